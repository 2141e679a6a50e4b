// Fixed-size float instantiation for n = 10 states, m = 3 inputs (the quadrotor of the paper).
#include "detail/ipm_engine.hpp"
#include "lbmpc/detail/ipm/iterations_impl.hpp"
#include "lbmpc/detail/ipm/riccati_impl.hpp"
#include "lbmpc/detail/ipm/setup_impl.hpp"

namespace lbmpc::detail {

template class IpmCore<float, 10, 3>;

std::unique_ptr<IpmEngineBase> make_ipm_engine_10x3_float(const Problem& problem, const IpmSettings& settings) {
  return std::make_unique<IpmEngine<float, 10, 3>>(problem, settings);
}

}  // namespace lbmpc::detail
