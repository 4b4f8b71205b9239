#include "models/em_lead.h"
#include "engine/text.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/autodiff.h"
#include "engine/care.h"
#include "engine/error.h"
#include "engine/roots.h"

namespace roasweep::em {

// ----------------------------------------------------------------------------- plant --

void Plant::set_gap_stops(double capture_gap_m, double escape_gap_m) {
  if (escape_gap_m > 0 && !(capture_gap_m < escape_gap_m)) throw InputError("capture_gap must be below escape_gap");
  x_low_m = capture_gap_m;
  x_high_m = escape_gap_m > 0 ? escape_gap_m : std::numeric_limits<double>::infinity();
  low_name = "captured: gap < capture_gap";
  high_name = "escaped: gap > escape_gap (distance cut)";
  high_threshold = true;
}

void Plant::equilibrate(const std::string& what) {
  const double x = set_point_m;
  if (!(x > x_low_m && x < x_high_m))
    throw InputError(what + ": set point " + fmt_num(x * 1e3, "%g") + " mm is outside the valid range (" +
                     fmt_num(x_low_m * 1e3, "%g") + ", " + fmt_num(x_high_m * 1e3, "%g") + ") mm");
  const double dA = x - pA_m, dB = x - pB_m;
  // 0 = s0 + sA/dA² + cB i²/dB²  →  i² = −(s0 + sA/dA²) dB²/cB
  const double rest = s0_m_per_s2 + (sA_m3_per_s2 != 0.0 ? sA_m3_per_s2 / (dA * dA) : 0.0);
  const double i2 = -rest * dB * dB / cB_m3_per_s2_a2;
  if (!(i2 > 0) || !std::isfinite(i2))
    throw InputError(what + ": no equilibrium at the set point " + fmt_num(x * 1e3, "%g") +
                     " mm: the driven coil cannot balance an acceleration of " + fmt_num(rest, "%g") +
                     " m/s^2 there (it pulls the other way)");
  i_e = std::sqrt(i2);
  v_e = resistance_ohm * i_e;
  a1 = -2.0 * (sA_m3_per_s2 != 0.0 ? sA_m3_per_s2 / (dA * dA * dA) : 0.0) -
       2.0 * cB_m3_per_s2_a2 * i2 / (dB * dB * dB);
  a3 = 2.0 * cB_m3_per_s2_a2 * i_e / (dB * dB);
}

Mat3 Plant::A() const {
  Mat3 A;
  A << 0, 1, 0, a1, 0, a3, 0, 0, -resistance_ohm / inductance_h;
  return A;
}

Vec3 Plant::B() const { return Vec3(0, 0, 1.0 / inductance_h); }

// ------------------------------------------------------------------------ closed loop --

LeadLoop::LeadLoop(const Plant& plant, const Lead& lead, const Drive& drive)
    : plant_(plant), lead_(lead), drive_(drive) {
  const Plant& P = plant_;
  if (!(drive_.v_min_v < P.v_e && P.v_e < drive_.v_max_v))
    throw InputError("drive limits [" + fmt_num(drive_.v_min_v, "%g") + ", " + fmt_num(drive_.v_max_v, "%g") +
                     "] V do not contain the equilibrium voltage v_e = " + fmt_num(P.v_e, "%g") + " V");
  sign_ = P.a3 < 0 ? -1.0 : 1.0;
  set_events();
  find_converged_set();
}

void LeadLoop::set_events() {
  const Plant& P = plant_;
  using A = EventSpec::Action;
  // Both directions: a displacement that starts beyond a bound and comes back across it
  // passed through the magnet (or fell off) and must not count as converged.
  events_ = {EventSpec{P.low_name, A::stop, P.low_outcome, 0, +1}};
  has_high_ = std::isfinite(P.x_high_m);
  if (has_high_) events_.push_back(EventSpec{P.high_name, A::stop, P.high_outcome, 0, -1, P.high_threshold});
  // Escape beyond the coil's reach (docs/models.md, "Stop criteria"): for a plant pulled
  // away by s0 > 0 and only attracted by the driven coil (sA = 0, cB < 0: em1d,
  // em2d-vertical) with a bounded drive |v| ≤ V, di/dt = (v − R i)/L gives
  // |i(t)| ≤ I = max(|i(t0)|, V/R) for all t ≥ t0. Beyond x_I = pB + I·sqrt(|cB|/s0) the
  // pull |cB| i²/(x − pB)² is below s0, so if x > x_I and ẋ ≥ 0 at t0, then ẍ > 0, x keeps
  // growing and stays beyond x_I > x_e (x_e = pB + i_e sqrt(|cB|/s0) and i_e = v_e/R < V/R):
  // the ball never returns. With an unbounded drive there is no such bound, and no escape.
  reach_drive_v_ = std::max(std::abs(drive_.v_min_v), std::abs(drive_.v_max_v));
  has_reach_ = P.s0_m_per_s2 > 0 && P.sA_m3_per_s2 == 0 && P.cB_m3_per_s2_a2 < 0 &&
               std::isfinite(reach_drive_v_) && P.high_outcome == Outcome::escaped;
  if (has_reach_)
    events_.push_back(EventSpec{"escaped: beyond the coil's reach at the largest current the "
                                "drive can reach, moving away",
                                A::stop, Outcome::escaped, +1, -1});
  if (std::isfinite(drive_.v_max_v))
    events_.push_back(EventSpec{"saturation corner v = v_max", A::restart, Outcome::diverged, 0});
  if (std::isfinite(drive_.v_min_v))
    events_.push_back(EventSpec{"saturation corner v = v_min", A::restart, Outcome::diverged, 0});
}

void LeadLoop::find_converged_set() {
  const Plant& P = plant_;
  // Certified neighbourhood. Scaled state z = S⁻¹δ (S: 1 mm and the matching velocity,
  // current and compensator-state scales); P solves ÃᵀP + PÃ = −I for Ã = S⁻¹(A_cl)S.
  // Only ẍ is nonlinear (inside the set the drive is unsaturated), with remainder
  // |r| ≤ ½ H (z1² + z3²), H = ‖S₁₃ ∇²a S₁₃‖_F bounded entrywise on the box the
  // ellipsoid spans, so on zᵀPz ≤ c
  //   V̇ ≤ −|z|² + ‖P e₂‖ H/s₂ |z|³ < 0   when  |z| < s₂/(‖P e₂‖ H).
  // The level c is the largest (bisection in log c) for which that holds with a factor 2
  // to spare, the box stays within half the distance to the capture/escape bounds and the
  // coil singularities, and the linear drive voltage stays within half its margin to the
  // limits. Such a sublevel set is invariant and every solution in it tends to the
  // equilibrium (V̇ < 0 except at 0).
  const Mat4 Acl = closed_loop_matrix();
  const auto ev = eigenvalues(Acl);
  stiffness_ = ev.cwiseAbs().maxCoeff();
  if (ev.real().maxCoeff() >= 0) {
    level_ = -1.0;  // no certificate: converged() is never true, ROA' = 0
    return;
  }
  const double sx = 1e-3;
  const double a1 = std::abs(P.a1) > 0 ? std::abs(P.a1) : 1.0;
  scale_ << sx, sx * std::sqrt(a1), sx * a1 / std::abs(P.a3), sx / lead_.pole_per_s;
  const Mat4 S = scale_.asDiagonal();
  const Mat4 Sinv = scale_.cwiseInverse().asDiagonal();
  const Mat4 At = Sinv * Acl * S;
  P_ = lyapunov(At, Mat4::Identity());
  const Mat4 Pinv = P_.inverse();
  const double lam_min = Eigen::SelfAdjointEigenSolver<Mat4>(P_).eigenvalues().minCoeff();
  const double pe2 = P_.col(1).norm();
  const double room_x = 0.5 * std::min({P.set_point_m - P.x_low_m, P.x_high_m - P.set_point_m,
                                        std::abs(P.set_point_m - P.pB_m),
                                        P.sA_m3_per_s2 != 0 ? std::abs(P.set_point_m - P.pA_m)
                                                            : std::numeric_limits<double>::infinity()});
  Eigen::Matrix<double, 1, 4> ell;  // δv = ell · δ (linear, unsaturated)
  ell << -sign_ * lead_.gain_v_per_m, 0, 0, -sign_ * lead_.gain_v_per_m * (lead_.zero_per_s - lead_.pole_per_s);
  const Eigen::Matrix<double, 1, 4> ell_t = ell * S;
  const double v_margin = std::min(drive_.v_max_v - P.v_e, P.v_e - drive_.v_min_v);
  auto feasible = [&](double c) {
    const double rx = scale_(0) * std::sqrt(c * Pinv(0, 0));
    const double ri = scale_(2) * std::sqrt(c * Pinv(2, 2));
    if (!(rx <= room_x)) return false;
    if (std::isfinite(v_margin) &&
        !(std::sqrt(c * (ell_t * Pinv * ell_t.transpose())(0, 0)) <= 0.5 * v_margin))
      return false;
    const double dB = std::abs(P.set_point_m - P.pB_m) - rx;
    const double imax = P.i_e + ri;
    const double cB = std::abs(P.cB_m3_per_s2_a2);
    double hxx = 6.0 * cB * imax * imax / std::pow(dB, 4);
    if (P.sA_m3_per_s2 != 0.0) {
      const double dA = std::abs(P.set_point_m - P.pA_m) - rx;
      hxx += 6.0 * std::abs(P.sA_m3_per_s2) / std::pow(dA, 4);
    }
    const double hxi = 4.0 * cB * imax / std::pow(dB, 3);
    const double hii = 2.0 * cB / (dB * dB);
    // Hessian in the scaled coordinates (z1, z3): entries times s1², s1 s3, s3².
    const double s1 = scale_(0), s3 = scale_(2);
    const double H = std::hypot(hxx * s1 * s1, std::sqrt(2.0) * hxi * s1 * s3, hii * s3 * s3);
    const double zmax = std::sqrt(c / lam_min);
    return zmax <= 0.5 * scale_(1) / (pe2 * H);
  };
  // The estimate above is floating point; the converged set used is the largest level at
  // or below it that prove_converged_set proves (none: no converged set, ROA' = 0).
  const double guess = largest_holding(feasible, 1e-24, 1e4, 80);
  level_ = first_holding_halving([&](double c) { return prove_converged_set(c); }, guess, 40);
  norm_level_ = level_;
}

Mat4 LeadLoop::closed_loop_matrix() const {
  const Plant& P = plant_;
  const double k = lead_.gain_v_per_m, z = lead_.zero_per_s, p = lead_.pole_per_s;
  const double L = P.inductance_h, R = P.resistance_ohm;
  // δv = −sign k (δx + (z − p) ξ)
  Mat4 A;
  A << 0, 1, 0, 0,                                                   //
      P.a1, 0, P.a3, 0,                                              //
      -sign_ * k / L, 0, -R / L, -sign_ * k * (z - p) / L,           //
      1, 0, 0, -p;
  return A;
}

template <class T>
T LeadLoop::voltage_t(const T* s) const {
  const T e = s[0] - plant_.set_point_m;
  const T yc = lead_.gain_v_per_m * ((lead_.zero_per_s - lead_.pole_per_s) * s[3] + e);
  const T v = plant_.v_e - sign_ * yc;
  if (v > drive_.v_max_v) return T(drive_.v_max_v);
  if (v < drive_.v_min_v) return T(drive_.v_min_v);
  return v;
}

template <class T>
void LeadLoop::rhs_t(const T* s, T* ds) const {
  const T v = voltage_t(s);
  ds[0] = s[1];
  ds[1] = plant_.accel(s[0], s[2]);
  ds[2] = (v - plant_.resistance_ohm * s[2]) / plant_.inductance_h;
  ds[3] = -lead_.pole_per_s * s[3] + (s[0] - plant_.set_point_m);
}

void LeadLoop::rhs(const double* s, double* ds) const { rhs_t(s, ds); }

void LeadLoop::jacobian(const double* s, double* J) const {
  exact_jacobian<4>([this](const auto* x, auto* dx) { rhs_t(x, dx); }, s, J);
}

double LeadLoop::voltage(const double* s) const { return voltage_t(s); }

void LeadLoop::event_functions(const double* s, double* g) const {
  g[0] = s[0] - plant_.x_low_m;
  int k = 1;
  if (has_high_) g[k++] = s[0] - plant_.x_high_m;
  if (has_reach_) {
    constexpr double tau = 1.0;  // s: speeds on the scale of distances in min(·, ·)
    const double I = std::max(std::abs(s[2]), reach_drive_v_ / plant_.resistance_ohm);
    const double x_reach =
        plant_.pB_m + I * std::sqrt(-plant_.cB_m3_per_s2_a2 / plant_.s0_m_per_s2);
    g[k++] = std::min(s[0] - x_reach, tau * s[1]);
  }
  if (std::isfinite(drive_.v_max_v) || std::isfinite(drive_.v_min_v)) {
    const double e = s[0] - plant_.set_point_m;
    const double v = plant_.v_e - sign_ * lead_.gain_v_per_m *
                                      ((lead_.zero_per_s - lead_.pole_per_s) * s[3] + e);
    if (std::isfinite(drive_.v_max_v)) g[k++] = v - drive_.v_max_v;
    if (std::isfinite(drive_.v_min_v)) g[k++] = v - drive_.v_min_v;
  }
}

Vec4 LeadLoop::scaled_deviation(const double* s) const {
  Vec4 z;
  z << (s[0] - plant_.set_point_m) / scale_(0), s[1] / scale_(1), (s[2] - plant_.i_e) / scale_(2),
      s[3] / scale_(3);
  return z;
}

double LeadLoop::lyapunov_value(const double* s) const {
  const Vec4 z = scaled_deviation(s);
  return z.dot(P_ * z);
}

double LeadLoop::lyapunov_derivative(const double* s) const {
  double f[4];
  rhs(s, f);
  const Vec4 fz = Eigen::Map<const Vec4>(f).cwiseQuotient(scale_);
  return 2.0 * scaled_deviation(s).dot(P_ * fz);
}

bool LeadLoop::converged(const double* s) const {
  if (level_ <= 0) return false;
  return lyapunov_value(s) <= level_;
}

std::string LeadLoop::describe_convergence() const {
  std::ostringstream os;
  if (level_ <= 0) {
    os << "none: the linearised closed loop is not asymptotically stable (max Re lambda = "
       << eigenvalues(closed_loop_matrix()).real().maxCoeff() << " 1/s), no run converges";
    return os.str();
  }
  os << "z^T P z <= " << level_ << " with z = ((x-x_e)/" << scale_(0) << " m, v/" << scale_(1)
     << " m/s, (i-i_e)/" << scale_(2) << " A, xi/" << scale_(3)
     << " m s) and A~^T P + P A~ = -I: inside the basin of an equilibrium enclosed within "
        "rounding of (x_e, 0, i_e, 0), proven in outward-rounded interval arithmetic (Lyapunov "
        "function about the equilibrium, Hessian bound of the ball acceleration, drive unsaturated)";
  return os.str();
}

void LeadLoop::initial_state(double d, double* s) const {
  // Displacements beyond the capture/escape bounds start outside the valid range; the
  // stop events (both directions) end such runs when they cross back.
  s[0] = plant_.set_point_m + d;
  s[1] = 0.0;
  s[2] = plant_.i_e;
  s[3] = 0.0;
}

void LeadLoop::equilibrium_state(double* s) const {
  s[0] = plant_.set_point_m;
  s[1] = 0.0;
  s[2] = plant_.i_e;
  s[3] = 0.0;
}

void LeadLoop::abs_tol_scale(double* scale) const {
  scale[0] = scale[1] = scale[2] = 1.0;
  scale[3] = 1e-3;
}

void LeadLoop::signals(const double* s, double* out) const {
  out[0] = voltage(s);
  out[1] = s[0] - plant_.set_point_m;
}

// ----------------------------------------------------------------------------- system --

namespace {

class LeadSystem final : public System {
 public:
  LeadSystem(const Plant& p, const Lead& l, const Drive& d) : plant_(p), lead_(l), drive_(d) {
    loop_ = std::make_shared<LeadLoop>(plant_, lead_, drive_);  // validates the drive limits
  }
  std::vector<double> derived() const override {
    const double abscissa = eigenvalues(loop_->closed_loop_matrix()).real().maxCoeff();
    return {plant_.set_point_m, plant_.i_e, plant_.v_e, plant_.a1, plant_.a3, abscissa};
  }
  std::shared_ptr<const ClosedLoop> close(double) const override { return loop_; }
  std::vector<double> gains(double) const override {
    return {lead_.gain_v_per_m, lead_.zero_per_s, lead_.pole_per_s};
  }
  // Controller design (docs/design.md): the lead's k, z, p, each within a decade of the
  // configured compensator, in log10; replayed as a gain vector (k [V/m], z, p [1/s]).
  std::shared_ptr<const ClosedLoop> close_gains(const std::vector<double>& g) const override {
    if (g.size() != 3)
      throw InputError("gains: a lead compensator has 3 gains (lead_gain, lead_zero, lead_pole), got " +
                       std::to_string(g.size()));
    for (double v : g)
      if (!(std::isfinite(v) && v > 0)) throw InputError("gains: lead_gain, lead_zero and lead_pole must be > 0");
    auto loop = std::make_shared<LeadLoop>(plant_, Lead{g[0], g[1], g[2]}, drive_);
    const double abscissa = eigenvalues(loop->closed_loop_matrix()).real().maxCoeff();
    if (!(abscissa < 0))
      throw InputError("gains (" + fmt_num(g[0], "%.6g") + ", " + fmt_num(g[1], "%.6g") + ", " + fmt_num(g[2], "%.6g") +
                       ") do not stabilise the linearised loop (largest real part of its poles " +
                       fmt_num(abscissa, "%.4g") + " 1/s)");
    return loop;
  }
  std::optional<DesignSpace> design_space(double) const override {
    DesignSpace s;
    s.names = {"log10_lead_gain", "log10_lead_zero", "log10_lead_pole"};
    s.help = {"lead gain k [V/m]", "lead zero z [1/s]", "lead pole p [1/s]"};
    s.start = {std::log10(lead_.gain_v_per_m), std::log10(lead_.zero_per_s), std::log10(lead_.pole_per_s)};
    for (double v : s.start) {
      s.lo.push_back(v - 1);
      s.hi.push_back(v + 1);
    }
    s.description = "the lead compensator's gain, zero and pole, each within a decade of the configured one "
                    "(log10); the configured compensator is the start";
    return s;
  }
  std::vector<double> design_gains(const std::vector<double>& z) const override {
    if (z.size() != 3) throw InputError("lead design: 3 coordinates expected");
    return {std::pow(10.0, z[0]), std::pow(10.0, z[1]), std::pow(10.0, z[2])};
  }

