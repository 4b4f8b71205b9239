// The readings of seed 000's ROA' study, side by side (docs/paper_readings.md).
//
//   roasweep_paper_readings [--threads N] [TABLE...]
//
// prints markdown tables of ROA' = [−x_L, x_H] for seed 000 under each reading of what the
// paper leaves open: the stop criteria (a 150 mm distance cut, other cuts, the
// physical criteria of docs/models.md, a servo stroke), the horizon (10 s, 40 s, undecided
// runs extended to 160 s), the settling-time norm that constrains β (state_si, position)
// and the corn-syrup viscosity (0.8–2.5 Pa s; the paper gives none). TABLE is any of
// acceptance, corn, corn_beta, viscosity, fig5, fig6 (default: all). Every cell is one
// engine call (find_roa, or optimize_tuning for "β*") on the shipped, RECONSTRUCTED magnet
// data; each side is tagged with the Outcome of the run that decided it:
//   C captured, E escaped (physical criterion), X escaped (distance cut), D diverged,
//   U undecided (the horizon decided: horizon_limited), F solver failure,
//   + the deciding run left the field data range (15-50 mm: extrapolated force),
//   ' a converging run inside the interval left it.
// Rows run in parallel over --threads (default 1); the output does not depend on it.
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "bench/common.h"
#include "engine/roa_search.h"
#include "engine/tuning.h"

namespace rb = roasweep::bench;
using namespace roasweep;

