// The corner extension of a parameter cell of seed 000 (docs/certificates.md, "Whole parameter
// cells"): each sub-range's certified interval extended by the set model affine in the start
// (FlCertifier::prove_piece_corner, engine/validated_segment.h) with the loop's flow model
// enclosed over every plant of the sub-range.
//
// Why it proves the claim for every plant: in its own coordinates (9) each plant of the
// sub-range has the saturated FL loop ζ̇ = M(σ, a′(0))ζ + e4 (sat(ξ) − ξ)/r, and the flow model
// of the sub-range's certifier encloses f and its Clarke Jacobian over the box of ζ AND over
// every σ, kC, d, a′(0) of the sub-range's enclosures and every saturation level αS of the
// cell's S range. For one plant the error E = z − z̃ − u s of the segment obeys the same
// differential inequality with its own Jacobian and defect, each inside those enclosures, so
// the one bound ε (and the tube's admissibility) holds for each plant at once; the floating-
// point reference (the enclosures' middle) is only a guess. The start ζ0(x0) of each plant
// (x0 from its own equilibrium) is enclosed by the family's a(q) and a′(0). The target is the
// sub-range's own E_c, invariant for every plant of it (the cell's proof; (a)–(d) proven
// again by extend before the first piece).
#include <algorithm>
#include <exception>
#include <limits>
#include <numeric>
#include <sstream>
#include <string>

#include "models/pm_cell_certificate.h"

namespace roasweep::pm {

std::optional<FlCertifier> cell_certifier(const Plant& ctrl, const RowVec4& K, double stroke_m, const CellPiece& piece,
                                          const Interval& slew) {
  std::optional<FlCertifier> fc;
  const double k0 = ctrl.p.magnet_scale;
  if (piece.k.lo == k0 && piece.k.hi == k0) {
    fc.emplace(ctrl, K, stroke_m, piece.sigma);
  } else {
    const MagnetFamily fam = magnet_family(ctrl, piece.k, piece.sigma, stroke_m);
    if (!fam.ok) return std::nullopt;
    fc.emplace(fam.mid, K, stroke_m, fam.enc);
  }
  fc->set_slew_range(slew);
  return fc;
}

namespace {

struct CellCorner {
  double low = 0.0, high = 0.0;  // m: the cell's interval after the extension
  int sides = 0;                 // sub-range sides extended
  long pieces = 0, steps = 0;    // proven pieces of the line and validated steps in them
  double t_max = 0.0;            // longest proven entry time (s)
};

// Per side, the sub-ranges in order of their bound: each one below the smallest extended
// bound so far is extended by FlCertifier::extend with the corner model into its own E_c, up
// to that bound; the cell's bound is the smallest over the sub-ranges.
CellCorner extend_pieces(const Plant& ctrl, const RowVec4& K, double stroke_m, const Interval& slew,
                         const std::vector<CellPiece>& pieces, long max_steps) {
  CellCorner out;
  for (int dir : {-1, +1}) {
    auto bound = [&](std::size_t i) { return dir < 0 ? pieces[i].low.low : pieces[i].high.high; };
    std::vector<std::size_t> order(pieces.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return bound(a) < bound(b); });
    // The cell's bound on this side: the smallest over the sub-ranges of their extended
    // bounds. A sub-range whose ellipsoid already reaches the smallest so far cannot lower
    // it (an extension only grows a bound), so the loop ends there.
    double cur = std::numeric_limits<double>::infinity();
    for (std::size_t i : order) {
      const double b0 = bound(i);
      if (!(b0 < cur)) break;
      double reached = b0;
      const auto fc = cell_certifier(ctrl, K, stroke_m, pieces[i], slew);
      if (fc) {
        FlCertifier::ExtendOptions eo;
        eo.max_steps = max_steps;
        eo.corner = true;
        eo.stop_at_m = cur;
        try {
          const auto ext = fc->extend(dir < 0 ? pieces[i].low : pieces[i].high, dir, b0, eo);
          reached = ext.bound;
          out.pieces += ext.pieces;
          out.steps += ext.steps;
          out.t_max = std::max(out.t_max, ext.t_max);
        } catch (const std::exception&) {
          reached = b0;  // nothing proven beyond the ellipsoid (e.g. a reference that failed)
        }
      }
      ++out.sides;
      cur = std::min(cur, reached);
    }
    (dir < 0 ? out.low : out.high) = pieces.empty() ? 0.0 : cur;
  }
  return out;
}

std::string mm_range(const Interval& x) {
  std::ostringstream os;
  os.precision(5);
  os << "[" << x.lo * 1e3 << ", " << x.hi * 1e3 << "]";
  return os.str();
}

}  // namespace

void extend_cell_corner(const Plant& ctrl, const RowVec4& K, double stroke, const Interval& slew, const CellOptions& opt,
                        CellProof& out) {
  out.ellipsoid_low = out.low;
  out.ellipsoid_high = out.high;
  if (!(opt.corner_steps > 0)) return;
  if (opt.mismatch) {
    out.proof += "; not extended by the corner model (it integrates the family's loop, not the mismatch loop)";
    return;
  }
  const CellCorner c = extend_pieces(ctrl, K, stroke, slew, out.sub_ranges, opt.corner_steps);
  out.low = std::max(out.low, c.low);
  out.high = std::max(out.high, c.high);
  out.corner_sides = c.sides;
  out.corner_pieces = c.pieces;
  out.corner_steps = c.steps;
  std::ostringstream os;
  os.precision(4);
  os << "; extended by validated integration across the saturation corner (the corner model: each piece of the "
        "line a segment z~ + u s + E carried into its sub-range's own E_c, f and its Clarke Jacobian enclosed, "
        "branch by branch of sat, over the sub-range's sigma"
     << (out.magnet_scale.lo != out.magnet_scale.hi ? ", k" : "") << " and every saturation level alpha S, S in "
     << mm_range(slew) << " mm/s, so the one error bound holds for every plant of it; RK4 reference at "
        "the enclosures' middle and secant sensitivity, defect and log-norm bounds in outward-rounded interval "
        "arithmetic, no stop event on the tube; at most "
     << opt.corner_steps << " validated steps per side and sub-range): low " << out.ellipsoid_low * 1e3 << " -> "
     << out.low * 1e3 << " mm, high " << out.ellipsoid_high * 1e3 << " -> " << out.high * 1e3 << " mm ("
     << c.sides << " sub-range sides extended, " << c.pieces << " pieces, entry within " << c.t_max << " s)";
  out.proof += os.str();
}

}  // namespace roasweep::pm
