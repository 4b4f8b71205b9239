// The files of a sweep run beside its output OUT (sweeps/run/runner.h): the checks of the
// output path before any work, the advisory lock that keeps two runs off one OUT, and the
// clean-up of partial files an interrupted final write left (docs/failures.md).
#pragma once
#include <iosfwd>
#include <string>
#include <vector>

#include "outputs/file_io.h"

namespace roasweep {

std::string journal_path(const std::string& output);  // OUT.journal
bool file_exists(const std::string& path);

// Throws InputError (prefixed by `from`: the config line or "-o: ") when OUT cannot be
// written (outputs/file_io.h output_path_problem): empty, too long, its directory missing
// or not writable, not a regular file, or one of the files the run reads.
void check_output_path(const std::string& out, const std::vector<InputFile>& inputs, const std::string& from);

// An exclusive advisory lock (flock) on OUT.lock, holding the owner's pid, for the run's
// lifetime. A second run on the same OUT is refused with "OUT is being written by pid N".
// The lock dies with its process, so a killed run leaves no stale lock.
class RunLock {
 public:
  RunLock(const std::string& out, const std::string& from);  // throws InputError if held
  ~RunLock();
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;

 private:
  std::string path_;
  int fd_ = -1;
};

// Removes "OUT.tmp-PID" and "OUT.journal.tmp-PID" files of processes that no longer exist
// (kill -9 during the final write, or while a resume rewrote the journal).
void remove_stale_partials(const std::string& out, std::ostream& log, bool quiet);

}  // namespace roasweep
