// Certified inner ROA' interval of seed 000's feedback-linearised loop (docs/models.md,
// "Certified inner intervals"; engine/validated.h for the generic machinery).
//
// In ζ = Φ(s) = (x, v_x, ỹ, ṽ_y) of (9) the unsaturated loop is exactly ζ̇ = Mζ, M = A − BK of
// (6)–(7). If on a sublevel set E_c = {ζᵀPζ ≤ c} (MᵀP + PM ≺ 0) every state s = Φ⁻¹(ζ)
//   (a) leaves the saturation of (5d) inactive: |ξ(s)| ≤ αS,
//   (b) has a′(x − y) > 0 (so (9) is invertible: x − y = a⁻¹(a′(0)(x − ỹ)) on a domain where a
//       is proven increasing),
//   (c) has w = x − y + d strictly inside [max(capture distance, first field sample),
//       min(escape distance, last field sample)] (no extrapolated force, no stop event),
//   (d) has |y| below the servo travel limit (and the stroke, when the model has one),
// then E_c is invariant and every run starting in Φ⁻¹(E_c) converges: ζ(t) = e^{Mt}ζ(0).
//
// ξ as a function of ζ: with q = x − y, r = a′(0)/a′(q), h = a″(q)/a′(q), D = ζ2 − ζ4,
// E = a′(0)(ζ1 − ζ3) = a(q) and Lζ = row 4 of M times ζ, eq. (10) substituted into (5d) gives
//   ξ = ℓζ + (r − 1)(Lζ − v̇_x − αD) + h r² D²,   ℓζ = Lζ + αζ4,   v̇_x = −σζ2 + E,
// whose linear part ℓζ is the linearised saturation argument. Only r and h are nonlinear,
// and they depend on ζ through E alone; so E_c is covered by slabs of E, on which r, h
// (the magnet polynomial in interval Horner form, a⁻¹ by a verified bracket) are enclosed by
// interval arithmetic and the linear forms are maximised over the slab in closed form.
#pragma once
#include <array>
#include <bit>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>

#include "engine/closed_loop.h"
#include "engine/interval.h"
#include "engine/validated.h"
#include "engine/validated_flow.h"
#include "engine/validated_segment.h"
#include "models/pm_levitation.h"

namespace roasweep::pm {

// The linear form c·z over a box (outward-rounded).
inline Interval dot4(const std::array<Interval, 4>& c, const Interval* z) {
  return c[0] * z[0] + c[1] * z[1] + c[2] * z[2] + c[3] * z[3];
}

class FlCertifier {
 public:
  // `stroke_m`: servo stroke limit |y| ≤ stroke (infinity: none beyond servo_travel_m).
  FlCertifier(const Plant& plant, const RowVec4& K,
              double stroke_m = std::numeric_limits<double>::infinity());
  // The same for every drag rate σ in `sigma` (plant and feedback linearisation alike, the
  // gains K fixed): σ enters M and ξ's forms as an interval (models/pm_cell_certificate.h).
  FlCertifier(const Plant& plant, const RowVec4& K, double stroke_m, const Interval& sigma);
  // The same for every plant whose σ, a′(0), equilibrium distance d and magnet coefficient
  // kC lie in the given enclosures (the fitted polynomial shared): every proof below holds
  // for each such plant in its own coordinates (9). `plant` serves the floating-point
  // estimates only (designs, point estimates, refutations).
  struct Enclosure {
    Interval sigma, a1, d, coef;
    // ≥ 0: the magnets of a magnet_scale range, each at its own equilibrium with
    // |a(0)| ≤ a0_eps; a(q) is then also enclosed by its mean-value form in d
    // (models/pm_cell_magnet.cpp), which keeps the correlation of kC and d.
    double a0_eps = -1.0;
  };
  FlCertifier(const Plant& plant, const RowVec4& K, double stroke_m, const Enclosure& enc);

