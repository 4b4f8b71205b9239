#include "models/pm_cell_certificate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <vector>

#include "engine/care.h"
#include "models/pm_certificate.h"

namespace roasweep::pm {

using validated::CoverOptions;
using validated::CoverResult;
using validated::IMat;
using validated::LyapunovCertificate;

Interval sigma_range(const Plant& nominal, const CellBox& box) {
  const Params& p = nominal.p;
  const bool fixed = box.viscosity.lo == box.viscosity.hi && box.viscosity.lo == p.viscosity_pa_s &&
                     box.radius.lo == box.radius.hi && box.radius.lo == p.radius_m;
  if (fixed || (box.viscosity.hi == 0.0 && nominal.sigma == 0.0)) return Interval(nominal.sigma);
  const Interval rho(p.density_kg_per_m3);
  Interval s = Interval(4.5) * box.viscosity / (rho * sqr(box.radius));
  // The stored σ of a plant at a corner (make_plant's floating-point expression), which the
  // simulation uses, may lie an ulp outside the real-number enclosure: joined.
  for (double eta : {box.viscosity.lo, box.viscosity.hi})
    for (double r : {box.radius.lo, box.radius.hi})
      s = hull(s, Interval(4.5 * eta / (p.density_kg_per_m3 * r * r)));
  s = hull(s, Interval(nominal.sigma));
  s.lo = std::max(s.lo, 0.0);  // η ≥ 0: σ ≥ 0 (the enclosure's lower end may round below 0)
  return s;
}

namespace {

// One sub-range of σ: the point certificate's search (designs 1, 2, 0 and the level search
// of FlCertifier::certify_detail) with the Lyapunov inequality proven for the uncertain
// matrix at each level.
struct PieceResult {
  bool ok = false;
  double low = 0.0, high = 0.0;
  long boxes = 0;
  std::string why;  // when !ok
  FlCertifier::Proof plow, phigh;  // when ok: the ellipsoids of the two bounds
};

class PieceProver {
 public:
  // `fl`: the slab checks of ξ (the controller's: σ0 under mismatch, σ over the sub-range
  // for the family); `mismatch`: the Lyapunov inequality carries the mismatch term.
  // `a1`: the enclosure of a′(0) over the plants (M is affine in it, like in σ).
  PieceProver(const FlCertifier& fl, const Plant& plant, const RowVec4& K, double stroke, const Interval& sig,
              bool mismatch, const Interval& a1)
      : fl_(fl), sig_(sig), sigma0_(plant.sigma), a1_(a1), mismatch_(mismatch) {
    M_ = fl.closed_loop();
    M_(1, 1) = -sig;
    for (int j = 0; j < 4; ++j) c_lin_[j] = M_(3, j);  // ℓ = row 4 of M + α e4
    c_lin_[3] += Interval(plant.p.alpha_per_s);
    c_E_ = {a1_, Interval(0.0), -a1_, Interval(0.0)};
    // Candidate ellipsoids are designed for the sub-range's middle plant (floating point:
    // only candidates).
    Plant mid = plant;
    mid.sigma = sig.mid();
    design_.emplace(mid, K, stroke);
  }

