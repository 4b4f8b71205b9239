// Seed 000's closed loop (the model: models/pm_levitation.h): the plant of
// models/pm_plant.h under the controller u = mu(s) of (9)-(11).
#pragma once
#include <array>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "engine/closed_loop.h"
#include "engine/linalg.h"
#include "models/model.h"
#include "models/pm_plant.h"

namespace roasweep::pm {

// The state of the closed loop (5): (x, v_x, y, v_y), ball and magnet.
const std::vector<StateSpec>& states();

class PmClosedLoop final : public ClosedLoop {
 public:
  PmClosedLoop(const Plant& plant, const RowVec4& K, bool printed_sign_of_eq10 = false);

  int dim() const override { return 4; }
  void rhs(const double* s, double* ds) const override;
  bool has_jacobian() const override { return true; }
  void jacobian(const double* s, double* J) const override;
  std::span<const EventSpec> events() const override { return events_; }
  void event_functions(const double* s, double* g) const override;
  void reset_state(int event_index, double* s) const override;
  bool converged(const double* s) const override;
  std::string describe_convergence() const override;
  std::string describe_valid_range() const override;
  void initial_state(double x0, double* s) const override;
  double stiffness_hint() const override { return stiffness_; }
  std::vector<std::string> state_names() const override { return state_names_of(states()); }
  // The equilibrium of (5) is s = 0 (x, y measured from it).
  void equilibrium_state(double* s) const override;
  std::vector<std::string> state_units() const override { return state_units_of(states()); }
  std::vector<std::string> signal_names() const override { return {"u", "w", "xi"}; }
  void signals(const double* s, double* out) const override;
  // Certified inner interval (models/pm_certificate.h), computed on the first call; none for
  // the printed sign of (10), whose loop is not exactly linear.
  std::optional<CertifiedInterval> certified_interval() const override;
  // Extended by validated integration of the saturated loop (FlCertifier::extend, defined in
  // models/pm_certificate.cpp); cached for the last budget asked.
  std::optional<CertifiedInterval> certified_interval_extended(long max_steps) const override;
  // With the invariant ellipsoids of the saturated loop among the candidates
  // (FlCertifier::set_saturated, models/pm_certificate_sat.cpp), extended when max_steps > 0;
  // cached for the last budget asked.
  std::optional<CertifiedInterval> certified_interval_saturated(long max_steps) const override;
  std::optional<CertifiedInterval> certified_interval_corner(long max_steps) const override;

  // Feedback-linearising coordinates (9): (x, v_x, ỹ, ṽ_y).
  Vec4 fl_coordinates(const double* s) const;
  double control(const double* s) const;           // u of (10)
  double saturation_argument(const double* s) const;  // ξ
  const Plant& plant() const { return plant_; }
  const RowVec4& gains() const { return K_; }
  Mat4 closed_loop_matrix() const;  // A − BK of (6)
  // Distances beyond which the escape criteria hold (see the .cpp): the ball's terminal
  // speed exceeds S there (∞ when g ≤ σS: the servo outruns the ball everywhere), and the
  // magnet's pull is below gravity there.
  double escape_speed_distance() const { return w_speed_; }
  double reach_distance() const { return w_reach_; }

  template <class T>
  void rhs_t(const T* s, T* ds) const;

 private:
  template <class T>
  T control_t(const T* s, T& xi) const;
  // The same with F_m/m and its first two derivatives at w = x − y + d already evaluated
  // (the right-hand side needs them too: one magnet evaluation per call, not two).
  template <class T>
  T control_t(const T* s, const T* f, T& xi) const;

  Plant plant_;
  RowVec4 K_;
  bool printed_sign_;
  double sat_limit_;  // αS
  enum class Ev { capture, escape_speed, escape_reach, escape_cut, sat_hi, sat_lo, travel_hi,
                  travel_lo, below_data, above_data, stop_hi, stop_lo };
  std::vector<EventSpec> events_;
  std::vector<Ev> kinds_;  // kinds_[i] is the criterion of events_[i]
  double w_speed_ = 0.0;   // escape_speed_distance()
  double w_reach_ = 0.0;   // reach_distance()
  Mat4 lyap_P_;       // Lyapunov matrix of A − BK, for the convergence neighbourhood
  double lyap_level_ = 0.0;
  double stiffness_ = 0.0;
  mutable std::once_flag cert_once_;
  mutable std::optional<CertifiedInterval> cert_;
  mutable std::mutex ext_mutex_;
  mutable long ext_steps_ = -1;  // budget of ext_ (−1: none computed)
  mutable std::optional<CertifiedInterval> ext_;
  mutable long sat_steps_ = -1;  // budget of sat_ (−1: none computed)
  mutable std::optional<CertifiedInterval> sat_;
  mutable long corner_steps_ = -1;  // budget of corner_ (−1: none computed)
  mutable std::optional<CertifiedInterval> corner_;
};

}  // namespace roasweep::pm
