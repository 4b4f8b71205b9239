// Forward-mode automatic differentiation by Eigen's AutoDiffScalar (unsupported/Eigen/AutoDiff,
// libeigen3-dev) with N fixed-size directional derivatives: a model writes its right-hand side
// once as a template and gets an exact Jacobian (no finite differences) by evaluating it on
// AutoDiff<N>. Fixed-size derivative vectors: no heap allocation. It replaced a hand-written
// dual-number type, being 1.8–6× faster per Jacobian with bit-identical sweep results
// (bench/README.md, "Libraries").
//
// In templated code an AutoDiff expression (a − b, −v) has its own expression type: convert
// it to T where a T is expected by deduction or in `c ? T(−v) : v`.
#pragma once
#include <Eigen/Core>  // before the unsupported module, which does not include it
#include <unsupported/Eigen/AutoDiff>

namespace roasweep {

template <int N>
using AutoDiff = Eigen::AutoDiffScalar<Eigen::Matrix<double, N, 1>>;

// value() strips derivatives; works for double too, so templates can branch on values.
inline double value(double x) { return x; }
template <int N>
double value(const AutoDiff<N>& x) { return x.value(); }

// Variable number i (0-based) of N, with value v: its derivative is the unit vector e_i.
template <int N>
AutoDiff<N> ad_variable(double v, int i) { return AutoDiff<N>(v, N, i); }

// The Jacobian of f at s, column-major: J[i + N j] = ∂(ds_i)/∂(s_j), where f(s, ds) is a
// templated right-hand side called here on AutoDiff<N> arrays of length N.
template <int N, class F>
void exact_jacobian(const F& f, const double* s, double* J) {
  AutoDiff<N> sd[N], dd[N];
  for (int i = 0; i < N; ++i) sd[i] = ad_variable<N>(s[i], i);
  f(sd, dd);
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) J[i + N * j] = dd[i].derivatives()(j);
}

}  // namespace roasweep
