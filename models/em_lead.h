// Seed 002 (Sorour, MSc thesis IUG 2015): electromagnet ball levitation with a lead
// compensator acting on the NONLINEAR plant. Shared by em1d (§2.3) and the two components
// of the two-solenoid system em2d-vertical (§2.4.1) and em2d-horizontal (§2.4.2).
//
// Every one of the seed's plants has the form (x the ball coordinate along the controlled
// axis, i the driven coil current, v the drive voltage):
//   ẍ   = s0 + sA/(x − pA)² + cB i²/(x − pB)²          ball, (2.6) / (2.31) / (2.60)
//   di/dt = (v − R i)/L                                 driven coil, (2.7) / (2.33) / (2.61)
// em1d:       s0 = g, sA = 0,            cB = −K_c/m,  pB = 0  (x = gap below the magnet)
// vertical:   s0 = g, sA = 0,            cB = −(K_c1+K_c2)/m, R = R1+R2, L = L1+L2
// horizontal: s0 = 0, sA = −K_c1 I_hc²/m, pA = 0, cB = +K_c2/m, pB = b  (x from coil 1;
//             both coils ATTRACT the ball: see docs/models.md on the seed's sign slip)
//
// Controller: the seed's lead compensator C(s) = k (s + z)/(s + p) on the position error
// e = x − x_e, in the state-space form
//   ξ̇ = −p ξ + e,   y_c = k((z − p) ξ + e),   v = sat(v_e − sgn(a3) y_c; v_min, v_max)
// with the equilibrium voltage v_e as feed-forward. sgn(a3) (a3 = ∂ẍ/∂i at the equilibrium)
// makes the loop negative feedback: the seed's appendix scripts close unity feedback around
// −G(s) when the printed G(s) has a negative numerator, i.e. v − v_e = +C(s) e for a3 < 0.
//
// Closed-loop state s = (x, ẋ, i, ξ) [m, m/s, A, m·s].
#pragma once
#include <array>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "engine/closed_loop.h"
#include "engine/linalg.h"
#include "engine/validated_flow.h"
#include "engine/validated_segment.h"
#include "models/model.h"

namespace roasweep::em {

using Mat3 = Eigen::Matrix<double, 3, 3>;
using Vec3 = Eigen::Matrix<double, 3, 1>;

// The plant in the unified form above, SI units.
struct Plant {
  double s0_m_per_s2 = 0.0;      // constant acceleration (gravity along the axis)
  double sA_m3_per_s2 = 0.0;     // fixed-current coil: sA/(x − pA)²
  double pA_m = 0.0;
  double cB_m3_per_s2_a2 = 0.0;  // driven coil: cB i²/(x − pB)²
  double pB_m = 0.0;
  double resistance_ohm = 0.0;   // of the driven circuit
  double inductance_h = 0.0;
  double set_point_m = 0.0;      // x_e
  double x_low_m = 0.0;          // x below: run ends with low_outcome
  double x_high_m = 0.0;         // x above: run ends with high_outcome (+inf: no such bound)
  Outcome low_outcome = Outcome::captured;
  Outcome high_outcome = Outcome::escaped;
  std::string low_name = "captured by the magnet", high_name = "escaped (fell away)";
  bool high_threshold = false;   // the high bound is a distance cut (EventSpec::threshold)
  // Equilibrium, filled by equilibrate().
  double i_e = 0.0, v_e = 0.0;
  double a1 = 0.0, a3 = 0.0;     // ∂ẍ/∂x, ∂ẍ/∂i at the equilibrium

