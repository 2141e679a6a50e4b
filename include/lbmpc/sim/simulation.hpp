#pragma once
/// \file simulation.hpp
/// The LBMPC closed loop with learning: every period, measure the plant -> estimate the state ->
/// the oracle learns from the last transition and sets L, M, t -> solve (through a
/// `SafeController`, so a failed solve still gives a safe input) -> apply u0 to the plant. Every
/// step is logged; `write_csv` writes the log.
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "lbmpc/learning/oracle.hpp"
#include "lbmpc/safe_controller.hpp"
#include "lbmpc/scenario.hpp"
#include "lbmpc/sim/plant.hpp"
#include "lbmpc/solver.hpp"

namespace lbmpc {

/// How to run `simulate`.
struct SimulationSettings {
  int steps = 1000;                  ///< control periods, >= 1
  double period = 0.025;             ///< seconds per period (for the log's time column), > 0
  bool learning = true;              ///< false: the oracle never observes (its estimate stays at the priors)
  SafeControllerSettings safety;     ///< fallback policy when a solve fails
  /// Sets the references (xstar, and ustar/has_ustar if wanted) of step k; empty: the initial
  /// step's references are kept.
  std::function<void(int k, StepData& step)> references;
  /// State estimator: from the measurement y (n) and the previous input, writes x_hat (n);
  /// empty: x_hat = y.
  std::function<void(int k, const Eigen::VectorXd& y, const Eigen::VectorXd& u_prev, Eigen::VectorXd& x_hat)>
      estimator;
  /// Tolerance of the violation counts, relative: a row holds if a x <= b + tol (1 + |b|). 1e-6.
  double violation_tolerance = 1e-6;
  std::function<void(int)> on_step;  ///< progress callback (steps done); may be empty
  /// Called before every step is solved with its index and the data the solver gets (x_hat, the
  /// oracle's L, M, t, references), as ScenarioSettings::on_step_data: `--record`. May be empty.
  std::function<void(int k, const StepData& step)> on_step_data;
  /// Checks ranges; the message names the field.
  [[nodiscard]] Error validate() const;
};

/// Everything that happened in one closed loop. Columns are steps k = 0..steps-1.
struct SimulationLog {
  SolverKind solver = SolverKind::SparseIpm;  ///< the solver that drove the loop
  std::string oracle;             ///< the oracle's name
  int N = 0;                      ///< horizon
  int steps = 0;                  ///< steps run
  double period = 0;              ///< seconds per step
  Eigen::MatrixXd x_true;         ///< n x steps, true state at step k (before its input)
  Eigen::MatrixXd x_hat;          ///< n x steps, the estimate the solver got
  Eigen::MatrixXd reference;      ///< n x steps, xstar of the first stage
  Eigen::MatrixXd u;              ///< m x steps, input applied
  Eigen::MatrixXd parameters;     ///< oracle parameters x steps, the estimate used at step k
  std::vector<std::string> parameter_names;  ///< one per parameter row
  Eigen::VectorXd parameter_lower, parameter_upper;  ///< the oracle's bounds
  std::vector<double> solve_us;   ///< solve time of every step, microseconds
  std::vector<int> iterations;    ///< iterations of every step
  std::vector<SolveStatus> status;     ///< solver status of every step
  std::vector<ControlSource> source;   ///< where each applied input came from
  Eigen::VectorXd x_final;        ///< true state after the last step
  int failures = 0;               ///< solves whose status was not Solved
  int fallbacks = 0;              ///< steps whose input came from the fallback
  int input_violations = 0;       ///< applied inputs violating Fu[0] u <= fu[0]
  /// Steps whose true state (after the step) violates the state rows Fx[0] of the problem.
  int state_violations = 0;
  /// The largest violation of such a row by the true state (0 when none), in the row's units.
  double max_state_violation = 0;
  /// Solved steps whose nominal prediction xb_1..xb_N or inputs violate their hard stage rows or
  /// whose xb_j, theta violate the hard terminal rows: must be 0 (the solver's own feasibility;
  /// soft rows may be violated, their slacks are counted below).
  int prediction_violations = 0;
  /// Solved steps whose answer violated a soft row (ControlSource::Softened), and the largest
  /// slack of any step's answer (0 without soft rows).
  int softened_steps = 0;
  double max_slack = 0;
  /// Auto only (else 0): steps answered by the unconstrained solution / the Riccati active set /
  /// a hand-over to the constrained solver.
  int unconstrained_steps = 0, riccati_active_set_steps = 0, handed_over_steps = 0;
  TimingStats timing;             ///< of solve_us
};

/// Runs the closed loop from the plant state `x0`. `initial` gives the sizes and the initial
/// references; the oracle's estimate overwrites its L, M, t. Throws InputError on bad input.
SimulationLog simulate(const Problem& problem, Plant& plant, Oracle& oracle, const StepData& initial,
                       const Eigen::VectorXd& x0, const SolverOptions& solver, const SimulationSettings& settings);

/// Writes the log as CSV with a header: step, time, x_<name>, xhat_<name>, ref_<name>, u_<name>,
/// solve_us, iterations, status, source, then one column per oracle parameter. `state_names` and
/// `input_names` name the columns (empty: x0, x1, ... and u0, u1, ...).
void write_csv(const SimulationLog& log, std::ostream& out, const std::vector<std::string>& state_names = {},
               const std::vector<std::string>& input_names = {});

}  // namespace lbmpc
