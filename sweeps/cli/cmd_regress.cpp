// `roasweep regress BASELINE.h5 CANDIDATE.h5`: point-by-point comparison of two results
// files with per-quantity tolerances (the logic is outputs/regress.h; this is the CLI and
// its text / JSON report).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <set>
#include <stdexcept>

#include "engine/error.h"
#include "outputs/regress.h"
#include "sweeps/cli/commands.h"
#include "sweeps/run/isolate.h"
#include <nlohmann/json.hpp>

#include "engine/text.h"
#include "sweeps/schema/settings.h"

namespace roasweep {

namespace {

std::string g(double v, const char* f = "%.4g") { return std::isnan(v) ? "nan" : fmt_num(v, f); }

std::string tol_text(const Tolerance& t) {
  if (t.ignore) return "ignored";
  if (t.abs == 0 && t.rel == 0) return "exact";
  std::string s;
  if (t.abs > 0) s = "abs " + g(t.abs);
  if (t.rel > 0) s += (s.empty() ? "" : ", ") + std::string("rel ") + g(t.rel);
  return s;
}

// "QUANTITY=ABS[,REL]" or "QUANTITY=ignore".
ToleranceOverride parse_tol(const std::string& spec) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
    throw InputError("--tol '" + spec + "': expected QUANTITY=ABS[,REL] or QUANTITY=ignore");
  ToleranceOverride o;
  o.pattern = spec.substr(0, eq);
  const std::string v = spec.substr(eq + 1);
  if (v == "ignore") {
    o.tol.ignore = true;
    return o;
  }
  const auto comma = v.find(',');
  o.tol.abs = parse_number(v.substr(0, comma), "--tol " + o.pattern + " ABS");
  if (comma != std::string::npos) o.tol.rel = parse_number(v.substr(comma + 1), "--tol " + o.pattern + " REL");
  if (o.tol.abs < 0 || o.tol.rel < 0)
    throw InputError("--tol '" + spec + "': tolerances must be >= 0");
  return o;
}

ResultsFile read_input(const std::string& path) {
  try {
    return read_results(path);
  } catch (const std::runtime_error& e) {
    throw InputError(naming_file(path, e.what()));
  }
}

// Every override names a quantity of the baseline: a dataset of /results or /derived (x_L,
// derived/d), its unit-qualified key (x_L_mm), or a prefix ending in '*' (count_*). ABS is
// in the quantity's display unit (mm for x_L, as `roa` shows it; attribute display_unit),
// converted here to the SI unit the comparison uses.
void resolve_overrides(std::vector<ToleranceOverride>& tols, const ResultsFile& b, const std::string& path) {
  std::vector<std::string> names;
  for (ToleranceOverride& o : tols) {
    bool hit = false;
    const bool star = !o.pattern.empty() && o.pattern.back() == '*';
    const std::string stem = star ? o.pattern.substr(0, o.pattern.size() - 1) : o.pattern;
    for (const auto* group : {&b.results, &b.derived})
      for (const ResultDataset& d : *group) {
        const std::string full = std::string(group == &b.results ? "results/" : "derived/") + d.name;
        const ResultAttr* du = find_attr(d.attrs, "display_unit");
        const ResultAttr* per = find_attr(d.attrs, "display_per_si");
        const std::string unit = du ? du->text : d.units;
        const std::string qualified = qualified_key(d.name, unit == "1" ? "" : unit);
        names.push_back(d.name);
        bool match = false;
        for (const std::string& subject : {full, d.name, qualified})
          match = match || (star ? subject.rfind(stem, 0) == 0 : subject == stem);
        if (!match || (hit && !star)) continue;
        hit = true;
        if (star) continue;
        o.pattern = full;  // one dataset: its display unit applies
        if (per && per->number > 0) o.tol.abs /= per->number;
      }
    if (!hit)
      throw InputError("--tol " + o.pattern + ": no such quantity in " + path + did_you_mean(stem, names) +
                       " (names of /results and /derived datasets, e.g. x_L, derived/d, count_*)");
  }
}

void print_text(const RegressReport& r, const std::string& bpath, const std::string& cpath,
                std::ostream& os) {
  os << "baseline:  " << bpath << "\ncandidate: " << cpath << "\n";
  if (!r.comparable()) {
    os << "NOT COMPARABLE:\n";
    for (const std::string& s : r.incomparable) os << "  " << s << "\n";
    return;
  }
  if (!r.notes.empty()) {
    os << "changes (reported, not compared):\n";
    for (const std::string& s : r.notes) os << "  " << s << "\n";
  }
  const std::size_t n = r.point_labels.size();
  os << "\n" << n << " points; per quantity (tolerance: |candidate - baseline| <= max(abs, rel |baseline|)):\n";
  char line[1024];
  std::snprintf(line, sizeof line, "  %-30s %-22s %-12s %-10s %s\n", "quantity", "tolerance", "max |diff|",
                "max ratio", "out of tolerance");
  os << line;
  for (const QuantityReport& q : r.quantities) {
    const std::string unit = q.units.empty() || q.units == "1" ? "" : " " + q.units;
    std::snprintf(line, sizeof line, "  %-30s %-22s %-12s %-10s %zu\n", q.path.c_str(),
                  (tol_text(q.tol) + (q.tol.abs > 0 ? unit : "")).c_str(),
                  q.tol.ignore || q.is_text ? "-" : (g(q.max_abs_diff) + unit).c_str(),
                  q.tol.ignore ? "-" : g(q.max_ratio, "%.3g").c_str(), q.out_of_tolerance);
    os << line;
  }
  for (const std::string& m : r.missing) os << "  " << m << ": MISSING from the candidate\n";
  if (!r.deviations.empty()) {
    std::set<std::size_t> pts;
    for (const Deviation& d : r.deviations) pts.insert(d.point);
    os << "\nDRIFT: " << r.deviations.size() << " value" << (r.deviations.size() == 1 ? "" : "s")
       << " out of tolerance at " << pts.size() << " of " << n << " points:\n";
    std::snprintf(line, sizeof line, "  %5s  %-44s %-24s %-16s %-16s %-11s %s\n", "point", "where", "quantity",
                  "baseline", "candidate", "diff", "allowed");
    os << line;
    for (const Deviation& d : r.deviations) {
      const std::string& label = d.point < r.point_labels.size() ? r.point_labels[d.point] : "";
      const std::string bv = d.text ? "'" + d.baseline + "'" : d.baseline;
      const std::string cv = d.text ? "'" + d.candidate + "'" : d.candidate;
      std::snprintf(line, sizeof line, "  %5zu  %-44s %-24s %-16s %-16s %-11s %s\n", d.point, label.c_str(),
                    d.quantity.c_str(), bv.c_str(), cv.c_str(), d.text ? "-" : g(d.diff).c_str(),
                    d.text ? "equal" : g(d.allowed).c_str());
      os << line;
    }
  }
  os << "\nresult: "
     << (r.drift() ? "DRIFT (exit 1)" : "within tolerance (exit 0)") << "\n";
}

void print_json(const RegressReport& r, const std::string& bpath, const std::string& cpath,
                std::ostream& os) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(); };
  auto nums = [&](const std::vector<double>& v) {
    nlohmann::ordered_json a = nlohmann::ordered_json::array();
    for (double x : v) a.push_back(num(x));
    return a;
  };
  nlohmann::ordered_json o;
  o["baseline"] = bpath;
  o["candidate"] = cpath;
  o["comparable"] = r.comparable();
  o["drift"] = r.comparable() && r.drift();
  o["exit_status"] = r.exit_status();
  o["incomparable"] = r.incomparable;
  o["notes"] = r.notes;
  o["missing"] = r.missing;
  o["point_labels"] = r.point_labels;
  o["quantities"] = nlohmann::ordered_json::array();
  for (const QuantityReport& q : r.quantities) {
    nlohmann::ordered_json j;
    j["quantity"] = q.path;
    j["units"] = q.units;
    j["ignored"] = q.tol.ignore;
    j["abs"] = num(q.tol.abs);
    j["rel"] = num(q.tol.rel);
    j["text"] = q.is_text;
    j["out_of_tolerance"] = q.out_of_tolerance;
    j["max_abs_diff"] = num(q.max_abs_diff);
    j["max_ratio"] = num(q.max_ratio);
    j["max_ratio_infinite"] = std::isinf(q.max_ratio);
    j["diff"] = nums(q.diff);
    j["allowed"] = nums(q.allowed);
    o["quantities"].push_back(j);
  }
  o["deviations"] = nlohmann::ordered_json::array();
  for (const Deviation& d : r.deviations) {
    nlohmann::ordered_json j;
    j["point"] = d.point;
    j["where"] = d.point < r.point_labels.size() ? r.point_labels[d.point] : "";
    j["quantity"] = d.quantity;
    j["baseline"] = d.baseline;
    j["candidate"] = d.candidate;
    j["diff"] = num(d.diff);
    j["allowed"] = num(d.allowed);
    o["deviations"].push_back(j);
  }
  os << o.dump(2) << "\n";
}

}  // namespace

