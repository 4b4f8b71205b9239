#include "models/pm_levitation.h"
#include "models/pm_design.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <type_traits>

#include "engine/message.h"
#include "engine/autodiff.h"
#include "engine/care.h"
#include "engine/error.h"
#include "engine/text.h"
#include "engine/roots.h"
#include "models/pm_certificate.h"

namespace roasweep::pm {

namespace {

// Lifts p^(k)(w) to the scalar type of w: for an AutoDiff, the derivative is p^(k+1)(w)·dw.
inline double lift(double, double pk, double) { return pk; }
template <int N>
AutoDiff<N> lift(const AutoDiff<N>& w, double pk, double pk1) {
  return AutoDiff<N>(pk, (pk1 * w.derivatives()).eval());
}

std::string mm(double m) { return fmt_num(m * 1e3, "%g"); }

}  // namespace

// ---------------------------------------------------------------------------- magnet --

MagnetModel::MagnetModel(const std::vector<double>& distance_m,
                         const std::vector<double>& field_t, const Params& p) {
  std::vector<double> inv_b2(field_t.size());
  for (std::size_t i = 0; i < field_t.size(); ++i) inv_b2[i] = 1.0 / (field_t[i] * field_t[i]);
  poly_ = ScaledPolynomial::fit(distance_m, inv_b2, p.fit_order);
  const double chi = p.susceptibility;
  coef_ = p.magnet_scale * chi / (1.0 + chi / 3.0) / (2.0 * p.density_kg_per_m3 * p.mu0);
  wmin_ = distance_m.front();
  wmax_ = distance_m.back();
}

template <class T>
void MagnetModel::accel_t(const T& w, T out[3]) const {
  // F/m = kC p′/p²;  with q = 1/p:  (p′/p²)′ = p″/p² − 2p′²/p³,
  // (p′/p²)″ = p‴/p² − 6p′p″/p³ + 6p′³/p⁴.
  // p … p‴ at w; an AutoDiff w also needs p⁗ for the derivative of p‴.
  double pv[5] = {0, 0, 0, 0, 0};
  if constexpr (std::is_same_v<T, double>)
    poly_.eval_derivs_fixed<4>(w, pv);
  else
    poly_.eval_derivs_fixed<5>(value(w), pv);
  const T p0 = lift(w, pv[0], pv[1]);
  const T p1 = lift(w, pv[1], pv[2]);
  const T p2 = lift(w, pv[2], pv[3]);
  const T p3 = lift(w, pv[3], pv[4]);
  const T q = 1.0 / p0;
  const T q2 = q * q;
  out[0] = coef_ * (p1 * q2);
  out[1] = coef_ * (p2 * q2 - 2.0 * p1 * p1 * q2 * q);
  out[2] = coef_ * (p3 * q2 - 6.0 * p1 * p2 * q2 * q + 6.0 * p1 * p1 * p1 * q2 * q2);
}

void MagnetModel::accel(double w, double out[4]) const {
  const AutoDiff<1> wd = ad_variable<1>(w, 0);
  AutoDiff<1> f[3];
  accel_t(wd, f);
  out[0] = f[0].value();
  out[1] = f[1].value();
  out[2] = f[2].value();
  out[3] = f[2].derivatives()(0);
}

double MagnetModel::accel(double w) const {
  double f[3];
  accel_t(w, f);
  return f[0];
}

double MagnetModel::field(double w) const { return 1.0 / std::sqrt(poly_(w)); }

// ----------------------------------------------------------------------------- plant --

void Plant::a_derivs(double z, double out[4]) const {
  double f[4];
  magnet->accel(z + d, f);
  out[0] = p.g_m_per_s2 - f[0];
  out[1] = -f[1];
  out[2] = -f[2];
  out[3] = -f[3];
}

Plant make_plant(const Params& p, std::shared_ptr<const MagnetModel> magnet) {
  Plant pl;
  pl.p = p;
  pl.magnet = std::move(magnet);
  const MagnetModel& m = *pl.magnet;
  auto excess = [&](double w) { return m.accel(w) - p.g_m_per_s2; };
  const auto root = first_root_in(excess, m.w_min(), m.w_max(), 400, 1e-12);
  if (!root) {
    std::ostringstream os;
    os << "magnet_scale k = " << p.magnet_scale << ": no equilibrium F_m(d)/m = g = "
       << p.g_m_per_s2 << " m/s^2 for d in the field data range [" << mm(m.w_min()) << ", "
       << mm(m.w_max()) << "] mm (F_m/m there runs from " << m.accel(m.w_min()) << " to "
       << m.accel(m.w_max()) << " m/s^2)";
    throw InputError(os.str());
  }
  pl.d = *root;
  double a[4];
  pl.a_derivs(0.0, a);
  pl.a1 = a[1];
  if (!(pl.a1 > 0))
    throw InputError("the fitted magnet force does not decrease with distance at d = " +
                     mm(pl.d) + " mm (a'(0) = " + std::to_string(pl.a1) +
                     "): no levitation equilibrium to stabilise");
  pl.sigma = 4.5 * p.viscosity_pa_s / (p.density_kg_per_m3 * p.radius_m * p.radius_m);
  return pl;
}

Linearization linearize(const Plant& plant) {
  const Params& p = plant.p;
  const double wn = p.omega_n_per_s, z = p.zeta;
  Linearization L;
  L.A << 0, 1, 0, 0,                           // (6a)
      plant.a1, -plant.sigma, -plant.a1, 0,    // (6b)
      0, 0, 0, 1,                              // (6c)
      0, 0, -wn * wn, -2 * z * wn;             // (6d)
  L.B << 0, 0, 0, wn * wn;
  return L;
}

RowVec4 lqr_gains(double a1, double sigma, const Params& p, double beta, double* residual) {
  const double wn = p.omega_n_per_s, z = p.zeta, al = p.alpha_per_s;
  Mat A(4, 4), B(4, 1), Q(4, 4), R(1, 1), N(4, 1);
  A << 0, 1, 0, 0, a1, -sigma, -a1, 0, 0, 0, 0, 1, 0, 0, -wn * wn, -2 * z * wn;
  B << 0, 0, 0, wn * wn;
  // Cost (8): x² + β ξ², ξ = c·s + ω_n² u, c = (0, 0, −ω_n², −(2ζω_n − α)).
  Vec c(4);
  c << 0, 0, -wn * wn, -(2 * z * wn - al);
  Q = Mat::Zero(4, 4);
  Q(0, 0) = 1.0;
  Q += beta * c * c.transpose();
  R(0, 0) = beta * wn * wn * wn * wn;
  N = beta * wn * wn * c;
  const LqrResult r = lqr(A, B, Q, R, N);
  if (residual) *residual = r.residual;
  return r.K;
}

// ------------------------------------------------------------- escape certificates --


double certified_force_below(const MagnetModel& magnet, double c, double w_from) {
  const double inf = std::numeric_limits<double>::infinity();
  if (!(c > 0)) return inf;
  const ScaledPolynomial& P = magnet.inv_b2();
  const std::vector<double>& a = P.coefficients_scaled();
  const int n = static_cast<int>(a.size()) - 1;
  const double h = P.half_width(), ctr = P.center(), kC = magnet.coefficient();
  // F_m/m = kC p_w / p² with p_w = dp/dw = (dp/ds)/h, so F_m/m < c  ⇔  c p² − (kC/h) dp/ds > 0
  // wherever p > 0.
  // In outward-rounded interval arithmetic: the coefficients of c p² − (kC/h) p′ and the
  // Taylor shifts are enclosed, so Descartes' rule of signs is proven, not rounded.
  std::vector<Interval> pa(a.begin(), a.end()), q(2 * n + 1, Interval(0.0));
  const Interval ic(c), kch = Interval(kC) / Interval(h);
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) q[i + j] += ic * pa[i] * pa[j];
  for (int i = 1; i <= n; ++i) q[i - 1] -= kch * Interval(static_cast<double>(i)) * pa[i];
  auto certified = [&](double w) {
    // p > 0 and the difference > 0 for every s ≥ s0.lo ≤ (w − ctr)/h, hence for every w′ ≥ w
    const Interval s0((Interval(w) - Interval(ctr)) / Interval(h));
    return validated::positive_on_half_line(validated::taylor_shift(pa, Interval(s0.lo))) &&
           validated::positive_on_half_line(validated::taylor_shift(q, Interval(s0.lo)));
  };
  const double w_end = 1.0;
  // Start at the crossing F_m/m = c beyond w_from (the certificate cannot hold before it).
  double w0 = w_from;
  if (magnet.accel(w_from) >= c) {
    const auto root = first_root_in([&](double w) { return magnet.accel(w) - c; }, w_from, w_end,
                                    2000, 1e-12);
    if (!root) return inf;
    w0 = *root;
  }
  // Certification is monotone in w (shifting a polynomial with non-negative coefficients
  // by t > 0 keeps them non-negative): grow a step geometrically, then bisect to 0.01 mm.
  if (certified(w0)) return w0;
  double bad = w0, step = 1e-5, good = inf;
  for (double w = w0 + step; w <= w_end; step *= 2, w = w0 + step) {
    if (certified(w)) {
      good = w;
      break;
    }
    bad = w;
  }
  if (!std::isfinite(good)) return inf;
  while (good - bad > 1e-5) {
    const double mid = 0.5 * (good + bad);
    (certified(mid) ? good : bad) = mid;
  }
  return good;
}

