#include "support/crafted_problems.hpp"

namespace lbmpc::test {

Problem double_integrator(int N) {
  Problem p = Problem::zeros(Dimensions::uniform(2, 1, N, 4, 2, 6, N));
  p.A << 1, 0.1, 0, 1;
  p.B << 0.005, 0.1;
  p.K << -1.0, -1.5;  // A + B K has spectral radius 0.925
  p.Qt.setIdentity();
  p.Qtf = 10 * Eigen::MatrixXd::Identity(2, 2);
  p.R << 1;
  for (StageConstraints& st : p.stages) {
    st.Fx << 1, 0, 0, 1, -1, 0, 0, -1;
    st.fx.setConstant(5);
    st.Fu << 1, -1;
    st.fu.setConstant(1);
  }
  p.terminal.F_xTheta << 1, 0, -1, 0, 0, 1, 0, -1, 0, 0, 0, 0;
  p.terminal.F_theta << -1, 1, 0, 0, 1, -1;
  p.terminal.f_xTheta << 0.1, 0.1, 0.1, 0.1, 2, 2;
  return p;
}

StepData double_integrator_step(const Problem& p, double position, double velocity, double target) {
  StepData step = StepData::zeros(p.dims);
  step.x_hat << position, velocity;
  Eigen::VectorXd ref(2);
  ref << target, 0;
  step.set_constant_reference(ref);
  return step;
}

Problem state_box_contradicting_terminal_set(int N) {
  Problem p = double_integrator(N);
  p.stages[N - 1].fx(2) = -3;  // -x <= -3 on xb_N
  return p;
}

Problem contradicting_input_rows(int N) {
  Problem p = double_integrator(N);
  p.stages[3].fu << -0.5, -0.6;  // u <= -0.5 and -u <= -0.6
  return p;
}

}  // namespace lbmpc::test
