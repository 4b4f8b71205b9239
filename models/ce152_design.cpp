#include "models/ce152_design.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "engine/care.h"
#include "engine/error.h"
#include "engine/text.h"

namespace roasweep::ce152 {

namespace {
constexpr double kRhoLo = -10.0, kRhoHi = -2.0;      // log10 rho: the rho search's bounds
constexpr double kWeightLo = -8.0, kWeightHi = 2.0;  // log10 q; the lower end means q = 0
}  // namespace

RowVec3 lqr_gain_weighted(const Plant& plant, double rho, const double q[2]) {
  if (!(rho > 0)) throw InputError("ce152: LQR weight rho must be > 0");
  Mat A = plant.A(), B = plant.B();
  Mat Q = Mat::Zero(3, 3), R(1, 1), N = Mat::Zero(3, 1);
  Q(0, 0) = 1.0;  // as lqr_gain, plus the diagonal weights of v and i
  for (int k = 0; k < 2; ++k)
    if (q[k] > 0) Q(k + 1, k + 1) += q[k];
  R(0, 0) = rho;
  try {
    return lqr(A, B, Q, R, N).K;
  } catch (const std::exception& e) {
    throw InputError("ce152: no stabilising LQR gain for rho = " + fmt_num(rho, "%g") + ", q_v = " +
                     fmt_num(q[0], "%g") + ", q_i = " + fmt_num(q[1], "%g") + ": " + e.what());
  }
}

DesignSpace design_space(double rho) {
  DesignSpace s;
  s.names = {"log10_rho", "log10_q_v", "log10_q_i"};
  s.help = {"input weight rho of the LQR cost [m^2/V^2]",
            "weight of the velocity deviation dv^2 [s^2] (the lower end of the box: 0, as in the seed)",
            "weight of the current deviation di^2 [m^2/A^2] (the lower end: 0)"};
  s.lo = {kRhoLo, kWeightLo, kWeightLo};
  s.hi = {kRhoHi, kWeightHi, kWeightHi};
  s.start = {std::clamp(std::log10(rho), kRhoLo, kRhoHi), kWeightLo, kWeightLo};
  s.description =
      "LQR weights of the linearisation: cost dx^2 + q_v dv^2 + q_i di^2 + rho du^2; q = 0 is the seed's "
      "cost, so the rho family is the face q = 0 of the box";
  return s;
}

std::vector<double> design_gains(const Plant& plant, const std::vector<double>& z) {
  if (z.size() != 3) throw InputError("ce152 design: 3 coordinates expected, got " + std::to_string(z.size()));
  double q[2];
  for (int k = 0; k < 2; ++k) q[k] = z[k + 1] <= kWeightLo ? 0.0 : std::pow(10.0, z[k + 1]);
  const RowVec3 K = lqr_gain_weighted(plant, std::pow(10.0, z[0]), q);
  return {K(0), K(1), K(2)};
}

RowVec3 checked_gains(const Plant& plant, const std::vector<double>& k) {
  if (k.size() != 3) throw InputError("gains: ce152 has 3 gains (k_x, k_v, k_i), got " + std::to_string(k.size()));
  RowVec3 K;
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(k[i])) throw InputError("gains: gain " + std::to_string(i + 1) + " is not finite");
    K(i) = k[i];
  }
  const Mat3 Acl = plant.A() - plant.B() * K;
  const Eigen::Vector3cd ev = Eigen::EigenSolver<Mat3>(Acl).eigenvalues();
  for (int i = 0; i < 3; ++i)
    if (!(ev(i).real() < 0)) {
      std::string t;
      for (int j = 0; j < 3; ++j)
        t += (j ? ", " : "") + fmt_num(ev(j).real(), "%.4g") +
             (ev(j).imag() != 0 ? (ev(j).imag() > 0 ? "+" : "") + fmt_num(ev(j).imag(), "%.4g") + "i" : std::string());
      throw InputError("gains (" + fmt_num(k[0], "%.6g") + ", " + fmt_num(k[1], "%.6g") + ", " + fmt_num(k[2], "%.6g") +
                       ") do not stabilise the linearisation: eigenvalues of A - BK " + t);
    }
  return K;
}

}  // namespace roasweep::ce152