// ------------------------------------------------------------------------ closed loop --

PmClosedLoop::PmClosedLoop(const Plant& plant, const RowVec4& K, bool printed_sign_of_eq10)
    : plant_(plant), K_(K), printed_sign_(printed_sign_of_eq10) {
  const Params& p = plant_.p;
  sat_limit_ = p.alpha_per_s * p.slew_rate_m_per_s;
  // Escape criteria: recovery provably impossible (docs/models.md, "Seed 000: stop
  // criteria"). Write A(w) = a(w − d) = g − F_m(w)/m for the ball's acceleration away from
  // the magnet at distance w = x − y + d, (4)–(5b).
  // (i) Servo invariant: by (5d), v̇_y = −α v_y + sat(ξ; αS) ≤ 0 at v_y = S and ≥ 0 at
  //     v_y = −S, so |v_y| ≤ S for all t once it holds; every ROA' line state has v_y = 0
  //     (and an end stop only sets v_y = 0).
  // (ii) Too fast to follow: let w_S be such that A(w′) > σS for all w′ ≥ w_S (the ball's
  //     terminal speed A/σ exceeds S there; certified_force_below with c = g − σS; none
  //     when g ≤ σS). If w ≥ w_S and v_x ≥ S at t0 then, while w ≥ w_S,
  //     v̇_x = −σ v_x + A > σ(S − v_x), so v_x − S > 0 after t0 (Grönwall) and
  //     ẇ = v_x − v_y > S − S = 0: w keeps growing, stays ≥ w_S, and the ball never returns
  //     to w = d < w_S. In vacuum (σ = 0) w_S is just beyond d.
  // (iii) Out of reach at the stroke end: with end stops at y = ±stroke the magnet is never
  //     nearer than w = x − stroke + d. Let w_g be such that A(w′) > 0 for all w′ ≥ w_g
  //     (c = g). If x − stroke + d ≥ w_g and v_x ≥ 0 at t0, then w ≥ w_g, A > 0, so
  //     v̇_x > −σ v_x keeps v_x ≥ 0 and x non-decreasing: the ball never returns to x = 0.
  // Neither criterion depends on a distance threshold. The optional distance cut
  // (escape_distance > 0) is a plain threshold and says so in its event name.
  w_speed_ = certified_force_below(*plant_.magnet,  // g − σS rounded down: F_m/m < it is enough
                                   (Interval(p.g_m_per_s2) - Interval(plant_.sigma) * Interval(p.slew_rate_m_per_s)).lo,
                                   plant_.d);
  w_reach_ = certified_force_below(*plant_.magnet, p.g_m_per_s2, plant_.d);
  using A = EventSpec::Action;
  auto add = [&](Ev kind, EventSpec ev) {
    events_.push_back(std::move(ev));
    kinds_.push_back(kind);
  };
  add(Ev::capture, {"captured: w < capture distance", A::stop, Outcome::captured, -1, +1});
  if (p.physical_escape && std::isfinite(w_speed_))
    add(Ev::escape_speed, {"escaped: v_x > S beyond w_S (terminal speed above S): the servo cannot "
                           "follow", A::stop, Outcome::escaped, +1, -1});
  if (p.physical_escape && p.stroke_m > 0 && std::isfinite(w_reach_))
    add(Ev::escape_reach, {"escaped: beyond the magnet's reach at the servo's stroke end, moving "
                           "away", A::stop, Outcome::escaped, +1, -1});
  if (p.escape_distance_m > 0)
    add(Ev::escape_cut, {"escaped: w > escape distance (distance cut)", A::stop, Outcome::escaped,
                         +1, -1, /*threshold=*/true});
  add(Ev::sat_hi, {"saturation corner xi = +alpha S", A::restart, Outcome::diverged, 0});
  add(Ev::sat_lo, {"saturation corner xi = -alpha S", A::restart, Outcome::diverged, 0});
  // The 1 m travel bound is a threshold (no stroke is given: the rod is unlimited), not a
  // proof that the loop diverges: a boundary it decides is flagged threshold_limited.
  add(Ev::travel_hi, {"servo travel y > +limit", A::stop, Outcome::diverged, +1, -1, /*threshold=*/true});
  add(Ev::travel_lo, {"servo travel y < -limit", A::stop, Outcome::diverged, +1, -1, /*threshold=*/true});
  add(Ev::below_data, {"w below the field data range (force extrapolated)", A::mark,
                       Outcome::diverged, -1, +1});
  add(Ev::above_data, {"w above the field data range (force extrapolated)", A::mark,
                       Outcome::diverged, +1, -1});
  if (p.stroke_m > 0) {
    add(Ev::stop_hi, {"servo end stop y = +stroke", A::reset, Outcome::diverged, +1});
    add(Ev::stop_lo, {"servo end stop y = -stroke", A::reset, Outcome::diverged, -1});
  }

  // Certified neighbourhood: in the coordinates ζ = (x, v_x, ỹ, ṽ_y) the unsaturated loop
  // is exactly ζ̇ = (A − BK)ζ, so every sublevel set of V = ζᵀPζ, (A−BK)ᵀP + P(A−BK) = −I,
  // is invariant while it stays unsaturated. The level is the largest for which, on the
  // ellipsoid, the linearised saturation argument ℓ·ζ (ℓ = c − ω_n²K) is at most half the
  // limit αS, and |x|, |ỹ| ≤ 50 µm (where the linearisation of ξ is accurate).
  const Mat4 Acl = closed_loop_matrix();
  lyap_P_ = lyapunov(Acl, Mat4::Identity());
  const Mat4 Pinv = lyap_P_.inverse();
  const double wn = p.omega_n_per_s;
  RowVec4 ell;
  ell << 0, 0, -wn * wn, -(2 * p.zeta * wn - p.alpha_per_s);
  ell -= wn * wn * K_;
  const double half = 0.5 * sat_limit_;
  const double lim = 50e-6;
  lyap_level_ = std::min({half * half / (ell * Pinv * ell.transpose())(0, 0),
                          lim * lim / Pinv(0, 0), lim * lim / Pinv(2, 2)});
  const auto ev = Acl.eigenvalues();
  stiffness_ = std::max({ev.cwiseAbs().maxCoeff(), plant_.sigma, p.alpha_per_s});
}

