// Example 01: one QP, two solvers.
//
// Builds the paper's quadrotor with a horizon of N = 30, starts it hovering at 2 m altitude
// (z = -2 in north-east-down axes) with a reference of 1 m (z = -1) and the constant learned model
// (oracle), then solves the same QP with the sparse interior-point solver and with the dense
// active-set solver. Prints status, iterations and the input to apply, u0, of each, and exits 1 if
// the two u0 differ by more than 1e-6.
//
// Python twin: 01_single_solve.py.
#include <cstdio>
#include <string>

#include <lbmpc/dense_active_set.hpp>
#include <lbmpc/quadrotor.hpp>
#include <lbmpc/sparse_ipm.hpp>

// Prints "name: status, iterations, u0 = [...]" for a solver that has just solved.
static void print_result(const char* name, const lbmpc::QpSolver& solver) {
  const Eigen::VectorXd u0 = solver.solution().u0();
  std::printf("%-18s status %-8s iterations %3d  u0 = [% .9f, % .9f, % .9f]\n", name,
              std::string(lbmpc::to_string(solver.info().status)).c_str(), solver.info().iterations,
              u0(0), u0(1), u0(2));
}

int main() {
  // 1. The constant problem data: model, weights, constraints, terminal set.
  const lbmpc::Problem problem = lbmpc::quadrotor::problem(30);

  // 2. The data of this control step: state estimate, learned model (oracle), reference.
  lbmpc::StepData step = lbmpc::StepData::zeros(problem.dims);
  lbmpc::quadrotor::set_constant_oracle(step);
  step.x_hat = lbmpc::quadrotor::hover_state(-2.0);                   // hovering at 2 m
  step.set_constant_reference(lbmpc::quadrotor::hover_state(-1.0));   // go to 1 m

  // 3. The sparse interior-point solver: setup once (validates, allocates), then update + solve.
  lbmpc::SparseIpmSolver sparse;
  lbmpc::throw_if_error(sparse.setup(problem));
  lbmpc::throw_if_error(sparse.update(step));
  const lbmpc::SolveStatus sparse_status = sparse.solve();
  print_result("sparse-ipm", sparse);

  // 4. The dense active-set solver, same calls.
  lbmpc::DenseActiveSetSolver dense;
  lbmpc::throw_if_error(dense.setup(problem));
  lbmpc::throw_if_error(dense.update(step));
  const lbmpc::SolveStatus dense_status = dense.solve();
  print_result("dense-active-set", dense);

  // 5. Both solve the same QP, so they must give the same input.
  if (sparse_status != lbmpc::SolveStatus::Solved || dense_status != lbmpc::SolveStatus::Solved) {
    std::printf("FAILED: a solver did not solve\n");
    return 1;
  }
  const double difference = (sparse.solution().u0() - dense.solution().u0()).cwiseAbs().maxCoeff();
  std::printf("max |u0 difference| = %.3e\n", difference);
  if (difference > 1e-6) {
    std::printf("FAILED: the solvers disagree by more than 1e-6\n");
    return 1;
  }
  return 0;
}
