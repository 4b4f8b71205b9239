// Seed 002 §2.3: one electromagnet levitating a steel ball below it ("em1d").
//
//   (2.6)  ẍ = g − K_c i²/(m x²)          x: gap between magnet and ball [m], down positive
//   (2.7)  di/dt = −(R/L) i + v/L
//   (2.9)  i_e = sqrt(m g/K_c) x_e,  (2.10) v_e = R i_e
//   (2.18) A = [0 1 0; 2K_c i_e²/(m x_e³) 0 −2K_c i_e/(m x_e²); 0 0 −R/L], B = (0, 0, 1/L)
// Seed numbers (R = 3.5 Ω, m = 8.4 g, K_c = 68.823e−6 N·m²/A², L = 0.01 H, g = 9.81 m/s²,
// x_e = 0.01 m): i_e = 0.346025 A, v_e = 1.211087 V, A = [0 1 0; 1962 0 −56.7011; 0 0 −350],
// open-loop poles −350, ±44.2945 1/s, controllability rank 3.
//
// The seed designs no compensator for the 1-D system. Default controller (RECONSTRUCTED):
// the seed's vertical lead compensator (§4.3.1) with its gain scaled by the input gains,
// k = 4690 · (4009.37/5670.1) = 4690/√2 V/m, z = 34.71, p = 354.44 1/s: the 1-D plant is the
// vertical plant with the voltage scaled by √2 (K → 2K, R → 2R, L → 2L, i → i/√2), so this
// loop has exactly the closed-loop poles (4.10) and the same position trajectories.
#pragma once
#include "models/em_lead.h"

namespace roasweep::em1d {

struct Params {
  double set_point_m = 0.01;
  double mass_kg = 8.4 * 1e-3;  // 8.4 g, as a user types it (bit for bit)
  double coil_constant_n_m2_per_a2 = 68.823e-6;
  double resistance_ohm = 3.5;
  double inductance_h = 0.01;
  double g_m_per_s2 = 9.81;
  double capture_gap_m = 1e-3;   // ASSUMED: gap below which the ball is held by the magnet
  double escape_gap_m = 0.0;     // optional distance cut (0 = off); escape is proven instead
};

em::Plant make_plant(const Params& p);
const ModelSpec& spec();

}  // namespace roasweep::em1d
