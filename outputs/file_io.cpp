#include "outputs/file_io.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace roasweep {

void write_all(int fd, std::string_view data, const std::string& path) {
  std::size_t off = 0;
  while (off < data.size()) {
    const ssize_t n = ::write(fd, data.data() + off, data.size() - off);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(path + ": write failed: " + std::strerror(errno));
    }
    if (n == 0) throw std::runtime_error(path + ": write failed: no progress");
    off += static_cast<std::size_t>(n);
  }
}

std::string parent_dir(const std::string& p) {
  const std::size_t slash = p.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : p.substr(0, slash);
}

std::string base_name(const std::string& p) {
  const std::size_t slash = p.find_last_of('/');
  return slash == std::string::npos ? p : p.substr(slash + 1);
}

void sync_parent_dir(const std::string& path) {
  const int fd = ::open(parent_dir(path).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;  // best effort: some file systems do not allow it
  ::fsync(fd);
  ::close(fd);
}

namespace {

const char* kind_of(mode_t m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISSOCK(m)) return "a socket";
  if (S_ISLNK(m)) return "a symbolic link";
  return "not a regular file";
}

// "" when `path` is absent or may be replaced (a regular file, a symlink to one, a dangling
// symlink); else what is there.
std::string replaceable(const std::string& path) {
  struct stat lst {};
  if (::lstat(path.c_str(), &lst) != 0) return "";
  if (S_ISREG(lst.st_mode)) return "";
  if (!S_ISLNK(lst.st_mode)) return kind_of(lst.st_mode);
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || S_ISREG(st.st_mode)) return "";
  return std::string("a symbolic link to ") + kind_of(st.st_mode);
}

}  // namespace

bool same_file(const std::string& a, const std::string& b) {
  struct stat sa {}, sb {};
  return !a.empty() && !b.empty() && ::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0 &&
         sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

std::string output_path_problem(const std::string& path, const std::vector<InputFile>& inputs) {
  if (path.empty()) return "'': the output path is empty";
  const std::string name = base_name(path);
  if (name.empty() || name == "." || name == "..") return path + ": names a directory, not a file";
  // The temporary name (".tmp-PID") must fit too, so the limit is checked with it.
  const std::size_t tmp_extra = temporary_path(path).size() - path.size();
  if (name.size() + tmp_extra > NAME_MAX)
    return path.substr(0, 60) + "...: file name of " + std::to_string(name.size()) + " bytes is too long (at most " +
           std::to_string(NAME_MAX - tmp_extra) + ")";
  if (path.size() + tmp_extra >= PATH_MAX)
    return path.substr(0, 60) + "...: path of " + std::to_string(path.size()) + " bytes is too long (at most " +
           std::to_string(PATH_MAX - 1 - tmp_extra) + ")";
  const std::string dir = parent_dir(path);
  struct stat dst {};
  if (::stat(dir.c_str(), &dst) != 0) return path + ": directory '" + dir + "' does not exist";
  if (!S_ISDIR(dst.st_mode)) return path + ": directory '" + dir + "' does not exist (it is a file)";
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    return path + ": directory '" + dir + "' is not writable (" + std::strerror(errno) + ")";
  if (const std::string what = replaceable(path); !what.empty())
    return path + ": is " + what + "; only a regular file is ever replaced";
  for (const InputFile& in : inputs)
    if (same_file(path, in.path))
      return path + ": is " + in.role + " (" + in.path + "); give another output path";
  return "";
}

std::string temporary_path(const std::string& path) { return path + ".tmp-" + std::to_string(::getpid()); }

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)), tmp_(temporary_path(path_)) {
  if (const std::string what = replaceable(path_); !what.empty())
    throw std::runtime_error(path_ + ": is " + what + "; only a regular file is ever replaced");
  ::unlink(tmp_.c_str());
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd_ < 0) throw std::runtime_error(tmp_ + ": cannot create: " + std::strerror(errno));
}

AtomicFile::~AtomicFile() { discard(); }

void AtomicFile::discard() noexcept {
  if (fd_ >= 0) ::close(fd_);
  if (fd_ >= 0 || closed_) ::unlink(tmp_.c_str());
  fd_ = -1;
  closed_ = false;
}

void AtomicFile::write(std::string_view data) {
  if (fd_ < 0) throw std::logic_error(tmp_ + ": write after commit");
  try {
    write_all(fd_, data, tmp_);
  } catch (...) {
    discard();
    throw;
  }
}

void AtomicFile::fail(int err) {
  discard();
  throw std::runtime_error(tmp_ + ": write failed: " + std::strerror(err) + " (injected)");
}

void AtomicFile::commit() {
  if (fd_ < 0) throw std::logic_error(tmp_ + ": commit after commit");
  while (::fsync(fd_) != 0)
    if (errno != EINTR) {
      const std::string err = std::strerror(errno);
      discard();
      throw std::runtime_error(tmp_ + ": fsync failed: " + err);
    }
  const int fd = fd_;
  fd_ = -1;
  closed_ = true;
  if (::close(fd) != 0) {
    const std::string err = std::strerror(errno);
    discard();
    throw std::runtime_error(tmp_ + ": close failed: " + err);
  }
  // Checked again just before the rename: something else may have appeared at the path
  // while the data was written.
  if (const std::string what = replaceable(path_); !what.empty()) {
    discard();
    throw std::runtime_error(path_ + ": is " + what + "; only a regular file is ever replaced");
  }
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const std::string err = std::strerror(errno);
    discard();
    throw std::runtime_error(path_ + ": cannot rename " + tmp_ + " to it: " + err);
  }
  closed_ = false;
  sync_parent_dir(path_);
}

void write_file_atomically(const std::string& path, std::string_view data, int injected_errno) {
  AtomicFile f(path);
  if (injected_errno) {
    f.write(data.substr(0, data.size() / 2));
    f.fail(injected_errno);
  }
  f.write(data);
  f.commit();
}

std::vector<std::string> remove_dead_temporaries(const std::string& path) {
  const std::string dir = parent_dir(path);
  const std::string prefix = base_name(path) + ".tmp-";
  std::vector<std::string> stale;
  if (DIR* d = ::opendir(dir.c_str())) {
    while (const dirent* e = ::readdir(d)) {
      const std::string name = e->d_name;
      if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
      const std::string digits = name.substr(prefix.size());
      if (digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 9) continue;
      const long pid = std::stol(digits);
      if (pid == static_cast<long>(::getpid())) continue;
      if (pid > 0 && ::kill(static_cast<pid_t>(pid), 0) == 0) continue;  // still running
      if (pid > 0 && errno == EPERM) continue;                           // exists, another user's
      const std::string full = (path.find('/') == std::string::npos ? "" : dir + "/") + name;
      struct stat st {};
      if (::lstat(full.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) continue;
      stale.push_back(full);
    }
    ::closedir(d);
  }
  std::vector<std::string> removed;
  for (const std::string& f : stale)
    if (::unlink(f.c_str()) == 0) removed.push_back(f);
  return removed;
}

std::uint64_t check_input_file(const std::string& path, std::uint64_t max_bytes) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw std::runtime_error(path + ": cannot open file (" + std::strerror(errno) + ")");
  if (!S_ISREG(st.st_mode)) throw std::runtime_error(path + ": is " + std::string(kind_of(st.st_mode)) + ", not a regular file");
  const auto size = static_cast<std::uint64_t>(st.st_size);
  if (size > max_bytes)
    throw std::runtime_error(path + ": " + std::to_string(size) + " bytes, larger than the limit of " +
                             std::to_string(max_bytes) + " bytes");
  return size;
}

}  // namespace roasweep
