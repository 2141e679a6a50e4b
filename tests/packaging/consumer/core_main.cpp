// Uses the installed embeddable core (lbmpc::core) the way firmware would: built with
// -fno-exceptions -fno-rtti, no lbmpc::lbmpc. A double integrator (dt 0.1, |u| <= 1, terminal set
// |x - theta| <= 0.1, |v| <= 0.1) from x = (-0.1, 0) to 0 at N = 10, solved in double and in float;
// exits 0 only if both are Solved and agree, with u0 inside its bounds (not merely saturated).
#include <cmath>
#include <cstdio>

#include <lbmpc/sparse_ipm.hpp>

int main() {
  const int n = 2, m = 1, N = 10;
  lbmpc::Problem p = lbmpc::Problem::zeros(lbmpc::Dimensions::uniform(n, m, N, 0, 2, 6, N));
  p.A << 1, 0.1, 0, 1;
  p.B << 0.005, 0.1;
  p.K << -1, -1.5;
  p.R << 0.1;
  for (auto& stage : p.stages) {
    stage.Fu << 1, -1;
    stage.fu << 1, 1;
  }
  p.terminal.F_xTheta << 1, 0, -1, 0, 0, 1, 0, -1, 0, 0, 0, 0;
  p.terminal.F_theta << -1, 1, 0, 0, 1, -1;
  p.terminal.f_xTheta << 0.1, 0.1, 0.1, 0.1, 2, 2;
  lbmpc::StepData step = lbmpc::StepData::zeros(p.dims);
  step.x_hat << -0.1, 0;

  double u0[2] = {0, 0};
  int k = 0;
  for (lbmpc::Precision precision : {lbmpc::Precision::Double, lbmpc::Precision::Single}) {
    lbmpc::SparseIpmSolver solver;
    const lbmpc::IpmSettings settings =
        precision == lbmpc::Precision::Single ? lbmpc::IpmSettings::single_precision() : lbmpc::IpmSettings{};
    const lbmpc::Error e = solver.setup(p, settings, precision);
    if (!e.ok()) {
      std::printf("core consumer: setup failed: %s\n", e.message.c_str());
      return 1;
    }
    if (!solver.update(step).ok() || solver.solve() != lbmpc::SolveStatus::Solved) return 1;
    u0[k++] = solver.solution().u(0, 0);
  }
  std::printf("core consumer: u0 double %.9f, float %.9f\n", u0[0], u0[1]);
  return std::abs(u0[0]) < 0.99 && std::abs(u0[0] - u0[1]) <= 1e-4 * (1 + std::abs(u0[0])) ? 0 : 1;
}
