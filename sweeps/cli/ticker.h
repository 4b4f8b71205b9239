// A progress line on stderr for one long computation (a slice, a Python analysis): silent
// for the first `quiet_s` seconds, then every `every_s` seconds "LABEL: N simulations,
// T elapsed" (of about TOTAL when an estimate is known). It counts the process's
// simulations (engine/work.h), so it needs no hook in the algorithm it reports on.
#pragma once
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>

#include "engine/work.h"
#include "sweeps/cli/progress.h"

namespace roasweep {

class Ticker {
 public:
  explicit Ticker(std::string label, long long total = 0, double quiet_s = 3.0, double every_s = 5.0)
      : label_(std::move(label)), total_(total), start_sims_(work::simulations()),
        thread_([this, quiet_s, every_s] { loop(quiet_s, every_s); }) {}
  ~Ticker() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  Ticker(const Ticker&) = delete;
  Ticker& operator=(const Ticker&) = delete;

 private:
  void loop(double quiet_s, double every_s) {
    const auto t0 = std::chrono::steady_clock::now();
    auto next = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(quiet_s));
    std::unique_lock<std::mutex> lock(mu_);
    while (!cv_.wait_until(lock, next, [this] { return stop_; })) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const long long n = work::simulations() - start_sims_;
      std::string line = "roasweep: " + label_ + ": " + std::to_string(n) + " simulations";
      if (total_ > 0) line += " of about " + std::to_string(total_);
      line += ", " + format_duration(el) + " elapsed (Ctrl-C stops)\n";
      std::fputs(line.c_str(), stderr);
      std::fflush(stderr);
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(every_s));
    }
  }
  std::string label_;
  long long total_;
  long long start_sims_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace roasweep
