// Fixed-size unconstrained path for n = 10 states, m = 3 inputs (the quadrotor of the paper).
#include "detail/unconstrained_path_impl.hpp"

namespace lbmpc::detail {

template class UnconstrainedPath<10, 3>;

}  // namespace lbmpc::detail
