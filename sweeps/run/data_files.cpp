#include "sweeps/run/data_files.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <algorithm>
#include <fstream>
#include <sstream>

#include "engine/error.h"
#include "outputs/file_io.h"

#ifndef ROASWEEP_DEFAULT_DATA_DIR
#define ROASWEEP_DEFAULT_DATA_DIR "data"
#endif

namespace roasweep {

std::string data_dir() {
  if (const char* env = std::getenv("ROASWEEP_DATA_DIR"); env && *env) return env;
  return ROASWEEP_DEFAULT_DATA_DIR;
}

std::string resolve_data_path(const std::string& path) {
  if (path.rfind("data:", 0) == 0) return data_dir() + "/" + path.substr(5);
  return path;
}

namespace {
std::string trim_cell(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream is(line);
  while (std::getline(is, cell, ',')) cells.push_back(trim_cell(cell));
  if (!line.empty() && line.back() == ',') cells.push_back("");
  return cells;
}
}  // namespace

Table read_csv(const std::string& path_in) {
  const std::string path = resolve_data_path(path_in);
  try {
    check_input_file(path, kMaxDataFileBytes);
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file (" + std::strerror(errno) + ")");
  Table t;
  t.path = path;
  std::string line;
  int lineno = 0;
  bool have_header = false;
  while (std::getline(in, line)) {
    ++lineno;
    for (unsigned char c : line)
      if (c == 0 || (c < 0x20 && c != '\t' && c != '\r') || c >= 0x7f)
        throw InputError(path + ":" + std::to_string(lineno) +
                         ": unexpected byte 0x" + [&] {
                           std::ostringstream os;
                           os << std::hex << static_cast<int>(c);
                           return os.str();
                         }() + " (expected plain ASCII CSV)");
    const std::string tl = trim_cell(line);
    if (tl.empty() || tl[0] == '#') continue;
    auto cells = split(tl);
    if (!have_header) {
      t.header = cells;
      have_header = true;
      continue;
    }
    if (cells.size() != t.header.size())
      throw InputError(path + ":" + std::to_string(lineno) + ": " + std::to_string(cells.size()) +
                       " cells, the header has " + std::to_string(t.header.size()));
    t.rows.push_back(std::move(cells));
    t.lines.push_back(lineno);
  }
  if (!have_header)
    throw InputError(path + ":" + std::to_string(std::max(lineno, 1)) +
                     ": file is empty (expected a header line, then data rows)");
  if (t.rows.empty())
    throw InputError(path + ":" + std::to_string(lineno) + ": no data rows after the header");
  return t;
}

const Table& FileDataSource::table(const std::string& path) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = cache_.find(path);
  if (it == cache_.end()) it = cache_.emplace(path, std::make_unique<Table>(read_csv(path))).first;
  return *it->second;
}

std::vector<std::string> FileDataSource::paths() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<std::string> out;
  for (const auto& [key, table] : cache_) out.push_back(table->path);
  return out;
}

}  // namespace roasweep
