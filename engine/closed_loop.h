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
    mark,     // the run left the model's valid range (e.g. the range of its fitted data)
              // when g_i crosses zero in `direction`: recorded in RunResult::
              // left_valid_range, the run continues unchanged
    reset,    // an impact (e.g. an end stop): at the crossing the integrator calls
              // ClosedLoop::reset_state(i, x), then restarts from the new state
  };
  std::string name;
  Action action = Action::stop;
  Outcome outcome = Outcome::diverged;  // used when action == stop
  int direction = 0;                    // +1: g rising through 0, -1: falling, 0: both
  // Sign of g on the valid side of a stop surface (+1, −1; 0: not stated). A run whose
  // initial state is already on the other side (or on the surface) ends at t = 0 with
  // `outcome`, without integrating: e.g. a displacement that starts inside the magnet.
  // For a mark: a run that starts on the other side is marked at t = 0.
  int inside = 0;
  // A stop at a threshold the user or the model chose (a distance cut, a travel bound), not
  // at a proven outcome: a boundary it decides is flagged threshold_limited
  // (docs/architecture.md, "Evidence travels with every result").
  bool threshold = false;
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
  // For an event with Action::reset: the state just after the impact (in place).
  virtual void reset_state(int /*event_index*/, double* /*x*/) const {}

  // True when x lies inside the model's stated neighbourhood of the equilibrium from which
  // convergence is certain (describe_convergence() states it).
  virtual bool converged(const double* x) const = 0;
  virtual std::string describe_convergence() const = 0;

  // Initial state for a displacement along the ROA' line (SI units of the line's axis).
  virtual void initial_state(double displacement, double* x0) const = 0;

  // The equilibrium in the model's state coordinates (dim() values; default:
  // initial_state(0), the zero displacement along the ROA' line) and the index of the state
  // component along which the ROA' line runs (default 0): the settling time's readings
  // (engine/tuning.h SettlingNorm) measure the deviation from the equilibrium with them, and
  // the arbitrary initial states below are offsets from it.
  virtual void equilibrium_state(double* x) const;
  virtual int line_component() const { return 0; }

  // One line saying what the model's valid range is (its mark events), "" if it has none.
  virtual std::string describe_valid_range() const { return ""; }

  // Per-component scale of the absolute tolerance (default 1 for every component).
  virtual void abs_tol_scale(double* scale) const;

  // Fastest time scale of the linearisation at the equilibrium (1/s), used to choose
  // between a stiff and a non-stiff method.
  virtual double stiffness_hint() const = 0;

  // A certified inner interval of ROA', when the model can prove one for this loop; none by
  // default. Deterministic and thread-safe (models compute it once, lazily, under
  // std::call_once); a few milliseconds, so it may be asked for every loop of a β search.
  virtual std::optional<CertifiedInterval> certified_interval() const { return std::nullopt; }
  // The certified interval extended outward by validated integration (at most `max_steps`
  // validated steps per side, a deterministic budget), where the model can; by default the
  // plain certified interval. Computed once per loop and budget.
  virtual std::optional<CertifiedInterval> certified_interval_extended(long /*max_steps*/) const {
    return certified_interval();
  }
  // The same with the model's invariant sets of the SATURATED loop among the candidates
  // (RoaOptions::certify_saturated: larger where ROA' is made of saturated recoveries, and
  // slower), extended as above when `max_steps` > 0; by default the interval without them.
  virtual std::optional<CertifiedInterval> certified_interval_saturated(long max_steps) const {
    return max_steps > 0 ? certified_interval_extended(max_steps) : certified_interval();
  }
  // With RoaOptions::certify_corner: certified_interval_saturated with its extension's
  // pieces carried across the saturation corner as segments of starts (seed 000: the affine
  // set model, docs/certificates.md "Crossing the corner"; the em loops: their certified
  // interval extended by segments); by default that one.
  virtual std::optional<CertifiedInterval> certified_interval_corner(long max_steps) const {
    return certified_interval_saturated(max_steps);
  }
  // With RoaOptions::certify_cover: the model's more expensive proof of a certified interval
  // (a box cover instead of a norm bound, a designed Lyapunov matrix), extended as
  // certified_interval_extended when extend_steps > 0; by default that one.
  virtual std::optional<CertifiedInterval> certified_interval_cover(long extend_steps) const {
    return extend_steps > 0 ? certified_interval_extended(extend_steps) : certified_interval();
  }
  // With both RoaOptions::certify_cover and certify_corner: certified_interval_cover with its
  // extension's pieces carried as segments of starts where the model can (the em loops); by
  // default certified_interval_cover.
  virtual std::optional<CertifiedInterval> certified_interval_cover_corner(long extend_steps) const {
    return certified_interval_cover(extend_steps);
  }

  // Named signals along a trajectory, for `roasweep simulate --out`.
  virtual std::vector<std::string> state_names() const;
  // Other names accepted for each component (element i for component i; older spellings such
  // as `v` for `v_x`); none by default. Outputs and messages use state_names() only.
  virtual std::vector<std::vector<std::string>> state_aliases() const { return {}; }
  virtual std::vector<std::string> signal_names() const { return {}; }
  virtual void signals(const double* /*x*/, double* /*out*/) const {}

  // ---- Arbitrary initial states (ROA slices, smallest lost displacement, basin
  // fractions; engine/region.h). One contiguous block: keep other additions outside it.
  // x0 = equilibrium + offset, component by component, in the model's state coordinates and
  // SI units (state_units()). offset = (d, 0, ..., 0) along the line's component gives
  // initial_state(d). The default adds the offset to equilibrium_state().
  virtual void offset_state(const double* offset, double* x0) const;
  // SI unit of each state component, beside state_names() ("m", "m/s", "A", ...); default
  // "1" for every component.
  virtual std::vector<std::string> state_units() const;
  // ---- end of the arbitrary-initial-state block.
};

}  // namespace roasweep
