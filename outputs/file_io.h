// Checked POSIX file writes shared by the journal (outputs/journal.cpp) and the results
// file (outputs/results_file.cpp): every system call's failure is an exception that names
// the path and carries strerror(errno), so a full disk or a read-only directory is reported
// the same way by both.
#pragma once
#include <string>
#include <string_view>

namespace roasweep {

// Writes all of `data` to `fd`, repeating after short writes and EINTR. Throws
// std::runtime_error "PATH: write failed: <strerror>" on any other error.
void write_all(int fd, std::string_view data, const std::string& path);

// fsync of the directory holding `path`, so a rename or create there is durable. Best
// effort: silently skipped where the directory cannot be opened.
void sync_parent_dir(const std::string& path);

}  // namespace roasweep
