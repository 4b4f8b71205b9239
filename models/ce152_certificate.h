// Certified inner ROA' interval of the CE152 feedback-linearised loop (controller `fl`,
// docs/models.md "Certified inner intervals"; engine/validated.h).
//
// In ζ = (δx, v, ζ3), ζ3 = (α − a1 δx)/a3, α = v̇ of (26b), the loop is exactly ζ̇ = Mζ,
// M = A − BK, wherever the amplifier is unsaturated and i > 0 (models/ce152.h). The inverse
// map is x = x_e + ζ1, v = ζ2 and the positive root i = sqrt(N/c(x)),
// N = g + (k_x/m) ζ2|ζ2| + a1 ζ1 + a3 ζ3, c = L0 f f′/m of (25). If on E_c = {ζᵀPζ ≤ c}
//   (a) x_min < x < 0 (no stop event of the device range),
//   (b) c(x) > 0 and N > c(x) i_floor² (i above the current at which the run is stopped as
//       diverged, so the FL law is defined),
//   (c) with amplifier limits: u_min ≤ u(s) ≤ u_max for the FL control u of the state,
// then E_c is invariant and every run from Φ⁻¹(E_c) converges. (a) and (b) involve linear
// forms of ζ and c over the x-range of E_c only, so they are proven directly; (c), nonlinear,
// by a box cover of E_c (validated::cover_ball) with u in interval arithmetic.
#pragma once
#include <array>
#include <optional>
#include <vector>

#include "engine/closed_loop.h"
#include "engine/ellipsoid_design.h"
#include "engine/interval.h"
#include "engine/validated.h"
#include "engine/validated_flow.h"
#include "models/ce152.h"

namespace roasweep::ce152 {

// f, f′, f″ of (25) over every x in `x` (interval arithmetic).
void f_interval(const Params& p, const Interval& x, Interval out[3]);

class FlCertifier {
 public:
  FlCertifier(const Plant& plant, const RowVec3& K, double i_floor);

  using Box = std::array<Interval, 3>;
  // The state (x, v, i) over a box of ζ; nullopt when N/c is not provably positive.
  std::optional<Box> inverse(const Box& zeta) const;
  // The FL control voltage over Φ⁻¹ of a box of ζ (the whole line when undefined).
  Interval control(const Box& zeta) const;
  const validated::IMat& closed_loop() const { return M_; }

  // (a)–(c) on E_c for the Lyapunov matrix of `cert`.
  bool prove_level(const validated::LyapunovCertificate& cert, double c,
                   validated::CoverResult* cover = nullptr) const;
  std::optional<CertifiedInterval> certify() const;
  // The Lyapunov certificate certify() proves its levels for (the designed invariant
  // ellipsoid of M in ζ, or the one of MᵀP + PM = −I); with `limits`, the linear forms and
  // their rooms it was designed for.
  std::optional<validated::LyapunovCertificate> certificate(
      std::vector<validated::OutputLimit>* limits = nullptr) const;

  // The extension by segments of starts (models/ce152_certificate_flow.cpp): where (a)–(c)
  // hold on a box of ζ (the state inside the device range, i above the floor, the FL control
  // within the amplifier limits) the loop is exactly ζ̇ = Mζ; the FlowModel of that loop with
  // this test as its admissible set.
  bool admissible(const Box& zeta) const;
  validated::FlowModel flow_model() const;
  // The piece X of the line (SI displacements) carried as a segment of its starts
  // ζ0(d) = (d, 0, (c(x_e + d) i_e² − g − a1 d)/a3) (the curve's deviation from the chord
  // in the initial bound), proven to enter {ζᵀPζ ≤ c} (P = cert.P).
  validated::FlowResult prove_piece(const validated::FlowModel& fm, const validated::LyapunovCertificate& cert,
                                    double c, const Interval& X, const validated::FlowOptions& fo) const;
  // `base` (certify()'s interval, its level_low of certificate()) extended outward piece by
  // piece of the line, at most max_steps validated steps per side; step h (s).
  std::optional<CertifiedInterval> extend(const CertifiedInterval& base, long max_steps, double h) const;

 private:
  Interval c_of(const Interval& x, Interval* dc = nullptr) const;  // c(x), c′(x)
  Plant plant_;
  RowVec3 K_;
  double i_floor_;
  Interval a1_, a3_, a23_, a33_, b3_, kappa_, g_, xe_;
  validated::IMat M_;
  std::array<Interval, 3> c_N_;  // N − g − κ ζ2|ζ2| = c_N · ζ
  std::array<Interval, 3> c_nu_;  // ν = a23 ζ2 + a33 ζ3 − b3 Kζ (desired ζ̇3)
};

}  // namespace roasweep::ce152
