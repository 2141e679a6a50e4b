// Solves the built-in quadrotor at N = 10 through the installed lbmpc package; exits 0 only if
// the QP is Solved. Built by tests/packaging/test_install.sh against `cmake --install`'s prefix.
#include <cstdio>
#include <string>

#include <lbmpc/quadrotor.hpp>
#include <lbmpc/sparse_ipm.hpp>

int main() {
  const lbmpc::Problem problem = lbmpc::quadrotor::problem(10);
  lbmpc::StepData step = lbmpc::StepData::zeros(problem.dims);
  lbmpc::quadrotor::set_constant_oracle(step);
  step.x_hat = lbmpc::quadrotor::hover_state(-2.0);
  step.set_constant_reference(lbmpc::quadrotor::hover_state(-1.0));

  lbmpc::SparseIpmSolver solver;
  lbmpc::throw_if_error(solver.setup(problem));
  lbmpc::throw_if_error(solver.update(step));
  const lbmpc::SolveStatus status = solver.solve();
  const Eigen::VectorXd u0 = solver.solution().u0();
  std::printf("consumer: status %s, iterations %d, u0 = [%.9f, %.9f, %.9f]\n",
              std::string(lbmpc::to_string(status)).c_str(), solver.info().iterations, u0(0), u0(1), u0(2));
  return status == lbmpc::SolveStatus::Solved ? 0 : 1;
}
