// Seed 003 (Dušek, Tuček, Novotný, Honc, JMMM 587 (2023) 171330): first-principle model of
// the Humusoft CE152 magnetic levitation device ("ce152").
//
// x ≤ 0 is the ball position measured from the coil's lower edge (up positive), v = ẋ,
// i the coil current, u the control voltage of the current amplifier:
//   (25)  f(x) = x/√(x² + r_c²) − (x − l_c)/√((x − l_c)² + r_c²),   L(x) = L1 + L0 f²(x)
//   (26a) ẋ = v
//   (26b) v̇ = (L0/m) f(x) f′(x) i² − g − (k_x/m) v|v|
//   (26c) [L1 + L0 f²(x)] di/dt = k_a u − (R_L + 2 L0 f(x) f′(x) v) i
//   (21b) R_L = R + R_s (1 + k_a k_s)
//   (26d) y = a x + b
//   (27a) equilibrium current: g = (L0/m) f(x_e) f′(x_e) i_e²
// Parameters: Table 1 (a = 842.4561 V/m, b = 4.830 V, range −0.0057 m ≤ x ≤ 0), Table 2
// (k_a = 100, k_s = 13.33, R_s = 0.25 Ω, R = 3.5 Ω, L1 = 0.03 H), Table 3 (m = 8.28 g,
// g = 9.81), Table 4 MerStat00 (L0 = 3.300e−3 H, l_c = 79.21 mm, r_c = 5.973 mm). k_x is
// not given (default 0). SEED SLIPS: (27c) prints i_n = k_a u_n where (29c) and Table 2 mean
// the DC gain k_A = k_a/R_L; Table 2 gives k_A = 0.297 (= 100/337.0) but Table 3 0.287;
// Table 1 prints the lower limit as −(d − D) for −(D − d). We use k_A = k_a/R_L throughout.
//
// Controllers (the paper specifies none), `controller` = "lqr" (default) or "fl":
// lqr: LQR gain K on the linearisation about the set point, cost ∫ δx² + ρ δu² dt (ρ is the
// tuning parameter), u = u_e − K δ on the nonlinear plant (LqrLoop below).
// fl: the same gain K applied through EXACT feedback linearisation in the coordinates
//   ζ = (δx, v, ζ3),  ζ3 = (α(x, v, i) − a1 δx)/a3,  α = v̇ of (26b),
// which coincide with (δx, v, δi) to first order. The control solves ζ̇3 = A₃ζ + b₃(−Kζ)
// for u, so that where the amplifier is unsaturated and i > 0 the closed loop is exactly
// ζ̇ = (A − BK) ζ: the same linearisation as plain LQR, and a Lyapunov ellipsoid of A − BK
// in ζ is an exact certificate.
#pragma once
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "engine/closed_loop.h"
#include "engine/linalg.h"
#include "engine/validated_flow.h"
#include "models/model.h"

namespace roasweep::ce152 {

using Mat3 = Eigen::Matrix<double, 3, 3>;
using Vec3 = Eigen::Matrix<double, 3, 1>;
using RowVec3 = Eigen::Matrix<double, 1, 3>;

struct Params {
  // Table 3
  double mass_kg = 0.00828;
  double g_m_per_s2 = 9.81;
  // Table 2
  double amp_gain = 100.0;          // k_a
  double loop_gain = 13.33;         // k_s
  double sense_resistance_ohm = 0.25;  // R_s
  double coil_resistance_ohm = 3.5;    // R
  double l1_h = 0.03;               // L1 = L_inf
  // Table 4, MerStat00
  double l0_h = 3.300e-3;
  double coil_length_m = 79.21 * 1e-3;  // l_c (79.21 mm as a user types it, bit for bit)
  double coil_radius_m = 5.973e-3;  // r_c
  double drag_kg_per_m = 0.0;       // k_x (not given in the paper)
  // Table 1
  double sensor_gain_v_per_m = 842.4561;  // a
  double sensor_offset_v = 4.830;         // b
  double x_min_m = -0.0057;               // −(D − d): the ball lies on the pad
  // Controller and operating point
  double set_point_m = -0.00285;    // ASSUMED default: middle of the range
  double u_min_v = -std::numeric_limits<double>::infinity();
  double u_max_v = std::numeric_limits<double>::infinity();