  // a(q), a′(q), …, a^(n)(q) over every q in `q` (a = g − F_m(q + d)/m, eq. (4)), n ≤ 3.
  void a_derivs(const Interval& q, Interval* out, int n = 3) const;
  // Enclosure of every q in the domain of q (qdom_) with a(q) ∈ e; nullopt when some e ∈ e
  // has no preimage strictly inside it (or the bracket cannot be verified).
  std::optional<Interval> q_of(const Interval& e) const;

  using Box = std::array<Interval, 4>;
  // Φ⁻¹ over a box of ζ: enclosure of s = (x, v_x, y, v_y); nullopt as for q_of.
  std::optional<Box> inverse(const Box& zeta) const;
  // ξ over Φ⁻¹ of a box of ζ (the whole line when the box is not valid).
  Interval xi(const Box& zeta) const;
  double sat_limit() const { return sat_limit_.lo; }  // αS rounded down

  // The level searches end a cover as soon as it cannot succeed (prove_level: a narrow
  // failing slab one of whose ends fails at every depth), which leaves every proven level,
  // and so every certified bit, as the exhaustive cover has it; true: the exhaustive cover
  // (to check that in tests).
  void set_exhaustive(bool on) { exhaustive_ = on; }
  // Each level proof's cover starts where the previous proven cover of the same matrix was
  // tightest (Proof::focus), so a failing one ends sooner; false: every cover left to right.
  // The order changes no proven level, no slab count of a proven cover and no certified bit
  // (checked in tests), only the slabs of the failing covers.
  void set_focus(bool on) { focus_ = on; }
  // certify_detail proves the invariant ellipsoids of the saturated loop (below) beside the
  // unsaturated designs when on (RoaOptions::certify_saturated); off by default.
  void set_saturated(bool on) { saturated_ = on; }
  // The saturation level αS for every slew rate S in `S` (S.lo the plant's own): the flow
  // models (flow_model, corner_flow_model) then enclose the loop for each such level; the
  // checks of E_c keep its lower end (sat_limit()), which bounds αS from below for all of them
  // (a parameter cell's range of S, models/pm_cell_certificate.h).
  void set_slew_range(const Interval& S) { sat_limit_ = hull(sat_limit_, alpha_ * S); }

  // Closed-loop matrix M = A − BK in interval arithmetic (parameters as stored).
  const validated::IMat& closed_loop() const { return M_; }
  // The loop's fastest rate (the largest of |λ(M)|, σ and α at M's midpoint; the extension's
  // step is a fraction of its inverse) and the slowest mode's |Re λ(M)|; the extension's
  // corner pieces take the stiff step where fastest > ExtendOptions::stiff_ratio × slowest.
  struct Rates {
    double fastest = 0.0, slowest = 0.0;
  };
  Rates rates() const;
  // The linearised saturation argument ℓ (ℓζ = linear part of ξ), midpoints.
  Vec ell() const;

  // ξ at one point ζ in floating point (NaN outside the domain): for refutations and
  // tests only, never for a proof.
  // `tol_abs`: an absolute tolerance of a(q) = E for q = a⁻¹(E), besides the relative one.
  double xi_point(const Vec4& zeta, double tol_abs = 0.0) const;

  // Proof that (a)–(d) hold on E_c for the Lyapunov matrix of `cert`, by a cover of E_c
  // with slabs E ∈ [a, b] (validated::BallSlabs): on a slab q, r − 1 and h r² are
  // enclosed over the slab's E range, and ξ ≤ max over u ∈ [r − 1] of the maximum of the
  // linear form (ℓ + u m)ζ on the slab + max(h r², 0) max D² (likewise from below).
  bool prove_level(const validated::LyapunovCertificate& cert, double c,
                   validated::CoverResult* result = nullptr,
                   const validated::CoverOptions& opt = {}) const;

