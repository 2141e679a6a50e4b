// Dynamic-size Riccati paths, and the choice between the instantiated sizes.
#include "detail/lq_active_set_impl.hpp"

namespace lbmpc::detail {

template class LqActiveSet<Eigen::Dynamic, Eigen::Dynamic>;
extern template class LqActiveSet<10, 3>;

std::unique_ptr<LqActiveSetBase> make_lq_active_set(const Problem& problem, const LqActiveSetLimits& limits) {
  if (problem.dims.n == 10 && problem.dims.m == 3)
    return std::make_unique<LqActiveSet<10, 3>>(problem, limits);
  return std::make_unique<LqActiveSet<Eigen::Dynamic, Eigen::Dynamic>>(problem, limits);
}

}  // namespace lbmpc::detail
