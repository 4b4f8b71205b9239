// Inside the tuning search (engine/tuning.h): the pieces its two optimisers share.
// tuning.cpp holds the settling time, the classic search and the entry points;
// tuning_fast.cpp the fast search on the payoff lattice.
#pragma once
#include "engine/tuning.h"

namespace roasweep::tuning_detail {

// The reported evaluation at theta: settling time and the plain ROA' search with the
// caller's RoaOptions (both searches end with it).
void finish(const LoopFactory& make_loop, double theta, Integrator& integ, const IntegratorOptions& iopt,
            const RoaOptions& ropt, const TuningOptions& topt, TuningResult& out);

// TuningSearch::fast (engine/tuning.h).
TuningResult fast_search(const LoopFactory& make_loop, Integrator& integ, const IntegratorOptions& iopt,
                         const RoaOptions& ropt, const TuningOptions& topt, const TuningWarmStart* warm);

}  // namespace roasweep::tuning_detail