Mat4 PmClosedLoop::closed_loop_matrix() const {
  const Linearization L = linearize(plant_);
  return L.A - L.B * K_;
}

template <class T>
T PmClosedLoop::control_t(const T* s, T& xi) const {
  T f[3];
  plant_.magnet->accel_t(s[0] - s[2] + plant_.d, f);
  return control_t(s, f, xi);
}

template <class T>
T PmClosedLoop::control_t(const T* s, const T* f, T& xi) const {
  const Params& p = plant_.p;
  const double wn = p.omega_n_per_s, wn2 = wn * wn, a1 = plant_.a1;
  const T& x = s[0];
  const T& vx = s[1];
  const T& y = s[2];
  const T& vy = s[3];
  const T A0 = p.g_m_per_s2 - f[0];  // a(x − y)
  const T A1 = -f[1];                // a′(x − y)
  const T A2 = -f[2];                // a″(x − y)
  const T q = vx - vy;
  const T yt = x - A0 / a1;           // (9a)
  const T vyt = vx - A1 * q / a1;     // (9b)
  const T ut = -(K_(0) * x + K_(1) * vx + K_(2) * yt + K_(3) * vyt);
  const T r = a1 / A1;
  const double sgn = printed_sign_ ? -1.0 : 1.0;
  const T u = r * ut + y - r * yt - (r - 1.0) * (A0 - (plant_.sigma - 2 * p.zeta * wn) * vx) / wn2 +
              sgn * (A2 / A1) * q * q / wn2;  // (10), last sign corrected (see header)
  xi = -(2 * p.zeta * wn - p.alpha_per_s) * vy - wn2 * y + wn2 * u;
  return u;
}

