// Example 04: your own plant and your own oracle in the learning closed loop.
//
// Copy this to start a closed loop of your own. It shows the three pieces `lbmpc::simulate` takes
// besides the problem:
//  - a Plant: here a quadrotor whose real thrust is 6 % weaker than the nominal model's, with a
//    constant downdraft (derive from lbmpc::Plant and implement reset/step/state/measure);
//  - an Oracle: here a deliberately simple one of your own that learns only the vertical-velocity
//    offset t(9) by exponential averaging of the residual (derive from lbmpc::Oracle and
//    implement observe/name; the base keeps the estimate inside its bounds for you);
//  - the references and, optionally, a state estimator (here: the measurement itself).
// It then flies the same loop with the library's RLS oracle for comparison.
//
// Prints the steady-state altitude error with both oracles. Exits 1 if any solve failed, or if the
// learned loops do not hold 1 m within 2 cm while the nominal model alone (no learning) is off by
// more than 5 cm.
#include <cmath>
#include <cstdio>

#include <lbmpc/learning/rls_oracle.hpp>
#include <lbmpc/quadrotor.hpp>
#include <lbmpc/sim/simulation.hpp>

namespace {

// x+ = A x + B_true u + s + downdraft: thrust 6 % weaker than modelled, 0.2 m/s^2 downdraft.
class WeakThrustQuadrotor final : public lbmpc::Plant {
 public:
  explicit WeakThrustQuadrotor(const lbmpc::Problem& problem) : A_(problem.A), B_(problem.B), s_(problem.s) {
    B_(8, 2) *= 0.94;
    B_(9, 2) *= 0.94;
    s_(9) += 0.2 * lbmpc::quadrotor::kPeriod;  // z points down: a downdraft adds to vz
  }
  int num_states() const override { return 10; }
  int num_inputs() const override { return 3; }
  void reset(const Eigen::VectorXd& x0) override { x_ = x0; }
  void step(const Eigen::VectorXd& u) override { x_ = A_ * x_ + B_ * u + s_; }
  const Eigen::VectorXd& state() const override { return x_; }
  void measure(Eigen::VectorXd& y) override { y = x_; }  // a perfect sensor

 private:
  Eigen::MatrixXd A_, B_;
  Eigen::VectorXd s_, x_;
};

// Learns t(9) as an exponential average of the vertical-velocity residual.
class VerticalOffsetOracle final : public lbmpc::Oracle {
 public:
  using lbmpc::Oracle::Oracle;
  void observe(const lbmpc::Transition& transition) override {
    residual(transition, residual_);  // x_now - (A x_prev + B u_prev + s)
    estimate_(0) += 0.05 * (residual_(9) - estimate_(0));
    clip_estimate();  // keep the oracle bounded, as LBMPC requires
  }
  std::string name() const override { return "vertical-offset"; }

 private:
  Eigen::VectorXd residual_;
};

double steady_altitude_error(const lbmpc::SimulationLog& log) {
  double error = 0;
  for (int k = log.steps / 2; k < log.steps; ++k) error += std::abs(log.x_true(8, k) - log.reference(8, k));
  return error / (log.steps - log.steps / 2);
}

}  // namespace

int main() {
  const lbmpc::Problem problem = lbmpc::quadrotor::problem(10);
  WeakThrustQuadrotor plant(problem);

  // One parameter, t(9), within +-dT * 1 m/s^2.
  lbmpc::ParameterStructure mine;
  mine.n = 10;
  mine.m = 3;
  mine.parameters = {{lbmpc::ParameterKind::Offset, 9, 0, -0.025, 0.025, 0.0, "t_9"}};
  VerticalOffsetOracle own_oracle(mine, problem.A, problem.B, problem.s);
  lbmpc::RlsOracle rls(lbmpc::quadrotor::learning_structure(), problem.A, problem.B, problem.s);

  lbmpc::StepData initial = lbmpc::StepData::zeros(problem.dims);
  initial.set_constant_reference(lbmpc::quadrotor::hover_state(-1.0));  // hold 1 m
  lbmpc::SimulationSettings settings;
  settings.steps = 600;  // 15 s
  // settings.references = [](int k, lbmpc::StepData& step) { ... };  // moving references
  // settings.estimator = [](int k, const Eigen::VectorXd& y, const Eigen::VectorXd& u, Eigen::VectorXd& x_hat) { ... };
  const Eigen::VectorXd x0 = lbmpc::quadrotor::hover_state(-1.0);

  const lbmpc::SimulationLog own = lbmpc::simulate(problem, plant, own_oracle, initial, x0, {}, settings);
  const lbmpc::SimulationLog learned = lbmpc::simulate(problem, plant, rls, initial, x0, {}, settings);
  const double learned_t9 = own_oracle.estimate()(0);
  settings.learning = false;  // the same oracle, never observing: the nominal model alone
  own_oracle.reset();
  const lbmpc::SimulationLog nominal = lbmpc::simulate(problem, plant, own_oracle, initial, x0, {}, settings);

  const double e_own = steady_altitude_error(own), e_rls = steady_altitude_error(learned),
               e_none = steady_altitude_error(nominal);
  std::printf("steady-state altitude error: no learning %.4f m, own oracle %.4f m (t9 = %.5f), RLS %.4f m\n", e_none,
              e_own, learned_t9, e_rls);
  const int failures = own.failures + learned.failures + nominal.failures;
  std::printf("failed solves: %d\n", failures);
  return failures == 0 && e_own < 0.02 && e_rls < 0.02 && e_none > 0.05 ? 0 : 1;
}
