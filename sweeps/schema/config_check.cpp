// Building the model of every point of a sweep before any simulation (sweeps/schema/config.h).
#include <memory>

#include <atomic>
#include <exception>
#include <mutex>

#include "engine/message.h"
#include "engine/error.h"
#include "engine/text.h"
#include "sweeps/schema/config.h"

namespace roasweep {

std::string describe_point(const SweepConfig& cfg, const SweepPoint& p) {
  std::string s;
  for (std::size_t k = 0; k < cfg.axes.size(); ++k) {
    const SweepAxis& a = cfg.axes[k];
    s += (k ? ", " : "") + a.key + " = " + (a.is_text ? a.texts[p.coords[k]] : fmt_num(a.user[p.coords[k]]));
  }
  return s;
}

namespace {

// Where an error of the base parameters belongs: the line of a path parameter whose file
// the message is about (a bad field CSV is the field_data line's), else [model].
std::string base_error_place(const SweepConfig& cfg, const std::string& error) {
  for (const Setting& p : cfg.spec->params) {
    if (!p.is_path || !cfg.base.has(p.name)) continue;
    const auto line = cfg.key_lines.find(p.name);
    if (line == cfg.key_lines.end()) continue;
    const std::string& file = cfg.base.text(p.name);
    if (error.find(file) != std::string::npos)
      return cfg.path + ":" + std::to_string(line->second) + ": [model] " + p.name;
  }
  // A text value the message quotes ("unknown medium 'x'") is that key's line.
  for (const Setting& p : cfg.spec->params) {
    if (p.kind != SettingKind::text || p.is_path || !cfg.base.has(p.name)) continue;
    const auto line = cfg.key_lines.find(p.name);
    if (line == cfg.key_lines.end()) continue;
    if (error.find("'" + shown(cfg.base.text(p.name)) + "'") != std::string::npos)
      return cfg.path + ":" + std::to_string(line->second) + ": [model] " + p.name;
  }
  return cfg.path + ":" + std::to_string(cfg.model_line) + ": [model]";
}

}  // namespace

void check_points_buildable(const SweepConfig& cfg, const DataSource& data,
                            std::vector<std::shared_ptr<const System>>* built) {
  if (built) built->clear();  // filled only when every point builds
  const ModelSpec& spec = *cfg.spec;
  // The base parameters alone, then each distinct axis value alone over them: an error
  // there is the value's own and is reported at its axis, unless the base alone fails the
  // same way (then it is [model]'s, or its data file's line).
  std::string base_error;
  try {
    spec.build(cfg.base, data);
  } catch (const InputError& e) {
    base_error = e.what();
  }
  for (const SweepAxis& a : cfg.axes) {
    if (!a.param) continue;
    for (std::size_t j = 0; j < a.size(); ++j) {
      ParamValues v = cfg.base;
      if (a.is_text) v.set_text(a.name, a.texts[j]);
      else v.set_number(a.name, a.si[j]);
      try {
        spec.build(v, data);
      } catch (const InputError& e) {
        if (e.what() == base_error) throw InputError(base_error_place(cfg, base_error) + ": " + base_error);
        throw InputError(cfg.path + ":" + std::to_string(a.line) + ": [[sweep.axis]] (" + a.key +
                         "): value " + (a.is_text ? "'" + a.texts[j] + "'" : fmt_num(a.user[j])) +
                         ": " + e.what());
      }
    }
  }
  if (!base_error.empty() && cfg.axes.empty())
    throw InputError(base_error_place(cfg, base_error) + ": " + base_error);
  // Every point, over all threads (a 10^6-point dry run is a build per point); the error
  // reported is the first failing point's, as a serial loop would report it.
  const long n = static_cast<long>(cfg.points.size());
  if (built) built->resize(cfg.points.size());
  std::atomic<long> first_bad{n};
  std::mutex mu;
  std::exception_ptr bad;
#pragma omp parallel for schedule(dynamic, 256)
  for (long i = 0; i < n; ++i) {
    if (i > first_bad.load(std::memory_order_relaxed)) continue;
    try {
      std::shared_ptr<const System> system = spec.build(cfg.points[static_cast<std::size_t>(i)].params, data);
      if (built) (*built)[static_cast<std::size_t>(i)] = std::move(system);  // each thread its own elements
    } catch (...) {  // no exception may leave the parallel region
      const std::lock_guard<std::mutex> lock(mu);
      if (i < first_bad.load()) {
        first_bad.store(i);
        bad = std::current_exception();
      }
    }
  }
  if (first_bad.load() < n) {
    if (built) built->clear();
    const SweepPoint& p = cfg.points[static_cast<std::size_t>(first_bad.load())];
    std::string bad_error;
    try {
      std::rethrow_exception(bad);
    } catch (const InputError& e) {
      bad_error = e.what();
    }
    if (bad_error == base_error) throw InputError(base_error_place(cfg, base_error) + ": " + base_error);
    throw InputError(cfg.path + ":" + std::to_string(cfg.model_line) + ": [model] with point " +
                     std::to_string(p.index) + " (" + describe_point(cfg, p) + "): " + bad_error);
  }
}

}  // namespace roasweep