template <class T>
void PmClosedLoop::rhs_t(const T* s, T* ds) const {
  const Params& p = plant_.p;
  T f[3];
  plant_.magnet->accel_t<T>(s[0] - s[2] + plant_.d, f);
  T xi;
  const T u = control_t(s, f, xi);
  ds[0] = s[1];                                              // (5a)
  ds[1] = -plant_.sigma * s[1] + (p.g_m_per_s2 - f[0]);      // (5b)
  ds[2] = s[3];                                              // (5c)
  ds[3] = servo_accel(p, s[2], s[3], u);                     // (5d)
  if (p.stroke_m > 0) {
    // End stops: the reset events put the rod at rest on the stop; it stays there while
    // the drive pushes it outward and leaves as soon as the drive reverses. "On the stop,
    // at rest" up to 1 nm and eps_v: a Newton iteration with a reused Jacobian can move y
    // and v_y by rounding-level amounts off the exact stop, which must not release the rod
    // (f would jump by αS); a rod arriving at speed (|v_y| ≫ eps_v) is not held before its
    // reset event. The release, at f_y = 0, is continuous.
    const double eps_y = 1e-9, eps_v = 1e-6 * p.slew_rate_m_per_s;
    const double y = value(s[2]), vy = value(s[3]), fy = value(ds[3]);
    if ((y >= p.stroke_m - eps_y && vy <= eps_v && fy >= 0) ||
        (y <= -p.stroke_m + eps_y && vy >= -eps_v && fy <= 0)) {
      ds[2] = T(0.0);
      ds[3] = T(0.0);
    }
  }
}

