#include "models/em2d.h"

#include <cmath>
#include <limits>

#include "engine/error.h"

namespace roasweep::em2d {

em::Plant make_vertical_plant(const VerticalParams& p) {
  if (p.escape_gap_m > 0 && !(p.capture_gap_m < p.escape_gap_m))
    throw InputError("capture_gap must be below escape_gap");
  const Coils& c = p.coils;
  em::Plant pl;
  pl.s0_m_per_s2 = c.g_m_per_s2;
  pl.cB_m3_per_s2_a2 = -(c.coil_constant_1_n_m2_per_a2 + c.coil_constant_2_n_m2_per_a2) / c.mass_kg;
  pl.resistance_ohm = c.resistance_1_ohm + c.resistance_2_ohm;
  pl.inductance_h = c.inductance_1_h + c.inductance_2_h;
  pl.set_point_m = p.set_point_m;
  pl.x_low_m = p.capture_gap_m;
  pl.x_high_m = p.escape_gap_m > 0 ? p.escape_gap_m : std::numeric_limits<double>::infinity();
  pl.low_name = "captured: gap < capture_gap";
  pl.high_name = "escaped: gap > escape_gap (distance cut)";
  pl.high_threshold = true;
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

using K = ParamSpec::Kind;

Coils read_coils(const ParamValues& v, bool both) {
  Coils c;
  c.mass_kg = v.number("mass");
  c.g_m_per_s2 = v.number("gravity");
  c.coil_constant_1_n_m2_per_a2 = v.number("coil_constant_1");
  c.coil_constant_2_n_m2_per_a2 = v.number("coil_constant_2");
  c.resistance_2_ohm = v.number("resistance_2");
  c.inductance_2_h = v.number("inductance_2");
  if (both) {
    c.resistance_1_ohm = v.number("resistance_1");
    c.inductance_1_h = v.number("inductance_1");
  }
  return c;
}

std::vector<ParamSpec> coil_params(bool both) {
  std::vector<ParamSpec> ps = {
      {.name = "mass", .unit = "g", .si_unit = "kg", .si_per_unit = 1e-3, .default_value = 8.4,
       .min = 0.0, .max = 1e6, .min_exclusive = true, .help = "ball mass m (seed: 8.4 g)"},
      {.name = "gravity", .unit = "m/s^2", .si_unit = "m/s^2", .default_value = 9.81, .min = 0.0,
       .max = 1e3, .min_exclusive = true, .help = "gravitational acceleration g (seed: 9.81)"},
      {.name = "coil_constant_1", .unit = "N*m^2/A^2", .si_unit = "N*m^2/A^2",
       .default_value = 68.823e-6, .min = 0.0, .max = 1.0, .min_exclusive = true,
       .help = "coil constant K_c1 of solenoid 1 (seed: 68.823e-6, printed '6.8.823e-6')"},
      {.name = "coil_constant_2", .unit = "N*m^2/A^2", .si_unit = "N*m^2/A^2",
       .default_value = 68.823e-6, .min = 0.0, .max = 1.0, .min_exclusive = true,
       .help = "coil constant K_c2 of solenoid 2 (seed: 68.823e-6)"},
      {.name = "resistance_2", .unit = "ohm", .si_unit = "ohm", .default_value = 3.5, .min = 0.0,
       .max = 1e6, .min_exclusive = true, .help = "resistance R2 of solenoid 2 (seed: 3.5 ohm)"},
      {.name = "inductance_2", .unit = "H", .si_unit = "H", .default_value = 0.01, .min = 0.0,
       .max = 1e3, .min_exclusive = true, .help = "inductance L2 of solenoid 2 (seed: 0.01 H)"},
  };
  if (both) {
    ps.push_back({.name = "resistance_1", .unit = "ohm", .si_unit = "ohm", .default_value = 3.5,
                  .min = 0.0, .max = 1e6, .min_exclusive = true,
                  .help = "resistance R1 of solenoid 1 (seed: 3.5 ohm)"});
    ps.push_back({.name = "inductance_1", .unit = "H", .si_unit = "H", .default_value = 0.01,
                  .min = 0.0, .max = 1e3, .min_exclusive = true,
                  .help = "inductance L1 of solenoid 1 (seed: 0.01 H)"});
  }
  return ps;
}

std::unique_ptr<System> build_vertical(const ParamValues& v, const DataSource&) {
  VerticalParams p;
  p.coils = read_coils(v, true);
  p.set_point_m = v.number("set_point");
  p.capture_gap_m = v.number("capture_gap");
  p.escape_gap_m = v.number("escape_gap");
  return em::make_system(make_vertical_plant(p), em::read_lead(v), em::read_drive(v));
}

std::unique_ptr<System> build_horizontal(const ParamValues& v, const DataSource&) {
  HorizontalParams p;
  p.coils = read_coils(v, false);
  p.set_point_m = v.number("set_point");
  p.gap_b_m = v.number("gap_b");
  p.fixed_current_a = v.number("fixed_current");
  p.capture_gap_m = v.number("capture_gap");
  const std::string& law = v.text("force_signs");
  if (law != "attracting" && law != "printed")
    throw InputError("em2d-horizontal: force_signs must be 'attracting' or 'printed', not '" + law + "'");
  p.printed_force_signs = law == "printed";
  return em::make_system(make_horizontal_plant(p), em::read_lead(v), em::read_drive(v));
}

ModelSpec make_vertical() {
  ModelSpec s;
  s.name = "em2d-vertical";
  s.states = em::lead_states();
  s.gain_names = {"lead_gain", "lead_zero", "lead_pole"};
  s.gain_help = "the lead compensator k (s + z)/(s + p): k in V/m, z and p in 1/s (SI)";
  s.summary = "two solenoids in series, vertical axis, seed lead compensator on the nonlinear plant";
  s.source = "seed 002 (Sorour) section 2.4.1, eqs. (2.31)-(2.46), compensator (4.3.1)";
  s.build = &build_vertical;
  s.params = coil_params(true);
  s.params.push_back({.name = "set_point", .unit = "mm", .si_unit = "m", .si_per_unit = 1e-3,
                      .default_value = 10.0, .min = 0.0, .max = 1e3, .min_exclusive = true,
                      .help = "equilibrium gap x_ve (seed: 10 mm)"});
  s.params.push_back({.name = "capture_gap", .unit = "mm", .si_unit = "m", .si_per_unit = 1e-3,
                      .default_value = 1.0, .min = 0.0, .max = 1e3, .min_exclusive = true,
                      .help = "gap below which a run ends as captured (ASSUMED)"});
  s.params.push_back({.name = "escape_gap", .unit = "mm", .si_unit = "m", .si_per_unit = 1e-3,
                      .default_value = 0.0, .min = 0.0, .max = 1e4,
                      .help = "optional distance cut: gap above which a run ends as escaped; 0 = "
                              "off (default: escaped only beyond the coil's reach with a bounded drive)"});
  for (auto& q : em::lead_params(4690.0, 34.71, 354.44, "seed 002 section 4.3.1")) s.params.push_back(q);
  for (auto& q : em::drive_params()) s.params.push_back(q);
  s.default_scan_step = 1e-4;
  s.default_scan_max = 25e-3;
  s.default_tol = 1e-5;
  s.assumptions = {{"capture_gap", {0.8, 1.2}}, {"escape_gap", {2.0}, true}};
  return s;
}

ModelSpec make_horizontal() {
  ModelSpec s;
  s.name = "em2d-horizontal";
  s.states = em::lead_states();
  s.gain_names = {"lead_gain", "lead_zero", "lead_pole"};
  s.gain_help = "the lead compensator k (s + z)/(s + p): k in V/m, z and p in 1/s (SI)";
  s.summary = "two solenoids, horizontal axis: coil 1 at constant current, coil 2 driven, seed lead compensator";
  s.source = "seed 002 (Sorour) section 2.4.2, eqs. (2.47)-(2.75) with the force signs corrected, compensator (4.3.2)";
  s.build = &build_horizontal;
  s.params = coil_params(false);
  s.params.push_back({.name = "set_point", .unit = "mm", .si_unit = "m", .si_per_unit = 1e-3,
                      .default_value = 10.0, .min = 0.0, .max = 1e3, .min_exclusive = true,
                      .help = "equilibrium position x_he measured from coil 1 (seed: 10 mm)"});
  s.params.push_back({.name = "gap_b", .unit = "mm", .si_unit = "m", .si_per_unit = 1e-3,
                      .default_value = 40.0, .min = 0.0, .max = 1e4, .min_exclusive = true,
                      .help = "horizontal distance b between the solenoids (seed: 40 mm)"});
  s.params.push_back({.name = "fixed_current", .unit = "A", .si_unit = "A",
                      .default_value = 0.24467655, .min = 0.0, .max = 1e3, .min_exclusive = true,
                      .help = "constant current I_hc of solenoid 1 (seed: 0.24467655 A)"});
  s.params.push_back({.name = "capture_gap", .unit = "mm", .si_unit = "m", .si_per_unit = 1e-3,
                      .default_value = 1.0, .min = 0.0, .max = 1e3, .min_exclusive = true,
                      .help = "within this of either coil a run ends as captured (ASSUMED)"});
  {
    s.params.push_back({.name = "force_signs", .kind = K::text, .default_text = "attracting",
                        .help = "attracting: both coils pull the ball (physical); printed: the signs of the "
                        "seed's (2.60), both coils pushing (SEED SLIP, for comparison)",
                        .sweepable = false});
  }
  for (auto& q : em::lead_params(10590.0, 24.0, 360.0, "seed 002 section 4.3.2")) s.params.push_back(q);
  for (auto& q : em::drive_params()) s.params.push_back(q);
  s.default_scan_step = 1e-4;
  s.default_scan_max = 30e-3;
  s.default_tol = 1e-5;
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
