// Validated numerics for certified inner ROA' intervals (model-agnostic; a model supplies
// its closed-loop matrix, the linear functionals to keep small and a box test).
//
// The certificate pattern (docs/models.md, "Certified inner intervals"): a closed loop
// that is, or is bounded by, a linear system ζ̇ = Mζ in some coordinates ζ, a Lyapunov
// matrix P (MᵀP + PM ≺ 0, proven here in interval arithmetic) and a level c such that a
// model-specific property holds on the whole sublevel set E_c = {ζ : ζᵀPζ ≤ c}. The property
// is proven by covering E_c with boxes: with ζ = Tη (T ≈ chol(P)⁻¹, any nonsingular matrix
// of doubles) E_c lies inside the ball |η| ≤ ρ = sqrt(c/g), g a proven lower bound of
// λ_min(TᵀPT) ≈ 1; the ball's bounding box is bisected adaptively until each box either
// misses the ball or passes the model's interval test. A linear form ζ ↦ aᵀζ is aᵀT η on a
// box, whose range interval arithmetic gives exactly (each η_i appears once); over E_c it
// is at most |Tᵀa| ρ.
//
// Everything that decides a proof is computed in outward-rounded interval arithmetic
// (engine/interval.h); floating-point results (T, P from the design step, root estimates)
// are only guesses that the interval checks confirm or refuse. Deterministic: no
// randomness, no threads, fixed traversal order.
#pragma once
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "engine/interval.h"
#include "engine/linalg.h"

