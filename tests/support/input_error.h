// The message of the InputError a callable throws, for tests that check what an error names.
#pragma once

#include <string>

#include "amr/Error.h"

namespace valveflow::testing {

// e.what() of the InputError that f() throws, or "" when it throws none (other exceptions pass).
template <class F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace valveflow::testing
