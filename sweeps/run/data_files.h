// Reading tabular input files (CSV) for models: the DataSource used by the CLI and sweeps.
#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "models/model.h"

namespace roasweep {

// The shipped data directory: $ROASWEEP_DATA_DIR, else the source tree's data/.
std::string data_dir();
// "data:NAME" → data_dir()/NAME; other paths unchanged.
std::string resolve_data_path(const std::string& path);

// The largest data file read, in bytes: far above any measured table (the shipped ones are
// a few KiB), small enough that a wrong path (a device, a log) fails at once.
inline constexpr std::uint64_t kMaxDataFileBytes = 64ull << 20;

// Parses a CSV file with a header line. Blank lines and lines starting with '#' are
// skipped. Throws InputError (file, line) on a missing or empty file, a row with the wrong
// number of cells, or bytes that are not printable text; and on anything but a regular
// file of at most kMaxDataFileBytes (a FIFO or device is refused before it is opened).
Table read_csv(const std::string& path);

// Caches each file once; thread-safe.
class FileDataSource final : public DataSource {
 public:
  const Table& table(const std::string& path) const override;
  // The files read so far (resolved paths), for the check that no output replaces one.
  std::vector<std::string> paths() const;

 private:
  mutable std::mutex mu_;
  mutable std::map<std::string, std::unique_ptr<Table>> cache_;
};

}  // namespace roasweep
