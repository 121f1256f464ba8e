#include "fluid/Hypre.h"

#include <HYPRE_utilities.h>
#include <_hypre_parcsr_mv.h>
#include <mpi.h>

#include "amr/Error.h"

namespace valveflow::fluid {

namespace {
int session_depth = 0;
}

HypreSession::HypreSession() {
  int init = 0;
  MPI_Initialized(&init);
  if (!init) throw Error("HypreSession: MPI is not initialized; create an MpiSession (MPI_Init) first");
  if (session_depth++ == 0) hypre_check(HYPRE_Init(), "HYPRE_Init");
}

HypreSession::~HypreSession() {
  if (--session_depth > 0) return;
  int fin = 0;
  MPI_Finalized(&fin);
  if (!fin) HYPRE_Finalize();
}

bool HypreSession::active() { return session_depth > 0; }

void hypre_check(int code, const std::string& what) {
  if (code == 0) return;
  char descr[256] = {};
  HYPRE_DescribeError(code, descr);
  HYPRE_ClearAllErrors();
  throw Error(what + " failed: hypre error " + std::to_string(code) + " (" + descr + ")");
}

double* par_vector_data(void* par_vector) {
  return hypre_VectorData(hypre_ParVectorLocalVector(static_cast<hypre_ParVector*>(par_vector)));
}

}  // namespace valveflow::fluid
