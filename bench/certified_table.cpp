// Certified inner intervals next to the simulated ROA' (docs/models.md, "Certified inner
// intervals"): prints the markdown tables of that section.
//
//   build/release/bench/roasweep_certified_table
//
// Seed 000 at S = 81.62 mm/s, r = 0.5 mm for vacuum, soybean oil, olive oil and corn syrup,
// β = 1e-6 and the README's β*; the other models at their defaults. ROA' by find_roa with
// each model's default search and the engine's default solver settings (10 s horizon).
#include <cstdio>
#include <string>
#include <vector>

#include "bench/common.h"
#include "engine/integrator.h"
#include "engine/roa_search.h"
#include "models/pm_certificate.h"


namespace rb = roasweep::bench;
using namespace roasweep;

namespace {

// The best bound any certificate through an unsaturated invariant set can give on the line
// (seed 000): αS / sup_t |ℓ e^{Mt} e1| (the set must contain the linear trajectory).
double linear_bound(const ClosedLoop& loop) {
  const auto* pm = dynamic_cast<const pm::PmClosedLoop*>(&loop);
  if (!pm) return 0.0;
  const pm::FlCertifier fc(pm->plant(), pm->gains());
  const Mat4 M = pm->closed_loop_matrix();
  const Vec l = fc.ell();
  const double rate = -eigenvalues(M).real().maxCoeff();
  const Mat4 step = expm(Mat4(M * (20.0 / rate / 20000)));
  Vec z = Vec::Unit(4, 0);
  double sup = 0;
  for (int k = 0; k <= 20000; ++k, z = step * z) sup = std::max(sup, std::abs(l.dot(z)));
  return fc.sat_limit() / sup;
}

void row(const std::string& label, const ClosedLoop& loop, const ModelSpec& spec) {
  const auto ci = loop.certified_interval();
  Integrator integ;
  const IntegratorOptions io;
  RoaOptions ro = bench::plain_roa();
  ro.tol = spec.default_tol;
  ro.scan_step = spec.default_scan_step;
  ro.scan_max = spec.default_scan_max;
  const RoaResult r = find_roa(loop, integ, io, ro);
  const double lb = linear_bound(loop);
  const std::string lin = lb > 0 ? " " + std::to_string(lb * 1e3).substr(0, 5) + " |" : "";
  if (ci)
    std::printf("| %s | [−%.3f, %.3f] | [−%.3f, %.3f] | %.1f %% / %.1f %% |%s\n", label.c_str(),
                ci->low * 1e3, ci->high * 1e3, r.low.boundary * 1e3, r.high.boundary * 1e3,
                100 * ci->low / r.low.boundary, 100 * ci->high / r.high.boundary, lin.c_str());
  else
    std::printf("| %s | none | [−%.3f, %.3f] | |\n", label.c_str(), r.low.boundary * 1e3,
                r.high.boundary * 1e3);
}

}  // namespace

int main() {
  const ModelSpec& pm = find_model("pm_levitation");
  std::printf("| pm_levitation, S = 81.62 mm/s, r = 0.5 mm | certified (mm) | ROA' (mm) | certified/ROA' L / H | linear bound (mm) |\n");
  std::printf("| --- | --- | --- | --- | --- |\n");
  const std::vector<std::pair<std::string, double>> media = {
      {"vacuum", 3.16e-6}, {"soybean_oil", 3.16e-6}, {"olive_oil", 1.99e-6}, {"corn_syrup", 1e-9}};
  for (const auto& [medium, beta_star] : media)
    for (double beta : {1e-6, beta_star}) {
      const auto loop = rb::pm_loop(medium, beta);
      char label[96];
      std::snprintf(label, sizeof label, "%s, β = %.3g%s", medium.c_str(), beta,
                    beta == beta_star ? " (β*)" : "");
      row(label, *loop, pm);
    }
  std::printf("\n| model (defaults) | certified (mm) | ROA' (mm) | certified/ROA' L / H |\n");
  std::printf("| --- | --- | --- | --- |\n");
  for (const char* name : {"em1d", "em2d-vertical", "em2d-horizontal"}) {
    const ModelSpec& spec = find_model(name);
    const auto sys = spec.build(default_params(spec), rb::data());
    row(name, *sys->close(0.0), spec);
  }
  const ModelSpec& ce = find_model("ce152");
  for (const char* ctl : {"fl", "lqr"})
    for (double rho : {1e-6, 3.16e-3}) {
      ParamValues v = default_params(ce);
      v.set_text("controller", ctl);
      const auto sys = ce.build(v, rb::data());
      row(std::string("ce152 ") + ctl + ", ρ = " + (rho == 1e-6 ? "1e-6" : "3.16e-3"),
          *sys->close(rho), ce);
    }
  ParamValues v = default_params(ce);
  v.set_text("controller", "fl");
  v.set_number("u_min", 0.0);
  v.set_number("u_max", 3.0);
  row("ce152 fl, ρ = 3.16e-3, u ∈ [0, 3] V", *ce.build(v, rb::data())->close(3.16e-3), ce);
  return 0;
}
