// The human-readable reports of `roasweep info`, apart from the writers: what a results or
// region file holds, read back from its own attributes.
#pragma once
#include <iosfwd>
#include <string>

namespace roasweep {

// Summary of a results file: provenance, datasets with shape, range and units, the counts of
// every legend, the status and the failures with their messages. Throws std::runtime_error
// if the file cannot be read or is not a roasweep results file.
void print_results_summary(const std::string& path, std::ostream& os);
// The same for a region file of `roasweep slice` (format "roasweep-region", outputs/slice_file.h):
// provenance, each group's datasets with shape, range, units and enumeration counts.
void print_region_summary(const std::string& path, std::ostream& os);

}  // namespace roasweep