  PieceResult run() {
    struct Cand {
      LyapunovCertificate cert;
      int design;
      double level = 0, level_linear = 0, low = 0, high = 0;
      long boxes = 0;
    };
    std::vector<Cand> cands;
    bool lyap_any = false;
    auto attempt = [&](const Mat& P, int design) -> const Cand* {
      auto cert = lyapunov_vertices(P, std::nullopt);
      if (!cert) return nullptr;
      lyap_any = true;
      Cand c{std::move(*cert), design};
      const double S = fl_.sat_limit();
      const double b1 = c.cert.bound(c.cert.in_eta(c_lin_), 1.0);
      c.level_linear = (S / b1) * (S / b1);
      CoverOptions opt;
      opt.max_boxes = 400;
      const auto lvl = validated::largest_proven_level(
          [&](double lv) {
            long b = 0;
            const bool ok = prove(c.cert, lv, opt, &b);
            if (ok) c.boxes = b;
            return ok;
          },
          c.level_linear, 0.05);
      if (lvl) {
        c.level = lvl->level;
        c.low = fl_.line_bound(c.cert, c.level, -1);
        c.high = fl_.line_bound(c.cert, c.level, +1);
      }
      cands.push_back(std::move(c));
      return &cands.back();
    };
    // The point certificate's designs, with a growing Lyapunov margin until one matrix
    // serves every plant of the sub-range (a thin ellipsoid of the middle plant is often
    // Lyapunov for it alone); then MᵀP + PM = −I of the middle plant as the last resort.
    for (double margin : {1e-3, 1e-2, 1e-1, 1.0}) {
      const Cand* c1 = attempt(design_->candidate_matrix(1, margin), 1);
      if (!c1 || c1->level < 0.7 * c1->level_linear) attempt(design_->candidate_matrix(2, margin), 2);
      if (std::any_of(cands.begin(), cands.end(), [](const Cand& c) { return c.level > 0; })) break;
    }
    if (cands.empty()) attempt(lyapunov(M_.mid(), Mat::Identity(4, 4)), 0);
    PieceResult res;
    if (!lyap_any) {
      res.why = "M^T P + P M < 0 refused for every candidate P at the sub-range's ends (the gains may "
                "not stabilise every plant of the sub-range)";
      return res;
    }
    std::size_t bl = 0, bh = 0;
    for (std::size_t k = 1; k < cands.size(); ++k) {
      if (cands[k].low > cands[bl].low) bl = k;
      if (cands[k].high > cands[bh].high) bh = k;
    }
    if (!(cands[bl].level > 0) || !(cands[bh].level > 0)) {
      res.why = "no level c > 0 passed (|xi| <= alpha S_lo, the coordinates' domain and the Lyapunov "
                "inequality with the mismatch term on E_c)";
      return res;
    }
    refine(cands[bl].cert, cands[bl].level, cands[bl].boxes);
    cands[bl].low = fl_.line_bound(cands[bl].cert, cands[bl].level, -1);
    if (bh != bl) refine(cands[bh].cert, cands[bh].level, cands[bh].boxes);
    cands[bh].high = fl_.line_bound(cands[bh].cert, cands[bh].level, +1);
    res.ok = cands[bl].low > 0 && cands[bh].high > 0;
    res.low = cands[bl].low;
    res.high = cands[bh].high;
    res.boxes = cands[bl].boxes + (bh != bl ? cands[bh].boxes : 0);
    for (auto [k, pr] : {std::pair{bl, &res.plow}, std::pair{bh, &res.phigh}}) {
      pr->cert = cands[k].cert;
      pr->design = cands[k].design;
      pr->level = cands[k].level;
      pr->level_linear = cands[k].level_linear;
      pr->boxes = cands[k].boxes;
      pr->low = cands[k].low;
      pr->high = cands[k].high;
    }
    if (!res.ok) res.why = "the line's initial states are not proven inside the ellipsoid";
    return res;
  }

 private:
  // E_c proven: the Lyapunov inequality with the mismatch term over E_c's q range, then the
  // point certificate's slab checks of ξ (the controller's) against α S_lo.
  bool prove(const LyapunovCertificate& cert, double c, const CoverOptions& opt, long* boxes) const {
    if (!lyapunov_at(cert, c)) return false;
    CoverResult r;
    const bool ok = fl_.prove_level(cert, c, &r, opt);
    *boxes = r.tested;
    return ok;
  }

