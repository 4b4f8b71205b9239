// The resume protocol of a sweep run (sweeps/run/runner.h): what an existing journal beside
// OUT means before a run starts — a fresh start (no journal; or --force), a resume of the
// same config and program (its complete records kept, corrupt or truncated ones redone),
// or a refusal naming the reason. The journal format is outputs/journal.h.
#pragma once
#include <cstddef>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "outputs/journal.h"

namespace roasweep {

struct JournalState {
  std::vector<std::optional<JournalRecord>> results;  // by point index; set: already done
  std::vector<JournalPoint> kept;                     // the records a resume carries over
  bool resuming = false;                              // the journal is reopened with `kept`
  bool complete = false;  // --resume on an OUT that is complete (no journal): nothing to do
};

// `header` is the header this run would write (fingerprint, points). Throws InputError
// (prefixed by `from`) when OUT or its journal exist without --resume/--force, when the
// journal belongs to another config or program, or cannot be read.
JournalState prepare_journal(const std::string& out, const std::string& from, const JournalRecord& header,
                             std::size_t points, bool resume, bool force, bool dry_run, std::ostream& log);

}  // namespace roasweep
