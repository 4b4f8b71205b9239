// Checked POSIX file access shared by every writer (the results file, the region file, the
// journal, simulate's CSV) and by the readers of user-named files: every system call's
// failure is an exception that names the path and carries strerror(errno), so a full disk
// or a read-only directory is reported the same way everywhere (docs/failures.md).
//
// The rules for an output path, as `install` and `rsync` apply them: only a regular file
// (or a symbolic link, which is replaced, not followed) is ever replaced; a device, FIFO,
// socket or directory at the path is refused; a path naming a file the run reads (same
// device and inode, so through symbolic links, hard links and '..') is refused; the
// directory must exist and be writable and the name fit NAME_MAX / PATH_MAX. A write goes to
// "PATH.tmp-PID" (created exclusively, written, fsync'd) and is renamed over PATH only if
// PATH is still absent or a regular file, so PATH is the complete new file or untouched.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace roasweep {

// Writes all of `data` to `fd`, repeating after short writes and EINTR. Throws
// std::runtime_error "PATH: write failed: <strerror>" on any other error.
void write_all(int fd, std::string_view data, const std::string& path);

// fsync of the directory holding `path`, so a rename or create there is durable. Best
// effort: silently skipped where the directory cannot be opened.
void sync_parent_dir(const std::string& path);

// The directory part of `path` ("." when it has none) and its last component.
std::string parent_dir(const std::string& path);
std::string base_name(const std::string& path);

// A file a run reads, for the check that an output never replaces it.
struct InputFile {
  std::string role;  // "the config file being read", "a data file the run reads", "a shard being merged"
  std::string path;
};

// Why `path` cannot be an output, or "" when it can: empty, a name longer than NAME_MAX or
// a path longer than PATH_MAX, a missing or non-writable directory, something other than a
// regular file (or a symlink to one, or a dangling one) at the path, or one of `inputs`
// (same device and inode). The text starts with the path ("OUT: is a FIFO ...").
std::string output_path_problem(const std::string& path, const std::vector<InputFile>& inputs = {});

// Whether a and b name the same existing file (stat: same device and inode).
bool same_file(const std::string& a, const std::string& b);

// An output written in pieces: "PATH.tmp-PID" is created at once (so a bad path fails
// before any work), written as data comes, and renamed over PATH by commit(). Destroyed
// without commit (an exception, an error) it removes the temporary: PATH is untouched.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path);  // throws std::runtime_error naming the file
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  void write(std::string_view data);  // throws; the temporary is then removed
  void commit();                      // fsync, close, rename; throws; idempotent failure
  [[noreturn]] void fail(int err);    // an injected failure (outputs/fault.h): remove, throw
  const std::string& path() const { return path_; }

 private:
  void discard() noexcept;
  std::string path_, tmp_;
  int fd_ = -1;
  bool closed_ = false;  // closed, not yet renamed
};

// Writes `data` to `path` atomically (the rules above). `injected_errno` (outputs/fault.h)
// makes the write fail with that errno after half the data was written, as a real failure
// would. Throws std::runtime_error naming the file and the reason; nothing partial is left.
void write_file_atomically(const std::string& path, std::string_view data, int injected_errno = 0);

// The temporary file name write_file_atomically uses for `path` in this process.
std::string temporary_path(const std::string& path);

// Removes "PATH.tmp-PID" files beside `path` whose process PID no longer exists (kill -9
// during a write). Returns the names removed.
std::vector<std::string> remove_dead_temporaries(const std::string& path);

// For readers of user-named files: throws std::runtime_error "PATH: ..." unless `path` is
// a regular file (following symlinks) of at most `max_bytes` bytes; returns its size. A
// FIFO, device or directory is refused before it is opened, so nothing blocks or grows.
std::uint64_t check_input_file(const std::string& path, std::uint64_t max_bytes);

}  // namespace roasweep
