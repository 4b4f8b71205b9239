// roasweep._core: the compiled part of the Python package roasweep. The pure-Python
// parts (open_results, the keyword-argument front ends) live in python/roasweep/.
//
// Rules for every binding here:
//   - C++ work that takes more than microseconds runs with the GIL released
//     (py::gil_scoped_release), on plain C++ values; Python objects are built afterwards
//     with the GIL held. Two Python threads can then run roasweep calls in parallel.
//   - InputError (engine/error.h: anything the user can fix) becomes roasweep.InputError, a
//     subclass of ValueError, with the CLI's one-line message unchanged.
//   - Units: these functions take and give what the CLI and configs do (the settings' user
//     units, JSON keys with the unit in the name); the package converts to its rule (SI
//     unless a name carries a unit: docs/python.md) from the factors given here.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "engine/error.h"
#include "engine/message.h"
#include "engine/work.h"
#include "sweeps/cli/ticker.h"
#include "models/registry.h"
#include "sweeps/api/api.h"
#include "sweeps/run/data_files.h"
#include "sweeps/api/design_api.h"
#include "sweeps/schema/settings.h"
#include "sweeps/version.h"

namespace py = pybind11;

namespace roasweep {
namespace {

// NaN and +-inf (unset defaults, open ranges) as None.
py::object number_or_none(double v) {
  if (!std::isfinite(v)) return py::none();
  return py::float_(v);
}

// One setting of the settings schema (sweeps/schema/settings.h): what roa()/simulate() accept.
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
  d["si_per_unit"] = s.si_per_unit;  // value in `unit` x si_per_unit = SI
  d["help"] = s.help;
  d["sweepable"] = s.sweepable;
  d["analyses"] = s.analyses;  // the analyses it applies to ([]: all)
  d["simulate"] = s.simulate;  // whether simulate() takes it
  d["sweep_only"] = s.sweep_only;  // only a sweep's config takes it (roasweep run), not roa()
  return d;
}

py::dict parameter_dict(const Setting& p) {
  py::dict d;
  d["name"] = p.name;
  d["kind"] = p.kind == SettingKind::text ? "text" : "number";
  d["config_key"] = p.name;
  d["cli_flag"] = p.cli_flag();
  d["help"] = p.help;
  d["sweepable"] = p.sweepable;
  if (p.kind == SettingKind::text) {
    d["default"] = p.default_text.empty() ? py::object(py::none()) : py::object(py::str(p.default_text));
    return d;
  }
  d["unit"] = p.unit.empty() ? "1" : p.unit;  // what configs and flags are written in
  d["si_unit"] = p.si_unit.empty() ? "1" : p.si_unit;
  d["si_per_unit"] = p.si_per_unit;
  // in `unit`
  d["default"] = p.default_value ? py::object(py::float_(p.default_value->si / p.si_per_unit)) : py::object(py::none());
  d["min"] = number_or_none(p.range.min);
  d["max"] = number_or_none(p.range.max);
  d["min_exclusive"] = p.range.min_open;
  d["range"] = p.range.text(p.unit);
  return d;
}

py::dict model_dict(const ModelSpec& s) {
  py::dict d;
  d["name"] = s.name;
  d["summary"] = s.summary;
  d["source"] = s.source;
  py::list params;
  for (const Setting& p : s.params) params.append(parameter_dict(p));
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
  d["line_si_per_unit"] = s.line_si_per_unit;
  py::list states;  // the closed loop's state components (models/model.h, StateSpec)
  for (const StateSpec& st : s.states) {
    py::dict sd;
    sd["name"] = st.name;
    sd["unit"] = st.unit;  // SI
    sd["meaning"] = st.meaning;
    sd["aliases"] = st.aliases;
    states.append(sd);
  }
  d["states"] = states;
  return d;
}

py::list models_list() {
  py::list out;
  for (const ModelSpec* m : models()) out.append(model_dict(*m));
  return out;
}

py::dict one_model(const std::string& name) { return model_dict(find_model(name)); }

// Runs `body` (plain C++, no Python objects) on a worker thread with the GIL released,
// while the calling thread checks Python's signals every 50 ms: Ctrl-C (or any signal
// handler that raises) asks the computation to stop at its next simulation
// (engine/work.h) and its exception is raised here once the workers have stopped. A call
// running longer than a few seconds shows its progress on stderr (sweeps/cli/ticker.h).
// Ctrl-C stops every roasweep computation of the process (the request is process-wide);
// calls in other Python threads then raise KeyboardInterrupt too.
template <class R, class F>
R interruptible(const char* label, F&& body) {
  std::optional<R> result;
  std::exception_ptr error;
  std::mutex mu;
  std::condition_variable cv;
  bool done = false;
  bool interrupted = false;
  {
    py::gil_scoped_release nogil;
    const Ticker ticker(label);
    std::thread worker([&] {
      try {
        result.emplace(body());
      } catch (...) {
        error = std::current_exception();
      }
      std::lock_guard<std::mutex> lock(mu);
      done = true;
      cv.notify_all();
    });
    std::unique_lock<std::mutex> lock(mu);
    while (!cv.wait_for(lock, std::chrono::milliseconds(50), [&] { return done; })) {
      if (interrupted) continue;
      lock.unlock();
      {
        py::gil_scoped_acquire gil;
        if (PyErr_CheckSignals() != 0) {
          interrupted = true;
          work::request_cancel();
        }
      }
      lock.lock();
    }
    lock.unlock();
    worker.join();
  }
  if (interrupted) {
    work::reset_cancel();
    throw py::error_already_set();  // the KeyboardInterrupt PyErr_CheckSignals raised
  }
  if (error) {
    try {
      std::rethrow_exception(error);
    } catch (const Interrupted&) {  // stopped by a Ctrl-C in another thread's call
      PyErr_SetNone(PyExc_KeyboardInterrupt);
      throw py::error_already_set();
    }
  }
  return std::move(*result);
}

std::string roa_json_nogil(const std::map<std::string, std::string>& settings) {
  return interruptible<std::string>("roa", [&] { return roa_json(settings); });
}

std::string result_columns_nogil(const std::map<std::string, std::string>& settings) {
  py::gil_scoped_release nogil;
  return result_columns_json(settings);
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
  SimulateOutput out = interruptible<SimulateOutput>("simulate", [&] { return simulate(settings); });
  return py::make_tuple(out.json, out.t, out.state_names, out.states);
}

// InputError as roasweep.InputError (a ValueError) with the whole message: the message is
// passed with its length (a NUL in a value does not cut it) and its control bytes escaped.
void translate_input_error(std::exception_ptr p, PyObject* type) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const InputError& e) {
    const std::string m = message_line(e.what());
    const auto text = py::reinterpret_steal<py::str>(
        PyUnicode_DecodeUTF8(m.data(), static_cast<Py_ssize_t>(m.size()), "replace"));
    PyErr_SetObject(type, text.ptr());
  }
}

}  // namespace
}  // namespace roasweep

