// Seed 000's registry entry (models/pm_levitation.h): the parameter rows, the checks of
// the field samples and media CSV files, and the System that closes the loop per tuning.
#include "models/pm_levitation.h"
#include "models/pm_design.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "engine/error.h"
#include "engine/message.h"
#include "engine/text.h"
#include "models/pm_cell_certificate.h"
#include "models/pm_certificate.h"

namespace roasweep::pm {

// ------------------------------------------------------------------------ registry --

namespace {

class PmSystem final : public System {
 public:
  explicit PmSystem(Plant plant) : plant_(std::move(plant)) {}
  std::vector<double> derived() const override {
    return {plant_.d, plant_.a1, plant_.sigma, plant_.p.viscosity_pa_s};
  }
  std::optional<PaperRoa> paper_roa() const override {
    // Seed 000 §IV quotes ROA' at S = 81.62 mm/s, r = 0.5 mm, k = 1 (beta optimised).
    const Params& p = plant_.p;
    auto near = [](double a, double b) { return std::abs(a - b) <= 1e-9 * std::abs(b); };
    if (!near(p.slew_rate_m_per_s, 81.62e-3) || !near(p.radius_m, 0.5e-3) ||
        !near(p.magnet_scale, 1.0))
      return std::nullopt;
    // The comparison's caveats: the field data are reconstructed (data/README.md), and the
    // corn syrup's viscosity is an assumed value in the range the seed's medium spans.
    const std::string src = "seed 000 section IV, S = 81.62 mm/s";
    const std::string magnet = "our magnet is RECONSTRUCTED";
    if (p.viscosity_pa_s == 0.0) return PaperRoa{1.3e-3, 1.4e-3, src + ", vacuum", magnet};
    if (near(p.viscosity_pa_s, 25e-3)) return PaperRoa{3.0e-3, 4.7e-3, src + ", soybean oil", magnet};
    if (near(p.viscosity_pa_s, 1.3806))
      return PaperRoa{6.5e-3, 15.2e-3, src + ", corn syrup", magnet + ", the corn syrup's viscosity ASSUMED"};
    return std::nullopt;
  }
  std::shared_ptr<const ClosedLoop> close(double beta) const override {
    return std::make_shared<PmClosedLoop>(plant_, lqr_gains(plant_.a1, plant_.sigma, plant_.p, beta).K);
  }
  std::vector<double> gains(double beta) const override {
    const RowVec4 K = lqr_gains(plant_.a1, plant_.sigma, plant_.p, beta).K;
    return {K(0), K(1), K(2), K(3)};
  }
  // Controller design (models/pm_design.h).
  std::shared_ptr<const ClosedLoop> close_gains(const std::vector<double>& k) const override {
    return close_with_gains(plant_, k);
  }
  std::optional<DesignSpace> design_space(double beta) const override { return pm::design_space(plant_, beta); }
  std::vector<double> design_gains(const std::vector<double>& z) const override { return pm::design_gains(plant_, z); }
  CellCertificate certify_cell(const ClosedLoop& loop, const std::vector<CellRange>& cell, bool mismatch,
                               long corner_steps) const override;

