#include "fluid/BoundaryModel.h"

#include "amr/Error.h"

namespace valveflow::fluid {

void ResistanceModel::set_state(const std::vector<double>& s) {
  if (s.size() != 2)
    throw InputError("a resistance model's state has 2 numbers (p, Q), got " + std::to_string(s.size()));
  p_ = s[0];
  Q_ = s[1];
}

}  // namespace valveflow::fluid
