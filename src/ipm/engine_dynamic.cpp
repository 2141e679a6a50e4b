// The general (dynamic-size) instantiation of the interior-point engine, and the choice of
// instantiation by problem size.
#include "detail/ipm_iterations_impl.hpp"
#include "detail/ipm_riccati_impl.hpp"
#include "detail/ipm_setup_impl.hpp"

namespace lbmpc::detail {

template class IpmEngine<Eigen::Dynamic, Eigen::Dynamic>;

std::unique_ptr<IpmEngineBase> make_ipm_engine_10x3(const Problem& problem, const IpmSettings& settings);

std::unique_ptr<IpmEngineBase> make_ipm_engine(const Problem& problem, const IpmSettings& settings) {
  // Fixed-size blocks make the quadrotor's stage operations 2-3x faster; other sizes run dynamic.
  if (problem.dims.n == 10 && problem.dims.m == 3) return make_ipm_engine_10x3(problem, settings);
  return std::make_unique<IpmEngine<Eigen::Dynamic, Eigen::Dynamic>>(problem, settings);
}

}  // namespace lbmpc::detail
