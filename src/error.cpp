#include "lbmpc/error.hpp"

namespace lbmpc {

void throw_if_error(const Error& error) {
  if (!error.ok()) throw InputError(error.message);
}

}  // namespace lbmpc