PYBIND11_MODULE(_core, m) {
  using namespace roasweep;
  m.doc() = "roasweep's compiled core (pybind11); use the package roasweep, not this module";
  // Raised for every bad input; a ValueError, so `except ValueError` catches it.
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) { translate_input_error(p, input_error.ptr()); });
  m.attr("version") = kVersion;
  m.attr("git_commit") = kGitCommit;
  m.def("models", &models_list,
        "Every registered model: name, summary, source, parameters (name, kind, unit, si_unit, "
        "si_per_unit, default, min, max, min_exclusive, range, config_key, cli_flag, help, "
        "sweepable), settings (every setting roa()/simulate() accept, and the sweep_only ones of "
        "sweep configs: name, section, kind, unit, range, default, help, aliases), tuning and ROA' "
        "search defaults.");
  m.def("model", &one_model, py::arg("name"), "One model, as in models(); ValueError if unknown.");

  m.def("roa_json", &roa_json_nogil, py::arg("settings"),
        "roa --json of settings given as name -> text (the CLI's names and validation); the "
        "GIL is released while it runs.");
  m.def("result_columns", &result_columns_nogil, py::arg("settings"),
        "JSON array of the keys roa_json gives for these settings: key, group, name, unit (SI), "
        "display_unit, display_per_si, description.");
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