void PmClosedLoop::rhs(const double* s, double* ds) const { rhs_t(s, ds); }

void PmClosedLoop::jacobian(const double* s, double* J) const {
  exact_jacobian<4>([this](const auto* x, auto* dx) { rhs_t(x, dx); }, s, J);
}

double PmClosedLoop::control(const double* s) const {
  double xi;
  return control_t(s, xi);
}

double PmClosedLoop::saturation_argument(const double* s) const {
  double xi;
  control_t(s, xi);
  return xi;
}

void PmClosedLoop::event_functions(const double* s, double* g) const {
  const Params& p = plant_.p;
  const double w = s[0] - s[2] + plant_.d;
  const double xi = saturation_argument(s);
  constexpr double tau = 1.0;  // s: puts speeds on the scale of distances in min(·, ·)
  for (std::size_t i = 0; i < kinds_.size(); ++i) {
    switch (kinds_[i]) {
      case Ev::capture: g[i] = w - p.capture_distance_m; break;
      case Ev::escape_speed:
        g[i] = std::min(w - w_speed_, tau * (s[1] - p.slew_rate_m_per_s));
        break;
      case Ev::escape_reach:
        g[i] = std::min(s[0] - p.stroke_m + plant_.d - w_reach_, tau * s[1]);
        break;
      case Ev::escape_cut: g[i] = w - p.escape_distance_m; break;
      case Ev::sat_hi: g[i] = xi - sat_limit_; break;
      case Ev::sat_lo: g[i] = xi + sat_limit_; break;
      case Ev::travel_hi: g[i] = s[2] - p.servo_travel_m; break;
      case Ev::travel_lo: g[i] = -s[2] - p.servo_travel_m; break;
      case Ev::below_data: g[i] = w - plant_.magnet->w_min(); break;
      case Ev::above_data: g[i] = w - plant_.magnet->w_max(); break;
      // Half a nanometre before the stop, so that g is not identically 0 while the rod
      // rests exactly on it (CVODE's root finding rejects such functions); the reset puts
      // the rod on the stop, within the 1 nm the right-hand side allows for "on the stop".
      case Ev::stop_hi: g[i] = s[2] - (p.stroke_m - 0.5e-9); break;
      case Ev::stop_lo: g[i] = s[2] + (p.stroke_m - 0.5e-9); break;
    }
  }
}

void PmClosedLoop::reset_state(int i, double* s) const {
  // An inelastic impact on an end stop: the rod rests on it.
  const Ev kind = kinds_.at(static_cast<std::size_t>(i));
  if (kind == Ev::stop_hi || kind == Ev::stop_lo) {
    s[2] = kind == Ev::stop_hi ? plant_.p.stroke_m : -plant_.p.stroke_m;
    s[3] = 0.0;
  }
}

std::string PmClosedLoop::describe_valid_range() const {
  return "w in the field data range [" + mm(plant_.magnet->w_min()) + ", " +
         mm(plant_.magnet->w_max()) + "] mm (the fitted force is extrapolated outside it)";
}

Vec4 PmClosedLoop::fl_coordinates(const double* s) const {
  double f[3];  // F_m/m, d/dw, d²/dw²: a = g − f[0], a′ = −f[1]
  plant_.magnet->accel_t(s[0] - s[2] + plant_.d, f);
  Vec4 z;
  z << s[0], s[1], s[0] - (plant_.p.g_m_per_s2 - f[0]) / plant_.a1,
      s[1] + f[1] * (s[1] - s[3]) / plant_.a1;
  return z;
}

