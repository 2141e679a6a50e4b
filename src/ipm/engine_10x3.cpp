// Fixed-size instantiation for n = 10 states, m = 3 inputs (the quadrotor of the paper).
#include "detail/ipm_iterations_impl.hpp"
#include "detail/ipm_riccati_impl.hpp"
#include "detail/ipm_setup_impl.hpp"

namespace lbmpc::detail {

template class IpmEngine<10, 3>;

std::unique_ptr<IpmEngineBase> make_ipm_engine_10x3(const Problem& problem, const IpmSettings& settings) {
  return std::make_unique<IpmEngine<10, 3>>(problem, settings);
}

}  // namespace lbmpc::detail
