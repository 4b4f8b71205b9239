#include "outputs/merge.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <set>

#include "outputs/regress.h"

namespace roasweep {

namespace {

const char* const kShardAttrs[] = {"shard_index", "shard_count", "grid_points", "grid_shape"};

std::string shape_list_text(const std::vector<hsize_t>& s) {
  std::string t;
  for (std::size_t i = 0; i < s.size(); ++i) t += (i ? "," : "") + std::to_string(s[i]);
  return t;
}

std::vector<hsize_t> parse_shape(const std::string& text, const std::string& path) {
  std::vector<hsize_t> s;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t comma = std::min(text.find(',', pos), text.size());
    const std::string part = text.substr(pos, comma - pos);
    if (part.empty() || part.find_first_not_of("0123456789") != std::string::npos)
      throw MergeError(path + ": root attribute grid_shape '" + text + "' is not a list of sizes");
    s.push_back(std::stoull(part));
    pos = comma + 1;
  }
  return s;
}

long attr_integer(const ResultsFile& f, const std::string& name, const std::string& path) {
  const ResultAttr* a = find_attr(f.root, name);
  if (!a || a->kind != ResultAttr::Kind::integer)
    throw MergeError(path + ": not a shard file (no integer root attribute " + name +
                     "; write shards with roasweep run --shard I/N)");
  return static_cast<long>(a->number);
}

bool bit_equal(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

bool same_dataset(const ResultDataset& a, const ResultDataset& b) {
  return a.name == b.name && a.type == b.type && a.units == b.units && a.texts == b.texts &&
         bit_equal(a.values, b.values);
}

void set_attr(std::vector<ResultAttr>& attrs, ResultAttr a) {
  for (ResultAttr& x : attrs)
    if (x.name == a.name) {
      x = std::move(a);
      return;
    }
  attrs.push_back(std::move(a));
}

// Per-point datasets of every shard in `group` scattered into the whole grid.
std::vector<ResultDataset> merge_group(
    const std::vector<std::pair<std::string, ResultsFile>>& shards,
    const std::vector<std::vector<std::size_t>>& indices, std::size_t total,
    std::vector<ResultDataset> ResultsFile::*group, const std::string& gname) {
  std::vector<ResultDataset> out;
  std::map<std::string, std::size_t> where;
  for (const auto& [path, f] : shards)
    for (const ResultDataset& d : f.*group)
      if (!where.count(d.name)) {
        where[d.name] = out.size();
        ResultDataset m = d;
        if (m.type == h5::DType::str)
          m.texts.assign(total, "");
        else
          m.values.assign(total, NAN);  // a derived quantity no point of a shard has
        out.push_back(std::move(m));
      }
  for (std::size_t s = 0; s < shards.size(); ++s) {
    const auto& [path, f] = shards[s];
    for (ResultDataset& m : out) {
      const ResultDataset* d = nullptr;
      for (const ResultDataset& x : f.*group)
        if (x.name == m.name) d = &x;
      if (!d) {
        if (gname == "results")
          throw MergeError(path + ": no /results/" + m.name + " (another shard has it)");
        continue;  // derived: NaN at this shard's points, as a single run writes them
      }
      if (d->type != m.type || d->units != m.units)
        throw MergeError(path + ": /" + gname + "/" + m.name + " has another type or unit than in " +
                         shards[0].first);
      for (std::size_t j = 0; j < indices[s].size(); ++j) {
        const std::size_t k = indices[s][j];
        if (m.type == h5::DType::str)
          m.texts[k] = d->texts.at(j);
        else
          m.values[k] = d->values.at(j);
      }
    }
  }
  return out;
}

}  // namespace

std::vector<std::size_t> shard_points(std::size_t points, std::size_t index, std::size_t count) {
  std::vector<std::size_t> v;
  for (std::size_t k = index; k < points; k += count) v.push_back(k);
  return v;
}

void make_shard_file(ResultsFile& f, const std::vector<std::size_t>& indices,
                     const std::vector<hsize_t>& grid_shape_in, std::size_t index, std::size_t count) {
  const std::vector<hsize_t> grid_shape = grid_shape_in;  // may alias f.shape
  std::size_t total = 1;
  for (hsize_t d : grid_shape) total *= static_cast<std::size_t>(d);
  f.shape = {static_cast<hsize_t>(indices.size())};
  f.root.push_back(ResultAttr::integer("shard_index", static_cast<long>(index)));
  f.root.push_back(ResultAttr::integer("shard_count", static_cast<long>(count)));
  f.root.push_back(ResultAttr::integer("grid_points", static_cast<long>(total)));
  f.root.push_back(ResultAttr::txt("grid_shape", shape_list_text(grid_shape)));
  ResultDataset d;
  d.name = "point_index";
  d.units = "";
  d.description = "flat (row-major, last axis fastest) index in the whole sweep of each of this "
                  "shard's points (k mod shard_count == shard_index)";
  d.type = h5::DType::i64;
  for (std::size_t k : indices) d.values.push_back(static_cast<double>(k));
  f.shard = {std::move(d)};
}

namespace {

// The slice of shard `path` (its index, the points it holds: /shard/point_index), checked
// against the first shard p0: the same slicing and sweep, the index given once so far.
std::vector<std::size_t> check_shard(const std::string& path, const ResultsFile& f, const std::string& p0,
                                     const ResultsFile& f0, long count, std::size_t total,
                                     std::map<long, std::string>& seen) {
  const long idx = attr_integer(f, "shard_index", path);
  const long n = attr_integer(f, "shard_count", path);
  if (idx < 0 || idx >= n)
    throw MergeError(path + ": shard_index " + std::to_string(idx) + " is not in [0, " +
                     std::to_string(n) + ")");
  if (n != count)
    throw MergeError(path + " is a shard of " + std::to_string(n) + ", " + p0 + " one of " +
                     std::to_string(count) + ": not the same slicing");
  if (seen.count(idx))
    throw MergeError("shard " + std::to_string(idx) + " of " + std::to_string(count) +
                     " given twice: " + seen[idx] + " and " + path);
  seen[idx] = path;
  for (const char* a : {"format_version", "config", "model", "program_version", "git_commit",
                        "mode", "axes", "grid_shape", "grid_points", "roa_tol_m", "beta_mode", "tuning_mode", "tuning_name"})
    if (root_attr_text(f, a) != root_attr_text(f0, a))
      throw MergeError(path + " and " + p0 + " are shards of different sweeps: root attribute " +
                       a + " differs ('" + root_attr_text(f, a).substr(0, 60) + "' vs '" +
                       root_attr_text(f0, a).substr(0, 60) + "')");
  if (f.axes.size() != f0.axes.size())
    throw MergeError(path + " and " + p0 + " are shards of different sweeps: different axes");
  for (std::size_t k = 0; k < f.axes.size(); ++k)
    if (!same_dataset(f.axes[k], f0.axes[k]))
      throw MergeError(path + " and " + p0 + " are shards of different sweeps: axis " +
                       f.axes[k].name + " differs");
  if (f.shard.size() != 1 || f.shard[0].name != "point_index")
    throw MergeError(path + ": no /shard/point_index dataset");
  std::vector<std::size_t> mine;
  for (double v : f.shard[0].values) mine.push_back(static_cast<std::size_t>(v));
  if (mine != shard_points(total, static_cast<std::size_t>(idx), static_cast<std::size_t>(count)))
    throw MergeError(path + ": /shard/point_index is not the slice of shard " +
                     std::to_string(idx) + " of " + std::to_string(count));
  if (f.shape != std::vector<hsize_t>{static_cast<hsize_t>(mine.size())})
    throw MergeError(path + ": per-point datasets do not match /shard/point_index");
  return mine;
}

// The merged file's provenance: the largest thread count, elapsed time and date of the
// shards, their resumed points summed, their hosts listed; points, points_ok, merged_shards.
void merge_provenance(const std::vector<std::pair<std::string, ResultsFile>>& shards, std::size_t total,
                      long count, ResultsFile& out) {
  long threads = 0, resumed = 0, ok = 0;
  double elapsed = 0;
  std::string date, hosts;
  std::set<std::string> host_set;
  for (const auto& [path, f] : shards) {
    const ResultAttr* t = find_attr(f.root, "threads");
    const ResultAttr* e = find_attr(f.root, "elapsed_s");
    const ResultAttr* r = find_attr(f.root, "resumed_points");
    if (t) threads = std::max(threads, static_cast<long>(t->number));
    if (e) elapsed = std::max(elapsed, e->number);
    if (r) resumed += static_cast<long>(r->number);
    date = std::max(date, root_attr_text(f, "date_utc"));
    const std::string h = root_attr_text(f, "host");
    if (host_set.insert(h).second) hosts += (hosts.empty() ? "" : ",") + h;
  }
  for (const ResultDataset& d : out.results)
    if (d.name == "status")
      for (double s : d.values) ok += s == 0;
  set_attr(out.root, ResultAttr::integer("threads", threads));
  set_attr(out.root, ResultAttr::real("elapsed_s", elapsed));
  set_attr(out.root, ResultAttr::integer("resumed_points", resumed));
  set_attr(out.root, ResultAttr::txt("date_utc", date));
  set_attr(out.root, ResultAttr::txt("host", hosts));
  set_attr(out.root, ResultAttr::integer("points", static_cast<long>(total)));
  set_attr(out.root, ResultAttr::integer("points_ok", ok));
  set_attr(out.root, ResultAttr::integer("merged_shards", count));
}

}  // namespace

ResultsFile merge_shards(const std::vector<std::pair<std::string, ResultsFile>>& shards) {
  if (shards.empty()) throw MergeError("no shard files given");
  const std::string& p0 = shards[0].first;
  const ResultsFile& f0 = shards[0].second;
  const long count = attr_integer(f0, "shard_count", p0);
  const std::string grid_text = root_attr_text(f0, "grid_shape");
  const std::vector<hsize_t> grid = parse_shape(grid_text, p0);
  std::size_t total = 1;
  for (hsize_t d : grid) total *= static_cast<std::size_t>(d);

  std::map<long, std::string> seen;
  std::vector<std::vector<std::size_t>> indices;
  std::vector<char> covered(total, 0);
  for (const auto& [path, f] : shards) {
    std::vector<std::size_t> mine = check_shard(path, f, p0, f0, count, total, seen);
    for (std::size_t k : mine) covered[k] = 1;
    indices.push_back(std::move(mine));
  }
  std::string missing;
  for (long i = 0; i < count; ++i)
    if (!seen.count(i)) missing += (missing.empty() ? "" : ", ") + std::to_string(i);
  if (!missing.empty())
    throw MergeError("missing shard" + std::string(missing.find(',') == std::string::npos ? " " : "s ") +
                     missing + " of " + std::to_string(count) + " (given: " +
                     std::to_string(shards.size()) + " files)");
  if (std::count(covered.begin(), covered.end(), 0) != 0)
    throw MergeError("the shards do not cover every point of the sweep");

  ResultsFile out;
  out.shape = grid;
  out.axes = f0.axes;
  out.model = f0.model;
  out.results = merge_group(shards, indices, total, &ResultsFile::results, "results");
  out.derived = merge_group(shards, indices, total, &ResultsFile::derived, "derived");
  for (const ResultAttr& a : f0.root)
    if (std::none_of(std::begin(kShardAttrs), std::end(kShardAttrs),
                     [&](const char* s) { return a.name == s; }))
      out.root.push_back(a);
  merge_provenance(shards, total, count, out);
  return out;
}

}  // namespace roasweep
