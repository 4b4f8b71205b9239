// Certified share of ROA' on the points of Figs. 5–7 and the shipped model sweeps
// (docs/certificates.md): per point the optimised tuning, ROA', the certified interval of
// the invariant ellipsoid and the one extended by validated integration, with their costs,
// and the ellipsoid with the saturated loop's candidates as well (certify_saturated).
//
//   build/release/bench/roasweep_certified_share fig5|fig6|fig7|em|ce152 [steps] [cover|satext|corner|emseg|emsplit|probe|stiff] [LABEL]
//   build/release/bench/roasweep_certified_share emlimit MODEL KEY VALUE SIDE [steps]  (bench/em_split_probe.cpp)
//
// `steps`: the validated-step budget per side of the extension (default 400000). `cover`:
// the ellipsoid and its extension by the models' cover proof (RoaOptions::certify_cover,
// ClosedLoop::certified_interval_cover) instead of the default one. `satext`: two more
// columns, the saturated loop's certificate extended by validated integration (both
// certify_saturated and certify_extend on: ClosedLoop::certified_interval_saturated(steps)). `corner`:
// those two columns and two more, the same extension with each piece carried as a segment of
// starts by the affine set model (FlCertifier::ExtendOptions::corner; pm_levitation only), as first
// built (corner_sharp off) and branch by branch with halving (corner_sharp; env CORNER_STEP,
// CORNER_SPLIT: corner_step, corner_split; STIFF_STEP, STIFF_RATIO, STIFF_GROWTH: the stiff step
// (on by default on stiff loops; STIFF_STEP=0: off), ExtendOptions::stiff_step etc.; MIN_PIECE:
// min_piece_m; CORNER_SHARP_ONLY: the first column skipped). `probe`: where the corner pieces
// stop (bench/stiff_probe.cpp; ce152 `lqr`: bench/ce152_segment_probe.cpp, env PROBE_FULL).
// `stiff`: per point only the fastest rate, the slowest mode's rate and their ratio, as the
// corner extension tests them (FlCertifier::rates). `emseg` (em, ce152): four more columns, the
// cover's certificate alone, extended by balls and by segments of starts, and the default
// certificate extended by segments ([roa] certify_corner; ce152 `fl` has no cover: its first
// three repeat the default). `emsplit` (em): only the point, the cover's certificate and the
// cover's certificate extended by segments (certify_cover with certify_corner), timed. LABEL:
// only the points whose label holds it. Points:
// Fig. 5 at S ∈ {10, 40, 81.62, 140, 200} mm/s for each medium; Fig. 6 at 7 radii; Fig. 7 at
// 6 magnet scales; em/ce152 at every point of their shipped sweeps (sweeps/configs). The
// configs' settings (β range, settling limit, tol); no sensitivity (it does not change ROA').
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench/common.h"
#include "models/pm_certificate.h"
#include "sweeps/run/point.h"

namespace roasweep::bench {
void em_probe(const std::string& model, const std::string& key, double value);  // em_segment_probe.cpp
void ce152_probe(const ClosedLoop& loop, double xl, double xh);                  // ce152_segment_probe.cpp
void em_limit(const std::string& model, const std::string& key, double value, int dir, long budget);  // em_split_probe.cpp
}
// bench/stiff_probe.cpp
namespace roasweep::pm { class PmClosedLoop; }
void stiff_probe(const roasweep::pm::PmClosedLoop& pl);

namespace rb = roasweep::bench;
using namespace roasweep;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

bool g_cover = false;
bool g_satext = false;
bool g_corner = false;
bool g_emseg = false;

// The em loops' extensions by segments of starts ([roa] certify_corner): the cover's E_c
// (certify_cover) extended by balls and by segments, and the default E_c by segments, each
// with its bounds, shares and time (the cover's own time in the first).
void emseg_columns(const ClosedLoop& loop, long steps, double xl, double xh) {
  const auto col = [&](auto&& f) {
    const double t0 = now();
    const auto c = f();
    const double t = now() - t0;
    const double lo = c ? c->low : 0.0, hi = c ? c->high : 0.0;
    std::printf(" [−%.3f, %.3f] %.3f / %.3f | %.3f s |", lo * 1e3, hi * 1e3, lo / xl, hi / xh, t);
  };
  col([&] { return loop.certified_interval_cover(0); });
  col([&] { return loop.certified_interval_cover(steps); });
  col([&] { return loop.certified_interval_cover_corner(steps); });
  col([&] { return loop.certified_interval_corner(steps); });
}
bool g_emsplit = false;  // mode `emsplit`: only the cover and the cover extended by segments
bool g_probe = false;             // mode `probe` (bench/stiff_probe.cpp)
bool g_stiff = false;             // mode `stiff`: the stiffness ratio only
const char* g_filter = nullptr;  // only the points whose label holds this text

