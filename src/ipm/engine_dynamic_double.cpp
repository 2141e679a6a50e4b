// The general (dynamic-size) double instantiation of the interior-point engine, and the choice of
// instantiation by problem size and precision. (One instantiation per file: each takes a minute
// to compile, and separate files build in parallel.)
#include "detail/ipm_engine.hpp"
#include "lbmpc/detail/ipm/iterations_impl.hpp"
#include "lbmpc/detail/ipm/riccati_impl.hpp"
#include "lbmpc/detail/ipm/setup_impl.hpp"

namespace lbmpc::detail {

template class IpmCore<double, Eigen::Dynamic, Eigen::Dynamic>;

std::unique_ptr<IpmEngineBase> make_ipm_engine_10x3_double(const Problem& problem, const IpmSettings& settings);
std::unique_ptr<IpmEngineBase> make_ipm_engine_10x3_float(const Problem& problem, const IpmSettings& settings);
std::unique_ptr<IpmEngineBase> make_ipm_engine_dynamic_float(const Problem& problem, const IpmSettings& settings);

std::unique_ptr<IpmEngineBase> make_ipm_engine(const Problem& problem, const IpmSettings& settings,
                                               Precision precision) {
  const bool single = precision == Precision::Single;
  // Fixed-size blocks make the quadrotor's stage operations 2-3x faster; other sizes run dynamic.
  if (problem.dims.n == 10 && problem.dims.m == 3)
    return single ? make_ipm_engine_10x3_float(problem, settings) : make_ipm_engine_10x3_double(problem, settings);
  if (single) return make_ipm_engine_dynamic_float(problem, settings);
  return std::make_unique<IpmEngine<double, Eigen::Dynamic, Eigen::Dynamic>>(problem, settings);
}

}  // namespace lbmpc::detail
