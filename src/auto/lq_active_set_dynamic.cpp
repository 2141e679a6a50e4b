// Dynamic-size Riccati paths, and the choice between the instantiated sizes.
#include "detail/lq_active_set_host.hpp"
#include "lbmpc/detail/auto/lq_active_set_impl.hpp"

namespace lbmpc::detail {

template class LqActiveSet<double, Eigen::Dynamic, Eigen::Dynamic>;
extern template class LqActiveSet<double, 10, 3>;

std::unique_ptr<LqActiveSetBase> make_lq_active_set(const Problem& problem, const LqActiveSetLimits& limits) {
  if (problem.dims.n == 10 && problem.dims.m == 3)
    return std::make_unique<HostLqActiveSet<10, 3>>(problem, limits);
  return std::make_unique<HostLqActiveSet<Eigen::Dynamic, Eigen::Dynamic>>(problem, limits);
}

}  // namespace lbmpc::detail