  double load_resistance_ohm() const {  // (21b)
    return coil_resistance_ohm + sense_resistance_ohm * (1.0 + amp_gain * loop_gain);
  }
  double dc_gain_a_per_v() const { return amp_gain / load_resistance_ohm(); }  // k_A
};

// f(x) of (25) and its first derivatives (k = 0..3) on any scalar type.
template <class T>
void f_derivs(const T& x, double l_c, double r_c, T out[4]) {
  // φ(w) = w/√(w² + r²): φ′ = r²/(w²+r²)^{3/2}, φ″ = −3r² w/(w²+r²)^{5/2},
  // φ‴ = 3r²(4w² − r²)/(w²+r²)^{7/2}
  const double r2 = r_c * r_c;
  auto phi = [&](const T& w, T o[4]) {
    using std::sqrt;
    const T q = w * w + r2;
    const T sq = sqrt(q);
    const T q32 = q * sq;
    o[0] = w / sq;
    o[1] = r2 / q32;
    o[2] = -3.0 * r2 * w / (q32 * q);
    o[3] = 3.0 * r2 * (4.0 * w * w - r2) / (q32 * q * q);
  };
  T a[4], b[4];
  phi(x, a);
  phi(x - l_c, b);
  for (int k = 0; k < 4; ++k) out[k] = a[k] - b[k];
}

// Plant with its equilibrium at the set point.
struct Plant {
  Params p;
  double i_e = 0, u_e = 0;
  double a1 = 0, a3 = 0;      // ∂v̇/∂x, ∂v̇/∂i
  double a23 = 0, a33 = 0, b3 = 0;  // current row of the linearisation
  Mat3 A() const;
  Vec3 B() const;
  // c(x) = L0 f f′/m and its derivatives c′, c″
  template <class T>
  void c_derivs(const T& x, T out[3]) const {
    T f[4];
    f_derivs(x, p.coil_length_m, p.coil_radius_m, f);
    const double k = p.l0_h / p.mass_kg;
    out[0] = k * f[0] * f[1];
    out[1] = k * (f[1] * f[1] + f[0] * f[2]);
    out[2] = k * (3.0 * f[1] * f[2] + f[0] * f[3]);
  }
};

// Equilibrium current (27a) at the set point; throws InputError when there is none.
Plant make_plant(const Params& p);

// LQR gain for cost ∫ δx² + ρ δu² dt on (A, B).
RowVec3 lqr_gain(const Plant& plant, double rho);

// What both ce152 loops share: the state (x, v, i) started at the equilibrium current, the
// signals (u, y), the range and saturation stop events, the closed-loop matrix A − BK and
// its scaled Lyapunov certificate (scale_, P_, level_).
// The state of both ce152 loops: (x, v_x, i).
const std::vector<StateSpec>& states();

class Ce152Loop : public ClosedLoop {
 public:
  int dim() const override { return 3; }
  bool has_jacobian() const override { return true; }
  std::span<const EventSpec> events() const override { return events_; }
  void initial_state(double displacement, double* s) const override;
  double stiffness_hint() const override { return stiffness_; }
  std::vector<std::string> state_names() const override { return state_names_of(states()); }
  std::vector<std::vector<std::string>> state_aliases() const override { return state_aliases_of(states()); }
  // The equilibrium state: (x_e, 0, i_e) of (27a).
  void equilibrium_state(double* s) const override;
  std::vector<std::string> state_units() const override { return state_units_of(states()); }
  std::vector<std::string> signal_names() const override { return {"u", "y"}; }

  Mat3 closed_loop_matrix() const;  // A − BK
  double lyapunov_level() const { return level_; }
  // The certificate's scaling S (z = S⁻¹δ) and Lyapunov matrix P.
  const Vec3& lyapunov_scale() const { return scale_; }
  const Mat3& lyapunov_matrix() const { return P_; }
  const Plant& plant() const { return plant_; }
  const RowVec3& gains() const { return K_; }

