#include "engine/sundials_small.h"

#include <sunmatrix/sunmatrix_dense.h>

#include <cmath>
#include <cstring>
#include <type_traits>

namespace roasweep::sundials_small {

// Plain-loop N_Vector operations for small serial vectors (IntegratorOptions::
// small_vector_ops). Same arithmetic per element as the serial module's general case;
// every element is read before it is written, so in-place calls (z aliasing x or y) work.
namespace small_ops {

// Calls f with the length as a compile-time constant for the common small sizes (so the
// loops unroll), else as a run-time value.
template <class F>
void with_length(sunindextype n, F&& f) {
  switch (n) {
    case 2: f(std::integral_constant<sunindextype, 2>{}); return;
    case 3: f(std::integral_constant<sunindextype, 3>{}); return;
    case 4: f(std::integral_constant<sunindextype, 4>{}); return;
    case 6: f(std::integral_constant<sunindextype, 6>{}); return;
    default: f(n);
  }
}

void linear_sum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z) {
  const sunrealtype* xd = NV_DATA_S(x);
  const sunrealtype* yd = NV_DATA_S(y);
  sunrealtype* zd = NV_DATA_S(z);
  with_length(NV_LENGTH_S(x), [&](auto n) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
  });
}

void scale(sunrealtype c, N_Vector x, N_Vector z) {
  const sunrealtype* xd = NV_DATA_S(x);
  sunrealtype* zd = NV_DATA_S(z);
  with_length(NV_LENGTH_S(x), [&](auto n) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = c * xd[i];
  });
}

sunrealtype wrms_norm(N_Vector x, N_Vector w) {
  const sunindextype n = NV_LENGTH_S(x);
  const sunrealtype* xd = NV_DATA_S(x);
  const sunrealtype* wd = NV_DATA_S(w);
  sunrealtype sum = 0.0;
  for (sunindextype i = 0; i < n; ++i) {
    const sunrealtype p = xd[i] * wd[i];
    sum += p * p;
  }
  return std::sqrt(sum / static_cast<sunrealtype>(n));
}

int linear_combination(int nv, sunrealtype* c, N_Vector* X, N_Vector z) {
  const sunindextype n = NV_LENGTH_S(z);
  sunrealtype* zd = NV_DATA_S(z);
  for (sunindextype i = 0; i < n; ++i) {
    sunrealtype acc = c[0] * NV_DATA_S(X[0])[i];
    for (int j = 1; j < nv; ++j) acc += c[j] * NV_DATA_S(X[j])[i];
    zd[i] = acc;
  }
  return 0;
}

int scale_add_multi(int nv, sunrealtype* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  const sunrealtype* xd = NV_DATA_S(x);
  with_length(NV_LENGTH_S(x), [&](auto n) {
    sunrealtype xs[16];
    if (n > 16 || nv == 1) {  // element by element (x may alias a Z)
      for (sunindextype i = 0; i < n; ++i) {
        const sunrealtype xi = xd[i];
        for (int j = 0; j < nv; ++j) NV_DATA_S(Z[j])[i] = a[j] * xi + NV_DATA_S(Y[j])[i];
      }
      return;
    }
    for (sunindextype i = 0; i < n; ++i) xs[i] = xd[i];
    for (int j = 0; j < nv; ++j) {
      const sunrealtype* yd = NV_DATA_S(Y[j]);
      sunrealtype* zd = NV_DATA_S(Z[j]);
      for (sunindextype i = 0; i < n; ++i) zd[i] = a[j] * xs[i] + yd[i];
    }
  });
  return 0;
}

// Installs the loops on v (and so on every vector CVODE clones from it).
void install(N_Vector v, bool fused) {
  v->ops->nvlinearsum = linear_sum;
  v->ops->nvscale = scale;
  v->ops->nvwrmsnorm = wrms_norm;
  if (fused) {
    v->ops->nvlinearcombination = linear_combination;
    v->ops->nvscaleaddmulti = scale_add_multi;
  }
}

}  // namespace small_ops

