// Dynamic-size unconstrained path, and the choice between the instantiated sizes.
#include "detail/unconstrained_path_impl.hpp"

namespace lbmpc::detail {

template class UnconstrainedPath<Eigen::Dynamic, Eigen::Dynamic>;
extern template class UnconstrainedPath<10, 3>;

std::unique_ptr<UnconstrainedPathBase> make_unconstrained_path(const Problem& problem, double row_tolerance) {
  if (problem.dims.n == 10 && problem.dims.m == 3)
    return std::make_unique<UnconstrainedPath<10, 3>>(problem, row_tolerance);
  return std::make_unique<UnconstrainedPath<Eigen::Dynamic, Eigen::Dynamic>>(problem, row_tolerance);
}

}  // namespace lbmpc::detail