  // MᵀP + PM ≺ 0 for every (σ, γ) of the sub-range: the matrix is affine in (σ, γ) = (σ,
  // u (σ − σ0)) with u = a′(q)/a′(0) − 1 ∈ U, and that set lies in the convex hull of its
  // four corners (σ ∈ {lo, hi}, u ∈ {U.lo, U.hi}; bilinear in σ and u), so negative
  // definiteness at the corners (each enclosed in intervals) proves it everywhere. Without
  // U (before a level is chosen): γ = 0, the two ends of the σ range. A range of a′(0) (a
  // magnet_scale cell; no mismatch term there) adds its two ends: M is affine in a′(0).
  std::optional<LyapunovCertificate> lyapunov_vertices(const Mat& P, const std::optional<Interval>& U) const {
    std::optional<LyapunovCertificate> first;
    const bool a1_range = a1_.lo != a1_.hi;
    for (double s : {sig_.lo, sig_.hi}) {
      for (double a : {a1_.lo, a1_.hi}) {
        IMat Mv = M_;
        Mv(1, 1) = -Interval(s);
        if (a1_range) Mv(1, 0) = Interval(a), Mv(1, 2) = -Interval(a);
        const int nu = U ? 2 : 1;
        for (int k = 0; k < nu; ++k) {
          IMat Mu = Mv;
          if (U) Mu(3, 1) += Interval(k == 0 ? U->lo : U->hi) * (Interval(s) - Interval(sigma0_));
          auto cert = validated::prove_lyapunov(Mu, P);
          if (!cert) return std::nullopt;
          if (!first) first = std::move(cert);
        }
        if (!a1_range) break;
      }
      if (sig_.lo == sig_.hi) break;
    }
    return first;
  }

  bool lyapunov_at(const LyapunovCertificate& cert, double c) const {
    if (!mismatch_) return true;  // the family: proven at the σ ends before the level search
    // |E| ≤ eb on E_c (E = a′(0)(ζ1 − ζ3) = a(q)), so q ∈ a⁻¹([−eb, eb]) there.
    const double eb = cert.bound(cert.in_eta(c_E_), c);
    const auto q = fl_.q_of(Interval(-eb, eb));
    if (!q) return false;
    Interval ad[2];
    fl_.a_derivs(*q, ad, 1);
    const Interval U = ad[1] / a1_ - Interval(1.0);
    if (!U.is_finite()) return false;
    return lyapunov_vertices(cert.P, U).has_value();
  }

  void refine(const LyapunovCertificate& cert, double& level, long& boxes) const {
    CoverOptions opt;
    opt.max_boxes = 1000;
    const auto r = validated::refine_level(
        [&](double lv) {
          long b = 0;
          const bool ok = prove(cert, lv, opt, &b);
          if (ok) boxes = b;
          return ok;
        },
        level, level * 1.05, 4e-3);
    level = std::max(level, r.level);
  }

