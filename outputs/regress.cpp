#include "outputs/regress.h"
#include "engine/text.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>


namespace roasweep {

namespace {

std::string attr_value_text(const ResultAttr& a) {
  switch (a.kind) {
    case ResultAttr::Kind::text: return a.text;
    case ResultAttr::Kind::integer: return std::to_string(static_cast<long>(a.number));
    case ResultAttr::Kind::real: break;
  }
  return fmt_num(a.number, "%.17g");
}

const ResultDataset* find_dataset(const std::vector<ResultDataset>& v, const std::string& name) {
  for (const ResultDataset& d : v)
    if (d.name == name) return &d;
  return nullptr;
}

std::size_t point_count(const std::vector<hsize_t>& shape) {
  std::size_t n = 1;
  for (hsize_t d : shape) n *= static_cast<std::size_t>(d);
  return shape.empty() ? 0 : n;
}

bool pattern_matches(const std::string& pattern, const std::string& path) {
  // path is "results/x_L" or "derived/d"; a pattern without a group matches either group.
  const std::string name = path.substr(path.find('/') + 1);
  auto match = [&](const std::string& subject) {
    if (!pattern.empty() && pattern.back() == '*')
      return subject.compare(0, pattern.size() - 1, pattern, 0, pattern.size() - 1) == 0;
    return subject == pattern;
  };
  return match(path) || match(name);
}

bool same_value(double b, double c) {
  if (std::isnan(b) || std::isnan(c)) return std::isnan(b) && std::isnan(c);
  return b == c;
}

std::string shape_tuple_text(const std::vector<hsize_t>& s) {
  std::string t = "(";
  for (std::size_t i = 0; i < s.size(); ++i) t += (i ? ", " : "") + std::to_string(s[i]);
  return t + (s.size() == 1 ? ",)" : ")");
}

// Lines of `a` not in `b` (as a multiset, in a's order), prefixed.
void changed_lines(const std::string& a, const std::string& b, const std::string& prefix,
                   std::vector<std::string>& out) {
  std::multiset<std::string> lb;
  std::istringstream sb(b), sa(a);
  for (std::string l; std::getline(sb, l);) lb.insert(l);
  for (std::string l; std::getline(sa, l);) {
    const auto it = lb.find(l);
    if (it != lb.end())
      lb.erase(it);
    else
      out.push_back(prefix + l);
  }
}

void compare_axes(const ResultsFile& b, const ResultsFile& c, RegressReport& r) {
  std::vector<std::string> nb, nc;
  for (const ResultDataset& d : b.axes) nb.push_back(d.name);
  for (const ResultDataset& d : c.axes) nc.push_back(d.name);
  if (nb != nc) return;  // reported via the "axes" attribute
  for (const ResultDataset& db : b.axes) {
    const ResultDataset& dc = *find_dataset(c.axes, db.name);
    if ((db.type == h5::DType::str) != (dc.type == h5::DType::str)) {
      r.incomparable.push_back("axis " + db.name + ": text in one file, numbers in the other");
      continue;
    }
    if (db.type == h5::DType::str) {
      if (db.texts != dc.texts)
        r.incomparable.push_back("axis " + db.name + ": different values");
      continue;
    }
    if (db.values.size() != dc.values.size()) {
      r.incomparable.push_back("axis " + db.name + ": " + std::to_string(db.values.size()) +
                               " values in the baseline, " + std::to_string(dc.values.size()) +
                               " in the candidate");
      continue;
    }
    for (std::size_t i = 0; i < db.values.size(); ++i)
      if (!(std::fabs(db.values[i] - dc.values[i]) <= 1e-12 * std::fabs(db.values[i])) &&
          !same_value(db.values[i], dc.values[i])) {
        r.incomparable.push_back("axis " + db.name + " value " + std::to_string(i) + ": " +
                                 fmt_num(db.values[i], "%.9g") + " in the baseline, " + fmt_num(dc.values[i], "%.9g") +
                                 " in the candidate");
        break;
      }
  }
}

void compare_group(const std::string& group, const std::vector<ResultDataset>& gb,
                   const std::vector<ResultDataset>& gc, const ResultsFile& baseline,
                   const std::vector<ToleranceOverride>& overrides, RegressReport& r) {
  const std::size_t n = point_count(r.shape);
  for (const ResultDataset& db : gb) {
    const std::string path = group + "/" + db.name;
    const ResultDataset* dc = find_dataset(gc, db.name);
    if (!dc) {
      r.missing.push_back(path);
      continue;
    }
    QuantityReport q;
    q.path = path;
    q.units = db.units;
    q.is_text = db.type == h5::DType::str;
    q.tol = regress_default_tolerance(path, baseline);
    for (const ToleranceOverride& o : overrides)
      if (pattern_matches(o.pattern, path)) q.tol = o.tol;
    if ((db.type == h5::DType::str) != (dc->type == h5::DType::str)) {
      r.incomparable.push_back(path + ": text in one file, numbers in the other");
      continue;
    }
    if (db.type != dc->type) r.notes.push_back(path + ": the dataset type changed");
    if (db.units != dc->units)
      r.notes.push_back(path + ": units changed from '" + db.units + "' to '" + dc->units + "'");
    if (q.tol.ignore) {
      r.quantities.push_back(std::move(q));
      continue;
    }
    q.diff.assign(n, 0.0);
    q.allowed.assign(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      Deviation dev;
      dev.point = i;
      dev.quantity = path;
      dev.text = q.is_text;
      bool out = false;
      if (q.is_text) {
        out = db.texts[i] != dc->texts[i];
        dev.baseline = db.texts[i];
        dev.candidate = dc->texts[i];
        dev.diff = out ? NAN : 0.0;
        q.diff[i] = dev.diff;
        if (out) q.max_ratio = INFINITY;
      } else {
        const double b = db.values[i], c = dc->values[i];
        const double allowed = q.tol.allowed(b);
        q.allowed[i] = allowed;
        dev.allowed = allowed;
        dev.baseline = fmt_num(b, "%.9g");
        dev.candidate = fmt_num(c, "%.9g");
        if (same_value(b, c)) {
          dev.diff = 0;
        } else if (std::isnan(b) || std::isnan(c) || std::isinf(b) || std::isinf(c)) {
          dev.diff = c - b;  // NaN or +-inf
          out = true;
        } else {
          dev.diff = c - b;
          out = std::fabs(dev.diff) > allowed;
        }
        q.diff[i] = dev.diff;
        if (std::isfinite(dev.diff)) q.max_abs_diff = std::max(q.max_abs_diff, std::fabs(dev.diff));
        const double ratio = dev.diff == 0 ? 0.0
                             : allowed > 0 && std::isfinite(dev.diff) ? std::fabs(dev.diff) / allowed
                                                                      : INFINITY;
        q.max_ratio = std::max(q.max_ratio, ratio);
      }
      if (out) {
        ++q.out_of_tolerance;
        r.deviations.push_back(std::move(dev));
      }
    }
    r.quantities.push_back(std::move(q));
  }
  for (const ResultDataset& dc : gc)
    if (!find_dataset(gb, dc.name))
      r.notes.push_back(group + "/" + dc.name + ": only in the candidate (not compared)");
}

}  // namespace

double Tolerance::allowed(double baseline) const {
  return std::max(abs, rel * std::fabs(baseline));
}

const ResultAttr* find_attr(const std::vector<ResultAttr>& attrs, const std::string& name) {
  for (const ResultAttr& a : attrs)
    if (a.name == name) return &a;
  return nullptr;
}

std::string root_attr_text(const ResultsFile& f, const std::string& name) {
  const ResultAttr* a = find_attr(f.root, name);
  return a ? attr_value_text(*a) : "";
}

namespace {

// The tolerance a dataset states itself (attributes regress_abs, regress_rel,
// regress_ignore, written from the result-column schema since format version 2).
bool stated_tolerance(const std::string& path, const ResultsFile& baseline, Tolerance& t) {
  const auto slash = path.find('/');
  if (slash == std::string::npos) return false;
  const std::string group = path.substr(0, slash), name = path.substr(slash + 1);
  const auto& sets = group == "derived" ? baseline.derived : baseline.results;
  for (const ResultDataset& d : sets) {
    if (d.name != name) continue;
    const ResultAttr* abs = find_attr(d.attrs, "regress_abs");
    const ResultAttr* rel = find_attr(d.attrs, "regress_rel");
    const ResultAttr* ign = find_attr(d.attrs, "regress_ignore");
    if (!abs && !rel && !ign) return false;
    t.abs = abs ? abs->number : 0.0;
    t.rel = rel ? rel->number : 0.0;
    t.ignore = ign && ign->number != 0;
    return true;
  }
  return false;
}

}  // namespace

Tolerance regress_default_tolerance(const std::string& path, const ResultsFile& baseline) {
  Tolerance t;
  if (stated_tolerance(path, baseline, t)) return t;
  // Files written before the schema stated tolerances (format version 1).
  if (path == "results/x_L" || path == "results/x_H" || path == "results/P") {
    const ResultAttr* a = find_attr(baseline.root, "roa_tol_m");
    t.abs = a && a->kind != ResultAttr::Kind::text ? a->number : 0.0;
  } else if (path == "results/beta") {
    t.rel = 1e-2;
  } else if (path == "results/settling_time") {
    t.rel = 1e-3;
  } else if (path == "results/wall_time") {
    t.ignore = true;
  } else if (path.rfind("derived/", 0) == 0) {
    t.rel = 1e-9;
  }
  return t;
}

std::vector<std::string> point_labels(const ResultsFile& f) {
  const std::size_t n = point_count(f.shape);
  const bool zip = root_attr_text(f, "mode") == "zip";
  std::vector<std::string> labels(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t rest = i;
    std::vector<std::size_t> coord(f.axes.size(), i);
    if (!zip && f.shape.size() == f.axes.size())
      for (std::size_t k = f.axes.size(); k-- > 0;) {
        coord[k] = rest % static_cast<std::size_t>(f.shape[k]);
        rest /= static_cast<std::size_t>(f.shape[k]);
      }
    std::string s;
    for (std::size_t k = 0; k < f.axes.size(); ++k) {
      const ResultDataset& a = f.axes[k];
      const ResultAttr* key = find_attr(a.attrs, "config_key");
      const ResultAttr* per = find_attr(a.attrs, "config_per_si");
      s += (k ? ", " : "") + (key ? key->text : a.name) + "=";
      if (a.type == h5::DType::str)
        s += coord[k] < a.texts.size() ? a.texts[coord[k]] : "?";
      else
        s += coord[k] < a.values.size()
                 ? fmt_num(a.values[coord[k]] * (per && per->kind == ResultAttr::Kind::real ? per->number : 1.0), "%.6g")
                 : "?";
    }
    labels[i] = s;
  }
  return labels;
}

RegressReport regress(const ResultsFile& b, const ResultsFile& c,
                      const std::vector<ToleranceOverride>& overrides) {
  RegressReport r;
  r.shape = b.shape;
  for (const auto* f : {&b, &c})
    if (find_attr(f->root, "shard_count"))
      r.incomparable.push_back(std::string(f == &b ? "the baseline" : "the candidate") + " is shard " +
                               root_attr_text(*f, "shard_index") + " of " +
                               root_attr_text(*f, "shard_count") +
                               " of a sweep; merge the shards first (roasweep merge)");
  // Format versions 1 and 2 hold the same data (2 adds dimension scales): comparable.
  for (const char* a : {"model", "mode", "axes"}) {
    const std::string vb = root_attr_text(b, a), vc = root_attr_text(c, a);
    if (vb != vc)
      r.incomparable.push_back(std::string(a) + ": '" + vb + "' in the baseline, '" + vc +
                               "' in the candidate");
  }
  if (b.shape != c.shape)
    r.incomparable.push_back("per-point shape " + shape_tuple_text(b.shape) + " in the baseline, " +
                             shape_tuple_text(c.shape) + " in the candidate");
  compare_axes(b, c, r);
  if (!r.comparable()) return r;

  for (const char* a : {"format_version", "program_version", "git_commit", "roa_tol_m", "beta_mode", "tuning_mode",
                        "tuning_name"}) {
    const std::string vb = root_attr_text(b, a), vc = root_attr_text(c, a);
    if (vb != vc)
      r.notes.push_back(std::string(a) + " changed: '" + vb + "' (baseline) -> '" + vc + "' (candidate)");
  }
  const std::string cb = root_attr_text(b, "config"), cc = root_attr_text(c, "config");
  if (cb != cc) {
    r.notes.push_back("config text changed (" + root_attr_text(b, "config_path") + " -> " +
                      root_attr_text(c, "config_path") + "); lines - baseline only, + candidate only:");
    changed_lines(cb, cc, "  - ", r.notes);
    changed_lines(cc, cb, "  + ", r.notes);
  }
  for (const ResultAttr& mb : b.model) {
    const ResultAttr* mc = find_attr(c.model, mb.name);
    if (!mc)
      r.notes.push_back("model parameter " + mb.name + " only in the baseline");
    else if (attr_value_text(mb) != attr_value_text(*mc))
      r.notes.push_back("model parameter " + mb.name + " changed: " + attr_value_text(mb) + " -> " +
                        attr_value_text(*mc));
  }
  for (const ResultAttr& mc : c.model)
    if (!find_attr(b.model, mc.name)) r.notes.push_back("model parameter " + mc.name + " only in the candidate");

  r.point_labels = point_labels(b);
  compare_group("results", b.results, c.results, b, overrides, r);
  compare_group("derived", b.derived, c.derived, b, overrides, r);
  return r;
}

}  // namespace roasweep
