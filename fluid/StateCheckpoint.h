// Reading the integrator's checkpointed state (INSHierarchyIntegrator::restore): the checks that
// the file holds what the integrator wrote, with InputErrors that name the file.
#pragma once

#include <string>

#include "amr/Checkpoint.h"
#include "amr/Error.h"

namespace valveflow::fluid {

// meta.strings["integrator"] must be `name`; otherwise the checkpoint was written by another kind of
// run (`what` says which kind this integrator is, for the message).
template <int D>
void require_integrator(const amr::CheckpointReader<D>& in, const std::string& name,
                        const std::string& what) {
  const auto& s = in.meta().strings;
  const auto it = s.find("integrator");
  const std::string found = it == s.end() ? "none" : "'" + it->second + "'";
  if (it == s.end() || it->second != name)
    throw InputError("checkpoint '" + in.path() + "' holds no " + what + " state (its integrator is " +
                     found + ", this run needs '" + name +
                     "'): restart from a checkpoint of the same scene setup");
}

// A scalar the integrator wrote; InputError when it is missing.
template <int D>
double meta_scalar(const amr::CheckpointReader<D>& in, const std::string& key) {
  const auto& s = in.meta().scalars;
  const auto it = s.find(key);
  if (it == s.end())
    throw InputError("checkpoint '" + in.path() + "' has no meta scalar '" + key +
                     "'; it is damaged or older");
  return it->second;
}

}  // namespace valveflow::fluid
