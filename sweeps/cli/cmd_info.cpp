// `roasweep info FILE.h5`: a summary of a results file.
#include <iostream>
#include <stdexcept>

#include "engine/error.h"
#include "outputs/h5.h"
#include "outputs/results_file.h"
#include "outputs/results_report.h"
#include "outputs/slice_file.h"
#include "sweeps/cli/commands.h"
#include "sweeps/run/isolate.h"

namespace roasweep {

namespace {

bool is_region_file(const std::string& path) {
  try {
    h5::Handle f = h5::open_file_read(path);
    return h5::has_attr(f, "format") && h5::read_attr_string(f, "format") == kRegionFormat;
  } catch (const std::exception&) {
    return false;  // print_results_summary names what is wrong with the file
  }
}

}  // namespace

void add_info_command(cli::App& app, std::function<int()>& action) {
  auto path = std::make_shared<std::string>();
  cli::App* sub = app.add_subcommand(
      "info", "print a summary of a results file: provenance, axes, every dataset's shape, "
              "range and units, and how many points are ok (or of a region file of 'roasweep slice')");
  sub->add_option("FILE", *path, "results file written by 'roasweep run', or region file of 'roasweep slice -o' (HDF5)")
      ->required();
  sub->footer("Exit status: 0 ok, 2 the file is missing or not a roasweep results file.");
  sub->callback([path, &action] {
    action = [path]() -> int {
      return run_isolated({*path}, [&] {
      try {
        if (is_region_file(*path))
          print_region_summary(*path, std::cout);
        else
          print_results_summary(*path, std::cout);
      } catch (const std::runtime_error& e) {
        throw InputError(naming_file(*path, e.what()));
      }
      return 0;
      });
    };
  });
}

}  // namespace roasweep
