// Helpers of the seed 002 model tests (tests/test_em1d.cpp, test_em2d.cpp, test_em_lead.cpp).
#pragma once
#include "models/em1d.h"
#include "models/em2d.h"
#include "models/registry.h"
#include "sweeps/run/data_files.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "engine/error.h"
#include "engine/integrator.h"
#include "engine/roa_search.h"

using namespace roasweep;

namespace {

using cd = std::complex<double>;
using em::Mat3;
using em::Vec3;

inline std::vector<cd> sorted_eigs(const Mat& A) {
  const Eigen::VectorXcd ev = eigenvalues(A);
  std::vector<cd> r(ev.data(), ev.data() + ev.size());
  std::sort(r.begin(), r.end(), [](cd a, cd b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  });
  return r;
}

inline void expect_roots(const std::vector<cd>& got, const std::vector<cd>& want, double tol, const char* what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_NEAR(got[i].real(), want[i].real(), tol) << what << " root " << i;
    EXPECT_NEAR(got[i].imag(), want[i].imag(), tol) << what << " root " << i;
  }
}

inline Mat ctrb(const em::Plant& p) {
  Mat C(3, 3);
  const Mat3 A = p.A();
  const Vec3 B = p.B();
  C.col(0) = B;
  C.col(1) = A * B;
  C.col(2) = A * A * B;
  return C;
}

inline std::unique_ptr<System> build(const ModelSpec& spec, ParamValues v) {
  static FileDataSource data;
  return spec.build(v, data);
}

}  // namespace