  const FlCertifier& fl_;
  Interval sig_;
  double sigma0_;
  Interval a1_;
  bool mismatch_;
  IMat M_;
  std::array<Interval, 4> c_lin_, c_E_;
  std::optional<FlCertifier> design_;
};

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(5);
  os << v;
  return os.str();
}

// One sub-box of the bisection: a σ range and a k range.
struct Item {
  Interval s, k;
  int depth;
};

// The proof of one sub-box: the point's magnet (k fixed) or the family of magnets of the k
// range, each plant with its own equilibrium and feedback linearisation.
PieceResult prove_piece(const FlCertifier& fl, const Plant& ctrl, const RowVec4& K, double stroke, const Item& it,
                        bool k_fixed, bool mismatch, Interval* d_range) {
  if (k_fixed) {
    if (mismatch) return PieceProver(fl, ctrl, K, stroke, it.s, true, Interval(ctrl.a1)).run();
    const FlCertifier fc(ctrl, K, stroke, it.s);
    return PieceProver(fc, ctrl, K, stroke, it.s, false, Interval(ctrl.a1)).run();
  }
  const MagnetFamily fam = magnet_family(ctrl, it.k, it.s, stroke);
  if (!fam.ok) {
    PieceResult r;
    r.why = fam.refused;
    return r;
  }
  const FlCertifier fc(fam.mid, K, stroke, fam.enc);
  PieceResult r = PieceProver(fc, fam.mid, K, stroke, it.s, false, fam.enc.a1).run();
  if (r.ok) *d_range = d_range->lo <= d_range->hi ? hull(*d_range, fam.enc.d) : fam.enc.d;
  return r;
}

// The two halves of a sub-box: k when only k varies, σ when only σ does, in turn when both.
std::pair<Item, Item> split(const Item& it, bool k_fixed) {
  const bool split_k = !k_fixed && (it.s.lo == it.s.hi || it.depth % 2 == 0);
  const double m = split_k ? it.k.mid() : it.s.mid();
  Item a = it, b = it;
  a.depth = b.depth = it.depth + 1;
  (split_k ? a.k : a.s) = Interval(split_k ? it.k.lo : it.s.lo, m);
  (split_k ? b.k : b.s) = Interval(m, split_k ? it.k.hi : it.s.hi);
  return {a, b};
}

// A magnet_scale cell's pieces are proven with enclosures over the whole piece, so a wide
// piece proves a small interval: the piece that bounds the cell's interval (the smallest
// min(low, high)) is bisected again while both halves are proven with a bound larger than
// its by kRefineGain (relative), up to the depth limit and kRefineRounds rounds
// (deterministic).
constexpr int kRefineRounds = 24;
constexpr double kRefineGain = 0.01;
template <class Prove>
void refine_pieces(std::vector<std::pair<Item, PieceResult>>& done, int max_depth, Prove&& prove) {
  auto key = [](const PieceResult& r) { return std::min(r.low, r.high); };
  for (int round = 0; round < kRefineRounds && !done.empty(); ++round) {
    std::size_t w = 0;
    for (std::size_t i = 1; i < done.size(); ++i)
      if (key(done[i].second) < key(done[w].second)) w = i;
    if (done[w].first.depth >= max_depth) return;
    const auto [a, b] = split(done[w].first, false);
    PieceResult ra = prove(a), rb = prove(b);
    if (!ra.ok || !rb.ok || !(std::min(key(ra), key(rb)) > (1.0 + kRefineGain) * key(done[w].second))) return;
    done[w] = {a, std::move(ra)};
    done.insert(done.begin() + static_cast<std::ptrdiff_t>(w) + 1, {b, std::move(rb)});
  }
}

std::string range_text(const Interval& x, double f = 1.0) { return "[" + fmt(x.lo * f) + ", " + fmt(x.hi * f) + "]"; }

std::string cell_proof_text(const Plant& nominal, const CellProof& out, const std::string& s_text, bool k_fixed,
                            bool mismatch) {
  std::ostringstream os;
  os << "for every sigma in " << range_text(out.sigma) << " 1/s";
  if (!k_fixed)
    os << ", every magnet_scale k in " << range_text(out.magnet_scale)
       << " (F_m = k F0(w), the fitted F0 shared; each plant at its own equilibrium, the unique root of "
          "k F0(d) = m g in d in "
       << range_text(out.d, 1e3) << " mm, x0 measured from it)";
  os << " and every " << s_text << ", the gains K of the point held fixed, ";
  if (mismatch)
    os << "the feedback linearisation held at sigma0 = " << fmt(nominal.sigma)
       << " 1/s (model mismatch): zeta' = M(sigma) zeta + e4 (a'(q)/a'(0) - 1)(sigma - sigma0) zeta2 in the "
          "controller's coordinates (9), M^T P + P M < 0 at the corners of (sigma, mismatch term) over the q "
          "range of E_c";
  else if (k_fixed)
    os << "the feedback linearisation at the plant's sigma (the exactly linear FL loop zeta' = M(sigma) zeta), "
          "M^T P + P M < 0 at the sub-range's ends (affine in sigma)";
  else
    os << "the feedback linearisation with the plant's own sigma, a(q) and a'(0) (the exactly linear FL loop "
          "zeta' = M(sigma, a'(0)) zeta), M^T P + P M < 0 at the corners of (sigma, a'(0)) (affine in both), "
          "a(q) and its derivatives enclosed over k C and d";
  os << "; " << out.pieces << " sub-range(s) of " << (k_fixed ? "sigma" : "(sigma, k)")
     << ", each with its own ellipsoid E_c on which |xi| <= alpha S_lo "
     << "(xi's forms enclosed over " << (k_fixed ? "sigma" : "the sub-range") << "), a'(x-y) > 0, w in the valid range and |y| below the travel "
        "limit are proven in outward-rounded interval arithmetic ("
     << out.boxes << " slabs); the interval is the smallest over the sub-ranges";
  return os.str();
}

// A cell in S only: the point certificate of `fl` (the plant at S_lo, the point's gains) into
// `out`; false (out.refused set) when it has no proven ellipsoid.
bool slew_cell(const FlCertifier& fl, double s_lo, const std::string& s_text, CellProof& out) {
  const FlCertifier::Result det = fl.certify_detail();
  out.pieces = 1;
  const auto r = det.low && det.high ? std::optional(fl.certify_from(det)) : std::nullopt;
  if (!r || !(r->low > 0) || !(r->high > 0)) {
    out.refused = "no invariant ellipsoid proven at S = " + fmt(s_lo * 1e3) + " mm/s";
    return false;
  }
  out.proven = true;
  out.low = r->low;
  out.high = r->high;
  out.boxes = r->boxes;
  out.proof = "for every " + s_text + ": " + r->proof;
  out.sub_ranges.push_back({out.sigma, out.magnet_scale, *det.low, *det.high});
  return true;
}

}  // namespace