bool PmClosedLoop::converged(const double* s) const {
  const Vec4 z = fl_coordinates(s);
  return z.dot(lyap_P_ * z) <= lyap_level_;
}

std::string PmClosedLoop::describe_convergence() const {
  std::ostringstream os;
  os << "zeta^T P zeta <= " << lyap_level_
     << " with zeta = (x, v_x, y~, v~_y) of eq. (9) and (A-BK)^T P + P (A-BK) = -I: an "
        "invariant ellipsoid of the exactly linear closed loop on which |xi| <= alpha S / 2 "
        "and |x|, |y~| <= 50 um";
  return os.str();
}

void PmClosedLoop::initial_state(double x0, double* s) const {
  s[0] = x0;
  s[1] = s[2] = s[3] = 0.0;
}

void PmClosedLoop::equilibrium_state(double* s) const { s[0] = s[1] = s[2] = s[3] = 0.0; }

std::optional<CertifiedInterval> PmClosedLoop::certified_interval() const {
  // The certifier says "no certificate" by returning none; it throws nothing by design, so
  // an exception from it is a bug and propagates.
  std::call_once(cert_once_, [this] {
    if (printed_sign_) return;
    const double stroke = plant_.p.stroke_m > 0 ? plant_.p.stroke_m : std::numeric_limits<double>::infinity();
    cert_ = FlCertifier(plant_, K_, stroke).certify();
  });
  return cert_;
}

void PmClosedLoop::signals(const double* s, double* out) const {
  double xi;
  out[0] = control_t(s, xi);
  out[1] = s[0] - s[2] + plant_.d;
  out[2] = xi;
}

const std::vector<StateSpec>& states() {
  static const std::vector<StateSpec> s = {
      {"x", "m", "ball position from the equilibrium (the line of ROA')", {}},
      {"v_x", "m/s", "ball velocity dx/dt", {}},
      {"y", "m", "magnet position from the equilibrium (the servo's output)", {}},
      {"v_y", "m/s", "magnet velocity dy/dt (slew-rate limited)", {}},
  };
  return s;
}

// ------------------------------------------------------------------------ registry --

namespace {

class PmSystem final : public System {
 public:
  explicit PmSystem(Plant plant) : plant_(std::move(plant)) {}
  std::vector<Quantity> derived() const override {
    return {{"d", plant_.d, "m", "equilibrium distance from the magnet face, F_m(d)/m = g", 1e3, "mm"},
            {"a1", plant_.a1, "1/s^2", "a'(0), slope of the magnetic acceleration, eq. (6b)", 1.0, "1/s^2"},
            {"sigma", plant_.sigma, "1/s", "Stokes drag rate sigma = 9 eta / (2 rho r^2), eq. (4)", 1.0, "1/s"},
            {"viscosity", plant_.p.viscosity_pa_s, "Pa*s", "dynamic viscosity of the medium", 1.0, "Pa*s"}};
  }
  std::optional<PaperRoa> paper_roa() const override {
    // Seed 000 §IV quotes ROA' at S = 81.62 mm/s, r = 0.5 mm, k = 1 (beta optimised).
    const Params& p = plant_.p;
    auto near = [](double a, double b) { return std::abs(a - b) <= 1e-9 * std::abs(b); };
    if (!near(p.slew_rate_m_per_s, 81.62e-3) || !near(p.radius_m, 0.5e-3) ||
        !near(p.magnet_scale, 1.0))
      return std::nullopt;
    const std::string src = "seed 000 section IV, S = 81.62 mm/s";
    if (p.viscosity_pa_s == 0.0) return PaperRoa{1.3e-3, 1.4e-3, src + ", vacuum"};
    if (near(p.viscosity_pa_s, 25e-3)) return PaperRoa{3.0e-3, 4.7e-3, src + ", soybean oil"};
    if (near(p.viscosity_pa_s, 1.3806)) return PaperRoa{6.5e-3, 15.2e-3, src + ", corn syrup"};
    return std::nullopt;
  }
  std::shared_ptr<const ClosedLoop> close(double beta) const override {
    return std::make_shared<PmClosedLoop>(plant_, lqr_gains(plant_.a1, plant_.sigma, plant_.p, beta));
  }
  std::vector<double> gains(double beta) const override {
    const RowVec4 K = lqr_gains(plant_.a1, plant_.sigma, plant_.p, beta);
    return {K(0), K(1), K(2), K(3)};
  }
  // Controller design (models/pm_design.h).
  std::shared_ptr<const ClosedLoop> close_gains(const std::vector<double>& k) const override {
    return close_with_gains(plant_, k);
  }
  std::optional<DesignSpace> design_space(double beta) const override { return pm::design_space(plant_, beta); }
  std::vector<double> design_gains(const std::vector<double>& z) const override { return pm::design_gains(plant_, z); }