  // A proven ellipsoid: its Lyapunov certificate, the level c and the bounds on the line.
  struct Proof {
    validated::LyapunovCertificate cert;
    int design = 0;       // 1, 2: candidate_matrix(design); 0: MᵀP + PM = −I; 3: saturated
    Vec4 H = Vec4::Zero();  // design 3: the sector row (E_c ⊂ {|Hζ| ≤ αS})
    double level = 0.0;   // c
    double level_linear = 0.0;  // the level at which the linear part of ξ alone reaches αS
    long boxes = 0;       // slabs tested in the last successful cover
    int proofs = 0;       // level proofs attempted
    long tested = 0;      // slabs tested in all of them, proven or not
    double low = 0.0, high = 0.0;  // |x0| certified on each side (m)
    // Where the level proofs' covers start (prove_level): E at the tightest slab of the
    // last proven cover, in units of the half-range of E (NaN: none yet). Steers the order
    // of the slabs only.
    double focus = std::numeric_limits<double>::quiet_NaN();
  };
  // The designed matrix P (floating point; see the .cpp): design 1, or 2 with limits on
  // the factors of ξ's nonlinear terms. `margin`: design_invariant_ellipsoid's Lyapunov
  // margin (larger: a matrix that stays Lyapunov under larger changes of M).
  Mat candidate_matrix(int design, double margin = 1e-3) const;
  // Lyapunov proof, coarse level search (5 %) and line bounds for one P.
  std::optional<Proof> prove_candidate(const Mat& P, int design) const;
  // Narrows the level of a proof to 0.4 % and recomputes its line bounds.
  void refine(Proof& proof) const;
  struct Result {
    std::optional<Proof> low, high;  // the best proof for each side
  };
  Result certify_detail() const;

  // ---- Invariant ellipsoid of the saturated loop (models/pm_certificate_sat.cpp) ----
  // In ζ the saturated loop is exactly ζ̇ = Mζ + e4 (sat(ξ) − ξ)/r. For a row H with
  // |Hζ| ≤ αS, sat(ξ) − ξ = θ(Hζ − ξ) with θ ∈ [0, 1] (Hu–Lin sector), so V̇ is affine in θ
  // and E_c is invariant for the saturated loop when (1) MᵀP + PM ≺ 0, (2) V̇ < 0 at θ = 1,
  // i.e. 2ζᵀP(Mζ + e4 (Hζ − ξ(ζ))/r) < 0 on E_c \ {0}, (3) sup over E_c of |Hζ| ≤ αS, and
  // (b)–(d) hold on E_c. (2) per slab E ∈ [a, b]: (Hζ − ξ)/r = (H − ℓ + δ(H − ℓ + m_f) − w D)ζ
  // with δ = 1/r − 1 and w = h r D enclosed over the slab, an interval family of matrices
  // affine in (δ, w), proven negative definite at the four corners (congruence + Gershgorin).
  bool prove_level_saturated(const validated::LyapunovCertificate& cert, const Vec4& H, double c,
                             validated::CoverResult* result = nullptr,
                             const validated::CoverOptions& opt = {}) const;
  // Hu–Lin designs (engine/saturated_lmi.h) for the decay margins `eps` (1/s), each proven
  // with its level searched (5 %); candidates that fail are left out.
  std::vector<Proof> saturated_proofs(std::span<const double> eps) const;
  // P (with E_c ⊂ {|Hζ| ≤ αS} at c ≤ 1) proven for the saturated loop, level searched (5 %);
  // level 0 when no level is proven.
  Proof prove_saturated(const Mat& P, const Vec4& H) const;
  // The decay margins tried by certify_detail (fractions of M's slowest decay rate: 0.2).
  std::vector<double> saturated_margins() const;
  // Both sides; nullopt when no P can be proven a Lyapunov matrix of M.
  std::optional<CertifiedInterval> certify() const;
  // certify()'s interval and proof text from certify_detail()'s proofs (both sides given).
  CertifiedInterval certify_from(const Result& r) const;

