// Where the corner pieces stop (bench/certified_share.cpp, mode `probe`): per side of a
// point, pieces of 1, 10, 100 µm at the saturated certificate's bound, carried by
// FlCertifier::prove_piece_corner in the norms W and P; at the last accepted step the
// interval Jacobian over the segment's hull and the parts of its log-norm bound (the mid
// matrix's log-norm, the radius term) times h. Measurements, not proofs.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "engine/care.h"
#include "engine/validated_flow_detail.h"
#include "models/pm_certificate.h"
#include "models/pm_closed_loop.h"

using namespace roasweep;

namespace {

struct Last {
  double t = 0, eps = 0;
  Vec z, s;
  long n = 0;
};

// λ_max of the mid matrix's N-log-norm and the radius term of detail::lognorm_bound.
void lognorm_parts(const validated::IMat& J, const Mat& P, const Mat& Linv, double& lam, double& rad) {
  const int n = J.rows;
  const Mat Jm = J.mid();
  const Mat S = Linv * (Jm.transpose() * P + P * Jm) * Linv.transpose() * 0.5;
  lam = Eigen::SelfAdjointEigenSolver<Mat>(0.5 * (S + S.transpose())).eigenvalues().maxCoeff();
  Mat Jr(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) Jr(i, j) = J(i, j).rad();
  const Mat Pa = P.cwiseAbs();
  rad = (Linv.cwiseAbs() * (Jr.transpose() * Pa + Pa * Jr) * Linv.cwiseAbs().transpose()).norm();
}

}  // namespace

// One piece X (width w) in the norm nc (W when w_norm, else the proof's P): the result and,
// at its last accepted node, the log-norm parts of the Jacobians over the hull.
static void probe_piece(const pm::FlCertifier& fc, const validated::FlowModel& fm, const pm::FlCertifier::Proof& proof,
                        const validated::LyapunovCertificate& nc, bool w_norm, const Interval& X, double w, double rate) {
  const int norm = w_norm ? 0 : 1;
    validated::SegmentOptions so;
    so.flow.h = (std::getenv("CORNER_STEP") ? std::atof(std::getenv("CORNER_STEP")) : 0.01) / rate;
    so.branches = std::getenv("PROBE_SHARP") != nullptr;
    so.flow.t_max = 10.0;
    so.flow.max_steps = 400000;
    so.flow.check_every = 4;
    so.flow.norm = w_norm ? &nc : nullptr;
    if (const char* st = std::getenv("STIFF_STEP")) {  // the stiff step (SegmentOptions::ref_h)
      const double slow = eigenvalues(fc.closed_loop().mid()).real().cwiseAbs().minCoeff();
      so.ref_h = so.h_min = so.flow.h;
      so.flow.h = std::atof(st) / slow;
      so.growth_time = 1.0 / slow;
      if (const char* g = std::getenv("STIFF_GROWTH")) so.stiff_growth = std::atof(g);
      so.max_split = std::getenv("CORNER_SPLIT") ? std::atoi(std::getenv("CORNER_SPLIT")) : 0;
    }
    Last last;
    const bool trace = std::getenv("PROBE_TRACE") && std::abs(w - std::atof(std::getenv("PROBE_TRACE")) * 1e-6) < 1e-9;
    so.observe = [&](double t, const Vec& z, const Vec& s, double e) {
      last = {t, e, z, s, last.n + 1};
      if (trace && last.n % 250 == 0) {
        const Vec4 z4 = z, s4 = s;
        std::printf("    t %.4g ms z %.4g %.4g %.4g %.4g s %.3g %.3g %.3g %.3g xi/aS %.3f %.3f %.3f eps %.3g\n", t * 1e3,
                    z(0), z(1), z(2), z(3), s(0), s(1), s(2), s(3), fc.xi_point(z4 - s4) / fc.sat_limit(),
                    fc.xi_point(z4) / fc.sat_limit(), fc.xi_point(z4 + s4) / fc.sat_limit(), e);
      }
    };
    const auto fr = fc.prove_piece_corner(proof, X, so);
    // the hull of the segment and its error at the last accepted node
    const auto ax = validated::detail::axis_extents(nc, 4);
    std::vector<Interval> B(4), J(16), Jp(16), Z(4);
    for (int i = 0; i < 4; ++i) {
      B[i] = Interval(last.z(i)) + Interval(-1.0, 1.0) * Interval(std::abs(last.s(i))) +
             Interval(-last.eps, last.eps) * Interval(ax[i]);
      Z[i] = Interval(last.z(i));
    }
    const Mat Linv = Mat(Eigen::LLT<Mat>(nc.P).matrixL()).inverse();
    double lam = NAN, rad = NAN, lamp = NAN, radp = NAN;
    validated::IMat IJ(4, 4), IJp(4, 4);
    if (fm.jac_box(B, J.data())) {
      for (int i = 0; i < 16; ++i) IJ.a[i] = J[i];
      lognorm_parts(IJ, nc.P, Linv, lam, rad);
    }
    if (fm.jac_box(Z, Jp.data())) {
      for (int i = 0; i < 16; ++i) IJp.a[i] = Jp[i];
      lognorm_parts(IJp, nc.P, Linv, lamp, radp);
    }
    std::string br;
    if (fm.jac_branches) {
      std::vector<Interval> JK(48);
      const int k = fm.jac_branches(B, JK.data());
      for (int q = 0; q < k; ++q) {
        validated::IMat Jq(4, 4);
        for (int i = 0; i < 16; ++i) Jq.a[i] = JK[16 * q + i];
        double lq, rq;
        lognorm_parts(Jq, nc.P, Linv, lq, rq);
        char buf[96];
        std::snprintf(buf, sizeof buf, " br%d h*(lam %.3g rad %.3g proven %.3g)", q, lq * so.flow.h, rq * so.flow.h,
                      validated::detail::lognorm_bound(Jq, nc.P, Linv) * so.flow.h);
        br += buf;
      }
    }
    Vec4 z4 = last.z;
    if (trace) {
      for (int sg = -1; sg <= 1; ++sg) {
        const Vec4 zz = z4 + sg * Vec4(last.s);
        double f[4];
        fm.f_point(zz.data(), f);
        std::printf("    f_point at z%+d s: %.4g %.4g %.4g %.4g, E %.6g\n", sg, f[0], f[1], f[2], f[3],
                    zz(0) - zz(2));
      }
    }
    std::printf("  w %5.0f um %s: %s%s, steps %ld, splits %ld, t %.4g ms, eps %.3g, |s|_N %.3g, xi/aS %.3f; h*(lam_mid, rad) "
                "hull %.3g %.3g, point %.3g %.3g; J44 hull [%.4g, %.4g]%s\n",
                w * 1e6, norm == 0 ? "W" : "P", fr.proven ? "proven" : "refused: ", fr.failed, fr.steps, fr.splits,
                last.t * 1e3, last.eps, std::sqrt(last.s.dot(nc.P * last.s)),
                fc.xi_point(z4) / fc.sat_limit(), lam * so.flow.h, rad * so.flow.h, lamp * so.flow.h,
                radp * so.flow.h, J[15].lo, J[15].hi, br.c_str());
}

