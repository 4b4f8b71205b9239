#include "models/em2d.h"

#include <cmath>

#include "engine/error.h"

namespace roasweep::em2d {

em::Plant make_vertical_plant(const VerticalParams& p) {
  const Coils& c = p.coils;
  em::Plant pl;
  pl.s0_m_per_s2 = c.g_m_per_s2;
  pl.cB_m3_per_s2_a2 = -(c.coil_constant_1_n_m2_per_a2 + c.coil_constant_2_n_m2_per_a2) / c.mass_kg;
  pl.resistance_ohm = c.resistance_1_ohm + c.resistance_2_ohm;
  pl.inductance_h = c.inductance_1_h + c.inductance_2_h;
  pl.set_point_m = p.set_point_m;
  pl.set_gap_stops(p.capture_gap_m, p.escape_gap_m);
  pl.equilibrate("em2d-vertical");
  return pl;
}

em::Plant make_horizontal_plant(const HorizontalParams& p) {
  const Coils& c = p.coils;
  if (!(2 * p.capture_gap_m < p.gap_b_m))
    throw InputError("em2d-horizontal: capture_gap must be below half the coil spacing b");
  em::Plant pl;
  pl.s0_m_per_s2 = 0.0;
  const double sgn = p.printed_force_signs ? -1.0 : 1.0;
  pl.sA_m3_per_s2 = -sgn * p.fixed_current_a * p.fixed_current_a * c.coil_constant_1_n_m2_per_a2 / c.mass_kg;
  pl.pA_m = 0.0;
  pl.cB_m3_per_s2_a2 = sgn * c.coil_constant_2_n_m2_per_a2 / c.mass_kg;
  pl.pB_m = p.gap_b_m;
  pl.resistance_ohm = c.resistance_2_ohm;
  pl.inductance_h = c.inductance_2_h;
  pl.set_point_m = p.set_point_m;
  pl.x_low_m = p.capture_gap_m;
  pl.x_high_m = p.gap_b_m - p.capture_gap_m;
  pl.low_outcome = pl.high_outcome = Outcome::captured;
  pl.low_name = "captured by coil 1: x_h < capture_gap";
  pl.high_name = "captured by coil 2: x_h > b - capture_gap";
  pl.equilibrate("em2d-horizontal");
  return pl;
}

namespace {

std::vector<Setting> coil_params(bool both) {
  using namespace units;
  std::vector<Setting> ps = {
      param("mass", &Coils::mass_kg, gram, {0.0, 1e6, true}, "ball mass m (seed: 8.4 g)"),
      param("gravity", &Coils::g_m_per_s2, m_per_s2, {0.0, 1e3, true}, "gravitational acceleration g (seed: 9.81)"),
      param("coil_constant_1", &Coils::coil_constant_1_n_m2_per_a2, coil_constant, {0.0, 1.0, true},
            "coil constant K_c1 of solenoid 1 (seed: 68.823e-6, printed '6.8.823e-6')"),
      param("coil_constant_2", &Coils::coil_constant_2_n_m2_per_a2, coil_constant, {0.0, 1.0, true},
            "coil constant K_c2 of solenoid 2 (seed: 68.823e-6)"),
      param("resistance_2", &Coils::resistance_2_ohm, ohm, {0.0, 1e6, true},
            "resistance R2 of solenoid 2 (seed: 3.5 ohm)"),
      param("inductance_2", &Coils::inductance_2_h, henry, {0.0, 1e3, true},
            "inductance L2 of solenoid 2 (seed: 0.01 H)"),
  };
  if (both) {
    ps.push_back(param("resistance_1", &Coils::resistance_1_ohm, ohm, {0.0, 1e6, true},
                       "resistance R1 of solenoid 1 (seed: 3.5 ohm)"));
    ps.push_back(param("inductance_1", &Coils::inductance_1_h, henry, {0.0, 1e3, true},
                       "inductance L1 of solenoid 1 (seed: 0.01 H)"));
  }
  return ps;
}

// The horizontal model's text input: which force law (HorizontalParams::printed_force_signs).
struct ForceLaw {
  std::string force_signs = "attracting";
};

std::unique_ptr<System> build_vertical(const ParamValues& v, const DataSource&) {
  const std::vector<Setting>& rows = vertical_spec().params;
  VerticalParams p = params_from<VerticalParams>(rows, v);
  p.coils = params_from<Coils>(rows, v);
  return em::make_system(make_vertical_plant(p), params_from<em::Lead>(rows, v), em::read_drive(rows, v));
}

std::unique_ptr<System> build_horizontal(const ParamValues& v, const DataSource&) {
  const std::vector<Setting>& rows = horizontal_spec().params;
  HorizontalParams p = params_from<HorizontalParams>(rows, v);
  p.coils = params_from<Coils>(rows, v);
  const std::string law = params_from<ForceLaw>(rows, v).force_signs;
  if (law != "attracting" && law != "printed")
    throw InputError("em2d-horizontal: force_signs must be 'attracting' or 'printed', not '" + law + "'");
  p.printed_force_signs = law == "printed";
  return em::make_system(make_horizontal_plant(p), params_from<em::Lead>(rows, v), em::read_drive(rows, v));
}

ModelSpec make_vertical() {
  ModelSpec s = em::lead_model_spec(
      "em2d-vertical", "two solenoids in series, vertical axis, seed lead compensator on the nonlinear plant",
      "seed 002 (Sorour) section 2.4.1, eqs. (2.31)-(2.46), compensator (4.3.1)", &build_vertical);
  using namespace units;
  s.params = coil_params(true);
  s.params.push_back(param("set_point", &VerticalParams::set_point_m, mm, {0.0, 1e3, true},
                           "equilibrium gap x_ve (seed: 10 mm)"));
  s.params.push_back(param("capture_gap", &VerticalParams::capture_gap_m, mm, {0.0, 1e3, true},
                           "gap below which a run ends as captured (ASSUMED)"));
  s.params.push_back(param("escape_gap", &VerticalParams::escape_gap_m, mm, {0.0, 1e4},
                           "optional distance cut: gap above which a run ends as escaped; 0 = "
                           "off (default: escaped only beyond the coil's reach with a bounded drive)"));
  em::add_lead_rows(s, {4690.0, 34.71, 354.44}, "seed 002 section 4.3.1", 25e-3);
  s.assumptions = {{"capture_gap", {0.8, 1.2}}, {"escape_gap", {2.0}, true}};
  return s;
}

ModelSpec make_horizontal() {
  ModelSpec s = em::lead_model_spec(
      "em2d-horizontal",
      "two solenoids, horizontal axis: coil 1 at constant current, coil 2 driven, seed lead compensator",
      "seed 002 (Sorour) section 2.4.2, eqs. (2.47)-(2.75) with the force signs corrected, compensator (4.3.2)",
      &build_horizontal);
  using namespace units;
  s.params = coil_params(false);
  s.params.push_back(param("set_point", &HorizontalParams::set_point_m, mm, {0.0, 1e3, true},
                           "equilibrium position x_he measured from coil 1 (seed: 10 mm)"));
  s.params.push_back(param("gap_b", &HorizontalParams::gap_b_m, mm, {0.0, 1e4, true},
                           "horizontal distance b between the solenoids (seed: 40 mm)"));
  s.params.push_back(param("fixed_current", &HorizontalParams::fixed_current_a, {"A", "A"}, {0.0, 1e3, true},
                           "constant current I_hc of solenoid 1 (seed: 0.24467655 A)"));
  s.params.push_back(param("capture_gap", &HorizontalParams::capture_gap_m, mm, {0.0, 1e3, true},
                           "within this of either coil a run ends as captured (ASSUMED)"));
  s.params.push_back(not_swept(param("force_signs", &ForceLaw::force_signs,
                                     "attracting: both coils pull the ball (physical); printed: the signs of the "
                                     "seed's (2.60), both coils pushing (SEED SLIP, for comparison)")));
  em::add_lead_rows(s, {10590.0, 24.0, 360.0}, "seed 002 section 4.3.2", 30e-3);
  s.assumptions = {{"capture_gap", {0.8, 1.2}}};
  return s;
}

}  // namespace

const ModelSpec& vertical_spec() {
  static const ModelSpec s = make_vertical();
  return s;
}
const ModelSpec& horizontal_spec() {
  static const ModelSpec s = make_horizontal();
  return s;
}

}  // namespace roasweep::em2d
