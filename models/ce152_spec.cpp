// Seed 003's registry entry (models/ce152.h): the state table, the parameter rows and the
// System that closes the loop per tuning; the plant and its loops are in ce152.cpp.
#include "models/ce152.h"

#include "engine/error.h"
#include "engine/text.h"
#include "models/ce152_certificate.h"
#include "models/ce152_design.h"

namespace roasweep::ce152 {

const std::vector<StateSpec>& states() {
  static const std::vector<StateSpec> s = {
      {"x", "m", "ball position (distance from the coil, (21))", {}},
      {"v_x", "m/s", "ball velocity dx/dt", {"v"}},
      {"i", "A", "coil current", {}},
  };
  return s;
}

namespace {

class Ce152System final : public System {
 public:
  Ce152System(Plant plant, bool fl) : plant_(std::move(plant)), fl_(fl) {}
  std::vector<double> derived() const override {
    const Params& p = plant_.p;
    return {p.set_point_m, p.sensor_gain_v_per_m * p.set_point_m + p.sensor_offset_v, plant_.i_e, plant_.u_e,
            p.load_resistance_ohm(), plant_.a1};
  }
  std::shared_ptr<const ClosedLoop> close(double rho) const override {
    if (fl_) return std::make_shared<FlLqrLoop>(plant_, lqr_gain(plant_, rho));
    return std::make_shared<LqrLoop>(plant_, lqr_gain(plant_, rho));
  }
  std::vector<double> gains(double rho) const override {
    const RowVec3 K = lqr_gain(plant_, rho);
    return {K(0), K(1), K(2)};
  }
  // The LQR weights as a design space (models/ce152_design.h, docs/design.md).
  std::shared_ptr<const ClosedLoop> close_gains(const std::vector<double>& k) const override {
    const RowVec3 K = checked_gains(plant_, k);
    if (fl_) return std::make_shared<FlLqrLoop>(plant_, K);
    return std::make_shared<LqrLoop>(plant_, K);
  }
  std::optional<DesignSpace> design_space(double rho) const override { return ce152::design_space(rho); }
  std::vector<double> design_gains(const std::vector<double>& z) const override {
    return ce152::design_gains(plant_, z);
  }

 private:
  Plant plant_;
  bool fl_ = false;
};

// The model's text input: which control law.
struct Law {
  std::string controller = "lqr";
};

std::unique_ptr<System> build(const ParamValues& v, const DataSource&) {
  const Params p = params_from<Params>(spec().params, v);
  if (!(p.u_min_v < p.u_max_v)) throw InputError("ce152: u_min must be below u_max");
  const std::string ctl = params_from<Law>(spec().params, v).controller;
  if (ctl != "lqr" && ctl != "fl")
    throw InputError("ce152: controller '" + ctl + "' is unknown (lqr: plain LQR; fl: LQR gain through exact feedback linearisation)");
  return std::make_unique<Ce152System>(make_plant(p), ctl == "fl");
}

ModelSpec make_spec() {
  ModelSpec s;
  s.name = "ce152";
  s.states = states();
  s.derived = {{"x_e", "m", "set position (from the coil's lower edge, up positive)", 1e3, "mm"},
               {"y_e", "V", "sensor voltage at the set position, (26d)", 1.0, "V"},
               {"i_e", "A", "equilibrium current, (27a)", 1.0, "A"},
               {"u_e", "V", "equilibrium control voltage R_L i_e/k_a", 1.0, "V"},
               {"R_L", "ohm", "R + R_s (1 + k_a k_s), (21b)", 1.0, "ohm"},
               {"a1", "1/s^2", "d(vdot)/dx at the equilibrium", 1.0, "1/s^2"}};
  s.summary = "CE152 solenoid levitation (first-principle model), LQR on the linearisation, optionally through exact feedback linearisation";
  s.source = "seed 003 (Dusek et al. 2023), eqs. (21), (25)-(27), Tables 1-4 (MerStat00)";
  s.build = &build;
  s.gain_names = {"k_x", "k_v", "k_i"};
  s.gain_help = "LQR gains of u = u_e - (k_x dx + k_v dv + k_i di) in SI units (k_x V/m, k_v V s/m, k_i V/A)";
  s.tuning = TuningSpec{.name = "rho", .default_fixed = 1e-6, .min = 0.0, .max = 1e10,
                        .help = "input weight rho of the LQR cost  int dx^2 + rho du^2 dt  [m^2/V^2]"};
  using namespace units;
  s.params = {
      not_swept(param("controller", &Law::controller,
                      "lqr: u = u_e - K dx (LQR on the linearisation); fl: the same LQR gain through exact "
                      "feedback linearisation")),
      param("set_position", &Params::set_point_m, mm, {-1e3, 0.0},
            "set position x_e from the coil's lower edge, up positive, in (x_min, 0) (ASSUMED default: mid-range)"),
      param("mass", &Params::mass_kg, gram, {0.0, 1e6, true}, "ball mass m (Table 3: 8.28 g)"),
      param("gravity", &Params::g_m_per_s2, m_per_s2, {0.0, 1e3, true}, "gravitational acceleration g (Table 3: 9.81)"),
      param("l0", &Params::l0_h, {"mH", "H", 1e-3}, {0.0, 1e6, true},
            "dynamic coil inductance L0 (Table 4 MerStat00: 3.300 mH)"),
      param("coil_length", &Params::coil_length_m, mm, {0.0, 1e4, true},
            "coil length l_c (Table 4 MerStat00: 79.21 mm)"),
      param("coil_radius", &Params::coil_radius_m, mm, {0.0, 1e4, true},
            "coil radius r_c (Table 4 MerStat00: 5.973 mm)"),
      param("drag", &Params::drag_kg_per_m, {"kg/m", "kg/m"}, {0.0, 1e3},
            "quadratic drag coefficient k_x of (26b) (not given in the paper: default 0)"),
      param("amp_gain", &Params::amp_gain, dimensionless, {0.0, 1e6, true}, "amplifier gain k_a (Table 2: 100)"),
      param("amp_loop_gain", &Params::loop_gain, dimensionless, {0.0, 1e6},
            "amplifier closed-loop gain k_s (Table 2: 13.33)"),
      param("sense_resistance", &Params::sense_resistance_ohm, ohm, {0.0, 1e6},
            "amplifier sense resistance R_s (Table 2: 0.25 ohm)"),
      param("coil_resistance", &Params::coil_resistance_ohm, ohm, {0.0, 1e6}, "coil resistance R (Table 2: 3.5 ohm)"),
      param("l1", &Params::l1_h, henry, {0.0, 1e3, true}, "static coil inductance L1 = L_inf (Table 2: 0.03 H)"),
      param("x_min", &Params::x_min_m, mm, {-1e3, 0.0, true},
            "lowest ball position -(D - d): the ball on the pad (Table 1: -5.7 mm)"),
      unset(param("u_max", &Params::u_max_v, volt, {},
                  "upper limit of the amplifier control voltage; unset: unlimited (not given in the paper)")),
      unset(param("u_min", &Params::u_min_v, volt, {}, "lower limit of the amplifier control voltage; unset: unlimited")),
  };
  s.default_scan_step = 5e-5;
  s.default_scan_max = 6e-3;
  s.default_tol = 5e-6;
  return s;
}

}  // namespace

const ModelSpec& spec() {
  static const ModelSpec s = make_spec();
  return s;
}

}  // namespace roasweep::ce152