// A dense LU linear solver for small systems (IntegratorOptions::small_dense_lu): the same
// partial-pivoting factorisation and substitutions as SUNDIALS's SUNLinSol_Dense
// (SUNDlsMat_denseGETRF / denseGETRS, operation for operation), with the length known at
// compile time for the common sizes, and no per-call overhead of the generic routines.
namespace small_lu {

struct Content {
  sunindextype pivots[kMaxDim] = {};
  sunindextype last_flag = 0;
};

Content* content(SUNLinearSolver S) { return static_cast<Content*>(S->content); }

SUNLinearSolver_Type get_type(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
SUNLinearSolver_ID get_id(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
int initialize(SUNLinearSolver S) {
  content(S)->last_flag = 0;
  return SUNLS_SUCCESS;
}
sunindextype last_flag(SUNLinearSolver S) { return content(S)->last_flag; }

int setup(SUNLinearSolver S, SUNMatrix A) {
  Content& c = *content(S);
  sunrealtype** a = SM_COLS_D(A);
  sunindextype* p = c.pivots;
  sunindextype fail = 0;
  small_ops::with_length(SM_COLUMNS_D(A), [&](auto n) {
    for (sunindextype k = 0; k < n; ++k) {
      sunrealtype* col_k = a[k];
      sunindextype l = k;
      for (sunindextype i = k + 1; i < n; ++i)
        if (std::abs(col_k[i]) > std::abs(col_k[l])) l = i;
      p[k] = l;
      if (col_k[l] == 0.0) {
        fail = k + 1;
        return;
      }
      if (l != k)
        for (sunindextype i = 0; i < n; ++i) std::swap(a[i][l], a[i][k]);
      const sunrealtype mult = 1.0 / col_k[k];
      for (sunindextype i = k + 1; i < n; ++i) col_k[i] *= mult;
      for (sunindextype j = k + 1; j < n; ++j) {
        sunrealtype* col_j = a[j];
        const sunrealtype a_kj = col_j[k];
        if (a_kj != 0.0)
          for (sunindextype i = k + 1; i < n; ++i) col_j[i] -= a_kj * col_k[i];
      }
    }
  });
  c.last_flag = fail;
  return fail > 0 ? SUNLS_LUFACT_FAIL : SUNLS_SUCCESS;
}

int solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, sunrealtype) {
  Content& c = *content(S);
  sunrealtype** a = SM_COLS_D(A);
  const sunindextype* p = c.pivots;
  const sunrealtype* bd = NV_DATA_S(b);
  sunrealtype* xd = NV_DATA_S(x);
  small_ops::with_length(SM_COLUMNS_D(A), [&](auto n) {
    for (sunindextype i = 0; i < n; ++i) xd[i] = bd[i];
    for (sunindextype k = 0; k < n; ++k)
      if (p[k] != k) std::swap(xd[k], xd[p[k]]);
    for (sunindextype k = 0; k < n - 1; ++k) {
      const sunrealtype* col_k = a[k];
      const sunrealtype bk = xd[k];
      for (sunindextype i = k + 1; i < n; ++i) xd[i] -= col_k[i] * bk;
    }
    for (sunindextype k = n - 1; k > 0; --k) {
      const sunrealtype* col_k = a[k];
      xd[k] /= col_k[k];
      const sunrealtype bk = xd[k];
      for (sunindextype i = 0; i < k; ++i) xd[i] -= col_k[i] * bk;
    }
    xd[0] /= a[0][0];
  });
  c.last_flag = 0;
  return SUNLS_SUCCESS;
}

int free_solver(SUNLinearSolver S) {
  if (!S) return SUNLS_SUCCESS;
  delete content(S);
  S->content = nullptr;
  SUNLinSolFreeEmpty(S);
  return SUNLS_SUCCESS;
}

SUNLinearSolver create(SUNContext ctx) {
  SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
  if (!S) return nullptr;  // the caller reports it (a failed set-up call)
  S->content = new Content;
  S->ops->gettype = get_type;
  S->ops->getid = get_id;
  S->ops->initialize = initialize;
  S->ops->setup = setup;
  S->ops->solve = solve;
  S->ops->lastflag = last_flag;
  S->ops->free = free_solver;
  return S;
}

}  // namespace small_lu

}  // namespace roasweep::sundials_small
