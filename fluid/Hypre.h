// HypreSession: initializes hypre (HYPRE_Init) after MPI and finalizes it before MPI, once per
// process; nested sessions are no-ops. hypre_check turns a hypre error code into valveflow::Error;
// par_vector_data opens a hypre vector's local entries.
#pragma once

#include <string>

namespace valveflow::fluid {

class HypreSession {
 public:
  // Requires MPI to be initialized already (HYPRE_Init must follow MPI_Init).
  HypreSession();
  ~HypreSession();
  HypreSession(const HypreSession&) = delete;
  HypreSession& operator=(const HypreSession&) = delete;

  // True while some HypreSession is alive in this process.
  static bool active();
};

// Throws valveflow::Error naming `what` and hypre's description of `code` when code != 0, after
// clearing hypre's global error flag.
void hypre_check(int code, const std::string& what);

// This rank's entries of a HYPRE_ParVector (row ilower + r is entry r), to read and write in place.
double* par_vector_data(void* par_vector);

}  // namespace valveflow::fluid
