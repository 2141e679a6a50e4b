#include "lbmpc/build_info.hpp"

namespace lbmpc {

BuildInfo build_info() {
  return {LBMPC_BUILD_COMPILER, LBMPC_BUILD_FLAGS, LBMPC_BUILD_TYPE, LBMPC_VERSION};
}

}  // namespace lbmpc