 private:
  Plant plant_;
};

// A value of parameter row `name` (SI) as the user types it, with its unit.
std::string user_value(const std::string& name, double si) {
  const Setting* row = spec().find(name);
  const double f = row ? row->si_per_unit : 1.0;
  std::ostringstream os;
  os.precision(6);
  os << si / f;
  if (row && !row->unit.empty()) os << " " << row->unit;
  return os.str();
}

CellCertificate PmSystem::certify_cell(const ClosedLoop& loop, const std::vector<CellRange>& cell, bool mismatch,
                                       long corner_steps) const {
  const auto* pm = dynamic_cast<const PmClosedLoop*>(&loop);
  if (!pm) throw InputError("cell: the loop is not a pm_levitation loop");
  const Params& p = plant_.p;
  CellBox box{Interval(p.viscosity_pa_s), Interval(p.radius_m), Interval(p.slew_rate_m_per_s)};
  Interval k(p.magnet_scale);
  for (const CellRange& r : cell) {
    Interval* slot = r.name == "viscosity" ? &box.viscosity
                     : r.name == "radius"  ? &box.radius
                     : r.name == "slew_rate" ? &box.slew_rate
                     : r.name == "magnet_scale" ? &k
                                             : nullptr;
    if (!slot)
      throw InputError("cell " + r.name +
                       ": pm_levitation certifies cells of viscosity, radius, slew_rate and magnet_scale (" + r.name +
                       " is held at the point's value)");
    if (r.name == "magnet_scale" && mismatch)
      throw InputError("cell magnet_scale = " + user_value(r.name, r.lo) + " : " + user_value(r.name, r.hi) +
                       " with the mismatch claim: " + kMagnetMismatch);
    if (!(r.lo <= r.hi))
      throw InputError("cell " + r.name + " = " + user_value(r.name, r.lo) + " : " + user_value(r.name, r.hi) +
                       ": the low end exceeds the high end");
    const double v = slot->lo;
    // A range typed in another unit (Python's SI, converted to the row's unit) may miss the
    // point's value by a rounding of the conversion: such a range is widened to contain it
    // (a larger cell, so the proof still covers the one asked for).
    double lo = r.lo, hi = r.hi;
    const double slack = 1e-12 * std::abs(v);
    if (v < lo && lo - v <= slack) lo = v;
    if (v > hi && v - hi <= slack) hi = v;
    if (!(lo <= v && v <= hi))
      throw InputError("cell " + r.name + " = " + user_value(r.name, r.lo) + " : " + user_value(r.name, r.hi) +
                       " does not contain the point's value " + user_value(r.name, v) +
                       " (the cell certifies the point's controller on every plant of the cell)");
    if ((r.name == "radius" || r.name == "slew_rate" || r.name == "magnet_scale") && !(r.lo > 0))
      throw InputError("cell " + r.name + " = " + user_value(r.name, r.lo) + " : " + user_value(r.name, r.hi) +
                       ": must be > 0");
    *slot = Interval(lo, hi);
  }
  // The loops of this system use the corrected sign of (10) (the FL loop exactly linear).
  const double stroke = p.stroke_m > 0 ? p.stroke_m : std::numeric_limits<double>::infinity();
  if (k.lo != k.hi) box.magnet_scale = k;
  CellOptions opt;
  opt.mismatch = mismatch;
  opt.corner_steps = corner_steps;
  const CellProof pr = pm::certify_cell(pm->plant(), pm->gains(), box, stroke, opt);
  if (!pr.proven) {
    std::string names;
    for (const CellRange& r : cell)
      names += (names.empty() ? "" : ", ") + r.name + " = " + user_value(r.name, r.lo) + " : " +
               user_value(r.name, r.hi);
    throw InputError("cell " + names + ": refused by the prover: " + pr.refused);
  }
  CellCertificate c;
  c.low = pr.low;
  c.high = pr.high;
  c.proof = pr.proof;
  c.pieces = pr.pieces;
  c.boxes = pr.boxes;
  return c;
}

// The model's text inputs beside the plant's Params: where the viscosity and the field
// samples come from.
struct Inputs {
  std::string medium = "vacuum";
  std::string field_data = "data:magnet_axial_field.csv";
};

std::unique_ptr<System> build(const ParamValues& v, const DataSource& data) {
  Params p = params_from<Params>(spec().params, v);
  const Inputs in = params_from<Inputs>(spec().params, v);
  if (p.escape_distance_m > 0 && p.capture_distance_m >= p.escape_distance_m)
    throw InputError("capture_distance (" + mm(p.capture_distance_m) +
                     " mm) must be below escape_distance (" + mm(p.escape_distance_m) + " mm)");

  // Viscosity: given (its row has no default; params_from has set it), or the medium's from
  // the media table. The one choice between two rows, made here.
  const bool explicit_visc = v.is_explicit("viscosity");
  if (explicit_visc && v.is_explicit("medium"))
    throw InputError("give either medium ('" + in.medium + "') or viscosity, not both");
  if (!explicit_visc) {
    const Table& media = data.table("data:media.csv");
    const int cn = media.column("name"), cv = media.column("viscosity_pa_s");
    const std::string& want = in.medium;
    bool found = false;
    std::vector<std::string> names;
    for (std::size_t i = 0; i < media.rows.size(); ++i) {
      names.push_back(media.rows[i][cn]);
      if (media.rows[i][cn] == want) {
        p.viscosity_pa_s = media.number(i, cv);
        found = true;
      }
    }
    if (!found)
      throw InputError("unknown medium '" + shown(want) + "'" + did_you_mean(want, names) + " (known: " +
                       join(names) + "; or give a viscosity)");
  }

  // Field samples: distance_mm, field_T; strictly increasing distances, positive fields.
  const Table& t = data.table(in.field_data);
  const int cd = t.column("distance_mm"), cb = t.column("field_T");
  std::vector<double> w, b;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const double wi = t.number(i, cd) * 1e-3, bi = t.number(i, cb);
    if (!(wi > 0))
      throw InputError(t.where(i) + ": distance_mm = " + t.rows[i][cd] + " must be > 0");
    if (!(bi > 0))
      throw InputError(t.where(i) + ": field_T = " + t.rows[i][cb] +
                       " must be > 0 (the fit is of 1/B^2)");
    if (!w.empty() && !(wi > w.back()))
      throw InputError(t.where(i) + ": distance_mm = " + t.rows[i][cd] +
                       (wi == w.back() ? " repeats the previous distance"
                                       : " is below the previous distance (must increase)"));
    w.push_back(wi);
    b.push_back(bi);
  }
  if (static_cast<int>(w.size()) < p.fit_order + 2)
    throw InputError(t.where(t.rows.size() - 1) + ": " + std::to_string(w.size()) +
                     " samples (the last on this line); a fit of order " +
                     std::to_string(p.fit_order) + " needs at least " +
                     std::to_string(p.fit_order + 2));
  auto magnet = std::make_shared<const MagnetModel>(w, b, p);
  return std::make_unique<PmSystem>(make_plant(p, std::move(magnet)));
}

ModelSpec make_spec() {
  ModelSpec s;
  s.name = "pm_levitation";
  s.states = states();
  s.derived = {{"d", "m", "equilibrium distance from the magnet face, F_m(d)/m = g", 1e3, "mm"},
               {"a1", "1/s^2", "a'(0), slope of the magnetic acceleration, eq. (6b)", 1.0, "1/s^2"},
               {"sigma", "1/s", "Stokes drag rate sigma = 9 eta / (2 rho r^2), eq. (4)", 1.0, "1/s"},
               {"viscosity", "Pa*s", "dynamic viscosity of the medium", 1.0, "Pa*s"}};
  s.summary = "permanent magnet on a slew-rate-limited linear servo, LQR + feedback linearisation";
  s.source = "seed 000 (Shariatmadari & Komaee), eqs. (1)-(11)";
  s.build = &build;
  s.gain_names = {"k1", "k2", "k3", "k4"};
  s.gain_help = "LQR gains of eq. (7), u = -(k1 x + k2 v_x + k3 y~ + k4 v_y~) in SI units (k1, k3 m/m; k2, k4 s)";
  // max: the cross-term LQR of (8) has no stabilising solution at beta = 1e10 (found: 1e8 works).
  s.tuning = TuningSpec{.name = "beta", .default_fixed = 1e-6, .min = 0.0, .max = 1e8,
                        .help = "weight of the saturation argument in the LQR cost (8)"};
  using namespace units;
  const Unit mm_per_s{"mm/s", "m/s", 1e-3}, kg_per_m3{"kg/m^3", "kg/m^3"}, pa_s{"Pa*s", "Pa*s"};
  s.params = {
      param("medium", &Inputs::medium,
            "medium around the ball, a name from data/media.csv (vacuum, blood, soybean_oil, "
            "olive_oil, corn_syrup)"),
      unset(param("viscosity", &Params::viscosity_pa_s, pa_s, {0.0, 1e3},
                  "dynamic viscosity eta; overrides the medium's")),
      param("slew_rate", &Params::slew_rate_m_per_s, mm_per_s, {0.0, 1e5, true}, "servo slew rate S, eq. (2b)"),
      param("radius", &Params::radius_m, units::mm, {0.0, 100.0, true}, "ball radius r, eq. (4)"),
      param("magnet_scale", &Params::magnet_scale, dimensionless, {0.0, 1e3, true},
            "magnet strength factor k scaling F_m (Fig. 7)"),
      not_swept(param("field_data", &Inputs::field_data,
                      "CSV of the magnet's axial field (columns distance_mm, field_T); 'data:' = shipped data",
                      true)),
      not_swept(param("fit_order", &Params::fit_order, {1, 9}, "order of the polynomial fitted to 1/B^2(w)")),
      param("omega_n", &Params::omega_n_per_s, per_s, {0.0, 1e5, true}, "servo natural frequency omega_n, eq. (2)"),
      param("zeta", &Params::zeta, dimensionless, {0.0, 100, true}, "servo damping ratio zeta"),
      param("alpha", &Params::alpha_per_s, per_s, {0.0, 1e5, true}, "servo saturation rate alpha, eq. (2b)"),
      param("density", &Params::density_kg_per_m3, kg_per_m3, {0.0, 1e5, true}, "ball density rho = rho_m"),
      param("susceptibility", &Params::susceptibility, dimensionless, {0.0, 1e9, true},
            "magnetic susceptibility chi of the ball"),
      param("capture_distance", &Params::capture_distance_m, units::mm, {0.0, 1e4, true},
            "w below this ends a run as captured (fitted force invalid)"),
      param("escape_distance", &Params::escape_distance_m, units::mm, {0.0, 1e4},
            "optional distance cut: w above this ends a run as escaped; 0 = off (default: runs "
            "end as escaped only when recovery is provably impossible)"),
      param("stroke", &Params::stroke_m, units::mm, {0.0, 1e4},
            "servo stroke: end stops at y = +-stroke from the equilibrium position, the rod held "
            "there; 0 = unlimited (the seed gives none)"),
      param("travel_limit", &Params::servo_travel_m, units::mm, {0.0, 1e6, true},
            "servo travel |y| beyond this ends a run as diverged: a threshold, not physics (the seed "
            "gives no stroke; a side it decides is flagged threshold_limited, and the sensitivity "
            "analysis doubles it)"),
  };
  s.assumptions = {{"capture_distance", {0.8, 1.2}}, {"escape_distance", {2.0}, true}, {"travel_limit", {2.0}}};
  return s;
}

}  // namespace

const ModelSpec& spec() {
  static const ModelSpec s = make_spec();
  return s;
}

}  // namespace roasweep::pm