  // ---- Extension by validated integration (engine/validated_flow.h) ----
  // The saturated loop in ζ: ζ̇ = Mζ + e4 (sat(ξ) − ξ)/r, r = a′(0)/a′(q) (exact while Φ is
  // invertible: (9b) gives ṽ_y′ = Lζ + (a′(q)/a′(0))(v̇_y − v̇_y|unsaturated)). Boxes are
  // admissible when (b)–(d) hold on them; the Jacobian encloses sat′ ∈ [0, 1] at the corners.
  validated::FlowModel flow_model() const;
  // The Jacobian over a box of g, the loop with the branch `branch` of sat extended smoothly
  // (0: ζ̇ = Mζ; ±1: ζ̇ = Mζ − e4 (ξ − branch·αS)/r), whatever ξ is on the box; its last row
  // with the high gains cancelled symbolically: g4 = (1 − ρ)(E + (α − σ)ζ2) − αζ4
  // − a′(0) w D² + branch·ρ αS, ρ = a′(q)/a′(0), w = a″(q)/a′(q)². False when (b)–(d) fail.
  bool branch_jacobian(std::span<const Interval> box, int branch, Interval* J) const;
  // flow_model with the Jacobian of the branches of sat that ξ's range on a box allows
  // (branch_jacobian, their hull where the range holds a corner): the Clarke Jacobian of the
  // loop, much narrower than flow_model's on saturated arcs (models/pm_certificate_corner.cpp).
  // sharp: also jac_branches (each branch's Jacobian) and a reference that stays finite
  // near E = 0 (SegmentOptions::branches, ExtendOptions::corner_sharp).
  validated::FlowModel corner_flow_model(bool sharp = false) const;
  struct ExtendOptions {
    long max_steps = 400000;    // validated steps per side (a deterministic budget)
    double t_max_s = 10.0;      // longest proven recovery (s)
    double min_piece_m = 1e-5;  // pieces narrower than this are not tried
    // Each piece as a segment of starts carried by the affine set model
    // (prove_piece_corner) instead of a ball around its midpoint; the step is then
    // corner_step / (the loop's fastest rate) instead of 0.25 / rate.
    bool corner = false;
    double corner_step = 0.01;
    // With corner: the log-norm and the defects bounded branch by branch of sat where a
    // segment's hull holds the corner (SegmentOptions::branches; corner_flow_model(true)).
    bool corner_sharp = true;
    int corner_split = 4;  // with corner_sharp: SegmentOptions::max_split
    // No piece is tried once the side's proven bound reaches this (m; a parameter cell
    // needs each sub-range only as far as the smallest bound of the others).
    double stop_at_m = std::numeric_limits<double>::infinity();
    // With corner_sharp, on a stiff loop (rates(): fastest > stiff_ratio × slowest):
    // validated steps up to stiff_step / slowest, the reference in RK4 substeps of
    // corner_step / rate (SegmentOptions::ref_h; stiff_step = 0: off). On by default: of
    // Figs. 5–7 only corn syrup (ratio 302–327) and r = 0.05 mm (1480) are above 100.
    double stiff_step = 0.01;
    double stiff_ratio = 100.0;
    double stiff_growth = 0.01;  // SegmentOptions::stiff_growth (growth_time: 1 / slowest)
  };
  struct Extension {
    double bound = 0.0;  // |x0| proven on the side (≥ the ellipsoid's bound)
    long pieces = 0;     // proven pieces of the line beyond the ellipsoid's bound
    long steps = 0;      // validated steps in them
    double t_max = 0.0;  // longest proven time to enter E_c
  };
  // Every x0 (sign `dir`) in [start, bound] is proven to reach E_c of `proof` (pieces of
  // the line, each a small P-ball around ζ0 of its midpoint, integrated until inside).
  Extension extend(const Proof& proof, int dir, double start, const ExtendOptions& opt) const;
  // The segment prover's options of a corner piece (the step fo.h = corner_step / rate).
  validated::SegmentOptions corner_segment_options(const ExtendOptions& opt, validated::FlowOptions fo,
                                                   double rate) const;
  // certify() followed by extend() on both sides; the proof text says what was added.
  std::optional<CertifiedInterval> certify_extended(const ExtendOptions& opt) const;

  // Every x0 ∈ X reaches E_c of `proof`: the piece as the segment ζ0(m) + u ρ ζ0′(m) with the
  // Taylor remainder of ζ0 proven, by validated::prove_segment_enters with corner_flow_model
  // (so.flow.norm: the remainder's norm; none: the proof's P).
  validated::FlowResult prove_piece_corner(const Proof& proof, const Interval& X,
                                           const validated::SegmentOptions& so) const;

