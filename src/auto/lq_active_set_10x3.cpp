// Fixed-size Riccati paths for n = 10 states, m = 3 inputs (the quadrotor of the paper).
#include "detail/lq_active_set_host.hpp"
#include "lbmpc/detail/auto/lq_active_set_impl.hpp"

namespace lbmpc::detail {

template class LqActiveSet<double, 10, 3>;

}  // namespace lbmpc::detail
