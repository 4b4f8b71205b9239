// Seed 000's closed loop (models/pm_closed_loop.h): the plant (5) under the feedback-
// linearising LQR controller (9)-(11), its stop events, convergence test and certificate.
#include "models/pm_closed_loop.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "engine/autodiff.h"
#include "engine/care.h"
#include "engine/message.h"
#include "engine/text.h"
#include "models/pm_certificate.h"

namespace roasweep::pm {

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
  const auto ev = eigenvalues(Acl);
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

}  // namespace roasweep::pm