  template <class T>
  T accel(const T& x, const T& i) const {
    const T dA = x - pA_m, dB = x - pB_m;
    return s0_m_per_s2 + sA_m3_per_s2 / (dA * dA) + cB_m3_per_s2_a2 * i * i / (dB * dB);
  }
  // The stops of an axis that is the gap below a magnet: captured below capture_gap,
  // escaped above escape_gap (a distance cut; 0: none). Throws InputError unless
  // capture_gap < escape_gap when the cut is set.
  void set_gap_stops(double capture_gap_m, double escape_gap_m);
  // Solves for i_e > 0 and v_e; throws InputError (with `what` naming the model's
  // parameters) when the set point admits no equilibrium.
  void equilibrate(const std::string& what);
  // A, B of the linearisation in (δx, δẋ, δi), input δv: (2.18) / (2.45) / (2.74).
  Mat3 A() const;
  Vec3 B() const;
};

struct Lead {
  double gain_v_per_m = 0.0;  // k
  double zero_per_s = 0.0;    // z
  double pole_per_s = 0.0;    // p
};

struct Drive {
  double v_min_v = -std::numeric_limits<double>::infinity();
  double v_max_v = std::numeric_limits<double>::infinity();
};

// The state of the lead-compensated loops (em1d, em2d): (x, v_x, i, xi).
const std::vector<StateSpec>& lead_states();
// Their derived quantities (ModelSpec::derived; LeadSystem::derived() gives the values).
const std::vector<Quantity>& lead_derived();

class LeadLoop final : public ClosedLoop {
 public:
  // Throws InputError when the drive limits exclude v_e or the linear loop is unstable.
  LeadLoop(const Plant& plant, const Lead& lead, const Drive& drive);

  int dim() const override { return 4; }
  void rhs(const double* s, double* ds) const override;
  bool has_jacobian() const override { return true; }
  void jacobian(const double* s, double* J) const override;
  std::span<const EventSpec> events() const override { return events_; }
  void event_functions(const double* s, double* g) const override;
  bool converged(const double* s) const override;
  std::string describe_convergence() const override;
  void initial_state(double displacement, double* s) const override;
  void abs_tol_scale(double* scale) const override;
  double stiffness_hint() const override { return stiffness_; }
  std::vector<std::string> state_names() const override { return state_names_of(lead_states()); }
  std::vector<std::vector<std::string>> state_aliases() const override { return state_aliases_of(lead_states()); }
  // The equilibrium state: (x_e, 0, i_e, 0); the compensator state xi (xi' = -p xi + e) is in m*s.
  void equilibrium_state(double* s) const override;
  std::vector<std::string> state_units() const override { return state_units_of(lead_states()); }
  std::vector<std::string> signal_names() const override { return {"voltage", "error"}; }
  void signals(const double* s, double* out) const override;

