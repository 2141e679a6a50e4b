// Fixed-size Riccati paths for n = 10 states, m = 3 inputs (the quadrotor of the paper).
#include "detail/lq_active_set_impl.hpp"

namespace lbmpc::detail {

template class LqActiveSet<10, 3>;

}  // namespace lbmpc::detail
