// The closed-loop interface: the seam between engine/ (numerics) and models/ (plants and
// controllers), see docs/architecture.md. A ClosedLoop is a plant with its controller
// substituted: an autonomous ODE  dx/dt = f(x)  with stop conditions, a convergence test
// and a map from a scalar displacement along the ROA' line to an initial state.
//
// Thread-safety contract: a ClosedLoop is immutable once built; every method is const and
// free of side effects, so one instance may be shared by any number of threads. All
// mutable solver state lives in the Integrator that runs it.
#pragma once
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "engine/outcome.h"

namespace roasweep {

// One root function g_i(x) watched by the integrator.
struct EventSpec {
  enum class Action {
    stop,     // the run ends with `outcome` when g_i crosses zero in `direction`
    restart,  // a kink of f (e.g. a saturation corner): stop there exactly, restart the
              // multistep method from that point, continue
  };
  std::string name;
  Action action = Action::stop;
  Outcome outcome = Outcome::diverged;  // used when action == stop
  int direction = 0;                    // +1: g rising through 0, -1: falling, 0: both
  // Sign of g on the valid side of a stop surface (+1, −1; 0: not stated). A run whose
  // initial state is already on the other side (or on the surface) ends at t = 0 with
  // `outcome`, without integrating: e.g. a displacement that starts inside the magnet.
  int inside = 0;
};

// A proven inner part of ROA' along the line: every displacement in [−low, high] converges
// (docs/models.md, "Certified inner intervals"). Proven, not simulated: it depends on no
// stop threshold, tolerance or horizon. The ROA' search may start its outward scans at
// `low` / `high` and count scan points inside as converged without simulating them.
struct CertifiedInterval {
  double low = 0.0;   // SI units of the line, ≥ 0
  double high = 0.0;  // SI units of the line, ≥ 0
  std::string proof;  // one line: what was proven and how
  long boxes = 0;     // boxes of the interval-arithmetic cover(s) in the final proofs (0: none)
  double level_low = 0.0, level_high = 0.0;  // Lyapunov levels c of the two sides
};

class ClosedLoop {
 public:
  virtual ~ClosedLoop() = default;

  virtual int dim() const = 0;
  // dx/dt = f(x). Must not allocate: it runs millions of times.
  virtual void rhs(const double* x, double* dxdt) const = 0;
  // Exact Jacobian df/dx, column-major dim×dim, if the model provides one.
  virtual bool has_jacobian() const { return false; }
  virtual void jacobian(const double* x, double* jac_col_major) const;

  virtual std::span<const EventSpec> events() const = 0;
  virtual void event_functions(const double* x, double* g) const = 0;

  // True when x lies inside the model's stated neighbourhood of the equilibrium from which
  // convergence is certain (describe_convergence() states it).
  virtual bool converged(const double* x) const = 0;
  virtual std::string describe_convergence() const = 0;

  // Initial state for a displacement along the ROA' line (SI units of the line's axis).
  virtual void initial_state(double displacement, double* x0) const = 0;

  // Norm used for the settling time; default: Euclidean norm of the state.
  virtual double settling_norm(const double* x) const;

  // Per-component scale of the absolute tolerance (default 1 for every component).
  virtual void abs_tol_scale(double* scale) const;

  // Fastest time scale of the linearisation at the equilibrium (1/s), used to choose
  // between a stiff and a non-stiff method.
  virtual double stiffness_hint() const = 0;

  // A certified inner interval of ROA', when the model can prove one for this loop; none by
  // default. Deterministic and thread-safe (models compute it once, lazily, under
  // std::call_once); a few milliseconds, so it may be asked for every loop of a β search.
  virtual std::optional<CertifiedInterval> certified_interval() const { return std::nullopt; }

  // Named signals along a trajectory, for `roasweep simulate --out`.
  virtual std::vector<std::string> state_names() const;
  virtual std::vector<std::string> signal_names() const { return {}; }
  virtual void signals(const double* /*x*/, double* /*out*/) const {}
};

}  // namespace roasweep