  // Linearisation of the closed loop at the equilibrium, state (δx, δẋ, δi, ξ).
  Mat4 closed_loop_matrix() const;
  double voltage(const double* s) const;  // saturated drive voltage
  const Plant& plant() const { return plant_; }
  double lyapunov_level() const { return level_; }
  // Proof, in outward-rounded interval arithmetic, that the converged set {V ≤ level} lies
  // in the basin of an equilibrium: an equilibrium z* is enclosed (a sign change of the ball
  // acceleration along the equilibrium line of the compensator and the circuit), and on
  // E* = {(z − z*)ᵀP(z − z*) ≤ (√level + √V(z*))²} ⊇ {V ≤ level} the derivative of
  // (z − z*)ᵀP(z − z*) is negative off z* (validated::annulus_bound with f(z*) = 0, the
  // Jacobian enclosed over the box of z*, the Hessian over the box of E*), E* lies in the
  // valid range away from the coils and the drive is unsaturated on it. The constructor
  // uses the largest level (from the floating-point estimate down) this proves.
  bool prove_converged_set(double level) const;
  // The converged set {V ≤ level} proven by the cover of directions: {V ≤ eps0} by
  // prove_converged_set (eps0 = norm_level(), the norm bound's level) and V̇ < 0 on
  // {eps0 ≤ V ≤ level} about the nominal equilibrium by the norm bound or the cover
  // (proof::LevelProver, E_level admissible and the drive unsaturated on it).
  bool prove_converged_set_cover(double level) const;
  // The level the norm bound proves (prove_converged_set): the inner level of the cover's.
  double norm_level() const { return norm_level_; }
  // The certificate's coordinates z = S⁻¹(s − s_e) (S = diag(lyapunov_scale())) and V = zᵀPz.
  const Vec4& lyapunov_scale() const { return scale_; }
  const Mat4& lyapunov_matrix() const { return P_; }
  // V(s) = zᵀPz of the certificate and its derivative along the nonlinear rhs.
  double lyapunov_value(const double* s) const;
  double lyapunov_derivative(const double* s) const;
  // Certified inner interval (docs/models.md): the largest level c of the certificate's
  // V = zᵀPz for which V̇ < 0 is proven on {level ≤ V ≤ c} (validated::annulus_bound, the
  // Hessian of the ball acceleration bounded in interval arithmetic on the box of E_c), E_c
  // lies inside the valid range and the drive stays unsaturated: runs from there reach the
  // converged set. Computed on the first call.
  std::optional<CertifiedInterval> certified_interval() const override;
  // The proof of one level c of certified_interval() (E_c admissible and V̇ < 0 on
  // {level ≤ V ≤ c}, the norm bound or the cover of directions): false when refused.
  bool prove_certified_level(double c) const;
  // Extended outward by validated integration of the nonlinear loop (drive saturation
  // included) until inside E_c of certified_interval() (engine/validated_flow.h).
  std::optional<CertifiedInterval> certified_interval_extended(long max_steps) const override;
  // The opt-in proof (RoaOptions::certify_cover, docs/models.md §5): a Lyapunov matrix chosen
  // among designs (Ã + αI)ᵀP + P(Ã + αI) = −W by sampling V̇, and V̇ < 0 on {eps ≤ V ≤ c}
  // proven by the norm bound or a cover of directions (validated::prove_annulus_decrease);
  // the larger of its interval and that of P_ itself by the same proof. Extended by
  // validated integration from its E_c when extend_steps > 0. About 1-3 s per loop.
  std::optional<CertifiedInterval> certified_interval_cover(long extend_steps) const override;
  // With RoaOptions::certify_corner (opt-in): certified_interval() extended as
  // certified_interval_extended, each piece of the line carried as a segment of starts
  // z~ + u s + E (validated::prove_segment_enters) instead of a ball; with certify_cover as
  // well, the cover's E_c extended this way (certified_interval_cover_corner).
  std::optional<CertifiedInterval> certified_interval_corner(long max_steps) const override;
  std::optional<CertifiedInterval> certified_interval_cover_corner(long max_steps) const override;
  // The loop over boxes of the certificates' coordinates z (the drive's Clarke derivative
  // sat' in [0, 1] at a corner), for validated integration; with `branches`, the log-norm
  // bound and the defects of a tube that holds a corner from the two branches' Jacobians
  // (FlowModel::jac_branches; they differ in the circuit's row only).
  validated::FlowModel flow_model(bool branches = false) const;
  // The certificate (extents T, g) of a Lyapunov matrix of the scaled linear loop.
  std::optional<validated::LyapunovCertificate> flow_certificate(const Mat4& cert_P) const;
  // One piece X of the line (SI displacements) proven to enter {zᵀPz ≤ c} (P = cert.P): as a
  // ball around its centre or, with `segment`, as the segment of its starts.
  validated::FlowResult prove_piece(const validated::FlowModel& fm, const validated::LyapunovCertificate& cert,
                                    double c, const Interval& X, bool segment, const validated::FlowOptions& fo) const;
  // The segment of X's starts z0 + u s0 + E0 (E0 the rounding of X's centre and radius,
  // enclosed) proven to enter {zᵀPz ≤ c} by validated::prove_segment_enters with `so`.
  validated::FlowResult prove_segment(const validated::FlowModel& fm, const validated::LyapunovCertificate& cert,
                                      double c, const Interval& X, const validated::SegmentOptions& so) const;
  // The cover's Lyapunov matrix (after certified_interval_cover()).
  const Mat4& cover_matrix() const { return cover_P_; }
  // The validated step of the segment pieces, in units of 1/stiffness_hint() (ball pieces: 0.25).
  static constexpr double kSegmentStep = 0.01;

