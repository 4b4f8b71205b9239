// Seed 000's plant (the model: models/pm_levitation.h): its parameters, the fitted magnet,
// the plant (5) with its equilibrium, the servo's saturated acceleration, the linearisation
// (6) and the cross-term LQR gains of the cost (8), and the proven force bound of the
// escape criteria.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "engine/care.h"
#include "engine/linalg.h"
#include "engine/polyfit.h"

namespace roasweep::pm {

// A length in m as millimetre text (printf %g), for messages.
std::string mm(double m);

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
  double slew_rate_m_per_s = 81.62 * 1e-3;  // 81.62 mm/s, as a user types it (bit for bit)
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
  // kC of p (p.magnet_scale k), the constructor's floating-point expression: non-decreasing
  // in k (each rounded operation is monotone and the divisors are positive).
  static double coefficient_for(const Params& p);
  // The same fit with the coefficient of p (another magnet_scale): the magnet of a plant
  // at that k, as make_model builds it.
  std::shared_ptr<const MagnetModel> rescaled(const Params& p) const;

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
// Extra diagonal weights of the LQR cost beyond (8): q_v v_x² + q_y ỹ² + q_w ṽ_y² (each ≥ 0;
// a weight ≤ 0 adds nothing). All zero: the seed's cost (8) itself.
struct LqrWeights {
  double v = 0, y = 0, w = 0;
};
// Cross-term LQR for (6) with cost (8) plus the weights `q`: the gain K (1×4, u = −Kx),
// the Riccati solution and its residual (engine/care.h).
LqrResult lqr_gains(double a1, double sigma, const Params& p, double beta, const LqrWeights& q = {});

}  // namespace roasweep::pm
