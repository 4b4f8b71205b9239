// Shard files of one sweep (`roasweep run CONFIG --shard I/N`) and their merge
// (`roasweep merge OUT.h5 SHARD...`). Pure data: outputs/ never simulates.
//
// Slicing: shard I of N holds the points whose flat (row-major) index k has k mod N == I
// (round robin, so neighbouring points of different cost spread over the shards).
//
// A shard file is a results file whose per-point datasets are 1-D over the shard's points
// (in increasing k), plus:
//   root attributes  shard_index (I), shard_count (N), grid_points (points of the whole
//                    sweep), grid_shape ("5,40": the shape of the whole sweep)
//   /shard/point_index  int64, the flat index k of each of the shard's points
// The axes, the config text and every other provenance attribute are those of the whole
// sweep, so any shard alone says what the complete run is.
//
// merge_shards checks that the files are the N shards 0..N-1 of one sweep (each exactly
// once; same config text, model, program version and commit, axes and grid) and rebuilds
// the file of a single-machine run: every dataset and attribute equal to it except the
// provenance of the run itself (date_utc: the latest shard's, host: the shards' hosts,
// threads and elapsed_s: the largest shard's, resumed_points: the sum) and the root
// attribute merged_shards = N, which only a merged file has.
#pragma once
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "outputs/results_file.h"

namespace roasweep {

// The flat indices of shard `index` of `count` among `points` points.
std::vector<std::size_t> shard_points(std::size_t points, std::size_t index, std::size_t count);

// Turns the results file of a shard's points (per-point datasets in the order of
// `indices`, root attributes of the whole sweep) into a shard file (see above).
void make_shard_file(ResultsFile& f, const std::vector<std::size_t>& indices,
                     const std::vector<hsize_t>& grid_shape, std::size_t index, std::size_t count);

// A set of shards that cannot be merged (missing, duplicated, of different sweeps).
struct MergeError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// `shards`: (path, contents) of every shard file. Throws MergeError naming the files.
ResultsFile merge_shards(const std::vector<std::pair<std::string, ResultsFile>>& shards);

}  // namespace roasweep
