// The general (dynamic-size) instantiations of the interior-point engine, and the choice of
// instantiation by problem size and precision.
#include "detail/ipm_engine.hpp"
#include "lbmpc/detail/ipm/iterations_impl.hpp"
#include "lbmpc/detail/ipm/riccati_impl.hpp"
#include "lbmpc/detail/ipm/setup_impl.hpp"

namespace lbmpc::detail {

template class IpmCore<double, Eigen::Dynamic, Eigen::Dynamic>;
template class IpmCore<float, Eigen::Dynamic, Eigen::Dynamic>;

std::unique_ptr<IpmEngineBase> make_ipm_engine_10x3(const Problem& problem, const IpmSettings& settings,
                                                    Precision precision);

std::unique_ptr<IpmEngineBase> make_ipm_engine(const Problem& problem, const IpmSettings& settings,
                                               Precision precision) {
  // Fixed-size blocks make the quadrotor's stage operations 2-3x faster; other sizes run dynamic.
  if (problem.dims.n == 10 && problem.dims.m == 3) return make_ipm_engine_10x3(problem, settings, precision);
  if (precision == Precision::Single)
    return std::make_unique<IpmEngine<float, Eigen::Dynamic, Eigen::Dynamic>>(problem, settings);
  return std::make_unique<IpmEngine<double, Eigen::Dynamic, Eigen::Dynamic>>(problem, settings);
}

}  // namespace lbmpc::detail
