// The SUNDIALS glue of the CVODE driver (engine/integrator.cpp): owners of the SUNDIALS
// objects, and the fast paths for small systems that replace SUNDIALS's generic code —
// plain-loop N_Vector operations (IntegratorOptions::small_vector_ops) and a dense LU
// linear solver (IntegratorOptions::small_dense_lu), each checked against SUNDIALS's own
// in tests/test_fast_paths.cpp.
#pragma once
#include <memory>
#include <type_traits>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nonlinearsolver.h>

namespace roasweep::sundials_small {

// Owners of the SUNDIALS objects, each freed by its own destructor function.
struct NVectorFree {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct MatrixFree {
  void operator()(SUNMatrix A) const { SUNMatDestroy(A); }
};
struct LinSolFree {
  void operator()(SUNLinearSolver S) const { SUNLinSolFree(S); }
};
struct NonlinSolFree {
  void operator()(SUNNonlinearSolver S) const { SUNNonlinSolFree(S); }
};
struct CvodeFree {
  void operator()(void* mem) const { CVodeFree(&mem); }
};
struct ContextFree {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
using NVectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, NVectorFree>;
using MatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixFree>;
using LinSolPtr = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinSolFree>;
using NonlinSolPtr = std::unique_ptr<std::remove_pointer_t<SUNNonlinearSolver>, NonlinSolFree>;
using CvodePtr = std::unique_ptr<void, CvodeFree>;
using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextFree>;

namespace small_ops {
// Installs the plain-loop operations into v (and, with `fused`, the fused ones); vectors
// cloned from v inherit them.
void install(N_Vector v, bool fused);
}  // namespace small_ops

namespace small_lu {
constexpr sunindextype kMaxDim = 16;  // largest system the small LU solves
// A new solver (SUNLINEARSOLVER_DIRECT) for systems of dimension ≤ kMaxDim; null when
// SUNDIALS cannot allocate it.
SUNLinearSolver create(SUNContext ctx);
}  // namespace small_lu

}  // namespace roasweep::sundials_small