// The saturated certificate extended with ExtendOptions::corner (pm_levitation): the bounds
// (0 when none) and the time.
void corner_column(const ClosedLoop& loop, long steps) {
  const auto* pl = dynamic_cast<const pm::PmClosedLoop*>(&loop);
  if (!pl) return;
  const double stroke = pl->plant().p.stroke_m > 0 ? pl->plant().p.stroke_m : INFINITY;
  pm::FlCertifier fc(pl->plant(), pl->gains(), stroke);
  fc.set_saturated(true);
  pm::FlCertifier::ExtendOptions eo;
  eo.max_steps = steps;
  eo.corner = true;
  if (const char* cs = std::getenv("CORNER_STEP")) eo.corner_step = std::atof(cs);  // a study of the step
  if (const char* cs = std::getenv("CORNER_SPLIT")) eo.corner_split = std::atoi(cs);
  if (const char* cs = std::getenv("STIFF_STEP")) eo.stiff_step = std::atof(cs);
  if (const char* cs = std::getenv("STIFF_RATIO")) eo.stiff_ratio = std::atof(cs);
  if (const char* cs = std::getenv("STIFF_GROWTH")) eo.stiff_growth = std::atof(cs);
  if (const char* cs = std::getenv("MIN_PIECE")) eo.min_piece_m = std::atof(cs);
  for (bool sharp : {false, true}) {  // the corner model as first built, then branch by branch
    if (!sharp && std::getenv("CORNER_SHARP_ONLY")) {  // env: skip the first-built column
      std::printf(" – | – |");
      continue;
    }
    eo.corner_sharp = sharp;
    const double t0 = now();
    const auto cx = fc.certify_extended(eo);
    const double t = now() - t0;
    std::printf(" [−%.3f, %.3f] | %.3f s |", cx ? cx->low * 1e3 : 0.0, cx ? cx->high * 1e3 : 0.0, t);
  }
}

