// Fixed-size instantiations for n = 10 states, m = 3 inputs (the quadrotor of the paper).
#include "detail/ipm_engine.hpp"
#include "lbmpc/detail/ipm/iterations_impl.hpp"
#include "lbmpc/detail/ipm/riccati_impl.hpp"
#include "lbmpc/detail/ipm/setup_impl.hpp"

namespace lbmpc::detail {

template class IpmCore<double, 10, 3>;
template class IpmCore<float, 10, 3>;

std::unique_ptr<IpmEngineBase> make_ipm_engine_10x3(const Problem& problem, const IpmSettings& settings,
                                                    Precision precision) {
  if (precision == Precision::Single) return std::make_unique<IpmEngine<float, 10, 3>>(problem, settings);
  return std::make_unique<IpmEngine<double, 10, 3>>(problem, settings);
}

}  // namespace lbmpc::detail
