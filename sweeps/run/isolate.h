// Readers of user-named HDF5 files (`info`, `regress`, `merge`) run in a child process.
// The HDF5 library checks little of a file's metadata (files written with the default
// format bounds carry no metadata checksums) and can crash on crafted or damaged bytes
// (SIGSEGV in the global heap, aborts in its free lists). The parent only waits: a child
// killed by a signal is reported as a damaged file (exit 2), never as a crash of roasweep
// (docs/failures.md).
#pragma once
#include <functional>
#include <string>
#include <vector>

namespace roasweep {

// Runs `body` in a forked child with its stdout and stderr captured, then replays them and
// returns the child's exit status. In the child, InputError is "roasweep: error: ..." (2),
// OutputError "roasweep: output error: ..." (4), any other exception a read error naming
// `files` (2). A child ended by a signal: one line naming `files` and the signal, exit 2.
// A child still running after read_time_limit_s(files) is killed: exit 2 (the library can
// also loop forever on damaged metadata).
int run_isolated(const std::vector<std::string>& files, const std::function<int()>& body);

// 30 s + 2 s per MiB of the files: far beyond any read of a sound file (a results file of
// 10^4 points reads in milliseconds). ROASWEEP_READ_TIME_LIMIT_S overrides it (tests).
double read_time_limit_s(const std::vector<std::string>& files);

// `message`, prefixed by "PATH: " unless it names `path` already: every reader's error
// names its file.
std::string naming_file(const std::string& path, const std::string& message);

}  // namespace roasweep
