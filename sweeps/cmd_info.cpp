// `roasweep info FILE.h5`: a summary of a results file.
#include <iostream>
#include <stdexcept>

#include "engine/error.h"
#include "outputs/results_file.h"
#include "sweeps/commands.h"

namespace roasweep {

void add_info_command(CLI::App& app, std::function<int()>& action) {
  auto path = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand(
      "info", "print a summary of a results file: provenance, axes, every dataset's shape, "
              "range and units, and how many points are ok");
  sub->add_option("FILE", *path, "results file written by 'roasweep run' (HDF5)")->required();
  sub->footer("Exit status: 0 ok, 2 the file is missing or not a roasweep results file.");
  sub->callback([path, &action] {
    action = [path]() -> int {
      try {
        print_results_summary(*path, std::cout);
      } catch (const std::runtime_error& e) {
        throw InputError(e.what());
      }
      return 0;
    };
  });
}

}  // namespace roasweep
