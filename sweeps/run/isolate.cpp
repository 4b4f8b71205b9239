#include "sweeps/run/isolate.h"

#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <new>
#include <stdexcept>

#include "engine/error.h"
#include "engine/message.h"
#include "engine/text.h"

namespace roasweep {

namespace {

std::string names(const std::vector<std::string>& files) {
  std::string s;
  for (const std::string& f : files) s += (s.empty() ? "" : ", ") + shown(f, 200);
  return s;
}

int child_main(const std::vector<std::string>& files, const std::function<int()>& body) {
  int code = 0;
  try {
    code = body();
  } catch (const InputError& e) {
    std::cerr << "roasweep: error: " << message_line(e.what()) << "\n";
    code = 2;
  } catch (const OutputError& e) {
    std::cerr << "roasweep: output error: " << message_line(e.what()) << "\n";
    code = 4;
  } catch (const std::bad_alloc&) {
    std::cerr << "roasweep: error: " << names(files) << ": not a readable file (its sizes ask for more "
              << "memory than there is: damaged?)\n";
    code = 2;
  } catch (const std::exception& e) {
    std::cerr << "roasweep: error: " << names(files) << ": cannot be read: " << message_line(e.what()) << "\n";
    code = 2;
  }
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);
  return code;
}

void replay(int fd, int to) {
  if (::lseek(fd, 0, SEEK_SET) != 0) return;
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    for (ssize_t off = 0; off < n;) {
      const ssize_t w = ::write(to, buf + off, static_cast<std::size_t>(n - off));
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) return;
      off += w;
    }
  }
}

}  // namespace

double read_time_limit_s(const std::vector<std::string>& files) {
  if (const char* e = std::getenv("ROASWEEP_READ_TIME_LIMIT_S"); e && std::atof(e) > 0) return std::atof(e);
  double bytes = 0;
  for (const std::string& f : files) {
    struct stat st {};
    if (::stat(f.c_str(), &st) == 0) bytes += static_cast<double>(st.st_size);
  }
  return 30.0 + 2.0 * bytes / (1 << 20);
}

std::string naming_file(const std::string& path, const std::string& message) {
  if (message.find(path) != std::string::npos) return message;
  return path + ": " + message;
}

int run_isolated(const std::vector<std::string>& files, const std::function<int()>& body) {
  const int out_fd = ::memfd_create("roasweep-stdout", MFD_CLOEXEC);
  const int err_fd = ::memfd_create("roasweep-stderr", MFD_CLOEXEC);
  if (out_fd < 0 || err_fd < 0) throw std::runtime_error(std::string("memfd_create: ") + std::strerror(errno));
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    ::dup2(out_fd, STDOUT_FILENO);
    ::dup2(err_fd, STDERR_FILENO);
    ::_exit(child_main(files, body));
  }
  // The child is given read_time_limit_s(files); a child still reading then is stuck in
  // the library (damaged metadata can make it loop) and is killed.
  const double limit = read_time_limit_s(files);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit);
  int status = 0;
  for (long wait_us = 200;;) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (r < 0 && errno != EINTR) throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      ::close(out_fd);
      ::close(err_fd);
      std::cerr << "roasweep: error: " << names(files) << ": damaged or not an HDF5 file: reading it did not "
                << "finish within " << fmt_num(limit, "%.3g") << " s (the HDF5 library loops on it; stopped "
                << "in the checking child process)\n";
      return 2;
    }
    ::usleep(static_cast<useconds_t>(wait_us));
    wait_us = std::min(wait_us * 2, 20000L);
  }
  if (WIFSIGNALED(status)) {
    ::close(out_fd);
    ::close(err_fd);
    const int sig = WTERMSIG(status);
    const char* abbrev = sigabbrev_np(sig);
    if (sig == SIGINT || sig == SIGTERM) return 128 + sig;
    std::cerr << "roasweep: error: " << names(files) << ": damaged or not an HDF5 file: the HDF5 library "
              << "crashed reading it (SIG" << (abbrev ? abbrev : std::to_string(sig).c_str())
              << ", in the checking child process)\n";
    return 2;
  }
  replay(out_fd, STDOUT_FILENO);
  replay(err_fd, STDERR_FILENO);
  ::close(out_fd);
  ::close(err_fd);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 2;
}

}  // namespace roasweep