namespace roasweep::validated {

// A small dense matrix of intervals, row-major.
struct IMat {
  int rows = 0, cols = 0;
  std::vector<Interval> a;
  IMat() = default;
  IMat(int r, int c) : rows(r), cols(c), a(static_cast<std::size_t>(r) * c, Interval(0.0)) {}
  explicit IMat(const Mat& m);  // exact (point intervals)
  Interval& operator()(int i, int j) { return a[static_cast<std::size_t>(i) * cols + j]; }
  const Interval& operator()(int i, int j) const { return a[static_cast<std::size_t>(i) * cols + j]; }
  Mat mid() const;
};
IMat operator*(const IMat& A, const IMat& B);
IMat operator+(const IMat& A, const IMat& B);
IMat operator-(const IMat& A, const IMat& B);
IMat transpose(const IMat& A);

// Rigorous lower bound of λ_min over every symmetric matrix whose entries lie in S
// (Gershgorin discs; S square). May be negative or −inf.
double gershgorin_lower(const IMat& S);
// Proves that every symmetric matrix in S is positive definite: congruence with
// X ≈ chol(mid S)⁻ᵀ (a double matrix, so XᵀSX ∋ XᵀS'X for each member S') brings it near
// the identity, where Gershgorin decides. False when the proof fails.
bool prove_positive_definite(const IMat& S);

// Proven facts about a Lyapunov matrix P for ζ̇ = Mζ, M given as an interval matrix (its
// entries computed from the model's parameters in interval arithmetic).
struct LyapunovCertificate {
  Mat P;           // the matrix (exact doubles)
  Mat T;           // whitening: ζ = Tη
  double g = 0.0;  // λ_min(TᵀPT) ≥ g > 0
  // Radius of a ball in η that contains E_c = {ζᵀPζ ≤ c}: next_up(sqrt(c/g)).
  double radius(double c) const;
  // The coefficients Tᵀa of a linear form aᵀζ in η (a as an interval vector), for box
  // evaluations: aᵀζ = Σ (Tᵀa)_i η_i.
  std::vector<Interval> in_eta(std::span<const Interval> a) const;
  // sup over E_c of |aᵀζ| ≤ |Tᵀa| radius(c), given the coefficients in η.
  double bound(std::span<const Interval> a_eta, double c) const;
};
// P ≻ 0 and MᵀP + PM ≺ 0 for every M in `M`, proven; nullopt when either proof fails.
std::optional<LyapunovCertificate> prove_lyapunov(const IMat& M, const Mat& P);

// Annulus certificate for a nonlinear ż = f(z) (z in the coordinates of P, nominal
// equilibrium z = 0, f(0) ≈ 0 up to rounding of the equilibrium values): with f(z) =
// f(0) + Mz + r(z), Q = −(MᵀP + PM) and a model's bound |r_i(z)| ≤ K_i |z| on E_c (for
// example K_i = ½ ‖H_i‖_F w_max from a Hessian bound H_i ≥ |∂²f_i| on a convex set
// containing E_c and 0, w_max the largest norm on E_c of the components r_i depends on),
//   V̇ = 2zᵀP f(z) ≤ |z|² (−λ_min(Q) + 2 Σ_i |P_i·| K_i) + 2 |z| |P f(0)|
// (P_i· the i-th row of P), which is negative on {eps ≤ V ≤ c} when it is at
// |z| = r_lo = sqrt(eps/λ_max(P)) ≤ |z|. Every bound is computed in interval arithmetic
// (a stated Lipschitz-type bound: no cover).
struct AnnulusBound {
  double lq = 0;  // λ_min(Q), lower bound
  double pf = 0;  // |P f(0)|, upper bound
  double lp = 0;  // λ_max(P), upper bound
  std::vector<double> prow;  // |P_i·|, upper bounds
  // V̇ < 0 on {eps ≤ V ≤ c}, given K_i valid on E_c, proven.
  bool decreasing(double eps, std::span<const double> K) const;
};
// `M` the interval Jacobian at z = 0, `f0` an enclosure of f(0).
std::optional<AnnulusBound> annulus_bound(const LyapunovCertificate& cert, const IMat& M,
                                          std::span<const Interval> f0);

// Box cover of the ball |η| ≤ rho in R^n. `test(box)` must return true only if the
// property is proven for every point of the box (it may also return true when it proves
// that the box misses E_c). Boxes that miss the ball are skipped. A box whose test fails
// is bisected along its widest side, depth first, until max_depth or max_boxes.
struct CoverOptions {
  long max_boxes = 20000;  // tests allowed in one cover
  int max_depth = 40;      // bisections along one branch
  // cover_range: the half of a failing piece that contains `focus` is tested first (NaN:
  // the left one). The order changes neither which pieces a proven cover tests nor, for
  // tests and refutations that depend on the piece alone, whether a cover is proven; only
  // how soon a failing one ends.
  double focus = std::numeric_limits<double>::quiet_NaN();
};
struct CoverResult {
  bool proven = false;
  long tested = 0;    // boxes passed to `test`
  long accepted = 0;  // boxes on which the property was proven
  long skipped = 0;   // boxes outside the ball
  int depth = 0;      // deepest bisection used
  bool refuted = false;  // stopped by `refute`
};
// `refute(box)`, if given, is asked about a box whose test failed; returning true (e.g. the
// property fails at a point of the box inside E_c) ends the cover at once, unproven.
using BoxTest = std::function<bool(std::span<const Interval>)>;
CoverResult cover_ball(int n, double rho, const BoxTest& test, const CoverOptions& opt = {},
                       const BoxTest& refute = {});

// Slabs of the ball: S(a, b) = {|η| ≤ rho, eᵀη ∈ [a, b]}. For a model whose nonlinearity
// depends on one linear form E = eᵀη only (and is otherwise linear or quadratic in linear
// forms), a 1-D cover of E's range by slabs replaces a box cover of the ball: on each slab
// the nonlinear factors are enclosed by interval arithmetic over E ∈ [a, b], and linear
// forms are maximised over the slab in closed form.
//
// Rigorous upper bound of wᵀη over S(a, b) for an interval vector w (−inf when S is empty):
// with ê = e/|e|, t = êᵀη ∈ [a, b]/|e| ∩ [−rho, rho] and w = w∥ ê + w⊥,
// max = max_t w∥ t + |w⊥| sqrt(rho² − t²), which is rho |w| when the unconstrained maximiser
// t* = rho w∥/|w| lies in the t-range and the value at the nearer end otherwise. w and e
// enter through their midpoints, their radii through Cauchy–Schwarz terms.
class BallSlabs {
 public:
  BallSlabs(std::span<const Interval> e, double rho);
  struct Slab {
    bool empty = false, whole = false;
    Interval t_lo, t_hi;  // enclosures of the ends of the t-range
  };
  Slab slab(const Interval& range) const;  // range of E = eᵀη
  // A linear form prepared once (|w|², w∥, the radius term), for many slabs.
  struct Form {
    Interval w2, wpar, wperp, extra;
  };
  Form form(std::span<const Interval> w) const;
  double max(const Slab& s, const Form& f) const;
  double max(const Slab& s, std::span<const Interval> w) const { return max(s, form(w)); }
  Vec argmax(const Slab& s, std::span<const Interval> w) const;  // midpoints, floating point
  double rho() const { return rho_; }

