#include "models/ce152.h"
#include "engine/text.h"

#include <algorithm>
#include <sstream>

#include "engine/autodiff.h"
#include "engine/care.h"
#include "engine/error.h"
#include "engine/roots.h"
#include "models/ce152_certificate.h"
#include "models/ce152_design.h"

namespace roasweep::ce152 {

namespace {

}  // namespace

Plant make_plant(const Params& p) {
  if (!(p.coil_radius_m > 0) || !(p.coil_length_m > 0) || !(p.l0_h > 0))
    throw InputError("ce152: l0, coil_length and coil_radius must be > 0");
  const double x = p.set_point_m;
  if (!(x > p.x_min_m && x < 0.0))
    throw InputError("ce152: set point " + fmt_num(x * 1e3, "%g") + " mm is outside the device range (" +
                     fmt_num(p.x_min_m * 1e3, "%g") + ", 0) mm (Table 1)");
  Plant pl;
  pl.p = p;
  double c[3];
  pl.c_derivs(x, c);
  if (!(c[0] > 0))
    throw InputError("ce152: the coil does not attract the ball at x = " + fmt_num(x * 1e3, "%g") +
                     " mm (f f' = " + fmt_num(c[0] * p.mass_kg / p.l0_h, "%g") +
                     " <= 0): no equilibrium; the model (25) needs x below l_c/2");
  pl.i_e = std::sqrt(p.g_m_per_s2 / c[0]);  // (27a)
  const double RL = p.load_resistance_ohm();
  pl.u_e = RL * pl.i_e / p.amp_gain;
  if (!(p.u_min_v < pl.u_e && pl.u_e < p.u_max_v))
    throw InputError("ce152: amplifier limits [" + fmt_num(p.u_min_v, "%g") + ", " + fmt_num(p.u_max_v, "%g") +
                     "] V do not contain the equilibrium control voltage u_e = " + fmt_num(pl.u_e, "%g") + " V");
  double f[4];
  f_derivs(x, p.coil_length_m, p.coil_radius_m, f);
  const double Lx = p.l1_h + p.l0_h * f[0] * f[0];
  pl.a1 = c[1] * pl.i_e * pl.i_e;
  pl.a3 = 2.0 * c[0] * pl.i_e;
  pl.a23 = -2.0 * p.l0_h * f[0] * f[1] * pl.i_e / Lx;
  pl.a33 = -RL / Lx;
  pl.b3 = p.amp_gain / Lx;
  return pl;
}

Mat3 Plant::A() const {
  Mat3 A;
  A << 0, 1, 0, a1, 0, a3, 0, a23, a33;
  return A;
}

Vec3 Plant::B() const { return Vec3(0, 0, b3); }

RowVec3 lqr_gain(const Plant& plant, double rho) {
  if (!(rho > 0)) throw InputError("ce152: LQR weight rho must be > 0");
  Mat A = plant.A(), B = plant.B();
  Mat Q = Mat::Zero(3, 3), R(1, 1), N = Mat::Zero(3, 1);
  Q(0, 0) = 1.0;
  R(0, 0) = rho;
  try {
    const LqrResult r = lqr(A, B, Q, R, N);
    return r.K;
  } catch (const std::exception& e) {
    throw InputError("ce152: no stabilising LQR gain for rho = " + fmt_num(rho, "%g") + ": " + e.what());
  }
}

// ------------------------------------------------------------------------ closed loop --

void Ce152Loop::set_events(const std::vector<EventSpec>& extra) {
  const Params& p = plant_.p;
  using A = EventSpec::Action;
  events_ = {EventSpec{"captured: ball at the coil (x >= 0)", A::stop, Outcome::captured, 0, -1},
             EventSpec{"escaped: ball on the pad (x <= x_min)", A::stop, Outcome::escaped, 0, +1}};
  events_.insert(events_.end(), extra.begin(), extra.end());
  if (std::isfinite(p.u_max_v))
    events_.push_back(EventSpec{"saturation corner u = u_max", A::restart, Outcome::diverged, 0});
  if (std::isfinite(p.u_min_v))
    events_.push_back(EventSpec{"saturation corner u = u_min", A::restart, Outcome::diverged, 0});
}

Mat3 Ce152Loop::scaled_closed_loop(bool& stable) {
  const Mat3 Acl = closed_loop_matrix();
  const auto ev = Acl.eigenvalues();
  stiffness_ = ev.cwiseAbs().maxCoeff();
  const double sx = 1e-3;
  scale_ << sx, sx * std::sqrt(std::abs(plant_.a1)), sx * std::abs(plant_.a1 / plant_.a3);
  stable = ev.real().maxCoeff() < 0;
  const Mat3 S = scale_.asDiagonal();
  return scale_.cwiseInverse().asDiagonal() * Acl * S;
}

void Ce152Loop::saturation_event_values(double u, double* g, int k) const {
  if (std::isfinite(plant_.p.u_max_v)) g[k++] = u - plant_.p.u_max_v;
  if (std::isfinite(plant_.p.u_min_v)) g[k++] = u - plant_.p.u_min_v;
}

Mat3 Ce152Loop::closed_loop_matrix() const { return plant_.A() - plant_.B() * K_; }

void Ce152Loop::initial_state(double d, double* s) const {
  s[0] = plant_.p.set_point_m + d;
  s[1] = 0.0;
  s[2] = plant_.i_e;
}

void Ce152Loop::equilibrium_state(double* s) const {
  s[0] = plant_.p.set_point_m;
  s[1] = 0.0;
  s[2] = plant_.i_e;
}

FlLqrLoop::FlLqrLoop(const Plant& plant, const RowVec3& K) : Ce152Loop(plant, K) {
  const Params& p = plant_.p;
  using A = EventSpec::Action;
  // Smallest current the certified set can reach (c(x) i² ≥ g/2 there, see below), halved.
  double cmax = 0;
  for (int k = 0; k <= 400; ++k) {
    double c[3];
    plant_.c_derivs(p.x_min_m * (1.0 - k / 400.0), c);
    cmax = std::max(cmax, c[0]);
  }
  i_floor_ = 0.5 * std::sqrt(0.5 * p.g_m_per_s2 / cmax);
  set_events({EventSpec{"current below the FL floor (law undefined at i = 0)", A::stop,
                        Outcome::diverged, -1, +1}});

  // Certificate in ζ, scaled z = S⁻¹ζ; ÃᵀP + PÃ = −I for Ã = S⁻¹(A − BK)S. Where the
  // amplifier is unsaturated and i > 0, ζ̇ = (A − BK)ζ exactly, so every sublevel set of
  // V = zᵀPz is invariant once it lies where (a) the ball stays within half the distance
  // to the coil and to the pad, (b) c(x) i² = g + k_x/m v|v| + a1 ζ1 + a3 ζ3 ≥ g/2 (i > 0:
  // |a1 ζ1 + a3 ζ3| ≤ g/4 and k_x/m v² ≤ g/4) and (c) if the amplifier is limited, the
  // linearised control deviation |Kζ| stays within half its margin to the limits (as for
  // seed 000, this last condition is linearised, not exact).
  bool stable = false;
  const Mat3 At = scaled_closed_loop(stable);
  const Mat3 S = scale_.asDiagonal();
  P_ = lyapunov(At, Mat3::Identity());
  const Mat3 Pinv = P_.inverse();
  auto level_for = [&](const RowVec3& ell_zeta, double lim) {
    const RowVec3 l = ell_zeta * S;
    return lim * lim / (l * Pinv * l.transpose())(0, 0);
  };
  const double room = 0.5 * std::min(p.set_point_m - p.x_min_m, -p.set_point_m);
  double lvl = level_for(RowVec3(1, 0, 0), room);
  lvl = std::min(lvl, level_for(RowVec3(plant_.a1, 0, plant_.a3), 0.25 * p.g_m_per_s2));
  const double kappa = p.drag_kg_per_m / p.mass_kg;
  if (kappa > 0)
    lvl = std::min(lvl, level_for(RowVec3(0, 1, 0), std::sqrt(0.25 * p.g_m_per_s2 / kappa)));
  const double margin = std::min(p.u_max_v - plant_.u_e, plant_.u_e - p.u_min_v);
  if (std::isfinite(margin)) lvl = std::min(lvl, level_for(K_, 0.5 * margin));
  level_ = stable ? lvl : -1.0;
}

template <class T>
T FlLqrLoop::control_t(const T* s) const {
  const Params& p = plant_.p;
  const Plant& pl = plant_;
  const T& x = s[0];
  const T& v = s[1];
  const T& i = s[2];
  T c[3];
  pl.c_derivs(x, c);
  T f[4];
  f_derivs(x, p.coil_length_m, p.coil_radius_m, f);
  const double kappa = p.drag_kg_per_m / p.mass_kg;
  const T av = v < 0.0 ? T(-v) : v;  // |v|
  const T alpha = c[0] * i * i - p.g_m_per_s2 - kappa * v * av;  // (26b)
  const T z1 = x - p.set_point_m;
  const T z3 = (alpha - pl.a1 * z1) / pl.a3;
  const T ut = -(K_(0) * z1 + K_(1) * v + K_(2) * z3);
  const T nu = pl.a23 * v + pl.a33 * z3 + pl.b3 * ut;  // desired ζ̇3
  // α̇ = c′ v i² + 2 c i di/dt − 2κ|v| α  must equal a1 v + a3 ν
  const T didt = (pl.a1 * v + pl.a3 * nu - c[1] * v * i * i + 2.0 * kappa * av * alpha) / (2.0 * c[0] * i);
  const T Lx = p.l1_h + p.l0_h * f[0] * f[0];
  return (Lx * didt + (p.load_resistance_ohm() + 2.0 * p.mass_kg * c[0] * v) * i) / p.amp_gain;
}

template <class T>
void FlLqrLoop::rhs_t(const T* s, T* ds) const {
  const Params& p = plant_.p;
  T u = control_t(s);
  if (u > p.u_max_v) u = T(p.u_max_v);
  if (u < p.u_min_v) u = T(p.u_min_v);
  plant_rhs(plant_, s, u, ds);
}

void FlLqrLoop::rhs(const double* s, double* ds) const { rhs_t(s, ds); }

void FlLqrLoop::jacobian(const double* s, double* J) const {
  exact_jacobian<3>([this](const auto* x, auto* dx) { rhs_t(x, dx); }, s, J);
}

double FlLqrLoop::control(const double* s) const { return control_t(s); }

void FlLqrLoop::event_functions(const double* s, double* g) const {
  const Params& p = plant_.p;
  g[0] = s[0];
  g[1] = s[0] - p.x_min_m;
  g[2] = s[2] - i_floor_;
  if (std::isfinite(p.u_max_v) || std::isfinite(p.u_min_v)) saturation_event_values(control(s), g, 3);
}

Vec3 FlLqrLoop::fl_coordinates(const double* s) const {
  const Params& p = plant_.p;
  double c[3];
  plant_.c_derivs(s[0], c);
  const double kappa = p.drag_kg_per_m / p.mass_kg;
  const double alpha = c[0] * s[2] * s[2] - p.g_m_per_s2 - kappa * s[1] * std::abs(s[1]);
  const double z1 = s[0] - p.set_point_m;
  return Vec3(z1, s[1], (alpha - plant_.a1 * z1) / plant_.a3);
}

bool FlLqrLoop::converged(const double* s) const {
  if (level_ <= 0 || s[2] <= 0) return false;
  const Vec3 z = fl_coordinates(s).cwiseQuotient(scale_);
  return z.dot(P_ * z) <= level_;
}

std::string FlLqrLoop::describe_valid_range() const {
  return "coil current i > 0 (the seed's model (10b)); runs stop (diverged) at the current floor i = " +
         fmt_num(i_floor_, "%.4g") + " A, the project's choice (half the smallest current on the certified set, "
         "where the linearising law is defined), not a bound of the seed";
}

std::string FlLqrLoop::describe_convergence() const {
  std::ostringstream os;
  if (level_ <= 0) return "none: A - BK is not stable";
  os << "z^T P z <= " << level_ << ", z = zeta ./ (" << scale_(0) << ", " << scale_(1) << ", "
     << scale_(2) << ") with the FL coordinates zeta = (x - x_e, v, (vdot - a1 (x - x_e))/a3) and "
        "A~^T P + P A~ = -I: an invariant ellipsoid of the exactly linear loop inside half the "
        "device range, with c(x) i^2 >= g/2 (i > 0)"
     << (std::isfinite(plant_.p.u_max_v) || std::isfinite(plant_.p.u_min_v)
             ? " and the linearised control within half its margin to the amplifier limits"
             : "");
  return os.str();
}

std::optional<CertifiedInterval> FlLqrLoop::certified_interval() const {
  // The certifier says "no certificate" by returning none; it throws nothing by design, so
  // an exception from it is a bug and propagates.
  std::call_once(cert_once_, [this] {
    if (!(level_ > 0)) return;
    cert_ = FlCertifier(plant_, K_, i_floor_).certify();
  });
  return cert_;
}

void FlLqrLoop::signals(const double* s, double* out) const {
  const Params& p = plant_.p;
  out[0] = std::clamp(control(s), p.u_min_v, p.u_max_v);
  out[1] = p.sensor_gain_v_per_m * s[0] + p.sensor_offset_v;  // (26d)
}


// --------------------------------------------------------------------- plain LQR loop --

LqrLoop::LqrLoop(const Plant& plant, const RowVec3& K) : Ce152Loop(plant, K) {
  const Params& p = plant_.p;
  using A = EventSpec::Action;
  // The seed's model (10b) holds for 0 < i only (the force law is derived for a current in
  // one direction); the linear law may drive i through 0. The run goes on (c(x) i² is even
  // in i, so the ODE stays defined) and is marked: a run inside ROA' that does so flags the
  // point extrapolated, as pm_levitation's force outside its field data.
  set_events({EventSpec{"current i <= 0: outside the seed's model (10b), which needs 0 < i", A::mark,
                        Outcome::diverged, -1, +1}});
  bool stable = false;
  const Mat3 At = scaled_closed_loop(stable);
  const Mat3 S = scale_.asDiagonal();
  if (!stable) {
    P_ = Mat3::Zero();  // no Lyapunov matrix: every proof refuses
    level_ = -1;
    return;
  }
  P_ = lyapunov(At, Mat3::Identity());
  const Mat3 Pinv = P_.inverse();
  const double lam_min = Eigen::SelfAdjointEigenSolver<Mat3>(P_).eigenvalues().minCoeff();
  const double pe2 = P_.col(1).norm(), pe3 = P_.col(2).norm();
  const double room = 0.5 * std::min(p.set_point_m - p.x_min_m, -p.set_point_m);
  const double margin = std::min(p.u_max_v - plant_.u_e, plant_.u_e - p.u_min_v);
  const RowVec3 KS = K_ * S;
  RowVec3 lam = -p.amp_gain * K_;
  lam(2) -= p.load_resistance_ohm();
  const double lamS = (lam * S).norm();
  const double kappa = p.drag_kg_per_m / p.mass_kg;
  const double m = p.mass_kg;
  double fe[4];
  f_derivs(p.set_point_m, p.coil_length_m, p.coil_radius_m, fe);
  double ce[3];
  plant_.c_derivs(p.set_point_m, ce);
  const double e_e = 2.0 * m * ce[0] / (p.l1_h + p.l0_h * fe[0] * fe[0]);
  auto feasible = [&](double c) {
    const double rx = scale_(0) * std::sqrt(c * Pinv(0, 0));
    const double ri = scale_(2) * std::sqrt(c * Pinv(2, 2));
    if (!(rx <= room)) return false;
    if (std::isfinite(margin) && !(std::sqrt(c * (KS * Pinv * KS.transpose())(0, 0)) <= 0.5 * margin))
      return false;
    // Sup of |c|, |c'|, |c''|, |q'| (q = 1/L), |e'| (e = 2mc/L) on [x_e − rx, x_e + rx].
    const int n = std::max(201, static_cast<int>(std::ceil(2 * rx / (p.coil_radius_m / 1000))) + 1);
    double C0 = 0, C1 = 0, C2 = 0, Q1 = 0, E1 = 0;
    for (int k = 0; k < n; ++k) {
      const double x = p.set_point_m - rx + 2 * rx * k / (n - 1);
      double cc[3], f[4];
      plant_.c_derivs(x, cc);
      f_derivs(x, p.coil_length_m, p.coil_radius_m, f);
      const double L = p.l1_h + p.l0_h * f[0] * f[0];
      const double dL = 2.0 * m * cc[0];  // L' = 2 L0 f f'
      C0 = std::max(C0, std::abs(cc[0]));
      C1 = std::max(C1, std::abs(cc[1]));
      C2 = std::max(C2, std::abs(cc[2]));
      Q1 = std::max(Q1, std::abs(dL / (L * L)));
      E1 = std::max(E1, std::abs(2.0 * m * (cc[1] * L - cc[0] * dL) / (L * L)));
    }
    const double infl = 1.05;
    C0 *= infl, C1 *= infl, C2 *= infl, Q1 *= infl, E1 *= infl;
    const double imax = plant_.i_e + ri;
    const double s1 = scale_(0), s2 = scale_(1), s3 = scale_(2);
    // |r2| ≤ R2 |z|², |r3| ≤ R3 |z|²
    const double R2 = 0.5 * (C2 * imax * imax * s1 * s1 + 4.0 * C1 * imax * s1 * s3 + 2.0 * C0 * s3 * s3) +
                      kappa * s2 * s2;
    const double R3 = Q1 * s1 * lamS + (E1 * imax * s1 + std::abs(e_e) * s3) * s2;
    const double M = pe2 * R2 / s2 + pe3 * R3 / s3;
    return std::sqrt(c / lam_min) <= 0.25 / M;
  };
  // The estimate is floating point; the converged set used is the largest level at or below
  // it that prove_converged_set proves (none: no converged set, ROA' = 0).
  const double guess = largest_holding(feasible, 1e-24, 1e4, 60);
  level_ = first_holding_halving([&](double c) { return prove_converged_set(c); }, guess, 40);
}

double LqrLoop::control(const double* s) const {
  const Params& p = plant_.p;
  const double u = plant_.u_e - (K_(0) * (s[0] - p.set_point_m) + K_(1) * s[1] + K_(2) * (s[2] - plant_.i_e));
  return std::clamp(u, p.u_min_v, p.u_max_v);
}

template <class T>
void LqrLoop::rhs_t(const T* s, T* ds) const {
  const Params& p = plant_.p;
  T u = plant_.u_e - (K_(0) * (s[0] - p.set_point_m) + K_(1) * s[1] + K_(2) * (s[2] - plant_.i_e));
  if (u > p.u_max_v) u = T(p.u_max_v);
  if (u < p.u_min_v) u = T(p.u_min_v);
  plant_rhs(plant_, s, u, ds);
}

void LqrLoop::rhs(const double* s, double* ds) const { rhs_t(s, ds); }

void LqrLoop::jacobian(const double* s, double* J) const {
  exact_jacobian<3>([this](const auto* x, auto* dx) { rhs_t(x, dx); }, s, J);
}

void LqrLoop::event_functions(const double* s, double* g) const {
  const Params& p = plant_.p;
  g[0] = s[0];
  g[1] = s[0] - p.x_min_m;
  g[2] = s[2];  // the valid-range mark at i = 0
  if (std::isfinite(p.u_max_v) || std::isfinite(p.u_min_v))
    saturation_event_values(
        plant_.u_e - (K_(0) * (s[0] - p.set_point_m) + K_(1) * s[1] + K_(2) * (s[2] - plant_.i_e)), g, 3);
}

double LqrLoop::lyapunov_value(const double* s) const {
  const Vec3 z = Vec3(s[0] - plant_.p.set_point_m, s[1], s[2] - plant_.i_e).cwiseQuotient(scale_);
  return z.dot(P_ * z);
}

double LqrLoop::lyapunov_derivative(const double* s) const {
  double f[3];
  rhs(s, f);
  const Vec3 z = Vec3(s[0] - plant_.p.set_point_m, s[1], s[2] - plant_.i_e).cwiseQuotient(scale_);
  return 2.0 * z.dot(P_ * Vec3(f[0], f[1], f[2]).cwiseQuotient(scale_));
}

bool LqrLoop::converged(const double* s) const { return level_ > 0 && lyapunov_value(s) <= level_; }

std::string LqrLoop::describe_convergence() const {
  if (level_ <= 0) return "none: A - BK is not stable";
  std::ostringstream os;
  os << "z^T P z <= " << level_ << ", z = (x - x_e, v, i - i_e) ./ (" << scale_(0) << ", " << scale_(1)
     << ", " << scale_(2)
     << ") and A~^T P + P A~ = -I: inside the basin of an enclosed equilibrium z*, proven in "
        "outward-rounded interval arithmetic (V about z* decreases along the nonlinear loop, its "
        "remainders bounded on the box of the set), inside the device range with i > 0, amplifier "
        "unsaturated";
  return os.str();
}

std::string LqrLoop::describe_valid_range() const {
  return "coil current i > 0 (the seed's model (10b)); a run that drives i to 0 or below is marked (extrapolated)";
}

void LqrLoop::signals(const double* s, double* out) const {
  out[0] = control(s);
  out[1] = plant_.p.sensor_gain_v_per_m * s[0] + plant_.p.sensor_offset_v;
}

}  // namespace roasweep::ce152
