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
//
// magnet_scale k (family only): F_m = k F₀(w) moves the equilibrium distance d (k F₀(d) = mg)
// and with it a(q) = g − k F₀(q + d)/m and a′(0). Each plant is taken at its own equilibrium
// (x0 measured from it) with its own feedback linearisation, so its FL loop is exactly
// ζ̇ = M(σ, a′(0))ζ in its own coordinates (9); FlCertifier takes kC, d and a′(0) as
// enclosures over the k sub-range (magnet_family), M is affine in a′(0) (its corners are
// proven), and the (σ, k) box is bisected, k and σ in turn.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "engine/interval.h"
#include "models/pm_certificate.h"
#include "models/pm_plant.h"

namespace roasweep::pm {

// The uncertain parameters of a cell (SI). A point interval is that parameter held fixed;
// the point's own value must lie in each range.
struct CellBox {
  Interval viscosity, radius, slew_rate;
  std::optional<Interval> magnet_scale;  // k; unset: held at the point's value
};

struct CellOptions {
  // false: the family of systems (each plant with its own feedback linearisation, as each
  // sweep point is computed); true: the point's feedback linearisation (σ0) on every plant.
  bool mismatch = false;
  int max_depth = 10;  // bisections of the σ range (at most 2^max_depth sub-ranges)
  // > 0 (the family only; `[roa] certify_corner` with `certify_extend`): each side of each
  // sub-range that bounds the cell's interval is extended by the corner model (segments of
  // starts, models/pm_cell_corner.cpp), at most this many validated steps per side and
  // sub-range. 0: the ellipsoids alone.
  long corner_steps = 0;
};

// One proven sub-range of a cell: its σ and k ranges and the ellipsoids that bound its two
// sides (Proof::low of `low`, Proof::high of `high`), each proven for every plant of it.
struct CellPiece {
  Interval sigma, k;
  FlCertifier::Proof low, high;
};

struct CellProof {
  bool proven = false;
  double low = 0.0, high = 0.0;  // m: every x0 in [−low, high] converges for every plant of the box
  Interval sigma;                // the σ range covered (1/s)
  Interval magnet_scale;         // the k range covered
  Interval d;                    // the equilibrium distances of its plants (m): enclosure
  double sat_limit = 0.0;        // α S_lo rounded down (m/s²)
  int pieces = 0;                // σ sub-ranges, each with its own Lyapunov matrix
  long boxes = 0;                // slabs of the final covers, summed over the sub-ranges
  std::string proof;             // one line: what was proven
  std::string refused;           // when not proven: which check failed, and where
  std::vector<CellPiece> sub_ranges;  // the proven sub-ranges (empty when not proven)
  // The interval of the ellipsoids alone (= low, high without CellOptions::corner_steps),
  // and what the corner extension used: sub-range sides extended, proven pieces of the line,
  // validated steps in them.
  double ellipsoid_low = 0.0, ellipsoid_high = 0.0;
  int corner_sides = 0;
  long corner_pieces = 0, corner_steps = 0;
};

// Why a magnet_scale cell is refused under model mismatch.
inline constexpr const char* kMagnetMismatch =
    "magnet_scale cells are certified for the family of plants only (each with its own feedback "
    "linearisation and equilibrium): a controller that keeps the point's magnet model k0 cancels "
    "g - k0 F0(w) where the plant has g - k F0(w), so the residual (k - k0) F0(w) moves the loop's "
    "equilibrium away from the point's, which the mismatch certificate (a term e4 gamma zeta2 vanishing "
    "at the equilibrium) does not cover";

// The cell certificate of the loop (plant `nominal`, gains K; `stroke_m` as FlCertifier's).
// Deterministic; throws nothing for a box it cannot prove (refused says why).
CellProof certify_cell(const Plant& nominal, const RowVec4& K, const CellBox& box, double stroke_m,
                       const CellOptions& opt = {});

// The enclosure of σ = 9η/(2ρr²) over the box's η and r (outward-rounded), joined with the
// stored (floating-point) σ at its corners and at the point; the point's σ itself when
// neither η nor r varies.
Interval sigma_range(const Plant& nominal, const CellBox& box);

// The plants of a magnet_scale range k (models/pm_cell_magnet.cpp): F_m = k F₀(w), the fitted
// polynomial shared. `enc` encloses, for every k of the range (the plant as make_plant builds
// it), kC, the equilibrium distance d (proven the unique root of kC F̂(d) = g in enc.d) and
// a′(0), with σ = `sigma`; `mid` is the plant at the range's midpoint (its σ = sigma.mid()),
// for designs and estimates only. !ok: `refused` says why (no equilibrium, or not proven).
struct MagnetFamily {
  bool ok = false;
  Plant mid;
  FlCertifier::Enclosure enc;
  std::string refused;
};
MagnetFamily magnet_family(const Plant& nominal, const Interval& k, const Interval& sigma, double stroke_m);

// ---- The corner extension of a cell (models/pm_cell_corner.cpp) ----
// The certifier of every plant of a sub-range for the validated flow: `ctrl` the point's plant
// at S = slew.lo, σ over piece.sigma, the magnets of piece.k (magnet_family; the point's when k
// is the point's value) and every saturation level αS, S in `slew` (set_slew_range). nullopt
// when the magnet family is not proven.
std::optional<FlCertifier> cell_certifier(const Plant& ctrl, const RowVec4& K, double stroke_m, const CellPiece& piece,
                                          const Interval& slew);
// With opt.corner_steps > 0, `out` (proven, its sub_ranges set; slew the cell's S range)
// extended per side: the sub-ranges in order of their bound, each one below the smallest
// extended bound so far extended by FlCertifier::extend with the corner model (cell_certifier:
// every solution of every plant of the sub-range from a proven piece enters its own E_c), up to
// that bound; the cell's bound is the smallest over the sub-ranges. The proof text names the
// method, the box and the bounds; ellipsoid_low/high keep the interval before it. Not under
// model mismatch (the flow model is the family's loop): the text says so. Deterministic.
void extend_cell_corner(const Plant& ctrl, const RowVec4& K, double stroke_m, const Interval& slew,
                        const CellOptions& opt, CellProof& out);

}  // namespace roasweep::pm