 private:
  double rho_;
  Vec em_, eh_;
  Interval ne_, widen_;
};
// 1-D cover of `range` by pieces, bisected where `test` fails (depth first, left to right
// or towards CoverOptions::focus first), with the same budget and refutation rules as
// cover_ball.
using PieceTest = std::function<bool(const Interval&)>;
CoverResult cover_range(const Interval& range, const PieceTest& test, const CoverOptions& opt = {},
                        const PieceTest& refute = {});

// The largest c in (0, c_max] (to a relative tolerance) for which prove(c) holds: first
// c_max, then halving until a proof succeeds (at most max_halvings), then bisection in
// log c between the largest proven and the smallest refused level. Assumes nothing about
// monotonicity: the returned level is one for which prove() returned true. nullopt: none.
struct LevelResult {
  double level = 0.0;
  int proofs = 0;  // calls of prove()
};
std::optional<LevelResult> largest_proven_level(const std::function<bool(double)>& prove,
                                                double c_max, double rel_tol = 2e-3,
                                                int max_halvings = 40);
// Bisection in log c between a proven level `lo` and a refused (or untried) level `hi`,
// to hi ≤ lo (1 + rel_tol); returns the largest proven level.
LevelResult refine_level(const std::function<bool(double)>& prove, double lo, double hi,
                         double rel_tol);

// Along a ray x ∈ [0, x_max]: the largest x̄ such that g(x) ≤ c is proven for every x in
// [0, x̄], where `enclose(X)` returns an enclosure of g over the interval X and `point(x)`
// a floating-point value (used to place x̄ by bisection). The proof subdivides [0, x̄]
// adaptively (pieces ≥ x̄·1e-12); when it fails x̄ is lowered. Returns 0 if nothing is proven.
double largest_proven_prefix(const std::function<Interval(Interval)>& enclose,
                             const std::function<double(double)>& point, double c, double x_max);

// The quadratic form uᵀPv over boxes u, v (P as an interval matrix, each product rounded
// outward): the one enclosure of ζᵀPζ the certificates use.
Interval quad_form(const IMat& P, std::span<const Interval> u, std::span<const Interval> v);
// V(ζ(x)) = ζ(x)ᵀPζ(x) over every x of X along a curve ζ, given z ⊇ ζ(X), zm ⊇ ζ(m) for a
// point m of X and dz ⊇ ζ′(X): the direct enclosure z ᵀPz intersected with the mean-value
// form ζ(m)ᵀPζ(m) + 2 zᵀP dz (X − m) (the latter is O(|X|²) tight; the direct one wins on
// wide pieces). Both contain every value, so their intersection does.
Interval curve_quadratic(const IMat& P, std::span<const Interval> z, std::span<const Interval> zm,
                         std::span<const Interval> dz, const Interval& X, double m);

// Polynomials with interval coefficients (ascending powers). `taylor_shift`: the
// coefficients of p(s0 + t) for every p with coefficients in `a` and every s0 in `s0`
// (repeated synthetic division, in interval arithmetic).
std::vector<Interval> taylor_shift(std::vector<Interval> a, const Interval& s0);
// Descartes' rule of signs, proven: every coefficient ≥ 0 and the constant one > 0 (for
// every member of the intervals), so p(t) > 0 for all t ≥ 0.
bool positive_on_half_line(std::span<const Interval> a);

}  // namespace roasweep::validated
