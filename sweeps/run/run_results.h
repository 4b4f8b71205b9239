// The results file of a sweep run (outputs/results_file.h) assembled from its journal
// records: root provenance, the axes, the per-point datasets of the result-column schema
// (sweeps/schema/results_schema.h), the fixed model parameters.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "outputs/journal.h"
#include "outputs/results_file.h"
#include "sweeps/schema/config.h"
#include "sweeps/schema/results_schema.h"

namespace roasweep {

// Provenance of an output file: the UTC time now (ISO 8601, seconds) and this host's name.
std::string utc_now();
std::string host_name();

// The schema of a sweep's points: the model's columns (its derived quantities declared by
// ModelSpec::derived, so no point is built for it) for the sweep's settings.
ResultSchema sweep_schema(const SweepConfig& cfg);

// Fingerprint of config text + model + program version: a journal resumes only its own.
std::string config_fingerprint(const SweepConfig& cfg);

ResultsFile assemble_results(const SweepConfig& cfg, const ResultSchema& schema,
                             const std::vector<JournalRecord>& recs, int threads, double elapsed_s,
                             std::size_t resumed);

}  // namespace roasweep
