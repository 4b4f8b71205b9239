#include "models/em1d.h"

#include <cmath>

namespace roasweep::em1d {

em::Plant make_plant(const Params& p) {
  em::Plant pl;
  pl.s0_m_per_s2 = p.g_m_per_s2;
  pl.cB_m3_per_s2_a2 = -p.coil_constant_n_m2_per_a2 / p.mass_kg;
  pl.pB_m = 0.0;
  pl.resistance_ohm = p.resistance_ohm;
  pl.inductance_h = p.inductance_h;
  pl.set_point_m = p.set_point_m;
  pl.set_gap_stops(p.capture_gap_m, p.escape_gap_m);
  pl.equilibrate("em1d");
  return pl;
}

namespace {

std::unique_ptr<System> build(const ParamValues& v, const DataSource&) {
  const std::vector<Setting>& rows = spec().params;
  return em::make_system(make_plant(params_from<Params>(rows, v)), params_from<em::Lead>(rows, v),
                         em::read_drive(rows, v));
}

ModelSpec make_spec() {
  ModelSpec s = em::lead_model_spec(
      "em1d", "electromagnet levitating a ball (1-D), lead compensator on the nonlinear plant",
      "seed 002 (Sorour) section 2.3, eqs. (2.6)-(2.19); compensator of section 4.3.1 rescaled", &build);
  using namespace units;
  s.params = {
      param("set_point", &Params::set_point_m, mm, {0.0, 1e3, true},
            "equilibrium gap x_e between magnet and ball (seed: 10 mm)"),
      param("mass", &Params::mass_kg, gram, {0.0, 1e6, true}, "ball mass m (seed: 8.4 g)"),
      param("coil_constant", &Params::coil_constant_n_m2_per_a2, coil_constant, {0.0, 1.0, true},
            "coil constant K_c of f_m = K_c i^2/x^2, eq. (2.2) (seed: 68.823e-6)"),
      param("resistance", &Params::resistance_ohm, ohm, {0.0, 1e6, true}, "coil resistance R (seed: 3.5 ohm)"),
      param("inductance", &Params::inductance_h, henry, {0.0, 1e3, true}, "coil inductance L (seed: 0.01 H)"),
      param("gravity", &Params::g_m_per_s2, m_per_s2, {0.0, 1e3, true}, "gravitational acceleration g (seed: 9.81)"),
      param("capture_gap", &Params::capture_gap_m, mm, {0.0, 1e3, true},
            "gap below which a run ends as captured (ASSUMED; the seed gives no geometry)"),
      param("escape_gap", &Params::escape_gap_m, mm, {0.0, 1e4},
            "optional distance cut: gap above which a run ends as escaped; 0 = off (default: "
            "escaped only beyond the coil's reach with a bounded drive)"),
  };
  em::add_lead_rows(s, {4690.0 / std::sqrt(2.0), 34.71, 354.44},
                    "default: seed 002 (4.3.1) gain 4690 scaled by 1/sqrt(2), RECONSTRUCTED", 25e-3);
  s.assumptions = {{"capture_gap", {0.8, 1.2}}, {"escape_gap", {2.0}, true}};
  return s;
}

}  // namespace

const ModelSpec& spec() {
  static const ModelSpec s = make_spec();
  return s;
}

}  // namespace roasweep::em1d