CellProof certify_cell(const Plant& nominal, const RowVec4& K, const CellBox& box, double stroke_m,
                       const CellOptions& opt) {
  CellProof out;
  out.sigma = sigma_range(nominal, box);
  const double k0 = nominal.p.magnet_scale;
  out.magnet_scale = box.magnet_scale ? *box.magnet_scale : Interval(k0);
  const bool k_fixed = out.magnet_scale.lo == k0 && out.magnet_scale.hi == k0;
  out.d = Interval(nominal.d);
  // The controller's certifier: ξ of the point's controller, the saturation level α S_lo.
  Plant ctrl = nominal;
  ctrl.p.slew_rate_m_per_s = box.slew_rate.lo;
  const FlCertifier fl(ctrl, K, stroke_m);
  out.sat_limit = fl.sat_limit();
  const std::string s_text = "S >= " + fmt(box.slew_rate.lo * 1e3) +
                             " mm/s (the saturation level alpha S_lo bounds alpha S from below; S enters "
                             "nowhere else)";
  if (!k_fixed && opt.mismatch) {
    out.refused = kMagnetMismatch;
    return out;
  }
  if (k_fixed && out.sigma.lo == out.sigma.hi && out.sigma.lo == nominal.sigma) {
    // No drag uncertainty: the point certificate of the plant at S_lo with the same gains.
    if (slew_cell(fl, box.slew_rate.lo, s_text, out)) extend_cell_corner(ctrl, K, stroke_m, box.slew_rate, opt, out);
    return out;
  }
  // Bisection of the (σ, k) box, depth first, low half first (deterministic): k and σ in
  // turn when both vary.
  std::vector<Item> stack{{out.sigma, out.magnet_scale, 0}};
  std::vector<std::pair<Item, PieceResult>> done;
  Interval d_range(1.0, 0.0);  // empty until a family piece is proven
  while (!stack.empty()) {
    const Item it = stack.back();
    stack.pop_back();
    PieceResult r = prove_piece(fl, ctrl, K, stroke_m, it, k_fixed, opt.mismatch, &d_range);
    if (r.ok) {
      done.emplace_back(it, std::move(r));
      continue;
    }
    if (it.depth >= opt.max_depth) {
      out.refused = (k_fixed ? "" : "k in " + range_text(it.k) + ", ") + "sigma in " + range_text(it.s) +
                    " 1/s (after " + std::to_string(it.depth) + " bisections of " +
                    (k_fixed ? range_text(out.sigma) : "the cell") + "): " + r.why;
      return out;
    }
    const auto [a, b] = split(it, k_fixed);
    stack.push_back(b);
    stack.push_back(a);
  }
  if (!k_fixed) refine_pieces(done, opt.max_depth, [&](const Item& it) {
      return prove_piece(fl, ctrl, K, stroke_m, it, false, false, &d_range);
    });
  double low = std::numeric_limits<double>::infinity(), high = low;
  for (const auto& [it, r] : done) {
    ++out.pieces;
    low = std::min(low, r.low);
    high = std::min(high, r.high);
    out.boxes += r.boxes;
  }
  out.proven = true;
  out.low = low;
  out.high = high;
  if (!k_fixed) out.d = d_range;
  out.proof = cell_proof_text(nominal, out, s_text, k_fixed, opt.mismatch);
  for (const auto& [it, r] : done) out.sub_ranges.push_back({it.s, it.k, r.plow, r.phigh});
  extend_cell_corner(ctrl, K, stroke_m, box.slew_rate, opt, out);
  return out;
}

}  // namespace roasweep::pm