 private:
  Plant plant_;
};

std::unique_ptr<System> build(const ParamValues& v, const DataSource& data) {
  Params p;
  p.slew_rate_m_per_s = v.number("slew_rate");
  p.radius_m = v.number("radius");
  p.magnet_scale = v.number("magnet_scale");
  p.omega_n_per_s = v.number("omega_n");
  p.zeta = v.number("zeta");
  p.alpha_per_s = v.number("alpha");
  p.density_kg_per_m3 = v.number("density");
  p.susceptibility = v.number("susceptibility");
  p.capture_distance_m = v.number("capture_distance");
  p.escape_distance_m = v.number("escape_distance");
  p.stroke_m = v.number("stroke");
  p.servo_travel_m = v.number("travel_limit");
  p.fit_order = static_cast<int>(std::lround(v.number("fit_order")));
  if (p.escape_distance_m > 0 && p.capture_distance_m >= p.escape_distance_m)
    throw InputError("capture_distance (" + mm(p.capture_distance_m) +
                     " mm) must be below escape_distance (" + mm(p.escape_distance_m) + " mm)");

  // Viscosity: explicit value, or the medium's from the media table.
  const bool explicit_visc = v.is_explicit("viscosity");
  if (explicit_visc && v.is_explicit("medium"))
    throw InputError("give either medium ('" + v.text("medium") + "') or viscosity, not both");
  if (explicit_visc) {
    p.viscosity_pa_s = v.number("viscosity");
  } else {
    const Table& media = data.table("data:media.csv");
    const int cn = media.column("name"), cv = media.column("viscosity_pa_s");
    const std::string& want = v.text("medium");
    bool found = false;
    std::vector<std::string> names;
    for (std::size_t i = 0; i < media.rows.size(); ++i) {
      names.push_back(media.rows[i][cn]);
      if (media.rows[i][cn] == want) {
        p.viscosity_pa_s = media.number(i, cv);
        found = true;
      }
    }
    if (!found)
      throw InputError("unknown medium '" + shown(want) + "'" + did_you_mean(want, names) + " (known: " +
                       join(names) + "; or give a viscosity)");
  }

  // Field samples: distance_mm, field_T; strictly increasing distances, positive fields.
  const Table& t = data.table(v.text("field_data"));
  const int cd = t.column("distance_mm"), cb = t.column("field_T");
  std::vector<double> w, b;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const double wi = t.number(i, cd) * 1e-3, bi = t.number(i, cb);
    if (!(wi > 0))
      throw InputError(t.where(i) + ": distance_mm = " + t.rows[i][cd] + " must be > 0");
    if (!(bi > 0))
      throw InputError(t.where(i) + ": field_T = " + t.rows[i][cb] +
                       " must be > 0 (the fit is of 1/B^2)");
    if (!w.empty() && !(wi > w.back()))
      throw InputError(t.where(i) + ": distance_mm = " + t.rows[i][cd] +
                       (wi == w.back() ? " repeats the previous distance"
                                       : " is below the previous distance (must increase)"));
    w.push_back(wi);
    b.push_back(bi);
  }
  if (static_cast<int>(w.size()) < p.fit_order + 2)
    throw InputError(t.where(t.rows.size() - 1) + ": " + std::to_string(w.size()) +
                     " samples (the last on this line); a fit of order " +
                     std::to_string(p.fit_order) + " needs at least " +
                     std::to_string(p.fit_order + 2));
  auto magnet = std::make_shared<const MagnetModel>(w, b, p);
  return std::make_unique<PmSystem>(make_plant(p, std::move(magnet)));
}