  template <class T>
  void rhs_t(const T* s, T* ds) const;

 private:
  template <class T>
  T voltage_t(const T* s) const;
  Vec4 scaled_deviation(const double* s) const;
  // Constructor parts: the stop and restart events of the plant and drive; the certified
  // neighbourhood (scale_, P_, level_, stiffness_).
  void set_events();
  void find_converged_set();

  Plant plant_;
  Lead lead_;
  Drive drive_;
  double sign_ = 1.0;              // v − v_e = −sign_ · y_c, sign_ = sgn(a3)
  std::vector<EventSpec> events_;  // low, high (if finite), reach escape (if it applies),
                                   // then saturation corners if finite
  bool has_high_ = false;          // x_high_m finite
  bool has_reach_ = false;         // the escape-beyond-reach criterion applies
  double reach_drive_v_ = 0.0;     // V = max(|v_min|, |v_max|)
  Vec4 scale_;                     // state scaling for the Lyapunov certificate
  Mat4 P_;                         // Lyapunov matrix of the scaled closed-loop matrix
  mutable std::once_flag cert_once_;
  mutable std::optional<CertifiedInterval> cert_;
  mutable std::mutex ext_mutex_;
  mutable long ext_steps_ = -1;
  mutable std::optional<CertifiedInterval> ext_;
  mutable std::once_flag cover_once_;
  mutable std::optional<CertifiedInterval> cover_;  // certified_interval_cover()
  mutable Mat4 cover_P_;                            // its Lyapunov matrix
  mutable long cover_ext_steps_ = -1;
  mutable std::optional<CertifiedInterval> cover_ext_;
  // `base` (level_low of the Lyapunov matrix cert_P) extended by validated integration.
  std::optional<CertifiedInterval> extend(const CertifiedInterval& base, const Mat4& cert_P, long max_steps,
                                         bool segment = false) const;
  mutable long seg_steps_ = -1, cover_seg_steps_ = -1;
  mutable std::optional<CertifiedInterval> seg_, cover_seg_;  // certified_interval_corner, _cover_corner
  double level_ = 0.0;
  double norm_level_ = 0.0;  // the converged level prove_converged_set proves
  double stiffness_ = 0.0;
};

// The System of a lead-compensated plant (no tuning parameter: the seed's compensator is
// fixed; sweep its gain, zero, pole as parameters).
std::unique_ptr<System> make_system(const Plant& plant, const Lead& lead, const Drive& drive);

// Parameter rows shared by the em specs: the lead compensator's (its defaults the model's
// compensator, quoted from `source`) and the drive limits (unset: unlimited).
std::vector<Setting> lead_params(const Lead& defaults, const std::string& source);
std::vector<Setting> drive_params();
// The ModelSpec of a lead-compensated em model: `name`, `summary`, `source` and `build`
// with lead_states(), lead_derived() and the compensator's gains (k, z, p).
ModelSpec lead_model_spec(std::string name, std::string summary, std::string source,
                          std::unique_ptr<System> (*build)(const ParamValues&, const DataSource&));
// Appends lead_params(defaults, source) and drive_params() to s.params and sets the em
// models' search defaults: scan step 0.1 mm, tolerance 0.01 mm, scan limit `scan_max` (m).
void add_lead_rows(ModelSpec& s, const Lead& defaults, const std::string& source, double scan_max);
// The drive limits of `rows` (drive_params) from `v`; throws InputError unless v_min < v_max.
Drive read_drive(const std::vector<Setting>& rows, const ParamValues& v);

}  // namespace roasweep::em
