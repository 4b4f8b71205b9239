// Seed 002 §2.4: two solenoids at distance b apart, a ball levitated below them.
//
// "em2d-vertical" (§2.4.1): both coils in series at one current i (second possibility),
// angles φ1 = φ2 = 90° (2.26)–(2.27):
//   (2.31) ẍ_v = g − i²(K_c1 + K_c2)/(m x_v²),   (2.33) di/dt = (−(R1+R2) i + v)/(L1+L2)
//   (2.36) i_e = sqrt(m g/(K_c1+K_c2)) x_ve,  (2.37) v_e = (R1+R2) i_e
//   (2.45) A = [0 1 0; 1962 0 −80.1875; 0 0 −350], B = (0, 0, 50)
//   seed numbers at x_ve = 0.01 m: i_e = 0.244677 A, v_e = 1.712736 V;
//   lead compensator (§4.3.1) C_v = 4690 (s + 34.71)/(s + 354.44).
//
// "em2d-horizontal" (§2.4.2): coil 1 (at x_h = 0) at the constant current I_hc, coil 2 (at
// x_h = b) driven, cos φ ≈ 1. PHYSICALLY CONSISTENT form (both coils attract the ball):
//   ẍ_h = −I_hc² K_c1/(m x_h²) + i² K_c2/(m (b − x_h)²),   (2.61) di/dt = (−R2 i + v)/L2
//   (2.65) i_e = (b − x_he) I_hc/x_he · sqrt(K_c1/K_c2),  (2.66) v_e = R2 i_e
//   seed numbers (b = 0.04 m, x_he = 0.01 m, I_hc = 0.24467655 A): i_e = 0.734030 A,
//   v_e = 2.569104 V; lead compensator (§4.3.2) C_h = 10590 (s + 24)/(s + 360).
// SEED SLIP: (2.60) as printed has both signs reversed (each coil pushes the ball away),
// and its A (2.74) uses a1 = 654 s⁻² = |−981 + 327|, which is the derivative of neither
// form; with both coils attracting a1 = 2I_hc²K_c1/(m x³) + 2i_e²K_c2/(m(b−x)³)
// = 981 + 327 = 1308 s⁻² (poles ±36.2 1/s, the "positive pole (36)" of the seed's text) and
// a3 = +2 i_e K_c2/(m (b−x)²) = +13.3646. We simulate the physical plant with the printed
// compensator (polarity chosen for negative feedback); tests/test_em2d.cpp documents
// both the printed design numbers and what the compensator does on the physical plant.
#pragma once
#include "models/em_lead.h"

namespace roasweep::em2d {

struct Coils {
  double coil_constant_1_n_m2_per_a2 = 68.823e-6;  // K_c1 (seed prints "6.8.823e-6")
  double coil_constant_2_n_m2_per_a2 = 68.823e-6;  // K_c2
  double resistance_1_ohm = 3.5, resistance_2_ohm = 3.5;
  double inductance_1_h = 0.01, inductance_2_h = 0.01;
  double mass_kg = 8.4 * 1e-3;  // 8.4 g, as a user types it (bit for bit)
  double g_m_per_s2 = 9.81;
};

struct VerticalParams {
  Coils coils;
  double set_point_m = 0.01;
  double capture_gap_m = 1e-3;  // ASSUMED
  double escape_gap_m = 0.0;    // optional distance cut (0 = off)
};

struct HorizontalParams {
  Coils coils;
  double set_point_m = 0.01;         // x_he, from coil 1
  double gap_b_m = 0.04;             // b
  double fixed_current_a = 0.24467655;  // I_hc = the vertical i_e (seed §2.4.2)
  double capture_gap_m = 1e-3;       // ASSUMED: within this of either coil: captured
  // false: both coils attract (physical, default); true: the signs of (2.60) as printed
  // (both coils push the ball away), to show what the printed model would do.
  bool printed_force_signs = false;
};

em::Plant make_vertical_plant(const VerticalParams& p);
em::Plant make_horizontal_plant(const HorizontalParams& p);

const ModelSpec& vertical_spec();
const ModelSpec& horizontal_spec();

}  // namespace roasweep::em2d