void point(const std::string& label, const std::string& model, const ParamValues& v, long steps,
           double beta_lo = 1e-10) {
  const ModelSpec& spec = find_model(model);
  SolveSettings st = default_settings(spec);
  st.roa.certify = true;
  st.tuning.lo = beta_lo;
  if (model != "pm_levitation") st.roa.tol = 0.01e-3;
  if (g_filter && label.find(g_filter) == std::string::npos) return;
  Integrator integ;
  const double t0 = now();
  PointResult r;
  try {
    r = solve_point(spec, v, rb::data(), st, integ);
  } catch (const std::exception& e) {
    std::printf("| %s | error: %s |\n", label.c_str(), e.what());
    return;
  }
  const double t_point = now() - t0;
  const auto sys = spec.build(v, rb::data());
  const auto loop = sys->close(r.tuning);
  if (g_stiff) {  // the stiffness ratio the corner extension tests (FlCertifier::rates)
    if (const auto* pl = dynamic_cast<const pm::PmClosedLoop*>(loop.get())) {
      const double stroke = pl->plant().p.stroke_m > 0 ? pl->plant().p.stroke_m : INFINITY;
      const auto rt = pm::FlCertifier(pl->plant(), pl->gains(), stroke).rates();
      std::printf("| %s | %.4g | %.5g | %.4g | %.1f | %s |\n", label.c_str(), r.tuning, rt.fastest, rt.slowest,
                  rt.fastest / rt.slowest, rt.fastest > 100.0 * rt.slowest ? "yes" : "no");
      std::fflush(stdout);
    }
    return;
  }
  if (g_probe) {
    std::printf("%s: tuning %.4g, ROA' [-%.3f, %.3f] mm\n", label.c_str(), r.tuning, r.roa.low.boundary * 1e3,
                r.roa.high.boundary * 1e3);
    if (const auto* pl = dynamic_cast<const pm::PmClosedLoop*>(loop.get())) stiff_probe(*pl);
    rb::ce152_probe(*loop, r.roa.low.boundary, r.roa.high.boundary);
    return;
  }
  if (g_emsplit) {
    const double t1 = now();
    const auto cc = loop->certified_interval_cover(0);
    const double t_cov = now() - t1;
    const double xl = r.roa.low.boundary, xh = r.roa.high.boundary;
    std::printf("| %s | [−%.3f, %.3f] | %.2f s | [−%.3f, %.3f] %.3f / %.3f | %.2f s |", label.c_str(), xl * 1e3, xh * 1e3,
                t_point, cc ? cc->low * 1e3 : 0.0, cc ? cc->high * 1e3 : 0.0, cc ? cc->low / xl : 0.0,
                cc ? cc->high / xh : 0.0, t_cov);
    const double t2 = now();
    const auto cs = loop->certified_interval_cover_corner(steps);
    const double t_seg = now() - t2;
    std::printf(" [−%.3f, %.3f] %.3f / %.3f | %.2f s |\n", cs ? cs->low * 1e3 : 0.0, cs ? cs->high * 1e3 : 0.0,
                cs ? cs->low / xl : 0.0, cs ? cs->high / xh : 0.0, t_seg);
    std::fflush(stdout);
    return;
  }
  const double t1 = now();
  const auto ci = g_cover ? loop->certified_interval_cover(0) : loop->certified_interval();
  const double t_cert = now() - t1;
  double elo = NAN, ehi = NAN, t_ext = 0;
  if (const auto* pl = dynamic_cast<const pm::PmClosedLoop*>(loop.get()); pl && ci && steps > 0 && !g_cover) {
    pm::FlCertifier::ExtendOptions eo;
    eo.max_steps = steps;
    const double stroke = pl->plant().p.stroke_m > 0 ? pl->plant().p.stroke_m : INFINITY;
    const double t2 = now();
    const auto ex = pm::FlCertifier(pl->plant(), pl->gains(), stroke).certify_extended(eo);
    t_ext = now() - t2;
    if (ex) elo = ex->low, ehi = ex->high;
  } else if (ci && steps > 0) {
    const double t2 = now();
    const auto ex = g_cover ? loop->certified_interval_cover(steps) : loop->certified_interval_extended(steps);
    t_ext = now() - t2;
    if (ex) elo = ex->low, ehi = ex->high;
  }
  // The certificate with the saturated loop's invariant sets among the candidates
  // ([roa] certify_saturated), timed on its own (its cache is not the plain one's).
  const double t3 = now();
  const auto cs = loop->certified_interval_saturated(0);
  const double t_sat = now() - t3;
  const double slo = cs ? cs->low : 0.0, shi = cs ? cs->high : 0.0;
  const double xl = r.roa.low.boundary, xh = r.roa.high.boundary;
  if (ci) {
    std::printf("| %s | %.3g | [−%.3f, %.3f] | [−%.3f, %.3f] %.2f / %.2f | [−%.3f, %.3f] %.2f / %.2f | %.2f s | %.3f s | %.2f s "
                "| [−%.3f, %.3f] %.2f / %.2f | %.3f s |",
                label.c_str(), r.tuning, xl * 1e3, xh * 1e3, ci->low * 1e3, ci->high * 1e3,
                ci->low / xl, ci->high / xh, elo * 1e3, ehi * 1e3, elo / xl, ehi / xh, t_point, t_cert, t_ext,
                slo * 1e3, shi * 1e3, slo / xl, shi / xh, t_sat);
    if (g_satext) {  // the saturated certificate extended (certify_saturated with certify_extend)
      const double t4 = now();
      const auto cx = loop->certified_interval_saturated(steps);
      const double t_sx = now() - t4;
      const double xlo = cx ? cx->low : 0.0, xhi = cx ? cx->high : 0.0;
      std::printf(" [−%.3f, %.3f] %.2f / %.2f | %.3f s |", xlo * 1e3, xhi * 1e3, xlo / xl, xhi / xh, t_sx);
      if (g_corner) corner_column(*loop, steps);
    }
    if (g_emseg) emseg_columns(*loop, steps, xl, xh);
    std::printf("\n");
  } else
    std::printf("| %s | %.3g | [−%.3f, %.3f] | none | none | %.2f s | %.3f s | |\n", label.c_str(), r.tuning,
                xl * 1e3, xh * 1e3, t_point, t_cert);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string set = argc > 1 ? argv[1] : "fig5";
  if (set == "emprobe") {
    rb::em_probe("em1d", "set_point", 5e-3);
    rb::em_probe("em1d", "set_point", 10e-3);
    rb::em_probe("em1d", "set_point", 20e-3);
    rb::em_probe("em2d-horizontal", "fixed_current", 0.275);
    rb::em_probe("em2d-vertical", "lead_gain", 4899.0);
    return 0;
  }
  if (set == "emlimit" && argc > 5) {
    rb::em_limit(argv[2], argv[3], std::atof(argv[4]), std::atoi(argv[5]), argc > 6 ? std::atol(argv[6]) : 100000);
    return 0;
  }
  const long steps = argc > 2 ? std::atol(argv[2]) : 400000;
  g_cover = argc > 3 && std::string(argv[3]) == "cover";
  g_corner = argc > 3 && std::string(argv[3]) == "corner";
  if (argc > 4) g_filter = argv[4];
  g_probe = argc > 4 && std::string(argv[3]) == "probe";
  g_satext = g_corner || (argc > 3 && std::string(argv[3]) == "satext");
  g_emseg = argc > 3 && std::string(argv[3]) == "emseg";
  g_emsplit = argc > 3 && std::string(argv[3]) == "emsplit";
  g_stiff = argc > 3 && std::string(argv[3]) == "stiff";
  if (g_stiff) {
    std::printf("| point | tuning | fastest rate (1/s) | slowest mode's rate (1/s) | ratio | stiff (> 100) |\n");
    std::printf("| --- | --- | --- | --- | --- | --- |\n");
  } else if (g_emsplit) {
    std::printf("| point | ROA' (mm) | point time | cover (mm), share L / H | its time | cover extended by segments (mm), "
                "share L / H | its time |\n| --- | --- | --- | --- | --- | --- | --- |\n");
  } else {
    std::printf("| point | tuning | ROA' (mm) | ellipsoid (mm), share L / H | extended (mm), share L / H | point time | ellipsoid time | extension time "
                "| with the saturated candidate (mm), share L / H | its time |%s\n",
                g_satext ? (g_corner ? " saturated and extended (mm), share L / H | its time | with the corner model (mm) | its time | with the corner model, branch by branch (mm) | its time |"
                                     : " saturated and extended (mm), share L / H | its time |")
                         : (g_emseg ? " cover (mm), share L / H | its time | cover extended by balls | its time | cover "
                                      "extended by segments | its time | extended by segments | its time |"
                                    : ""));
    std::printf("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |%s\n",
                g_corner ? " --- | --- | --- | --- | --- | --- |"
                         : (g_satext ? " --- | --- |" : (g_emseg ? " --- | --- | --- | --- | --- | --- | --- | --- |" : "")));
  }
  const ModelSpec& pm = find_model("pm_levitation");
  if (set == "fig5") {
    for (const char* medium : {"vacuum", "blood", "soybean_oil", "olive_oil", "corn_syrup"})
      for (double S : {10.0, 40.0, 81.62, 140.0, 200.0}) {
        ParamValues v = rb::pm_params(medium, S * 1e-3);
        char l[64];
        std::snprintf(l, sizeof l, "fig5 %s S=%g", medium, S);
        point(l, "pm_levitation", v, steps);
      }
  } else if (set == "fig6") {
    for (double r : {0.05, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5}) {
      ParamValues v = rb::pm_params("olive_oil");
      v.set_number("radius", r * 1e-3);
      char l[64];
      std::snprintf(l, sizeof l, "fig6 r=%g mm", r);
      point(l, "pm_levitation", v, steps, default_settings(pm).tuning.lo);
    }
  } else if (set == "fig7") {
    for (double k : {0.2, 0.5, 1.0, 2.0, 3.0, 4.0}) {
      ParamValues v = rb::pm_params("soybean_oil");
      v.set_number("magnet_scale", k);
      char l[64];
      std::snprintf(l, sizeof l, "fig7 k=%g", k);
      point(l, "pm_levitation", v, steps, default_settings(pm).tuning.lo);
    }
  } else if (set == "em") {
    struct Sw {
      const char* model;
      const char* key;
      std::vector<double> values;
      double si;
    };
    std::vector<double> sp, fc, lg;
    for (int i = 0; i < 16; ++i) sp.push_back(5.0 + i);
    for (int i = 0; i < 11; ++i) fc.push_back(0.15 + 0.025 * i);
    for (int i = 0; i < 11; ++i) lg.push_back(2000.0 * std::pow(6.0, i / 10.0));
    for (const Sw& s : {Sw{"em1d", "set_point", sp, 1e-3}, Sw{"em2d-horizontal", "fixed_current", fc, 1.0},
                        Sw{"em2d-vertical", "lead_gain", lg, 1.0}}) {
      const ModelSpec& spec = find_model(s.model);
      for (double x : s.values) {
        ParamValues v = default_params(spec);
        v.set_number("v_min", 0.0);
        v.set_number("v_max", 12.0);
        v.set_number(s.key, x * s.si);
        char l[80];
        std::snprintf(l, sizeof l, "%s %s=%g", s.model, s.key, x);
        point(l, s.model, v, steps);
      }
    }
  } else if (set == "ce152") {
    const ModelSpec& spec = find_model("ce152");
    for (int i = 0; i < 12; ++i) {
      const double x = -0.6 - i * 4.4 / 11;
      for (const char* ctl : {"lqr", "fl"}) {
        ParamValues v = default_params(spec);
        v.set_text("controller", ctl);
        v.set_number("set_position", x * 1e-3);
        char l[80];
        std::snprintf(l, sizeof l, "ce152 %s set_position=%.2f", ctl, x);
        point(l, "ce152", v, steps);
      }
    }
  }
  return 0;
}
