// `roasweep roa`: ROA' of one configuration, human-readable or --json; both views iterate
// the result-column schema (sweeps/schema/results_schema.h).
#include <iostream>

#include "engine/error.h"
#include "sweeps/cli/commands.h"
#include "sweeps/run/data_files.h"
#include "sweeps/run/design_point.h"
#include "sweeps/schema/results_schema.h"

namespace roasweep {

void add_roa_command(cli::App& app, std::function<int()>& action, const ModelSpec& spec) {
  struct RoaCmd {
    SettingsArgs settings;
    bool json = false;
    std::string fail_on;
  };
  auto cmd = std::make_shared<RoaCmd>();
  cli::App* sub = app.add_subcommand(
      "roa", "ROA' = [-x_L, x_H] of one configuration (the tuning optimised unless fixed)");
  sub->allow_extras();
  add_settings_options(*sub, cmd->settings, spec);
  sub->add_flag("--json", cmd->json, "print one JSON object instead of text (keys: docs/schema.md)");
  add_fail_on_option(*sub, cmd->fail_on);
  sub->footer("Values in the units stated per flag (lengths mm, slew rate mm/s, viscosity Pa*s); SI "
              "inside.\n" + status_exit_help());
  sub->callback([cmd, &action, sub, &spec] {
    action = [cmd, sub, &spec]() -> int {
      const int fail_on = parse_fail_on(cmd->fail_on);
      const Configured c = resolve_settings(cmd->settings, *sub);
      FileDataSource data;
      Integrator integ;
      const PointResult r = solve_any_point(spec, c.params, data, c.solve, integ);
      const ResultSchema schema = result_schema(spec, c.solve);
      const PointView v{spec, c.params, c.solve, r};
      if (cmd->json)
        std::cout << point_json(schema, v).dump(2) << "\n";
      else
        print_point_text(schema, v, std::cout);
      return exit_status_for(r.status, fail_on);
    };
  });
}

}  // namespace roasweep
