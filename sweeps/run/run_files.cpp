#include "sweeps/run/run_files.h"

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
#include "outputs/file_io.h"

namespace roasweep {

std::string journal_path(const std::string& output) { return output + ".journal"; }

bool file_exists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0;
}

void check_output_path(const std::string& out, const std::vector<InputFile>& inputs, const std::string& from) {
  if (const std::string problem = output_path_problem(out, inputs); !problem.empty())
    throw InputError(from + "output " + problem);
}

RunLock::RunLock(const std::string& out, const std::string& from) : path_(out + ".lock") {
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK, 0644);
  if (fd_ < 0)
    throw InputError(from + "output " + out + ": cannot create the lock file " + path_ + " (" +
                     std::strerror(errno) + ")");
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {  // the pid is written into it
    ::close(fd_);
    fd_ = -1;
    throw InputError(from + "output " + out + ": the lock file " + path_ + " is not a regular file");
  }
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
  std::vector<std::string> removed = remove_dead_temporaries(out);
  for (std::string& f : remove_dead_temporaries(journal_path(out))) removed.push_back(std::move(f));
  const std::string rewrite = journal_path(out) + ".rewrite";  // written by older versions
  if (file_exists(rewrite) && ::unlink(rewrite.c_str()) == 0) removed.push_back(rewrite);
  if (!quiet)
    for (const std::string& f : removed)
      log << "roasweep: removed " << f << " (partial file left by an interrupted write)\n";
}

}  // namespace roasweep