void add_regress_command(cli::App& app, std::function<int()>& action) {
  struct RegressCmd {
    std::string baseline, candidate;
    std::vector<std::string> tols;
    bool json = false;
  };
  auto cmd = std::make_shared<RegressCmd>();
  cli::App* sub = app.add_subcommand(
      "regress", "compare a candidate results file with a baseline point by point, with a "
                 "tolerance per quantity; report every point and quantity out of tolerance");
  sub->add_option("BASELINE", cmd->baseline, "blessed results file (HDF5)")->required();
  sub->add_option("CANDIDATE", cmd->candidate, "results file to check, of the same sweep (HDF5)")->required();
  sub->add_option("--tol", cmd->tols,
                  "QUANTITY=ABS[,REL] or QUANTITY=ignore (repeatable; the last match wins): a "
                  "value is within tolerance when |candidate - baseline| <= max(ABS, REL "
                  "|baseline|), ABS in the quantity's display unit (mm for x_L, as roa shows it). "
                  "QUANTITY is a dataset of /results or /derived (x_L, derived/d), its "
                  "unit-qualified key (x_L_mm) or a prefix ending in * (count_*)");
  sub->add_flag("--json", cmd->json,
                "print the report as JSON on stdout instead of the table (every quantity's "
                "per-point diff and allowed deviation, every deviation; for scripts and plots)");
  sub->footer(
      "Default tolerances: as each baseline dataset states them (attributes regress_abs, "
      "regress_rel, regress_ignore; 'roasweep schema' lists them): x_L, x_H, P within the "
      "bisection tolerance; the tuning relative 1e-2; settling_time relative 1e-3; derived/* "
      "relative 1e-9; wall_time ignored; everything else exact (status bits, flags, "
      "simulation counts, paper values, messages). NaN equals NaN.\n"
      "Not comparable (exit 2): different format version, model, sweep mode, axes or axis "
      "values, or shape, or a shard file. A changed program version, git commit, config "
      "text, fixed model parameter, roa tolerance or tuning mode is printed, not failed.\n"
      "Exit status: 0 every value within tolerance, 1 drift (values out of tolerance or "
      "quantities missing from the candidate), 2 not comparable or unreadable input.");
  sub->callback([cmd, &action] {
    action = [cmd]() -> int {
      return run_isolated({cmd->baseline, cmd->candidate}, [&] {
      std::vector<ToleranceOverride> tols;
      for (const std::string& t : cmd->tols) tols.push_back(parse_tol(t));
      const ResultsFile b = read_input(cmd->baseline);
      const ResultsFile c = read_input(cmd->candidate);
      resolve_overrides(tols, b, cmd->baseline);
      const RegressReport r = regress(b, c, tols);
      if (cmd->json)
        print_json(r, cmd->baseline, cmd->candidate, std::cout);
      else
        print_text(r, cmd->baseline, cmd->candidate, std::cout);
      if (!r.comparable())
        std::cerr << "roasweep: error: " << cmd->candidate << " is not comparable with " << cmd->baseline
                  << ": " << r.incomparable.front() << "\n";
      return r.exit_status();
      });
    };
  });
}

}  // namespace roasweep
