#include "engine/outcome.h"

namespace roasweep {

std::optional<Outcome> outcome_from_name(std::string_view name) {
  for (int i = 0; i < kNumOutcomes; ++i) {
    if (outcome_name(static_cast<Outcome>(i)) == name) return static_cast<Outcome>(i);
  }
  return std::nullopt;
}

}  // namespace roasweep
