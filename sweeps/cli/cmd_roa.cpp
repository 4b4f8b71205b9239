// `roasweep roa`: ROA' of one configuration, human-readable or --json; both views iterate
// the result-column schema (sweeps/schema/results_schema.h).
#include <iostream>

#include "engine/error.h"
#include "sweeps/cli/commands.h"
#include "sweeps/run/cell.h"
#include "sweeps/run/data_files.h"
#include "sweeps/run/design_point.h"
#include "sweeps/schema/results_schema.h"

namespace roasweep {

void add_roa_command(cli::App& app, std::function<int()>& action, const ModelSpec& spec) {
  struct RoaCmd {
    SettingsArgs settings;
    bool json = false;
    std::string fail_on;
    std::vector<std::string> cells;
    bool cell_mismatch = false;
  };
  auto cmd = std::make_shared<RoaCmd>();
  cli::App* sub = app.add_subcommand(
      "roa", "ROA' = [-x_L, x_H] of one configuration (the tuning optimised unless fixed)");
  sub->allow_extras();
  add_settings_options(*sub, cmd->settings, spec);
  sub->add_flag("--json", cmd->json, "print one JSON object instead of text (keys: docs/schema.md)");
  add_fail_on_option(*sub, cmd->fail_on);
  sub->add_option("--cell", cmd->cells,
                  "NAME=LO:HI (repeatable): also prove an inner interval of ROA' valid for every value of "
                  "the parameter NAME from LO to HI (its --set unit), the point's gains held fixed and the "
                  "feedback linearisation at each plant's own parameters; the range must contain the point's "
                  "value (docs/certificates.md, \"Whole parameter cells\")");
  sub->add_flag("--cell-mismatch", cmd->cell_mismatch,
                "with --cell: hold the whole controller at the point (its feedback linearisation's model of "
                "the plant too: model mismatch), not only its gains");
  sub->footer("Values in the units stated per flag (lengths mm, slew rate mm/s, viscosity Pa*s); SI "
              "inside.\n" + status_exit_help());
  sub->callback([cmd, &action, sub, &spec] {
    action = [cmd, sub, &spec]() -> int {
      const int fail_on = parse_fail_on(cmd->fail_on);
      const Configured c = resolve_settings(cmd->settings, *sub);
      FileDataSource data;
      Integrator integ;
      const std::vector<CellRange> cells = parse_cells(spec, cmd->cells, "--cell");
      if (cmd->cell_mismatch && cells.empty()) throw InputError("--cell-mismatch needs --cell");
      const PointResult r = solve_any_point(spec, c.params, data, c.solve, integ);
      std::optional<CellResult> cell;
      if (!cells.empty()) cell = certify_point_cell(spec, c.params, data, r, cells, cmd->cell_mismatch,
                                                     cell_corner_steps(c.solve));
      const ResultSchema schema = result_schema(spec, c.solve);
      const PointView v{spec, c.params, c.solve, r};
      if (cmd->json) {
        auto j = point_json(schema, v);
        if (cell) j["cell"] = cell_json(spec, *cell);
        std::cout << j.dump(2) << "\n";
      } else {
        print_point_text(schema, v, std::cout);
        if (cell) print_cell_text(spec, *cell, std::cout);
      }
      return exit_status_for(r.status, fail_on);
    };
  });
}

}  // namespace roasweep
