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
#include <optional>
#include <string>
#include <vector>

#include "engine/error.h"
#include "models/registry.h"
#include "sweeps/data_files.h"
#include "sweeps/version.h"

namespace py = pybind11;

namespace roasweep {
namespace {

// NaN and +-inf (unset defaults, open ranges) as None.
py::object number_or_none(double v) {
  if (!std::isfinite(v)) return py::none();
  return py::float_(v);
}

// What the C++ side knows of one model, gathered without the GIL.
struct ModelInfo {
  const ModelSpec* spec = nullptr;
  std::optional<TuningSpec> tuning;
  std::string tuning_error;  // when the default system cannot be built (message of InputError)
};

ModelInfo model_info(const ModelSpec& spec) {
  ModelInfo info;
  info.spec = &spec;
  // The tuning parameter belongs to the controller family of a configured system: build it
  // once from the defaults and the shipped data (data/, or $ROASWEEP_DATA_DIR).
  try {
    static FileDataSource data;
    info.tuning = spec.build(default_params(spec), data)->tuning();
  } catch (const InputError& e) {
    info.tuning_error = e.what();
  }
  return info;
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

py::dict model_dict(const ModelInfo& info) {
  const ModelSpec& s = *info.spec;
  py::dict d;
  d["name"] = s.name;
  d["summary"] = s.summary;
  d["source"] = s.source;
  py::list params;
  for (const ParamSpec& p : s.params) params.append(parameter_dict(p));
  d["parameters"] = params;
  if (info.tuning) {
    py::dict t;
    t["name"] = info.tuning->name;
    t["help"] = info.tuning->help;
    t["search_min"] = info.tuning->default_lo;
    t["search_max"] = info.tuning->default_hi;
    t["fixed_default"] = info.tuning->default_fixed;
    t["exclusive_min"] = info.tuning->min;  // values must exceed it
    d["tuning"] = t;
  } else {
    d["tuning"] = py::none();
    if (!info.tuning_error.empty()) d["tuning_error"] = info.tuning_error;
  }
  py::dict roa;  // the ROA' search defaults of the model, SI (metres)
  roa["scan_step_m"] = s.default_scan_step;
  roa["scan_max_m"] = s.default_scan_max;
  roa["tol_m"] = s.default_tol;
  d["roa_defaults"] = roa;
  return d;
}

py::list models_list() {
  std::vector<ModelInfo> infos;
  {
    py::gil_scoped_release nogil;  // builds each default system (field fit, LQR)
    for (const ModelSpec* m : models()) infos.push_back(model_info(*m));
  }
  py::list out;
  for (const ModelInfo& i : infos) out.append(model_dict(i));
  return out;
}

py::dict one_model(const std::string& name) {
  ModelInfo info;
  {
    py::gil_scoped_release nogil;
    info = model_info(find_model(name));  // InputError naming the known models
  }
  return model_dict(info);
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
        "sweepable), tuning (name, help, search bounds, fixed default) and ROA' search defaults.");
  m.def("model", &one_model, py::arg("name"), "One model, as in models(); ValueError if unknown.");

  // ---- roa() and simulate(): the lead's C++ entry points (issue 11, part 2) ----------------
  // Expected (sweeps/, after the schema rewrite of issue 13):
  //   std::string roa_json(const std::map<std::string, std::string>& settings);
  //     settings: setting name -> text value, as a TOML value or a CLI flag's argument
  //     ("model" -> "pm_levitation", "radius_mm" -> "0.3", "beta" -> "1e-6"); validated as the
  //     CLI does (InputError with the CLI's message); returns the text of `roa --json`.
  //   SimulateOutput simulate(const std::map<std::string, std::string>& settings);
  //     {std::string json; std::vector<double> t; std::vector<std::string> state_names;
  //      std::vector<double> states;  // row-major, t.size() x state_names.size(), SI}
  // Bind them here, each with the GIL released around the C++ call, e.g.
  //   m.def("roa_json", [](const std::map<std::string, std::string>& s) {
  //     py::gil_scoped_release nogil;
  //     return roa_json(s);
  //   });
  // and, for simulate, return (json, t, state_names, states) with the arrays as NumPy
  // (py::array_t<double> over a moved std::vector). python/roasweep/__init__.py converts the
  // keyword arguments to text and the JSON to a dict; python/tests/test_roa.py runs once
  // `roa_json` / `simulate` exist.
}