 protected:
  Ce152Loop(const Plant& plant, const RowVec3& K) : plant_(plant), K_(K) {}
  // The captured/escaped range events (both directions: a run that starts outside the
  // device range ends when it crosses back), then `extra`, then a restart event at each
  // finite amplifier limit.
  void set_events(const std::vector<EventSpec>& extra);
  // Sets stiffness_ and scale_ (1 mm and the matching velocity and current scales) and
  // returns A~ = S⁻¹(A − BK)S; `stable` tells whether A − BK is Hurwitz.
  Mat3 scaled_closed_loop(bool& stable);
  // The restart-event values u − u_max, u − u_min at the finite limits, from g[k] on.
  void saturation_event_values(double u, double* g, int k) const;

  Plant plant_;
  RowVec3 K_;
  std::vector<EventSpec> events_;
  Vec3 scale_;
  Mat3 P_;
  double level_ = 0;
  double stiffness_ = 0;
};

class FlLqrLoop final : public Ce152Loop {
 public:
  FlLqrLoop(const Plant& plant, const RowVec3& K);

  void rhs(const double* s, double* ds) const override;
  void jacobian(const double* s, double* J) const override;
  void event_functions(const double* s, double* g) const override;
  bool converged(const double* s) const override;
  std::string describe_valid_range() const override;
  std::string describe_convergence() const override;
  void signals(const double* s, double* out) const override;

  // Certified inner interval (models/ce152_certificate.h), computed on the first call.
  std::optional<CertifiedInterval> certified_interval() const override;
  // With RoaOptions::certify_corner (opt-in): certified_interval() extended outward, each
  // piece of the line carried as a segment of starts through the exactly linear loop until
  // inside its E_c (FlCertifier::extend); at most `max_steps` validated steps per side.
  std::optional<CertifiedInterval> certified_interval_corner(long max_steps) const override;
  // The validated step of that extension, in units of 1/stiffness_hint().
  static constexpr double kSegmentStep = 0.25;

  Vec3 fl_coordinates(const double* s) const;
  double control(const double* s) const;  // unsaturated u
  double current_floor() const { return i_floor_; }

  template <class T>
  void rhs_t(const T* s, T* ds) const;

 private:
  template <class T>
  T control_t(const T* s) const;

  double i_floor_ = 0;  // current below which the FL law is undefined (stop, diverged)
  mutable std::once_flag cert_once_;
  mutable std::optional<CertifiedInterval> cert_;
  mutable std::mutex seg_mutex_;
  mutable long seg_steps_ = -1;
  mutable std::optional<CertifiedInterval> seg_;  // certified_interval_corner
};

// Plain LQR, u = sat(u_e − K δ), δ = (x − x_e, v, i − i_e), on the nonlinear plant.
// Converged set: a sublevel set of the Lyapunov function of A − BK (scaled). Its level is
// first estimated in floating point (the second-order remainders of v̇ and di/dt bounded
// on the box the ellipsoid spans from a grid of c, c′, c″, (1/L)′, (2mc/L)′, with a factor 2
// to spare, inside half the device range, drive unsaturated), then the largest level at or
// below the estimate (halving) that prove_converged_set proves is used (none: ROA' = 0).
class LqrLoop final : public Ce152Loop {
 public:
  LqrLoop(const Plant& plant, const RowVec3& K);

  void rhs(const double* s, double* ds) const override;
  void jacobian(const double* s, double* J) const override;
  void event_functions(const double* s, double* g) const override;
  bool converged(const double* s) const override;
  std::string describe_convergence() const override;
  std::string describe_valid_range() const override;
  void signals(const double* s, double* out) const override;

  double control(const double* s) const;  // saturated u
  double lyapunov_value(const double* s) const;
  double lyapunov_derivative(const double* s) const;  // along the nonlinear rhs

