// Progress of a sweep on stderr: points done/total, simulations per second, elapsed time
// and ETA. On a terminal, a live bar redrawn in place (at most 10 times a second);
// otherwise a plain line every `every_s` seconds. Not thread-safe: callers serialise.
#pragma once
#include <chrono>
#include <cstddef>
#include <iosfwd>

namespace roasweep {

class Progress {
 public:
  // `already` points were done before this run (resume); they count towards done/total but
  // not towards the rates and the ETA.
  Progress(std::ostream& os, std::size_t total, std::size_t already, bool enabled, bool tty,
           double every_s);
  void point_done(long simulations);
  void finish();  // final line (and newline after a live bar)
  double elapsed_s() const;

 private:
  void draw(bool final_line);
  std::ostream& os_;
  std::size_t total_, already_, done_ = 0;
  long sims_ = 0;
  bool enabled_, tty_;
  double every_s_;
  std::chrono::steady_clock::time_point start_, last_;
  bool drawn_ = false;
};

std::string format_duration(double seconds);  // "1:05", "1:02:03"

}  // namespace roasweep
