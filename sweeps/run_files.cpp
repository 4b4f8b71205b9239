#include "sweeps/run_files.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <ostream>
#include <vector>

#include "engine/error.h"

namespace roasweep {

std::string journal_path(const std::string& output) { return output + ".journal"; }

bool file_exists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0;
}

namespace {

std::string parent_dir(const std::string& p) {
  const auto slash = p.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : p.substr(0, slash);
}

std::string base_name(const std::string& p) {
  const auto slash = p.find_last_of('/');
  return slash == std::string::npos ? p : p.substr(slash + 1);
}

}  // namespace

void check_output_path(const std::string& out, const std::string& config_path, const std::string& from) {
  const std::string dir = parent_dir(out);
  struct stat dst {};
  if (::stat(dir.c_str(), &dst) != 0 || !S_ISDIR(dst.st_mode))
    throw InputError(from + "output " + out + ": directory '" + dir + "' does not exist");
  if (::access(dir.c_str(), W_OK) != 0)
    throw InputError(from + "output " + out + ": directory '" + dir + "' is not writable (" +
                     std::strerror(errno) + ")");
  struct stat ost {};
  if (::stat(out.c_str(), &ost) == 0) {
    if (S_ISDIR(ost.st_mode)) throw InputError(from + "output " + out + " is a directory");
    struct stat cst {};
    if (::stat(config_path.c_str(), &cst) == 0 && cst.st_dev == ost.st_dev && cst.st_ino == ost.st_ino)
      throw InputError(from + "output " + out + " is the config file being read (" + config_path +
                       "); give another output path");
  }
}

RunLock::RunLock(const std::string& out, const std::string& from) : path_(out + ".lock") {
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw InputError(from + "output " + out + ": cannot create the lock file " + path_ + " (" +
                     std::strerror(errno) + ")");
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    char buf[32] = {0};
    const ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
    ::close(fd_);
    fd_ = -1;
    const std::string pid = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "?";
    throw InputError(from + "output " + out + " is being written by pid " + pid.substr(0, pid.find('\n')) +
                     " (another roasweep run holds " + path_ + "); wait for it or give another output");
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    // The lock holds without the pid text; only the message of a second run is poorer.
  }
}

RunLock::~RunLock() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());
  ::close(fd_);  // releases the flock
}

void remove_stale_partials(const std::string& out, std::ostream& log, bool quiet) {
  const std::string dir = parent_dir(out);
  const std::string prefix = base_name(out) + ".tmp-";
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
      if (pid > 0 && errno == EPERM) continue;  // exists, another user's
      stale.push_back((dir == "." && out.find('/') == std::string::npos ? "" : dir + "/") + name);
    }
    ::closedir(d);
  }
  const std::string jpath = journal_path(out);
  if (file_exists(jpath + ".rewrite")) stale.push_back(jpath + ".rewrite");
  for (const std::string& f : stale)
    if (::unlink(f.c_str()) == 0 && !quiet)
      log << "roasweep: removed " << f << " (partial file left by an interrupted write)\n";
}

}  // namespace roasweep
