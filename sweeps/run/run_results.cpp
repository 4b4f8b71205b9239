#include "sweeps/run/run_results.h"

#include <unistd.h>

#include <cstdio>
#include <ctime>

#include "sweeps/version.h"

namespace roasweep {

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return b;
}

std::string host_name() {
  char b[256] = {0};
  if (::gethostname(b, sizeof b - 1) != 0) return "unknown";
  return b;
}

namespace {

ResultDataset axis_dataset(const SweepAxis& a) {
  ResultDataset d;
  d.name = a.name;
  d.units = a.si_unit;
  d.description = a.description;
  if (a.is_text) {
    d.type = h5::DType::str;
    d.texts = a.texts;
  } else {
    d.values = a.si;
  }
  d.attrs.push_back(ResultAttr::txt("config_key", a.name));
  d.attrs.push_back(ResultAttr::txt("spacing", a.spacing));
  if (!a.is_text) {
    d.attrs.push_back(ResultAttr::txt("config_unit", a.unit.empty() ? "1" : a.unit));
    d.attrs.push_back(ResultAttr::real("config_per_si", 1.0 / a.si_per_unit));
  }
  return d;
}

}  // namespace

ResultSchema sweep_schema(const SweepConfig& cfg) { return result_schema(*cfg.spec, cfg.settings); }

std::string config_fingerprint(const SweepConfig& cfg) {
  char b[16];
  std::snprintf(b, sizeof b, "%08x",
                static_cast<unsigned>(crc32(cfg.text + '\0' + cfg.spec->name + '\0' + kVersion + '\0' + kGitCommit)));
  return b;
}

ResultsFile assemble_results(const SweepConfig& cfg, const ResultSchema& schema,
                             const std::vector<JournalRecord>& recs, int threads, double elapsed_s,
                             std::size_t resumed) {
  ResultsFile f;
  for (std::size_t s : cfg.shape) f.shape.push_back(static_cast<hsize_t>(s));
  std::size_t ok = 0;
  for (const JournalRecord& r : recs) ok += r.number("status", -1) == 0;
  std::string axis_names;
  for (const SweepAxis& a : cfg.axes) axis_names += (axis_names.empty() ? "" : ",") + a.name;
  const std::string tuning_mode = cfg.settings.optimize ? "optimize" : "fixed";
  f.root = {
      ResultAttr::txt("format", kResultsFormat),
      ResultAttr::integer("format_version", kResultsFormatVersion),
      ResultAttr::txt("program", "roasweep"),
      ResultAttr::txt("program_version", kVersion),
      ResultAttr::txt("git_commit", kGitCommit),
      ResultAttr::txt("date_utc", utc_now()),
      ResultAttr::txt("host", host_name()),
      ResultAttr::integer("threads", threads),
      ResultAttr::real("elapsed_s", elapsed_s),
      ResultAttr::integer("resumed_points", static_cast<long>(resumed)),
      ResultAttr::txt("config", cfg.text),
      ResultAttr::txt("config_path", cfg.path),
      ResultAttr::txt("model", cfg.spec->name),
      ResultAttr::txt("model_source", cfg.spec->source),
      ResultAttr::txt("mode", cfg.mode_name()),
      ResultAttr::txt("axes", axis_names),
      ResultAttr::integer("points", static_cast<long>(recs.size())),
      ResultAttr::integer("points_ok", static_cast<long>(ok)),
      ResultAttr::real("roa_tol_m", cfg.settings.roa.tol),
      ResultAttr::txt("tuning_mode", cfg.spec->tuning ? tuning_mode : "none"),
  };
  if (cfg.spec->tuning) f.root.push_back(ResultAttr::txt("tuning_name", cfg.spec->tuning->name));
  if (cfg.settings.design) {  // [controller] tuning = "design" (docs/design.md)
    f.root.push_back(ResultAttr::txt("controller", "design"));
    f.root.push_back(ResultAttr::real("settling_max_s", cfg.settings.tuning.settling_max_s));
  }
  for (const SweepAxis& a : cfg.axes) f.axes.push_back(axis_dataset(a));
  add_result_datasets(schema, recs, f);
  for (const Setting& p : cfg.spec->params) {
    if (!cfg.base.has(p.name)) continue;
    if (p.kind == SettingKind::text) {
      f.model.push_back(ResultAttr::txt(p.name, cfg.base.text(p.name)));
    } else {
      f.model.push_back(ResultAttr::real(p.name, cfg.base.number(p.name)));
      f.model.push_back(ResultAttr::txt(p.name + "_units", p.si_unit.empty() ? "1" : p.si_unit));
    }
  }
  f.model.push_back(ResultAttr::txt("swept", axis_names));
  return f;
}

}  // namespace roasweep
