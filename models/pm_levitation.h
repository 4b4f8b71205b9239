// Seed 000 (Shariatmadari & Komaee): a magnetic ball levitated under a permanent magnet
// that a slew-rate-limited linear servomotor moves along its axis, stabilised by LQR on
// the approximate linearisation plus exact feedback linearisation.
//
// State s = (x, v_x, y, v_y) [m, m/s, m, m/s]: x ball displacement from the equilibrium
// (positive away from the magnet), y servo rod position (positive towards the ball).
//   (5a) ẋ = v_x
//   (5b) v̇_x = −σ v_x + a(x − y)
//   (5c) ẏ = v_y
//   (5d) v̇_y = −α v_y + sat(ξ; αS),   ξ = −(2ζω_n − α) v_y − ω_n² y + ω_n² u
// with (4) a(z) = g − F_m(z + d)/m, σ = (9/2) η/(ρ_m r²), and (1)
//   F_m(w)/m = k · χ/(1+χ/3) · 1/(2ρμ0) · (−d B²/dw),  1/B²(w) ≈ polynomial p(w),
// so F_m/m = k C p′/p² with C = χ/(1+χ/3)/(2ρμ0); d solves F_m(d)/m = g.
//
// Controller: u = μ(s) of (9)–(11): ũ = −K (x, v_x, ỹ, ṽ_y) with K the cross-term LQR gain
// for the linearisation (6) and cost (8); ỹ, ṽ_y from (9a)–(9b); u from (10).
// NOTE on (10): the last term of (10) as printed, −(1/ω_n²)(a″/a′)(v_x − v_y)², has the
// wrong sign; differentiating (9b) along (5) gives +(1/ω_n²)(a″/a′)(v_x − v_y)². Only with
// the + sign is the feedback-linearised dynamics exactly (6) (tests/test_pm_model.cpp checks
// both: the printed sign leaves an O((v_x−v_y)²) error). We implement the corrected law.
#pragma once
#include "models/model.h"
#include "models/pm_closed_loop.h"
#include "models/pm_plant.h"

namespace roasweep::pm {

// Registry entry.
const ModelSpec& spec();

}  // namespace roasweep::pm
