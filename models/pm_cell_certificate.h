// Certified inner ROA' interval of seed 000's loop valid for a whole box of plant parameters
// (docs/certificates.md, "Whole parameter cells"; the point certificate: models/pm_certificate.h).
//
// The claim: the gains K of the point, fixed, acting on the plant (5) with ANY viscosity η,
// radius r and slew rate S in the box, converge from every x0 in [−low, high]. η and r enter
// the plant only through σ = 9η/(2ρr²), S only through the saturation level αS; |ξ| ≤ αS is
// checked against α S_lo (rounded down), which bounds αS for every S of the box. Two claims:
//  * the family (default): the feedback linearisation (9)–(11) uses the plant's own σ, as
//    each sweep point is computed; the FL loop is exactly ζ̇ = M(σ)ζ and ξ's linear forms
//    depend on σ, enclosed over the sub-range (FlCertifier with an interval σ).
//  * model mismatch (`mismatch`): the feedback linearisation keeps the point's σ0. In its
//    coordinates ζ = Φ(s) (Φ uses the magnet only: the same map for every plant of the box)
//      ζ̇ = M(σ) ζ + e4 γ ζ2,   γ = (a′(q)/a′(0) − 1)(σ − σ0),
//    since the controller cancels −σ0 v_x where the plant has −σ v_x and (9b)'s derivative
//    carries the difference into ṽ_y with the factor 1 − a′(q)/a′(0); ξ is the point's.
// The Lyapunov inequality MᵀP + PM ≺ 0 is affine in (σ, γ): it is proven at the corners
// (σ at the sub-range's ends; γ's extremes over the q range of the level set under
// mismatch), which proves it on their convex hull. The σ range is bisected until every
// sub-range has its own proven ellipsoid (a matrix thin along ξ stays Lyapunov only over a
// narrow range of σ); the cell's interval is the smallest over the sub-ranges.
#pragma once
#include <string>

#include "engine/interval.h"
#include "models/pm_plant.h"

namespace roasweep::pm {

// The uncertain parameters of a cell (SI). A point interval is that parameter held fixed;
// the point's own value must lie in each range.
struct CellBox {
  Interval viscosity, radius, slew_rate;
};

struct CellOptions {
  // false: the family of systems (each plant with its own feedback linearisation, as each
  // sweep point is computed); true: the point's feedback linearisation (σ0) on every plant.
  bool mismatch = false;
  int max_depth = 10;  // bisections of the σ range (at most 2^max_depth sub-ranges)
};

struct CellProof {
  bool proven = false;
  double low = 0.0, high = 0.0;  // m: every x0 in [−low, high] converges for every plant of the box
  Interval sigma;                // the σ range covered (1/s)
  double sat_limit = 0.0;        // α S_lo rounded down (m/s²)
  int pieces = 0;                // σ sub-ranges, each with its own Lyapunov matrix
  long boxes = 0;                // slabs of the final covers, summed over the sub-ranges
  std::string proof;             // one line: what was proven
  std::string refused;           // when not proven: which check failed, and where
};

// The cell certificate of the loop (plant `nominal`, gains K; `stroke_m` as FlCertifier's).
// Deterministic; throws nothing for a box it cannot prove (refused says why).
CellProof certify_cell(const Plant& nominal, const RowVec4& K, const CellBox& box, double stroke_m,
                       const CellOptions& opt = {});

// The enclosure of σ = 9η/(2ρr²) over the box's η and r (outward-rounded), joined with the
// stored (floating-point) σ at its corners and at the point; the point's σ itself when
// neither η nor r varies.
Interval sigma_range(const Plant& nominal, const CellBox& box);

}  // namespace roasweep::pm