void stiff_probe(const pm::PmClosedLoop& pl) {
  const double stroke = pl.plant().p.stroke_m > 0 ? pl.plant().p.stroke_m : INFINITY;
  pm::FlCertifier fc(pl.plant(), pl.gains(), stroke);
  fc.set_saturated(true);
  const auto r = fc.certify_detail();
  if (!r.low || !r.high) {
    std::printf("no certificate\n");
    return;
  }
  const Mat Mm = fc.closed_loop().mid();
  const double rate = std::max({eigenvalues(Mm).cwiseAbs().maxCoeff(), pl.plant().sigma, pl.plant().p.alpha_per_s});
  const auto wc = validated::norm_certificate(lyapunov(Mm, Mat::Identity(4, 4)));
  const auto fm = fc.corner_flow_model(std::getenv("PROBE_SHARP") != nullptr);
  std::printf("rate %.4g /s, eig(M) =", rate);
  for (const auto& e : eigenvalues(Mm)) std::printf(" %.4g%+.4gi", e.real(), e.imag());
  std::printf("\n");
  for (int dir : {-1, 1}) {
    const auto& proof = dir < 0 ? *r.low : *r.high;
    const double b = std::getenv("PROBE_START") ? std::atof(std::getenv("PROBE_START")) * 1e-3
                                                : (dir < 0 ? proof.low : proof.high);
    std::printf("side %+d: bound %.4f mm, design %d, xi/aS at the bound %.3f\n", dir, b * 1e3, proof.design,
                fc.xi_point(fc.initial_zeta(dir * b)) / fc.sat_limit());
    for (double w : {1e-6, 1e-5, 1e-4})
      for (int norm = 0; norm < 2; ++norm) {
        probe_piece(fc, fm, proof, norm == 0 ? *wc : proof.cert, norm == 0,
                    dir > 0 ? Interval(b, b + w) : Interval(-b - w, -b), w, rate);
      }
  }
}
