#include "lbmpc/quadrotor.hpp"

#include <string>

#include "lbmpc/io.hpp"

namespace lbmpc::detail {
extern const unsigned char kQuadN5Bin[];
extern const std::size_t kQuadN5Bin_size;
}  // namespace lbmpc::detail

namespace lbmpc::quadrotor {

Problem problem(int N) {
  if (N < 1) throw InputError("N: must be >= 1, got " + std::to_string(N));
  // quad_N5.bin as written by the original design scripts: n=10, m=3, N=5, lx=20, lu=6, lt=36.
  static const Problem base = bin_problem_from_bytes(
      std::string(reinterpret_cast<const char*>(detail::kQuadN5Bin), detail::kQuadN5Bin_size),
      Dimensions::uniform(kStates, kInputs, 5, 20, 6, 36, 1), nullptr, "built-in quad_N5.bin");
  return base.with_horizon(N);
}

void set_constant_oracle(StepData& step, double factor) {
  step.L.setZero(kStates, kStates);
  step.M.setZero(kStates, kInputs);
  step.t.setZero(kStates);
  step.L(3, 2) = step.L(3, 3) = step.L(7, 6) = step.L(7, 7) = 0.01 * factor;
  step.M(3, 0) = step.M(7, 1) = 0.001 * factor;
  step.M(9, 2) = 1e-5 * factor;
  step.t(1) = step.t(3) = step.t(5) = step.t(7) = 1e-3 * factor;
  step.t(8) = 1e-5 * factor;
  step.t(9) = 80 * 1e-5 * factor;
}

Eigen::VectorXd hover_state(double z) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(kStates);
  x(8) = z;
  return x;
}

}  // namespace lbmpc::quadrotor
