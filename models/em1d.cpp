#include "models/em1d.h"

#include <cmath>
#include <limits>

#include "engine/error.h"

namespace roasweep::em1d {

em::Plant make_plant(const Params& p) {
  if (p.escape_gap_m > 0 && !(p.capture_gap_m < p.escape_gap_m))
    throw InputError("capture_gap must be below escape_gap");
  em::Plant pl;
  pl.s0_m_per_s2 = p.g_m_per_s2;
  pl.cB_m3_per_s2_a2 = -p.coil_constant_n_m2_per_a2 / p.mass_kg;
  pl.pB_m = 0.0;
  pl.resistance_ohm = p.resistance_ohm;
  pl.inductance_h = p.inductance_h;
  pl.set_point_m = p.set_point_m;
  pl.x_low_m = p.capture_gap_m;
  pl.x_high_m = p.escape_gap_m > 0 ? p.escape_gap_m : std::numeric_limits<double>::infinity();
  pl.low_name = "captured: gap < capture_gap";
  pl.high_name = "escaped: gap > escape_gap (distance cut)";
  pl.high_threshold = true;
  pl.equilibrate("em1d");
  return pl;
}

namespace {

std::unique_ptr<System> build(const ParamValues& v, const DataSource&) {
  Params p;
  p.set_point_m = v.number("set_point");
  p.mass_kg = v.number("mass");
  p.coil_constant_n_m2_per_a2 = v.number("coil_constant");
  p.resistance_ohm = v.number("resistance");
  p.inductance_h = v.number("inductance");
  p.g_m_per_s2 = v.number("gravity");
  p.capture_gap_m = v.number("capture_gap");
  p.escape_gap_m = v.number("escape_gap");
  return em::make_system(make_plant(p), em::read_lead(v), em::read_drive(v));
}

ModelSpec make_spec() {
  ModelSpec s;
  s.name = "em1d";
  s.states = em::lead_states();
  s.gain_names = {"lead_gain", "lead_zero", "lead_pole"};
  s.gain_help = "the lead compensator k (s + z)/(s + p): k in V/m, z and p in 1/s (SI)";
  s.summary = "electromagnet levitating a ball (1-D), lead compensator on the nonlinear plant";
  s.source = "seed 002 (Sorour) section 2.3, eqs. (2.6)-(2.19); compensator of section 4.3.1 rescaled";
  s.build = &build;
  s.params = {
      {.name = "set_point", .unit = "mm", .si_unit = "m", .si_per_unit = 1e-3,
       .default_value = 10.0, .min = 0.0, .max = 1e3, .min_exclusive = true,
       .help = "equilibrium gap x_e between magnet and ball (seed: 10 mm)"},
      {.name = "mass", .unit = "g", .si_unit = "kg", .si_per_unit = 1e-3, .default_value = 8.4,
       .min = 0.0, .max = 1e6, .min_exclusive = true, .help = "ball mass m (seed: 8.4 g)"},
      {.name = "coil_constant", .unit = "N*m^2/A^2", .si_unit = "N*m^2/A^2",
       .default_value = 68.823e-6, .min = 0.0, .max = 1.0, .min_exclusive = true,
       .help = "coil constant K_c of f_m = K_c i^2/x^2, eq. (2.2) (seed: 68.823e-6)"},
      {.name = "resistance", .unit = "ohm", .si_unit = "ohm", .default_value = 3.5, .min = 0.0,
       .max = 1e6, .min_exclusive = true, .help = "coil resistance R (seed: 3.5 ohm)"},
      {.name = "inductance", .unit = "H", .si_unit = "H", .default_value = 0.01, .min = 0.0,
       .max = 1e3, .min_exclusive = true, .help = "coil inductance L (seed: 0.01 H)"},
      {.name = "gravity", .unit = "m/s^2", .si_unit = "m/s^2", .default_value = 9.81, .min = 0.0,
       .max = 1e3, .min_exclusive = true, .help = "gravitational acceleration g (seed: 9.81)"},
      {.name = "capture_gap", .unit = "mm", .si_unit = "m", .si_per_unit = 1e-3,
       .default_value = 1.0, .min = 0.0, .max = 1e3, .min_exclusive = true,
       .help = "gap below which a run ends as captured (ASSUMED; the seed gives no geometry)"},
      {.name = "escape_gap", .unit = "mm", .si_unit = "m", .si_per_unit = 1e-3,
       .default_value = 0.0, .min = 0.0, .max = 1e4,
       .help = "optional distance cut: gap above which a run ends as escaped; 0 = off (default: "
               "escaped only beyond the coil's reach with a bounded drive)"},
  };
  for (auto& q : em::lead_params(4690.0 / std::sqrt(2.0), 34.71, 354.44,
                                 "default: seed 002 (4.3.1) gain 4690 scaled by 1/sqrt(2), RECONSTRUCTED"))
    s.params.push_back(q);
  for (auto& q : em::drive_params()) s.params.push_back(q);
  s.default_scan_step = 1e-4;
  s.default_scan_max = 25e-3;
  s.default_tol = 1e-5;
  s.assumptions = {{"capture_gap", {0.8, 1.2}}, {"escape_gap", {2.0}, true}};
  return s;
}

}  // namespace

const ModelSpec& spec() {
  static const ModelSpec s = make_spec();
  return s;
}

}  // namespace roasweep::em1d