namespace {

// One reading of the paper's procedure.
struct Reading {
  std::string name;
  double cut_mm = 0.0;       // escape_distance; 0 = physical criteria only
  double stroke_mm = 0.0;    // 0 = unlimited
  double horizon_s = 10.0;
  bool extend = false;       // undecided runs re-run up to 16 × horizon
  bool optimize = false;     // β optimised under T_s = 1 s (else fixed beta)
  double beta = 1e-9;
  SettlingNorm norm = SettlingNorm::state_si;
  bool sensitivity = false;  // also re-bisect under perturbed assumptions (roa_sensitivity)
};

// The point of the parameter space (SI).
struct Point {
  std::string medium = "corn_syrup";
  double viscosity = -1.0;    // > 0 overrides the medium's
  double slew_rate = 81.62e-3;
  double radius = 0.5e-3;
};

struct Cell {
  double x_L = 0, x_H = 0, beta = 0, settling = 0;
  bool feasible = true, optimized = false;
  bool sensitivity = false;          // spreads computed
  double spread_L = 0, spread_H = 0;  // mm, roa_sensitivity over every perturbation
  std::string tag_L, tag_H;
  long sims = 0;
};

std::string tag(const RoaSide& s) {
  if (s.limited) return "lim";
  if (!s.decided) return "?";
  std::string t;
  switch (s.decided->outcome) {
    case Outcome::captured: t = "C"; break;
    case Outcome::escaped:
      t = s.decided->event.find("distance cut") != std::string::npos ? "X" : "E";
      break;
    case Outcome::diverged: t = "D"; break;
    case Outcome::undecided: t = "U"; break;
    case Outcome::solver_failure: t = "F"; break;
    case Outcome::converged: t = "?"; break;
  }
  if (s.decided->left_valid_range) t += "+";
  if (s.inside_left_valid_range) t += "'";
  return t;
}

Cell evaluate(const Point& pt, const Reading& rd) {
  const ModelSpec& spec = find_model("pm_levitation");
  ParamValues v = default_params(spec);
  v.set_text("medium", pt.medium);
  if (pt.viscosity >= 0) {
    v.set_text("medium", "vacuum", false);
    v.set_number("viscosity", pt.viscosity);
  }
  v.set_number("slew_rate", pt.slew_rate);
  v.set_number("radius", pt.radius);
  v.set_number("escape_distance", rd.cut_mm * 1e-3);
  v.set_number("stroke", rd.stroke_mm * 1e-3);
  const std::shared_ptr<const System> system = spec.build(v, rb::data());
  const LoopFactory make = [system](double beta) { return system->close(beta); };
  Integrator integ;
  IntegratorOptions io;
  io.horizon_s = rd.horizon_s;
  RoaOptions ro;
  ro.extend_undecided = rd.extend;
  TuningOptions to;
  to.settling.norm = rd.norm;
  const TuningResult r = rd.optimize ? optimize_tuning(make, integ, io, ro, to)
                                     : evaluate_fixed(make, rd.beta, integ, io, ro, to);
  Cell c;
  c.x_L = r.roa.low.boundary * 1e3;
  c.x_H = r.roa.high.boundary * 1e3;
  c.beta = r.theta;
  c.settling = r.settling_s;
  c.feasible = r.feasible;
  c.tag_L = tag(r.roa.low);
  c.tag_H = tag(r.roa.high);
  c.optimized = rd.optimize;
  c.sims = r.counts.total();
  if (rd.sensitivity) {
    // Horizon x2, tolerances /100, capture distance +-20 %, the cut x2 where one is set.
    const auto loop = system->close(r.theta);
    std::vector<Perturbation> ps = solver_perturbations(io);
    for (auto& p : assumption_perturbations(spec, v, rb::data(), r.theta, io)) ps.push_back(p);
    const RoaSensitivity sv = roa_sensitivity(*loop, r.roa, integ, io, ro, ps);
    c.sensitivity = true;
    c.spread_L = sv.low_spread * 1e3;
    c.spread_H = sv.high_spread * 1e3;
    c.sims += sv.counts.total();
  }
  return c;
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string cell_text(const Cell& c, bool show_beta, const char* sep) {
  std::string s = "[−" + fmt("%.3f", c.x_L) + ", " + fmt("%.3f", c.x_H) + "] " + c.tag_L + "/" +
                  c.tag_H;
  if (show_beta) {
    s += std::string(sep) + "β " + fmt("%.2g", c.beta) + ", T_s " + fmt("%.2f", c.settling);
    if (!c.feasible) s += c.optimized ? " (T_s > 1 s for every β)" : " (T_s > 1 s)";
  }
  return s;
}

std::string spread_text(const Cell& c) {
  return c.sensitivity ? fmt("%.3f", c.spread_L) + " / " + fmt("%.3f", c.spread_H) : "";
}

// Evaluates every (point, reading) pair over the threads, in a fixed order.
std::vector<Cell> run_all(const std::vector<std::pair<Point, Reading>>& jobs, int threads) {
  std::vector<Cell> out(jobs.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (long i = 0; i < static_cast<long>(jobs.size()); ++i)
    out[i] = evaluate(jobs[i].first, jobs[i].second);
  return out;
}

// One point: one row per reading. Several points: readings R1..Rn as columns (named in a
// list above the table), one row per point.
void table(const std::string& title, const std::vector<std::string>& col_names,
           const std::vector<Point>& cols, const std::vector<Reading>& rows, int threads,
           bool show_beta) {
  std::vector<std::pair<Point, Reading>> jobs;
  bool sensitivity = false;
  for (const Reading& r : rows) {
    sensitivity = sensitivity || r.sensitivity;
    for (const Point& p : cols) jobs.push_back({p, r});
  }
  const std::vector<Cell> cells = run_all(jobs, threads);
  auto at = [&](std::size_t reading, std::size_t point) -> const Cell& {
    return cells[reading * cols.size() + point];
  };
  long sims = 0;
  for (const Cell& c : cells) sims += c.sims;
  std::printf("\n### %s\n\n", title.c_str());
  if (cols.size() == 1) {
    std::printf("| reading | %s |%s\n| --- | --- |%s\n", col_names[0].c_str(),
                sensitivity ? " spread x_L / x_H (mm) |" : "", sensitivity ? " --- |" : "");
    for (std::size_t i = 0; i < rows.size(); ++i) {
      std::printf("| %s | %s |", rows[i].name.c_str(), cell_text(at(i, 0), show_beta, ", ").c_str());
      if (sensitivity) std::printf(" %s |", spread_text(at(i, 0)).c_str());
      std::printf("\n");
    }
  } else {
    for (std::size_t i = 0; i < rows.size(); ++i)
      std::printf("- R%zu: %s%s\n", i + 1, rows[i].name.c_str(),
                  rows[i].sensitivity ? " (with the sensitivity spread x_L / x_H, mm)" : "");
    std::printf("\n| |");
    for (std::size_t i = 0; i < rows.size(); ++i) std::printf(" R%zu |", i + 1);
    std::printf("\n| --- |");
    for (std::size_t i = 0; i < rows.size(); ++i) std::printf(" --- |");
    std::printf("\n");
    for (std::size_t j = 0; j < cols.size(); ++j) {
      std::printf("| %s |", col_names[j].c_str());
      for (std::size_t i = 0; i < rows.size(); ++i) {
        const Cell& c = at(i, j);
        std::printf(" %s", cell_text(c, show_beta, "<br>").c_str());
        if (c.sensitivity) std::printf("<br>spread %s", spread_text(c).c_str());
        std::printf(" |");
      }
      std::printf("\n");
    }
  }
  std::printf("\n(%ld simulations)\n", sims);
  std::fflush(stdout);
}

Reading physical(double horizon, bool extend) {
  Reading r;
  r.horizon_s = horizon;
  r.extend = extend;
  r.name = "physical, horizon " + fmt("%.0f", horizon) + " s" + (extend ? ", extended to 16x" : "");
  return r;
}

Reading cut(double mm, double horizon) {
  Reading r;
  r.cut_mm = mm;
  r.horizon_s = horizon;
  r.name = "cut " + fmt("%.0f", mm) + " mm, horizon " + fmt("%.0f", horizon) + " s";
  return r;
}

Reading with_stroke(Reading r, double mm) {
  r.stroke_mm = mm;
  r.name += ", stroke " + fmt("%.0f", mm) + " mm";
  return r;
}

Reading sensitive(Reading r) {
  r.sensitivity = true;
  return r;
}

Reading optimised(Reading r, SettlingNorm n) {
  r.optimize = true;
  r.norm = n;
  r.name += ", β* (" + std::string(settling_norm_name(n)) + ")";
  return r;
}

Reading fixed_beta(Reading r, double beta) {
  r.beta = beta;
  r.name += ", β " + fmt("%.3g", beta);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  int threads = 1;
  std::set<std::string> want;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--threads") == 0 && i + 1 < argc) {
      threads = std::max(1, std::atoi(argv[++i]));
    } else {
      want.insert(argv[i]);
    }
  }
  auto on = [&](const char* t) { return want.empty() || want.count(t) > 0; };
  std::printf("<!-- generated by build/release/bench/roasweep_paper_readings%s -->\n",
              want.empty() ? "" : " (selected tables)");
  std::printf("Tags per side: C captured, E escaped (physical criterion), X escaped (distance "
              "cut), D diverged, U undecided (horizon_limited), F solver failure, lim scan "
              "limit (50 mm); + the deciding run left the field data (15-50 mm), ' a "
              "converging run inside the interval did.\n");

  const Point corn;  // corn syrup 1.3806 Pa s (ASSUMED), S = 81.62 mm/s, r = 0.5 mm

  if (on("acceptance")) {
    // Vacuum and soybean oil at fixed β: a 150 mm cut and the default (physical criteria).
    std::vector<Point> cols(2);
    cols[0].medium = "vacuum";
    cols[1].medium = "soybean_oil";
    std::vector<Reading> rows;
    for (double b : {1e-6, 3.16228e-6}) {
      rows.push_back(fixed_beta(cut(150, 10), b));
      rows.push_back(fixed_beta(physical(10, false), b));
    }
    table("Acceptance: vacuum and soybean oil at fixed β (150 mm cut vs physical criteria)",
          {"vacuum", "soybean oil"}, cols, rows, threads, false);
  }

  if (on("corn")) {
    std::vector<Reading> rows = {
        cut(50, 10),  cut(100, 10),  cut(150, 10),  cut(150, 40),       cut(200, 10),
        cut(300, 10), cut(1000, 10), cut(1000, 30), physical(5, false), physical(10, false),
        physical(40, false), physical(160, false), physical(10, true)};
    for (double s : {20.0, 30.0, 50.0, 100.0, 300.0}) rows.push_back(with_stroke(physical(10, true), s));
    for (auto& r : rows) {
      r = fixed_beta(r, 1e-9);
      r.sensitivity = true;
    }
    table("Corn syrup (η = 1.3806 Pa s ASSUMED), S = 81.62 mm/s, β = 1e-9 fixed (main's β*): "
          "stop criteria and horizon; sensitivity spread x_L / x_H (mm)",
          {"ROA' (mm), decided by"}, {corn}, rows, threads, false);
  }

  if (on("corn_beta")) {
    std::vector<Reading> rows;
    for (SettlingNorm n : {SettlingNorm::state_si, SettlingNorm::position}) {
      rows.push_back(optimised(cut(150, 10), n));
      rows.push_back(sensitive(optimised(physical(10, true), n)));
      rows.push_back(optimised(with_stroke(physical(10, true), 50), n));
    }
    table("Corn syrup, S = 81.62 mm/s, β optimised under T_s = 1 s: settling norm × stop "
          "criteria",
          {"ROA' (mm), decided by, β*, T_s (s)"}, {corn}, rows, threads, true);
  }

  if (on("viscosity")) {
    std::vector<Point> cols;
    std::vector<std::string> names;
    for (double eta : {0.8, 1.0, 1.3806, 1.8, 2.5}) {
      Point p;
      p.viscosity = eta;
      cols.push_back(p);
      names.push_back("η = " + fmt("%.4g", eta) + " Pa s");
    }
    std::vector<Reading> rows = {
        sensitive(optimised(cut(150, 10), SettlingNorm::state_si)),
        sensitive(optimised(physical(10, true), SettlingNorm::state_si)),
        optimised(physical(10, true), SettlingNorm::position),
        optimised(with_stroke(physical(10, true), 50), SettlingNorm::state_si)};
    table("Corn-syrup viscosity (not stated by the paper), S = 81.62 mm/s, β optimised", names,
          cols, rows, threads, true);
  }

  if (on("fig5")) {
    std::vector<Point> cols;
    std::vector<std::string> names;
    for (double S : {10.0, 20.0, 30.0, 45.0, 60.0, 81.62, 100.0, 120.0, 160.0, 200.0}) {
      Point p;
      p.slew_rate = S * 1e-3;
      cols.push_back(p);
      names.push_back("S = " + fmt("%g", S) + " mm/s");
    }
    std::vector<Reading> rows = {
        fixed_beta(cut(150, 10), 1e-9),
        fixed_beta(physical(10, true), 1e-9),
        optimised(cut(150, 10), SettlingNorm::state_si),
        sensitive(optimised(physical(10, true), SettlingNorm::state_si)),
        optimised(physical(10, true), SettlingNorm::position),
        optimised(with_stroke(physical(10, true), 50), SettlingNorm::state_si)};
    table("Fig. 5, corn syrup: ROA' against the slew rate S (mm/s)", names, cols, rows, threads,
          true);
  }

  if (on("fig6")) {
    std::vector<Point> cols;
    std::vector<std::string> names;
    for (double r : {0.05, 0.075, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5}) {
      Point p;
      p.medium = "olive_oil";
      p.radius = r * 1e-3;
      cols.push_back(p);
      names.push_back("r = " + fmt("%g", r) + " mm");
    }
    std::vector<Reading> rows = {
        optimised(cut(150, 10), SettlingNorm::state_si),
        sensitive(optimised(physical(10, true), SettlingNorm::state_si)),
        optimised(physical(10, true), SettlingNorm::position),
        fixed_beta(physical(10, true), 1e-6)};
    table("Fig. 6, olive oil (η = 0.056 Pa s), S = 81.62 mm/s: ROA' against the radius r (mm)",
          names, cols, rows, threads, true);
  }
  return 0;
}