  // ζ0(x0) = Φ(x0, 0, 0, 0) = (x0, 0, x0 − a(x0)/a′(0), 0).
  Vec4 initial_zeta(double x0) const;
  // The largest x̄ (side `direction` = ±1) with ζ0(x) ∈ E_c of `cert` proven for every x
  // between 0 and x̄ (m): the line's part of a certificate.
  double line_bound(const validated::LyapunovCertificate& cert, double level, int direction) const;

 private:
  // Values of a function of one double, remembered by the argument within one cover (a
  // small direct-mapped table; a miss recomputes, so the values are the function's own).
  template <class V>
  class PointMemo {
   public:
    template <class F>
    V operator()(double e, F&& f) {
      const auto b = std::bit_cast<std::uint64_t>(e);
      Entry& x = t_[(b ^ (b >> 17) ^ (b >> 37)) % kSize];
      if (!(x.key == e) || std::signbit(x.key) != std::signbit(e)) {
        x.key = e;
        x.value = f();
      }
      return x.value;
    }

   private:
    static constexpr int kSize = 64;
    struct Entry {
      double key = std::numeric_limits<double>::quiet_NaN();  // never equal: empty
      V value{};
    };
    std::array<Entry, kSize> t_;
  };
  // q_of's point estimates and verified ends (a slab's halves share its ends and each
  // other's).
  struct QMemo {
    PointMemo<double> point;
    PointMemo<std::optional<double>> lo, hi;
  };
  std::optional<Interval> q_of(const Interval& e, QMemo* memo) const;
  // prove_level's conditions on the slabs of one level (models/pm_certificate_level.cpp).
  class SlabCheck;
  // prove_level, its cover started at `focus` (Proof::focus; read and updated).
  bool prove_level(const validated::LyapunovCertificate& cert, double c, validated::CoverResult* result,
                   const validated::CoverOptions& opt, double* focus) const;
  // prove_candidate, with the line bounds only when `bounds`.
  std::optional<Proof> prove_candidate(const Mat& P, int design, bool bounds) const;
  // candidate_matrix, given design 1's matrix (design 2's first step).
  Mat candidate_matrix(int design, const Mat* design1, double margin = 1e-3) const;
  std::optional<double> q_end(double e, double q0, int side) const;
  void corner_sharp(validated::FlowModel& fm) const;  // corner_flow_model(true)'s additions
  // The floating-point right-hand side of the saturated loop in ζ (flow_model's f_point, a
  // guess only), ξ with q = a⁻¹(E) accepted to |a(q) − E| ≤ xi_tol_abs besides the relative
  // tolerance (xi_point).
  std::function<void(const double*, double*)> point_rhs(double xi_tol_abs = 0.0) const;
  struct Forms {  // values of the linear forms over a box
    Interval z[4], E, D, lin, mf;
  };
  Interval xi_from(const Forms& f, const Interval& q) const;
  double q_point(double e) const;  // floating-point a⁻¹(e) on the domain (NaN if none)

  // A failing slab narrower than 2^-kHopelessDepth of the cover's range has its ends checked
  // (the proven covers of the media's loops reach depths 9 to 15; failing ones went on to
  // the depth limit of 40).
  static constexpr int kHopelessDepth = 10;
  // a(q) over the magnets of Enclosure::a0_eps ≥ 0 (models/pm_cell_magnet.cpp), intersected
  // with `direct`, the direct enclosure.
  Interval family_a(const Interval& q, const Interval& direct) const;
  double family_eps_ = -1.0;
  bool exhaustive_ = false;
  bool focus_ = true;
  bool saturated_ = false;
  Plant plant_;
  RowVec4 K_;
  double y_limit_;
  Interval a1_, sigma_, W_, Z2_, alpha_, sat_limit_, d_, g_, coef_;
  validated::IMat M_;
  std::array<Interval, 4> c_E_, c_D_, c_lin_, c_mf_;  // coefficients in ζ
  Interval qdom_;  // the domain of q = x − y used: a′ > 0 proven on it, w = q + d inside the valid range
};

}  // namespace roasweep::pm
