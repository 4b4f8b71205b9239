// Reading tabular input files (CSV) for models: the DataSource used by the CLI and sweeps.
#pragma once
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "models/model.h"

namespace roasweep {

// The shipped data directory: $ROASWEEP_DATA_DIR, else the source tree's data/.
std::string data_dir();
// "data:NAME" → data_dir()/NAME; other paths unchanged.
std::string resolve_data_path(const std::string& path);

// Parses a CSV file with a header line. Blank lines and lines starting with '#' are
// skipped. Throws InputError (file, line) on a missing or empty file, a row with the wrong
// number of cells, or bytes that are not printable text.
Table read_csv(const std::string& path);

// Caches each file once; thread-safe.
class FileDataSource final : public DataSource {
 public:
  const Table& table(const std::string& path) const override;

 private:
  mutable std::mutex mu_;
  mutable std::map<std::string, std::unique_ptr<Table>> cache_;
};

}  // namespace roasweep