ModelSpec make_spec() {
  using K = ParamSpec::Kind;
  ModelSpec s;
  s.name = "pm_levitation";
  s.states = states();
  s.summary = "permanent magnet on a slew-rate-limited linear servo, LQR + feedback linearisation";
  s.source = "seed 000 (Shariatmadari & Komaee), eqs. (1)-(11)";
  s.build = &build;
  s.gain_names = {"k1", "k2", "k3", "k4"};
  s.gain_help = "LQR gains of eq. (7), u = -(k1 x + k2 v_x + k3 y~ + k4 v_y~) in SI units (k1, k3 m/m; k2, k4 s)";
  // max: the cross-term LQR of (8) has no stabilising solution at beta = 1e10 (found: 1e8 works).
  s.tuning = TuningSpec{.name = "beta", .default_fixed = 1e-6, .min = 0.0, .max = 1e8,
                        .help = "weight of the saturation argument in the LQR cost (8)"};
  s.params = {
      {.name = "medium", .kind = K::text, .default_text = "vacuum",
       .help = "medium around the ball, a name from data/media.csv (vacuum, blood, soybean_oil, "
       "olive_oil, corn_syrup)"},
      {.name = "viscosity", .unit = "Pa*s", .si_unit = "Pa*s", .min = 0.0, .max = 1e3,
       .help = "dynamic viscosity eta; overrides the medium's"},
      {.name = "slew_rate", .unit = "mm/s", .si_unit = "m/s", .si_per_unit = 1e-3,
       .default_value = 81.62, .min = 0.0, .max = 1e5, .min_exclusive = true,
       .help = "servo slew rate S, eq. (2b)"},
      {.name = "radius", .unit = "mm", .si_unit = "m", .si_per_unit = 1e-3, .default_value = 0.5,
       .min = 0.0, .max = 100.0, .min_exclusive = true, .help = "ball radius r, eq. (4)"},
      {.name = "magnet_scale", .default_value = 1.0, .min = 0.0, .max = 1e3, .min_exclusive = true,
       .help = "magnet strength factor k scaling F_m (Fig. 7)"},
      {.name = "field_data", .kind = K::text, .default_text = "data:magnet_axial_field.csv",
       .help = "CSV of the magnet's axial field (columns distance_mm, field_T); 'data:' = shipped data",
       .sweepable = false, .is_path = true},
      {.name = "fit_order", .default_value = 5, .min = 1, .max = 9,
       .help = "order of the polynomial fitted to 1/B^2(w)", .sweepable = false},
      {.name = "omega_n", .unit = "1/s", .si_unit = "1/s", .default_value = 39.8, .min = 0.0,
       .max = 1e5, .min_exclusive = true, .help = "servo natural frequency omega_n, eq. (2)"},
      {.name = "zeta", .default_value = 0.7, .min = 0.0, .max = 100, .min_exclusive = true,
       .help = "servo damping ratio zeta"},
      {.name = "alpha", .unit = "1/s", .si_unit = "1/s", .default_value = 67.0, .min = 0.0,
       .max = 1e5, .min_exclusive = true, .help = "servo saturation rate alpha, eq. (2b)"},
      {.name = "density", .unit = "kg/m^3", .si_unit = "kg/m^3", .default_value = 7800, .min = 0.0,
       .max = 1e5, .min_exclusive = true, .help = "ball density rho = rho_m"},
      {.name = "susceptibility", .default_value = 1e3, .min = 0.0, .max = 1e9,
       .min_exclusive = true, .help = "magnetic susceptibility chi of the ball"},
      {.name = "capture_distance", .unit = "mm", .si_unit = "m", .si_per_unit = 1e-3,
       .default_value = 10.0, .min = 0.0, .max = 1e4, .min_exclusive = true,
       .help = "w below this ends a run as captured (fitted force invalid)"},
      {.name = "escape_distance", .unit = "mm", .si_unit = "m", .si_per_unit = 1e-3,
       .default_value = 0.0, .min = 0.0, .max = 1e4,
       .help = "optional distance cut: w above this ends a run as escaped; 0 = off (default: runs "
               "end as escaped only when recovery is provably impossible)"},
      {.name = "stroke", .unit = "mm", .si_unit = "m", .si_per_unit = 1e-3, .default_value = 0.0,
       .min = 0.0, .max = 1e4,
       .help = "servo stroke: end stops at y = +-stroke from the equilibrium position, the rod held "
               "there; 0 = unlimited (the seed gives none)"},
      {.name = "travel_limit", .unit = "mm", .si_unit = "m", .si_per_unit = 1e-3, .default_value = 1000.0,
       .min = 0.0, .max = 1e6, .min_exclusive = true,
       .help = "servo travel |y| beyond this ends a run as diverged: a threshold, not physics (the seed "
               "gives no stroke; a side it decides is flagged threshold_limited, and the sensitivity "
               "analysis doubles it)"},
  };
  s.assumptions = {{"capture_distance", {0.8, 1.2}}, {"escape_distance", {2.0}, true}, {"travel_limit", {2.0}}};
  return s;
}

}  // namespace

const ModelSpec& spec() {
  static const ModelSpec s = make_spec();
  return s;
}

}  // namespace roasweep::pm
