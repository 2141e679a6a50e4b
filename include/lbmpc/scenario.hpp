#pragma once
/// \file scenario.hpp
/// The reference closed loops of lbmpc-qp.md on the built-in quadrotor: `hover` (2 m -> 1 m),
/// `steps` (1 m left/right every 80 steps) and `disturbed`, with a constant or a varying oracle.
/// The plant is the nominal model, x(k+1) = A x(k) + B u_0(k) + s (+ noise for `disturbed`).
/// Also the soak, the closed loop of `lbmpc tune`, and `replay_steps`, which solves recorded steps.
#include <string_view>
#include <optional>
#include <vector>

#include <Eigen/Dense>

#include <functional>

#include "lbmpc/auto_solver.hpp"
#include "lbmpc/safe_controller.hpp"
#include "lbmpc/settings.hpp"
#include "lbmpc/solver.hpp"
#include "lbmpc/status.hpp"

namespace lbmpc {

/// Which reference closed loop.
enum class Scenario {
  Hover,  ///< from 2 m to 1 m altitude; no constraint becomes active
  Steps,  ///< from hover at 1 m, 1 m left for 80 steps, back for 80, ...; roll saturates
  /// The hard steps of lbmpc-qp.md: from hover at 1 m, a new random hover target every
  /// `ScenarioSettings::hold_steps` steps (from step 0), the varying oracle whatever
  /// `ScenarioSettings::oracle` says, and plant noise uniform in `disturbance_fraction` times the
  /// box W of quadrotor.md; deterministic from `ScenarioSettings::seed`.
  Disturbed,
};
/// How the oracle behaves along the run.
enum class OracleMode {
  Constant,  ///< the constant oracle of lbmpc-qp.md
  Varying,   ///< each entry times (1 + 0.2 sin(2 pi k / 100)) at step k
};

/// The CLI name of a scenario: hover, steps, disturbed.
std::string_view to_string(Scenario scenario);
/// The scenario of a CLI name; nullopt when unknown.
std::optional<Scenario> scenario_from_string(std::string_view name);
/// The CLI name of an oracle mode: constant, varying.
std::string_view to_string(OracleMode mode);
/// The oracle mode of a CLI name; nullopt when unknown.
std::optional<OracleMode> oracle_mode_from_string(std::string_view name);

/// What to run.
struct ScenarioSettings {
  Scenario scenario = Scenario::Hover;   ///< which closed loop
  OracleMode oracle = OracleMode::Constant; ///< oracle behaviour
  int N = 30;                            ///< horizon, >= 1 (ignored when `problem` is set)
  int steps = 1000;                      ///< closed-loop steps, >= 1
  /// The problem to fly instead of the built-in quadrotor::problem(N), e.g. one from
  /// `lbmpc design`; it must have the quadrotor's n = 10 and m = 3. Default: the built-in one.
  std::optional<Problem> problem;
  /// Fly the soft variant (docs/problem.md, "Soft constraints"): quadrotor::soft_problem(N), or
  /// `problem` with its state and terminal rows softened by quadrotor::kSoftL1, kSoftL2 unless it
  /// has soft rows of its own. Default false (a problem with soft rows is flown soft anyway).
  bool soft = false;
  SolverOptions solver;                  ///< solver driving the loop (and its settings)
  SafeControllerSettings safety;         ///< fallback policy when a solve fails
  /// Disturbed only: seed of the targets and the noise. Default 1.
  unsigned seed = 1;
  /// Disturbed only: steps between target jumps, >= 1. Default 40.
  int hold_steps = 40;
  /// Disturbed only: noise bound as a fraction of W, in [0, 1]. Default 0.5.
  double disturbance_fraction = 0.5;
  /// Called after every step with the number of steps done (progress display); may be empty.
  std::function<void(int)> on_step;
  /// Called before every step is solved with its index and its data (x_hat, oracle, references):
  /// `--record` writes them out. May be empty.
  std::function<void(int, const StepData&)> on_step_data;
};

/// Per-run statistics and per-step records.
struct ScenarioResult {
  SolverKind solver = SolverKind::SparseIpm; ///< which solver
  int N = 0;                       ///< horizon
  int steps = 0;                   ///< steps run
  double median_us = 0;            ///< median solve time, microseconds
  double mean_us = 0;              ///< mean solve time
  double p99_us = 0;               ///< 99th percentile solve time (nearest rank)
  double max_us = 0;               ///< largest solve time
  double mean_iterations = 0;      ///< mean iterations per solve
  double mean_polish_attempts = 0; ///< mean polishes tried per solve (interior point; each about one iteration's cost)
  int max_iterations = 0;          ///< largest iterations of one solve
  int failures = 0;                ///< solves whose status was not Solved
  int fallbacks = 0;               ///< steps whose input came from the fallback (= failures)
  /// Solved steps whose answer violated a soft row (SolveInfo::softened; their input was applied,
  /// ControlSource::Softened). 0 for a problem without soft rows.
  int softened_steps = 0;
  double max_slack = 0;            ///< largest soft-row slack of any step's answer (0 without soft rows)
  /// Steps whose state (x_hat, the plant's state in these loops) violated the state rows of stage 0,
  /// Fx[0] x <= fx[0] (for the quadrotor the box X of quadrotor.md), by more than 1e-9 (1 + |fx|)
  int state_violations = 0;
  double max_state_violation = 0;  ///< the largest such violation (0 when none)
  /// Mean over the steps of (x - x*)' Qt (x - x*), x* the step's first reference (xstar column 0):
  /// how well the loop tracked
  double tracking_cost = 0;
  int projections = 0;             ///< steps whose input had to be projected onto Fu[0] u <= fu[0]
  /// Applied inputs violating Fu[0] u <= fu[0] by more than 1e-9 (1 + |fu|), checked
  /// independently of the controller: must be 0.
  int input_violations = 0;
  double final_z = 0;              ///< altitude state x(8) after the last step
  /// Largest |u0 - u0 of the driving solver| (max-norm) over the steps both solved; 0 for the driver.
  double max_u0_difference = 0;
  std::vector<double> solve_us;    ///< solve time of every step
  std::vector<int> iterations;     ///< iterations of every step
  std::vector<SolveStatus> status; ///< status of every step
  std::vector<Eigen::VectorXd> u0; ///< the solver's u0 of every step (last iterate on failure)
  std::vector<Eigen::VectorXd> applied; ///< the input applied (the controller's safe input)
  std::vector<ControlSource> source;    ///< where each applied input came from
  std::vector<double> slack;       ///< the largest soft-row slack of every step's answer (0 without soft rows)
  std::vector<Eigen::VectorXd> x;  ///< state before every step
  /// auto only: the path that answered every step (empty for the other solvers)
  std::vector<AutoPath> paths;
  /// auto only: steps answered by the unconstrained solution / the Riccati active set / a
  /// hand-over to the constrained solver
  int unconstrained_steps = 0, riccati_active_set_steps = 0, handed_over_steps = 0;
};

/// Runs the closed loop with `settings.solver`. Throws InputError on bad settings.
ScenarioResult run_scenario(const ScenarioSettings& settings);

/// Runs the closed loop once with every solver of `solvers` solving every step's QP, each inside a
/// `SafeController`; the first one's input drives the plant, so all solve the same states and
/// their u0 can be compared.
/// `settings.solver` is ignored. One result per solver, in order. Throws InputError.
std::vector<ScenarioResult> run_scenario_with(const ScenarioSettings& settings,
                                              const std::vector<SolverOptions>& solvers);

/// A closed loop on any problem, as `lbmpc tune` runs it: x_hat = x every step, oracle and
/// references as in `step`, plant x+ = A x + B u0 + s + w with w Gaussian (standard deviation
/// `disturbance` per state, fixed `seed`). The first solver drives the plant.
struct ClosedLoopSettings {
  int steps = 200;             ///< closed-loop steps, >= 1
  double disturbance = 0;      ///< standard deviation of the additive plant noise per state, >= 0
  unsigned seed = 1;           ///< seed of the noise
  SafeControllerSettings safety;  ///< fallback policy when a solve fails
  std::function<void(int)> on_step;  ///< progress callback (steps done); may be empty
};
/// Runs that loop with every solver of `solvers`; one result per solver. Throws InputError.
std::vector<ScenarioResult> run_closed_loop(const Problem& problem, const StepData& step,
                                            const ClosedLoopSettings& settings,
                                            const std::vector<SolverOptions>& solvers);

/// The long randomised closed loop of the reliability checks, on the built-in quadrotor: the
/// oracle changes every step (the varying oracle of lbmpc-qp.md), the reference jumps to a random
/// hover point every `hold_steps` steps (x in [-1.5, 1.5], y in [-2, 2], z in [-2.5, -0.5] m), and
/// the plant is the nominal model plus noise drawn uniformly from `disturbance_fraction` times the
/// model-mismatch box W of quadrotor.md, the disturbance the constraints are robustified for.
struct SoakSettings {
  int N = 30;                       ///< horizon, >= 1
  bool soft = false;                ///< fly quadrotor::soft_problem(N) instead of the hard problem
  int steps = 100000;               ///< closed-loop steps, >= 1
  SolverOptions solver;             ///< solver and its settings
  SafeControllerSettings safety;    ///< fallback policy
  double disturbance_fraction = 0.5;  ///< noise bound as a fraction of W, in [0, 1]
  int hold_steps = 80;              ///< steps between reference jumps, >= 1
  unsigned seed = 1;                ///< seed of references and noise
  std::function<void(int)> on_step; ///< progress callback; may be empty
  /// Called before every step is solved with its index and data; may be empty (as in ScenarioSettings).
  std::function<void(int, const StepData&)> on_step_data;
};
/// Runs the soak; throws InputError on bad settings.
ScenarioResult run_soak(const SoakSettings& settings);

/// Solves recorded steps (e.g. read by `read_step_records` from a `--record` file) in order with
/// every solver of `solvers`, each inside its own `SafeController`, as the closed loop did:
/// open loop (x_hat is the record's, no plant), warm starts carried from one step to the next.
/// Before the timed steps, a throwaway copy of each solver solves the first step once (untimed):
/// the first solve of a process would otherwise pay for its first touch of the solver's code.
/// One result per solver, in order, with the closed loops' fields (x is each step's x_hat,
/// max_u0_difference is against the first solver, final_z is the last step's x_hat(8)).
/// `on_step` gets the number of steps done (progress); may be empty. Throws InputError: no steps,
/// no solvers, or a step not of the problem's dimensions (the message names the step and field).
std::vector<ScenarioResult> replay_steps(const Problem& problem, const std::vector<StepData>& steps,
                                         const std::vector<SolverOptions>& solvers,
                                         const SafeControllerSettings& safety = {},
                                         const std::function<void(int)>& on_step = {});

/// Median, mean, p99 (nearest rank) and max of `values` (which it sorts a copy of).
struct TimingStats {
  double median = 0, mean = 0, p99 = 0, max = 0;
};
TimingStats timing_stats(const std::vector<double>& values);

}  // namespace lbmpc
