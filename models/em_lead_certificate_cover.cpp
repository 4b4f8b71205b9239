// The lead-compensated loops' opt-in cover proof (RoaOptions::certify_cover, docs/models.md
// §5): candidate Lyapunov matrices designed in floating point and scored by sampling, the
// best of them and the converged set's own P proven by LevelProver (models/em_lead_certificate.h).
#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include <Eigen/Eigenvalues>

#include "engine/care.h"
#include "models/em_lead_certificate.h"

namespace roasweep::em {

namespace {

using validated::IMat;

// The design step of a Lyapunov matrix for the certified level (floating point, never a
// proof): candidates P solving (Ã + αI)ᵀP + P(Ã + αI) = −W for a few decay rates α and
// diagonal weights W, each scored by the extent along the line, S_0 √(c/P_00), of its
// largest level c at which V̇ < 0 at sampled points of the boundary of E_c (rays through a
// lattice of the cube's faces in the whitened coordinates; the model's saturated drive) and
// E_c keeps within the valid range. The best candidate is then proven (LevelProver).
struct Candidate {
  Mat4 P;
  double level = 0.0;   // sampled estimate
  double extent = 0.0;  // S_0 √(level/P_00)
};

Candidate sampled_candidate(const LeadLoop& loop, const Vec4& sc, const Mat4& P, double c_lo, double room) {
  Candidate cand;
  cand.P = P;
  const Eigen::LLT<Mat4> llt(P);
  if (llt.info() != Eigen::Success) return cand;
  const Mat4 T = Mat4(llt.matrixL()).inverse().transpose();
  const Mat4 Pinv = P.inverse();
  const double bx = sc(0) * std::sqrt(Pinv(0, 0));  // extent along x of E_1
  double best = (room / bx) * (room / bx);  // the drive may saturate on E_c (LevelProver)
  const Plant& pl = loop.plant();
  auto vdot = [&](const Vec4& z) {
    const double s[4] = {pl.set_point_m + z(0) * sc(0), z(1) * sc(1), pl.i_e + z(2) * sc(2), z(3) * sc(3)};
    double f[4];
    loop.rhs(s, f);
    return 2.0 * z.dot(P * Eigen::Map<const Vec4>(f).cwiseQuotient(sc));
  };
  constexpr int kGrid = 5;
  for (int face = 0; face < 8 && best > c_lo; ++face)
    for (int a = 0; a < kGrid * kGrid * kGrid; ++a) {
      Vec4 u;
      int rest = a;
      for (int i = 0, j = 0; i < 4; ++i) {
        if (i == face / 2) {
          u(i) = face % 2 ? -1.0 : 1.0;
          continue;
        }
        u(i) = -1.0 + 2.0 * (rest % kGrid) / (kGrid - 1);
        rest /= kGrid;
        ++j;
      }
      Vec4 y = T * u;
      y /= std::sqrt(y.dot(P * y));  // V(y) = 1
      for (double c = c_lo; c < best; c *= 1.2)
        if (!(vdot(std::sqrt(c) * y) < 0)) {
          best = c / 1.2;
          break;
        }
    }
  cand.level = best;
  cand.extent = sc(0) * std::sqrt(std::max(best, 0.0) / P(0, 0));
  return cand;
}

// The design step: candidate Lyapunov matrices scored by sampling (sampled_candidate); the
// converged set's own P0 (ÃᵀP0 + P0Ã = −I) is the first, the others follow by extent.
std::vector<Candidate> cover_candidates(const LeadLoop& loop, const Vec4& sc, const Mat4& P0, double level,
                                        double room) {
  const Mat4 S = sc.asDiagonal();
  const Mat4 At = sc.cwiseInverse().asDiagonal() * loop.closed_loop_matrix() * S;
  const double sigma = -eigenvalues(At).real().maxCoeff();
  std::vector<Candidate> cands{sampled_candidate(loop, sc, P0, level, room)};
  for (double alpha : {0.0, 0.5, 0.8})
    for (const Vec4& w : {Vec4(1, 1, 1, 1), Vec4(1, 1, 0.01, 1), Vec4(1, 1, 100, 1), Vec4(100, 1, 1, 1),
                         Vec4(1, 100, 1, 1), Vec4(1, 1, 1, 100), Vec4(0.01, 1, 1, 1)}) {
      if (alpha == 0.0 && w == Vec4(1, 1, 1, 1)) continue;  // P0 itself
      Mat4 Pc = lyapunov(At + alpha * sigma * Mat4::Identity(), Mat4(w.asDiagonal()));
      Pc = 0.5 * (Pc + Pc.transpose());
      Pc /= Pc.norm();
      if (!Pc.allFinite()) continue;
      cands.push_back(sampled_candidate(loop, sc, Pc, 1e-2 * level, room));
    }
  std::stable_sort(cands.begin() + 1, cands.end(),
                   [](const Candidate& a, const Candidate& b) { return a.extent > b.extent; });
  return cands;
}

// A candidate's inner level: {zᵀP_c z ≤ eps_c} inside the converged set {zᵀP0 z ≤ level}
// when P_c − μ P0 ⪰ 0 (proven) and eps_c = μ level; 0 when not proven.
double inner_level(const Mat4& Pc, const Mat4& P0, double level) {
  const Eigen::GeneralizedSelfAdjointEigenSolver<Mat4> ges(Pc, P0);
  const double mu = 0.999 * ges.eigenvalues().minCoeff();
  if (!(mu > 0)) return 0.0;
  // P_c − μ (P0 + P0ᵀ)/2 (the exact symmetric part of P0: V's form) in interval arithmetic
  IMat D(4, 4);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      D(i, j) = Interval(Pc(i, j)) - Interval(mu) * (Interval(P0(i, j)) + Interval(P0(j, i))) * Interval(0.5);
  if (!validated::prove_positive_definite(D)) return 0.0;
  return (Interval(mu) * Interval(level)).lo;
}

// The interval of the best proven candidate, its Lyapunov matrix, which one it is, and the
// covers' work.
struct CoverProof {
  CertifiedInterval ci;
  Mat4 P = Mat4::Zero();
  const char* which = "";
  long pieces = 0;
  int covers = 0;
  bool limited = false;
};

// The best sampled candidate proven, then (if it proves less) the converged set's own P0
// (cands.front()).
CoverProof prove_candidates(const LeadLoop& loop, const Lead& lead, const Drive& drive, double sign, const Vec4& sc,
                            const std::vector<Candidate>& cands, double level, double room) {
  CoverProof best;
  double best_d = 0.0;
  const std::vector<const Candidate*> order = cands.size() > 1 && cands[1].extent > cands[0].extent
                                                  ? std::vector<const Candidate*>{&cands[1], &cands[0]}
                                                  : std::vector<const Candidate*>{&cands[0]};
  for (const Candidate* cand : order) {
    const bool own = cand == &cands.front();
    const double eps = own ? level : inner_level(cand->P, cands.front().P, level);
    if (!(eps > 0)) continue;
    const double d_est = cand->extent;
    if (d_est <= best_d) continue;
    proof::LevelProver prove(loop, lead, drive, sign, sc, cand->P, eps, true);
    const auto& cert = prove.cert();
    if (!cert) continue;
    // from the sampled level (or, for P0, the level where E_c reaches the nearer range bound)
    const double bx1 = cert->bound(cert->in_eta(proof::unit4(0)), 1.0) * sc(0);
    const double c_max = own ? (room / bx1) * (room / bx1) : cand->level;
    const auto lvl = validated::largest_proven_level([&](double c) { return prove(c); }, c_max, 1e-2, 80);
    best.pieces += prove.pieces;
    best.covers += prove.covers;
    best.limited = prove.limited();
    if (lvl && lvl->level >= eps) {
      // V(d e1) = P11 (d/S1)² ≤ c
      const double d = (Interval(sc(0)) * sqrt(Interval(lvl->level) / Interval(cert->P(0, 0)))).lo;
      if (d > best_d) {
        best_d = d;
        best.ci.low = best.ci.high = std::max(0.0, d);
        best.ci.level_low = best.ci.level_high = lvl->level;
        best.P = cert->P;
        best.which = own ? "the converged-set certificate's P (M^T P + P M = -I in scaled coordinates)"
                         : "P of (M + a I)^T P + P (M + a I) = -W (a design chosen by sampling; its inner level "
                           "eps = mu level with P - mu P_conv >= 0 proven)";
      }
    }
  }
  return best;
}

std::string cover_proof_text(const CoverProof& r) {
  std::ostringstream os;
  os << "x0 e1 in E_c = {z^T P z <= c}, " << r.which
     << ", proven Lyapunov for the linearisation; V' < 0 on {eps <= V <= c} for the "
        "ODE of the plant and lead compensator with the stored parameters (f = f(0) + M z + R(z), R the "
        "ball acceleration's Taylor remainder, its Hessian enclosed on the segments from the "
        "equilibrium), by the norm bound or a cover of directions z = t T u (u on the faces of the cube, "
        "t in [t_eps, t_c]: centred form of the quadratic part, exact ranges of the linear forms; "
     << r.pieces << " pieces in " << r.covers
     << " covers); {V <= eps} inside the converged set, E_c inside the valid range away from the coils"
     << (r.limited ? "; where the linear drive voltage can leave its limits on E_c, R holds the drive's dead zone "
                     "(max(0, a - m_hi/t) + min(0, a + m_lo/t) over the cone piece, a the linear voltage's slope)"
                   : "")
     << ", proven in outward-rounded interval arithmetic";
  return os.str();
}

}  // namespace

std::optional<CertifiedInterval> LeadLoop::certified_interval_cover(long extend_steps) const {
  std::call_once(cover_once_, [this] {
    if (!(level_ > 0)) return;
    const Plant& P = plant_;
    const Vec4 sc = scale_;
    const double room = std::min(P.set_point_m - P.x_low_m, P.x_high_m - P.set_point_m);
    const std::vector<Candidate> cands = cover_candidates(*this, sc, P_, level_, room);
    CoverProof best = prove_candidates(*this, lead_, drive_, sign_, sc, cands, level_, room);
    best.ci.proof = cover_proof_text(best);
    cover_P_ = best.P;
    cover_ = best.ci;
  });
  if (!cover_ || extend_steps <= 0) return cover_;
  const std::lock_guard<std::mutex> lock(ext_mutex_);
  if (cover_ext_steps_ != extend_steps) {
    cover_ext_steps_ = extend_steps;
    cover_ext_ = extend(*cover_, cover_P_, extend_steps);
  }
  return cover_ext_;
}

}  // namespace roasweep::em
