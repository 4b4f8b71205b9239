#include "models/pm_design.h"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "engine/care.h"
#include "engine/error.h"
#include "engine/text.h"

namespace roasweep::pm {

namespace {
constexpr double kBetaLo = -10.0, kBetaHi = -2.0;  // log10 beta: the beta search's bounds
constexpr double kWeightLo = -6.0, kWeightHi = 2.0;  // log10 q; the lower end means q = 0
}  // namespace

DesignSpace design_space(const Plant&, double beta) {
  DesignSpace s;
  s.names = {"log10_beta", "log10_q_v", "log10_q_y", "log10_q_w"};
  s.help = {"weight beta of the saturation argument xi^2 in the LQR cost (8)",
            "weight of v_x^2 [s^2] (the lower end of the box: 0, as in (8))",
            "weight of y~^2, the FL servo coordinate (9a) (the lower end: 0)",
            "weight of v_y~^2 [s^2], the FL servo rate (9b) (the lower end: 0)"};
  s.lo = {kBetaLo, kWeightLo, kWeightLo, kWeightLo};
  s.hi = {kBetaHi, kWeightHi, kWeightHi, kWeightHi};
  s.start = {std::clamp(std::log10(beta), kBetaLo, kBetaHi), kWeightLo, kWeightLo, kWeightLo};
  s.description =
      "LQR weights of the FL loop (6): cost x^2 + q_v v_x^2 + q_y y~^2 + q_w v_y~^2 + beta xi^2; "
      "q = 0 is the seed's cost (8), so the beta family is the face q = 0 of the box";
  return s;
}

std::vector<double> design_gains(const Plant& plant, const std::vector<double>& z) {
  if (z.size() != 4) throw InputError("pm_levitation design: 4 coordinates expected, got " + std::to_string(z.size()));
  // A weight coordinate at the lower end of its box is the weight 0.
  auto weight = [&](std::size_t i) { return z[i] <= kWeightLo ? 0.0 : std::pow(10.0, z[i]); };
  const RowVec4 K = lqr_gains(plant.a1, plant.sigma, plant.p, std::pow(10.0, z[0]), LqrWeights{weight(1), weight(2), weight(3)}).K;
  return {K(0), K(1), K(2), K(3)};
}

std::shared_ptr<const ClosedLoop> close_with_gains(const Plant& plant, const std::vector<double>& k) {
  if (k.size() != 4)
    throw InputError("gains: pm_levitation has 4 gains (k1, k2, k3, k4), got " + std::to_string(k.size()));
  RowVec4 K;
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(k[i])) throw InputError("gains: k" + std::to_string(i + 1) + " is not finite");
    K(i) = k[i];
  }
  const Linearization L = linearize(plant);
  const Mat4 Acl = L.A - L.B * K;
  const Eigen::Vector4cd ev = eigenvalues(Acl);
  for (int i = 0; i < 4; ++i)
    if (!(ev(i).real() < 0)) {
      std::string t;
      for (int j = 0; j < 4; ++j)
        t += (j ? ", " : "") + fmt_num(ev(j).real(), "%.4g") + (ev(j).imag() != 0 ? (ev(j).imag() > 0 ? "+" : "") + fmt_num(ev(j).imag(), "%.4g") + "i" : std::string());
      throw InputError("gains (" + fmt_num(k[0], "%.6g") + ", " + fmt_num(k[1], "%.6g") + ", " +
                       fmt_num(k[2], "%.6g") + ", " + fmt_num(k[3], "%.6g") +
                       ") do not stabilise the feedback-linearised loop (6): eigenvalues of A - BK " + t);
    }
  return std::make_shared<PmClosedLoop>(plant, K);
}

}  // namespace roasweep::pm
