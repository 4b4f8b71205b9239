// Seed 000 (Shariatmadari & Komaee): a magnetic ball levitated under a permanent magnet
// that a slew-rate-limited linear servomotor moves along its axis, stabilised by LQR on
// the approximate linearisation plus exact feedback linearisation.
//
// State s = (x, v_x, y, v_y) [m, m/s, m, m/s]: x ball displacement from the equilibrium
// (positive away from the magnet), y servo rod position (positive towards the ball).
//   (5a) ẋ = v_x
//   (5b) v̇_x = −σ v_x + a(x − y)
//   (5c) ẏ = v_y
//   (5d) v̇_y = −α v_y + sat(ξ; αS),   ξ = −(2ζω_n − α) v_y − ω_n² y + ω_n² u
// with (4) a(z) = g − F_m(z + d)/m, σ = (9/2) η/(ρ_m r²), and (1)
//   F_m(w)/m = k · χ/(1+χ/3) · 1/(2ρμ0) · (−d B²/dw),  1/B²(w) ≈ polynomial p(w),
// so F_m/m = k C p′/p² with C = χ/(1+χ/3)/(2ρμ0); d solves F_m(d)/m = g.
//
// Controller: u = μ(s) of (9)–(11): ũ = −K (x, v_x, ỹ, ṽ_y) with K the cross-term LQR gain
// for the linearisation (6) and cost (8); ỹ, ṽ_y from (9a)–(9b); u from (10).
// NOTE on (10): the last term of (10) as printed, −(1/ω_n²)(a″/a′)(v_x − v_y)², has the
// wrong sign; differentiating (9b) along (5) gives +(1/ω_n²)(a″/a′)(v_x − v_y)². Only with
// the + sign is the feedback-linearised dynamics exactly (6) (tests/test_pm_model.cpp checks
// both: the printed sign leaves an O((v_x−v_y)²) error). We implement the corrected law.
#pragma once
#include <array>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "engine/closed_loop.h"
#include "engine/linalg.h"
#include "engine/polyfit.h"
#include "models/model.h"

namespace roasweep::pm {

// Physical constants and parameters, SI units.
struct Params {
  // Magnet and ball material, eq. (1) and §II-A.
  double density_kg_per_m3 = 7800.0;   // ρ = ρ_m = 7.8 g/cm³
  double susceptibility = 1e3;         // χ
  double mu0 = 4e-7 * 3.14159265358979323846;  // H/m
  double g_m_per_s2 = 9.806;           // Fig. 3 caption
  double magnet_scale = 1.0;           // k (Fig. 7)
  int fit_order = 5;                   // polynomial order for 1/B²
  // Servo, eq. (2), §II-B.
  double omega_n_per_s = 39.8;
  double zeta = 0.7;
  double alpha_per_s = 67.0;
  double slew_rate_m_per_s = 81.62e-3;
  // Ball and medium, eqs. (3)–(4).
  double radius_m = 0.5e-3;
  double viscosity_pa_s = 0.0;
  // Stop criteria (docs/models.md, "Seed 000: stop criteria").
  double capture_distance_m = 10e-3;   // w below: captured (fit invalid there)
  double escape_distance_m = 0.0;      // w above: escaped; 0 = no distance cut (default)
  double stroke_m = 0.0;               // servo end stops at y = ±stroke; 0 = unlimited
  double servo_travel_m = 1.0;         // |y| above: diverged
  // The escape criteria of docs/models.md (recovery provably impossible). Off only for
  // studies and tests of those criteria (C++ API, not a model parameter).
  bool physical_escape = true;
};

// The fitted magnet: F_m/m and its derivatives as functions of the distance w.
class MagnetModel {
 public:
  // distance_m strictly increasing, field_t > 0 (checked by the caller), fit of 1/B².
  MagnetModel(const std::vector<double>& distance_m, const std::vector<double>& field_t,
              const Params& p);
  // F_m(w)/m and its first three w-derivatives.
  void accel(double w, double out[4]) const;
  double accel(double w) const;
  // B(w) of the fit, tesla.
  double field(double w) const;
  double w_min() const { return wmin_; }
  double w_max() const { return wmax_; }
  const ScaledPolynomial& inv_b2() const { return poly_; }
  double coefficient() const { return coef_; }  // k C  [m²/s² per (1/T²)/m … see header]

  template <class T>
  void accel_t(const T& w, T out[3]) const;  // F_m/m, d/dw, d²/dw² on any scalar type