 private:
  Plant plant_;
  Lead lead_;
  Drive drive_;
  std::shared_ptr<const LeadLoop> loop_;
};

}  // namespace

std::unique_ptr<System> make_system(const Plant& plant, const Lead& lead, const Drive& drive) {
  return std::make_unique<LeadSystem>(plant, lead, drive);
}

Drive read_drive(const std::vector<Setting>& rows, const ParamValues& v) {
  const Drive d = params_from<Drive>(rows, v);
  if (!(d.v_min_v < d.v_max_v))
    throw InputError("v_min (" + fmt_num(d.v_min_v, "%g") + " V) must be below v_max (" + fmt_num(d.v_max_v, "%g") +
                     " V)");
  return d;
}

std::vector<Setting> lead_params(const Lead& defaults, const std::string& source) {
  return {
      param("lead_gain", &Lead::gain_v_per_m, {"V/m", "V/m"}, {0.0, 1e9, true},
            "lead compensator gain k of C(s) = k (s+z)/(s+p) (" + source + ")", defaults),
      param("lead_zero", &Lead::zero_per_s, units::per_s, {0.0, 1e7, true},
            "lead compensator zero z (" + source + ")", defaults),
      param("lead_pole", &Lead::pole_per_s, units::per_s, {0.0, 1e7, true},
            "lead compensator pole p (" + source + ")", defaults),
  };
}

const std::vector<StateSpec>& lead_states() {
  static const std::vector<StateSpec> s = {
      {"x", "m", "ball position along the model's axis (distance from the coil face)", {}},
      {"v_x", "m/s", "ball velocity dx/dt", {"v"}},
      {"i", "A", "coil current", {}},
      {"xi", "m*s", "lead compensator state (xi' = -p xi + e)", {}},
  };
  return s;
}

const std::vector<Quantity>& lead_derived() {
  static const std::vector<Quantity> d = {
      {"x_e", "m", "set point", 1e3, "mm"},
      {"i_e", "A", "equilibrium coil current", 1.0, "A"},
      {"v_e", "V", "equilibrium drive voltage", 1.0, "V"},
      {"a1", "1/s^2", "d(xddot)/dx at the equilibrium", 1.0, "1/s^2"},
      {"a3", "m/(s^2*A)", "d(xddot)/di at the equilibrium", 1.0, "m/(s^2*A)"},
      {"spectral_abscissa", "1/s", "largest real part of the linearised closed-loop poles", 1.0, "1/s"},
  };
  return d;
}

ModelSpec lead_model_spec(std::string name, std::string summary, std::string source,
                          std::unique_ptr<System> (*build)(const ParamValues&, const DataSource&)) {
  ModelSpec s;
  s.name = std::move(name);
  s.states = lead_states();
  s.derived = lead_derived();
  s.gain_names = {"lead_gain", "lead_zero", "lead_pole"};
  s.gain_help = "the lead compensator k (s + z)/(s + p): k in V/m, z and p in 1/s (SI)";
  s.summary = std::move(summary);
  s.source = std::move(source);
  s.build = build;
  return s;
}

void add_lead_rows(ModelSpec& s, const Lead& defaults, const std::string& source, double scan_max) {
  for (auto& q : lead_params(defaults, source)) s.params.push_back(std::move(q));
  for (auto& q : drive_params()) s.params.push_back(std::move(q));
  s.default_scan_step = 1e-4;
  s.default_scan_max = scan_max;
  s.default_tol = 1e-5;
}

std::vector<Setting> drive_params() {
  return {
      unset(param("v_max", &Drive::v_max_v, units::volt, {},
                  "upper drive-voltage limit (saturation); unset: unlimited (the seed gives none)")),
      unset(param("v_min", &Drive::v_min_v, units::volt, {}, "lower drive-voltage limit (saturation); unset: unlimited")),
  };
}

}  // namespace roasweep::em
