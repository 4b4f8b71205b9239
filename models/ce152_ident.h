// Static identification of the CE152 model, seed 003 §4.2, eq. (29): choose
// p = (L0, l_c, r_c) minimising the STD of the acceleration mismatch over steady states
// (u_n, y_n):
//   STD(p) = sqrt( 1/(N−1) Σ_j ( g − (1/2m) i_j² ∂L/∂x(x_j; p) )² ),        (29a)
//   i_j = k_A u_j (29c),  x_j = (y_j − b)/a (29d),  L = L1 + L0 f²(x; l_c, r_c) (29e)
// so (1/2m) i² ∂L/∂x = (L0/m) f f′ i² (L1 drops out). Pure numerics, no files.
//
// Method: Levenberg–Marquardt on the N residuals in the scaled unknowns (L0 [mH], l_c [mm],
// r_c [mm]), exact Jacobian by forward AD, L0 started from its closed-form least-squares
// value for the starting (l_c, r_c). The result carries the Gauss–Newton covariance
// σ̂² (JᵀJ)⁻¹ (σ̂² = SSR/(N − 3)), the standard errors and the correlation matrix.
//
// The paper's 24 measurements are not published; synthesize_steady_states() generates them
// from the model (the same protocol: 12 positions evenly between 10 % and 90 % of the
// pad–coil distance, visited up and down) with Gaussian noise on both voltages.
#pragma once
#include <cstdint>
#include <vector>

#include "models/ce152.h"

namespace roasweep::ce152 {

struct SteadyState {
  double u_v = 0;  // control voltage u_n
  double y_v = 0;  // sensor voltage y_n
};

struct StaticModel {
  double mass_kg = 0.00828;        // Table 3
  double g_m_per_s2 = 9.81;
  double k_A_a_per_v = 100.0 / 337.0;  // k_a/R_L of Table 2 (Table 3 prints 0.287, see ce152.h)
  double a_v_per_m = 842.4561;     // Table 1
  double b_v = 4.830;
};

struct CoilParams {
  double l0_h = 0;
  double coil_length_m = 0;
  double coil_radius_m = 0;
};

struct IdentResult {
  CoilParams p;
  double std_m_per_s2 = 0;   // (29a) at the optimum
  int iterations = 0;
  bool converged = false;
  Vec3 std_error;            // standard errors of (L0 [H], l_c [m], r_c [m])
  Mat3 correlation;
};

// (29a).
double mismatch_std(const std::vector<SteadyState>& data, const StaticModel& m, const CoilParams& p);

IdentResult identify_static(const std::vector<SteadyState>& data, const StaticModel& m,
                            const CoilParams& start, int max_iterations = 200);

struct SynthesisOptions {
  int positions = 12;               // per direction (up and down): 2 × 12 = 24
  double from_fraction = 0.1, to_fraction = 0.9;  // of the pad–coil distance
  double x_min_m = -0.0057;         // Table 1
  double noise_u_v = 0.0;           // standard deviation of the noise on u_n
  double noise_y_v = 0.0;           // and on y_n
  std::uint64_t seed = 1;
};

std::vector<SteadyState> synthesize_steady_states(const StaticModel& m, const CoilParams& truth,
                                                  const SynthesisOptions& opt);

}  // namespace roasweep::ce152