 private:
  ScaledPolynomial poly_;
  double coef_ = 0.0;  // k χ/(1+χ/3)/(2ρμ0)
  double wmin_ = 0.0, wmax_ = 0.0;
};

// Plant with its equilibrium: a(z), a′(0), σ, d.
struct Plant {
  Params p;
  std::shared_ptr<const MagnetModel> magnet;
  double d = 0.0;       // equilibrium distance (m)
  double a1 = 0.0;      // a′(0) (1/s²)
  double sigma = 0.0;   // σ (1/s)
  // a(z), a′(z), a″(z), a‴(z)
  void a_derivs(double z, double out[4]) const;
};

// Throws InputError when there is no equilibrium in the data range.
Plant make_plant(const Params& p, std::shared_ptr<const MagnetModel> magnet);

// Servo acceleration of (2b)/(5d): −α v_y + sat(−(2ζω_n − α) v_y − ω_n² y + ω_n² u; αS).
template <class T>
T servo_accel(const Params& p, const T& y, const T& vy, const T& u) {
  const double wn = p.omega_n_per_s, lim = p.alpha_per_s * p.slew_rate_m_per_s;
  const T xi = -(2 * p.zeta * wn - p.alpha_per_s) * vy - wn * wn * y + wn * wn * u;
  const T sat = xi > lim ? T(lim) : (xi < -lim ? T(-lim) : xi);
  return -p.alpha_per_s * vy + sat;
}

// The smallest w ≥ w_from (to 0.01 mm) beyond which, provably, the fitted force satisfies
// F_m(w′)/m < c for every w′ ≥ w (and 1/B² > 0): Descartes' rule of signs on the Taylor
// coefficients of c p² − kC p′ and of p at w, p the fitted 1/B² (eq. (1)), all in
// outward-rounded interval arithmetic (c and the stored coefficients taken as exact). +∞ if
// no such w ≤ 1 m. Used by the escape criteria.
double certified_force_below(const MagnetModel& magnet, double c, double w_from);

// Linearisation (6): A, B; the cost (8) as Q, R, N.
struct Linearization {
  Mat4 A;
  Vec4 B;
};
Linearization linearize(const Plant& plant);
// Cross-term LQR gains for (6) with cost (8); residual out if non-null.
RowVec4 lqr_gains(double a1, double sigma, const Params& p, double beta,
                  double* residual = nullptr);

// The state of the closed loop (5): (x, v_x, y, v_y), ball and magnet.
const std::vector<StateSpec>& states();

class PmClosedLoop final : public ClosedLoop {
 public:
  PmClosedLoop(const Plant& plant, const RowVec4& K, bool printed_sign_of_eq10 = false);

  int dim() const override { return 4; }
  void rhs(const double* s, double* ds) const override;
  bool has_jacobian() const override { return true; }
  void jacobian(const double* s, double* J) const override;
  std::span<const EventSpec> events() const override { return events_; }
  void event_functions(const double* s, double* g) const override;
  void reset_state(int event_index, double* s) const override;
  bool converged(const double* s) const override;
  std::string describe_convergence() const override;
  std::string describe_valid_range() const override;
  void initial_state(double x0, double* s) const override;
  double stiffness_hint() const override { return stiffness_; }
  std::vector<std::string> state_names() const override { return state_names_of(states()); }
  // The equilibrium of (5) is s = 0 (x, y measured from it).
  void equilibrium_state(double* s) const override;
  std::vector<std::string> state_units() const override { return state_units_of(states()); }
  std::vector<std::string> signal_names() const override { return {"u", "w", "xi"}; }
  void signals(const double* s, double* out) const override;
  // Certified inner interval (models/pm_certificate.h), computed on the first call; none for
  // the printed sign of (10), whose loop is not exactly linear.
  std::optional<CertifiedInterval> certified_interval() const override;
  // Extended by validated integration of the saturated loop (FlCertifier::extend, defined in
  // models/pm_certificate.cpp); cached for the last budget asked.
  std::optional<CertifiedInterval> certified_interval_extended(long max_steps) const override;

  // Feedback-linearising coordinates (9): (x, v_x, ỹ, ṽ_y).
  Vec4 fl_coordinates(const double* s) const;
  double control(const double* s) const;           // u of (10)
  double saturation_argument(const double* s) const;  // ξ
  const Plant& plant() const { return plant_; }
  const RowVec4& gains() const { return K_; }
  Mat4 closed_loop_matrix() const;  // A − BK of (6)
  // Distances beyond which the escape criteria hold (see the .cpp): the ball's terminal
  // speed exceeds S there (∞ when g ≤ σS: the servo outruns the ball everywhere), and the
  // magnet's pull is below gravity there.
  double escape_speed_distance() const { return w_speed_; }
  double reach_distance() const { return w_reach_; }

  template <class T>
  void rhs_t(const T* s, T* ds) const;

 private:
  template <class T>
  T control_t(const T* s, T& xi) const;
  // The same with F_m/m and its first two derivatives at w = x − y + d already evaluated
  // (the right-hand side needs them too: one magnet evaluation per call, not two).
  template <class T>
  T control_t(const T* s, const T* f, T& xi) const;

  Plant plant_;
  RowVec4 K_;
  bool printed_sign_;
  double sat_limit_;  // αS
  enum class Ev { capture, escape_speed, escape_reach, escape_cut, sat_hi, sat_lo, travel_hi,
                  travel_lo, below_data, above_data, stop_hi, stop_lo };
  std::vector<EventSpec> events_;
  std::vector<Ev> kinds_;  // kinds_[i] is the criterion of events_[i]
  double w_speed_ = 0.0;   // escape_speed_distance()
  double w_reach_ = 0.0;   // reach_distance()
  Mat4 lyap_P_;       // Lyapunov matrix of A − BK, for the convergence neighbourhood
  double lyap_level_ = 0.0;
  double stiffness_ = 0.0;
  mutable std::once_flag cert_once_;
  mutable std::optional<CertifiedInterval> cert_;
  mutable std::mutex ext_mutex_;
  mutable long ext_steps_ = -1;  // budget of ext_ (−1: none computed)
  mutable std::optional<CertifiedInterval> ext_;
};

// Registry entry.
const ModelSpec& spec();

}  // namespace roasweep::pm
