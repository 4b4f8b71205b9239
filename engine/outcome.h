// How one closed-loop simulation ended (docs/architecture.md, "Outcomes"). Every run ends in
// exactly one of these; only `converged` counts as inside the region of attraction.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace roasweep {

enum class Outcome : std::uint8_t {
  converged = 0,   // entered the model's certified neighbourhood of the equilibrium
  captured,        // hit / fell into the actuator (e.g. w below the capture distance)
  escaped,         // left the valid range away from the actuator
  diverged,        // state blew up (non-finite, or beyond the model's divergence bounds)
  undecided,       // horizon reached without converging
  solver_failure,  // CVODE returned an error flag
};
inline constexpr int kNumOutcomes = 6;

constexpr std::string_view outcome_name(Outcome o) {
  constexpr std::array<std::string_view, kNumOutcomes> names = {
      "converged", "captured", "escaped", "diverged", "undecided", "solver_failure"};
  return names[static_cast<int>(o)];
}

// Number of simulations ending in each Outcome, and the message of the first
// solver_failure (CVODE's flag name and message, RunResult::message) so that a failure is
// reported with its cause, not only counted.
struct OutcomeCounts {
  std::array<long, kNumOutcomes> n{};
  std::string first_failure;  // message of the first solver_failure added; "" if none
  void add(Outcome o) { ++n[static_cast<int>(o)]; }
  void add(Outcome o, const std::string& message) {
    if (o == Outcome::solver_failure && first_failure.empty())
      first_failure = message.empty() ? "solver failure (no message)" : message;
    add(o);
  }
  long operator[](Outcome o) const { return n[static_cast<int>(o)]; }
  long total() const {
    long s = 0;
    for (long v : n) s += v;
    return s;
  }
  OutcomeCounts& operator+=(const OutcomeCounts& o) {
    for (int i = 0; i < kNumOutcomes; ++i) n[i] += o.n[i];
    if (first_failure.empty()) first_failure = o.first_failure;
    return *this;
  }
};

}  // namespace roasweep
