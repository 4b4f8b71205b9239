// roasweep._core: the compiled part of the Python package roasweep (issue 11). The pure-Python
// parts (open_results, the keyword-argument front ends) live in python/roasweep/.
//
// Rules for every binding here:
//   - C++ work that takes more than microseconds runs with the GIL released
//     (py::gil_scoped_release), on plain C++ values; Python objects are built afterwards
//     with the GIL held. Two Python threads can then run roasweep calls in parallel.
//   - InputError (engine/error.h: anything the user can fix) becomes roasweep.InputError, a
//     subclass of ValueError, with the CLI's one-line message unchanged.
//   - Units: what the CLI and configs say (ParamSpec: user unit and factor to SI).
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "engine/error.h"
#include "models/registry.h"
#include "sweeps/api.h"
#include "sweeps/data_files.h"
#include "sweeps/design_api.h"
#include "sweeps/settings.h"
#include "sweeps/version.h"

namespace py = pybind11;

namespace roasweep {
namespace {

// NaN and +-inf (unset defaults, open ranges) as None.
py::object number_or_none(double v) {
  if (!std::isfinite(v)) return py::none();
  return py::float_(v);
}

// One setting of the settings schema (sweeps/settings.h): what roa()/simulate() accept.
py::dict setting_dict(const Setting& s) {
  py::dict d;
  d["name"] = s.name;
  d["section"] = s.section;
  static const char* kinds[] = {"real", "integer", "boolean", "choice", "text", "tuning", "numbers"};
  d["kind"] = kinds[static_cast<int>(s.kind)];
  d["unit"] = s.unit;
  d["qualified_key"] = s.qualified_key();
  d["aliases"] = s.aliases;
  d["cli_flag"] = s.cli_flag();
  d["default"] = s.default_text.empty() ? py::object(py::none()) : py::object(py::str(s.default_text));
  if (s.kind == SettingKind::real || s.kind == SettingKind::integer || s.kind == SettingKind::tuning ||
      s.kind == SettingKind::numbers) {
    d["min"] = number_or_none(s.range.min);
    d["max"] = number_or_none(s.range.max);
    d["range"] = s.range.text(s.unit);
  }
  if (s.kind == SettingKind::numbers) d["count"] = s.count;  // 0: any number of values
  if (!s.choices.empty()) d["choices"] = s.choices;
  d["help"] = s.help;
  d["sweepable"] = s.sweepable;
  return d;
}

py::dict parameter_dict(const ParamSpec& p) {
  py::dict d;
  d["name"] = p.name;
  d["kind"] = p.kind == ParamSpec::Kind::text ? "text" : "number";
  d["config_key"] = p.config_key();
  d["cli_flag"] = p.cli_flag();
  d["help"] = p.help;
  d["sweepable"] = p.sweepable;
  if (p.kind == ParamSpec::Kind::text) {
    d["default"] = p.default_text.empty() ? py::object(py::none()) : py::object(py::str(p.default_text));
    return d;
  }
  d["unit"] = p.unit.empty() ? "1" : p.unit;  // what configs and flags are written in
  d["si_unit"] = p.si_unit.empty() ? "1" : p.si_unit;
  d["si_per_unit"] = p.si_per_unit;
  d["default"] = number_or_none(p.default_value);  // in `unit`
  d["min"] = number_or_none(p.min);
  d["max"] = number_or_none(p.max);
  d["min_exclusive"] = p.min_exclusive;
  d["range"] = p.range_text();
  return d;
}

py::dict model_dict(const ModelSpec& s) {
  py::dict d;
  d["name"] = s.name;
  d["summary"] = s.summary;
  d["source"] = s.source;
  py::list params;
  for (const ParamSpec& p : s.params) params.append(parameter_dict(p));
  d["parameters"] = params;
  py::list settings;
  for (const Setting& st : settings_for(s)) settings.append(setting_dict(st));
  d["settings"] = settings;
  if (s.tuning) {
    py::dict t;
    t["name"] = s.tuning->name;
    t["help"] = s.tuning->help;
    t["search_min"] = s.tuning->default_lo;
    t["search_max"] = s.tuning->default_hi;
    t["fixed_default"] = s.tuning->default_fixed;
    t["exclusive_min"] = s.tuning->min;  // values must exceed it
    t["max"] = s.tuning->max;
    d["tuning"] = t;
  } else {
    d["tuning"] = py::none();
  }
  py::dict roa;  // the ROA' search defaults of the model, SI (metres)
  roa["scan_step_m"] = s.default_scan_step;
  roa["scan_max_m"] = s.default_scan_max;
  roa["tol_m"] = s.default_tol;
  d["roa_defaults"] = roa;
  d["line_unit"] = s.line_unit;
  return d;
}

py::list models_list() {
  py::list out;
  for (const ModelSpec* m : models()) out.append(model_dict(*m));
  return out;
}

py::dict one_model(const std::string& name) { return model_dict(find_model(name)); }

std::string roa_json_nogil(const std::map<std::string, std::string>& settings) {
  py::gil_scoped_release nogil;
  return roa_json(settings);
}

std::string design_json_nogil(const std::map<std::string, std::string>& settings) {
  py::gil_scoped_release nogil;
  return design_json(settings);
}

std::string require_json_nogil(const std::map<std::string, std::string>& settings) {
  py::gil_scoped_release nogil;
  return require_json(settings);
}

py::tuple simulate_nogil(const std::map<std::string, std::string>& settings) {
  SimulateOutput out;
  {
    py::gil_scoped_release nogil;
    out = simulate(settings);
  }
  return py::make_tuple(out.json, out.t, out.state_names, out.states);
}

}  // namespace
}  // namespace roasweep

PYBIND11_MODULE(_core, m) {
  using namespace roasweep;
  m.doc() = "roasweep's compiled core (pybind11); use the package roasweep, not this module";
  // Raised for every bad input; a ValueError, so `except ValueError` catches it.
  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);
  m.attr("version") = kVersion;
  m.attr("git_commit") = kGitCommit;
  m.def("models", &models_list,
        "Every registered model: name, summary, source, parameters (name, kind, unit, si_unit, "
        "si_per_unit, default, min, max, min_exclusive, range, config_key, cli_flag, help, "
        "sweepable), settings (every setting roa()/simulate() accept: name, section, kind, "
        "unit, range, default, help, aliases), tuning and ROA' search defaults.");
  m.def("model", &one_model, py::arg("name"), "One model, as in models(); ValueError if unknown.");

  m.def("roa_json", &roa_json_nogil, py::arg("settings"),
        "roa --json of settings given as name -> text (the CLI's names and validation); the "
        "GIL is released while it runs.");
  m.def("design_json", &design_json_nogil, py::arg("settings"),
        "design --json of settings given as name -> text, plus the design options (global_points, step, "
        "min_step, max_evaluations, threads); the GIL is released while it runs.");
  m.def("require_json", &require_json_nogil, py::arg("settings"),
        "require --json: settings as for roa_json plus param, need, from, to, largest, param_tol, "
        "scan_points, design and the design options; the GIL is released while it runs.");
  m.def("simulate", &simulate_nogil, py::arg("settings"),
        "(json, t, state_names, states) of simulate --json and its trajectory sampled every "
        "sample_dt; the GIL is released while it runs.");
}