  // Proof, in outward-rounded interval arithmetic (models/ce152_lqr_certificate.cpp), that
  // {V ≤ level} lies in the basin of an equilibrium: the equilibrium z* is enclosed (a sign
  // change of c(x) i(x)² − g along the line of v = 0, di/dt = 0), and on
  // E* = {(z − z*)ᵀP(z − z*) ≤ (√level + √V(z*))²} ⊇ {V ≤ level} the derivative of
  // (z − z*)ᵀP(z − z*) is negative off z* (validated::annulus_bound, the Jacobian enclosed
  // at z*, the remainders from c, c′, c″, (1/L)′, (2mc/L)′ on the box of E*), E* lies inside
  // the device range with i > 0, and the drive is unsaturated on it.
  bool prove_converged_set(double level) const;
  // Certified inner interval: the largest level c of V for which V̇ < 0 is proven on the
  // annulus {level ≤ V ≤ c} by the norm bound (validated::annulus_bound), E_c inside the
  // device range with i > 0 and the drive unsaturated; computed on the first call.
  std::optional<CertifiedInterval> certified_interval() const override;
  // The same with V̇ < 0 proven by the norm bound or the cover of directions
  // (validated::prove_annulus_decrease; RoaOptions::certify_cover, opt-in). No extension.
  std::optional<CertifiedInterval> certified_interval_cover(long extend_steps) const override;
  // The proof of one level c of those (cover: with the cover of directions).
  bool prove_certified_level(double c, bool cover) const;
  // With RoaOptions::certify_corner (opt-in): certified_interval() extended outward, each
  // piece of the line carried as a segment of starts z~ + u s + E until inside its E_c
  // (validated::prove_segment_enters, models/ce152_lqr_certificate_flow.cpp); with
  // certify_cover as well, the cover's E_c extended this way. At most `max_steps` validated
  // steps per side; computed once per budget.
  std::optional<CertifiedInterval> certified_interval_corner(long max_steps) const override;
  std::optional<CertifiedInterval> certified_interval_cover_corner(long max_steps) const override;
  // The loop over boxes of z = S⁻¹(x − x_e, v, i − i_e), for validated integration: inside
  // the device range with i > 0 (admissible); with amplifier limits, the drive's Clarke
  // derivative sat′ ∈ [0, 1] at a corner and the two branches' Jacobians
  // (FlowModel::jac_branches; they differ in the current's row only).
  validated::FlowModel flow_model() const;
  // The certificate (extents T, g) of the converged set's P for the scaled linear loop.
  std::optional<validated::LyapunovCertificate> flow_certificate() const;
  // The piece X of the line (SI displacements) carried as the segment of its starts, proven
  // to enter {zᵀPz ≤ c} (P = cert.P).
  validated::FlowResult prove_piece(const validated::FlowModel& fm, const validated::LyapunovCertificate& cert,
                                    double c, const Interval& X, const validated::FlowOptions& fo,
                                    int max_split = kSegmentSplit) const;
  // `base` (its level_low of P_) extended by segments, at most max_steps validated steps per side.
  std::optional<CertifiedInterval> extend(const CertifiedInterval& base, long max_steps) const;
  // The validated step, in units of 1/stiffness_hint(), and the halvings of a segment in
  // flight (SegmentOptions::max_split).
  static constexpr double kSegmentStep = 0.05;
  static constexpr int kSegmentSplit = 0;

  template <class T>
  void rhs_t(const T* s, T* ds) const;

 private:
  std::optional<CertifiedInterval> certify(bool cover) const;
  mutable std::once_flag cert_once_, cover_once_;
  mutable std::optional<CertifiedInterval> cert_, cover_;
  mutable std::mutex seg_mutex_;
  mutable long seg_steps_ = -1, cover_seg_steps_ = -1;
  mutable std::optional<CertifiedInterval> seg_, cover_seg_;  // certified_interval_corner, _cover_corner
};

// v̇ and di/dt of (26b)–(26c) for a given control voltage u.
template <class T>
void plant_rhs(const Plant& pl, const T* s, const T& u, T* ds) {
  const Params& p = pl.p;
  T c[3];
  pl.c_derivs(s[0], c);
  T f[4];
  f_derivs(s[0], p.coil_length_m, p.coil_radius_m, f);
  const double kappa = p.drag_kg_per_m / p.mass_kg;
  const T av = s[1] < 0.0 ? T(-s[1]) : s[1];
  ds[0] = s[1];                                                   // (26a)
  ds[1] = c[0] * s[2] * s[2] - p.g_m_per_s2 - kappa * s[1] * av;  // (26b)
  const T Lx = p.l1_h + p.l0_h * f[0] * f[0];                     // L(x)
  ds[2] = (p.amp_gain * u - (p.load_resistance_ohm() + 2.0 * p.mass_kg * c[0] * s[1]) * s[2]) / Lx;  // (26c)
}

const ModelSpec& spec();

}  // namespace roasweep::ce152
