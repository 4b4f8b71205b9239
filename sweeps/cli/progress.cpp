#include "sweeps/cli/progress.h"

#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>

namespace roasweep {

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = std::lround(s);
  char b[32];
  if (t >= 3600)
    std::snprintf(b, sizeof b, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  else
    std::snprintf(b, sizeof b, "%ld:%02ld", t / 60, t % 60);
  return b;
}

Progress::Progress(std::ostream& os, std::size_t total, std::size_t already, bool enabled,
                   bool tty, double every_s)
    : os_(os), total_(total), already_(already), enabled_(enabled), tty_(tty), every_s_(every_s),
      start_(std::chrono::steady_clock::now()), last_(start_) {}

double Progress::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::point_done(long simulations) {
  ++done_;
  sims_ += simulations;
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  if (since >= (tty_ ? 0.1 : every_s_)) {
    last_ = now;
    draw(false);
  }
}

void Progress::finish() {
  if (!enabled_) return;
  draw(true);
}

void Progress::draw(bool final_line) {
  const double el = elapsed_s();
  const std::size_t done = already_ + done_;
  const double rate = el > 0 ? static_cast<double>(sims_) / el : 0.0;
  const std::size_t left = total_ - done;
  const double eta = done_ > 0 ? el / static_cast<double>(done_) * static_cast<double>(left) : NAN;
  char b[200];
  std::snprintf(b, sizeof b, "%zu/%zu points  %.0f sims/s  elapsed %s  ETA %s", done, total_, rate,
                format_duration(el).c_str(), left == 0 ? "0:00" : format_duration(eta).c_str());
  if (tty_) {
    constexpr int width = 30;
    const int filled = total_ ? static_cast<int>(width * done / total_) : width;
    std::string bar = "[" + std::string(static_cast<std::size_t>(filled), '#') +
                      std::string(static_cast<std::size_t>(width - filled), '.') + "] ";
    os_ << "\r" << bar << b << "\033[K";
    if (final_line) os_ << "\n";
    os_.flush();
    drawn_ = true;
  } else {
    os_ << "roasweep: " << b << "\n";
    os_.flush();
  }
}

}  // namespace roasweep
