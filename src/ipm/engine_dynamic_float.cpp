// The general (dynamic-size) single-precision instantiation of the interior-point engine.
#include "detail/ipm_engine.hpp"
#include "lbmpc/detail/ipm/iterations_impl.hpp"
#include "lbmpc/detail/ipm/riccati_impl.hpp"
#include "lbmpc/detail/ipm/setup_impl.hpp"

namespace lbmpc::detail {

template class IpmCore<float, Eigen::Dynamic, Eigen::Dynamic>;

std::unique_ptr<IpmEngineBase> make_ipm_engine_dynamic_float(const Problem& problem, const IpmSettings& settings) {
  return std::make_unique<IpmEngine<float, Eigen::Dynamic, Eigen::Dynamic>>(problem, settings);
}

}  // namespace lbmpc::detail
