#pragma once
/// \file system.hpp
/// A whole LBMPC application for any linear system, from one file (docs/systems.md): the design
/// spec (or a problem file), the true plant to simulate (its own A, B, s or a mismatch on the
/// nominal model, process and measurement noise, a disturbance schedule), the learning structure,
/// the references, the initial state and the period. `read_system_file` reads and checks it;
/// `fly_system` flies its closed loop (`lbmpc simulate --system`, `scenario`, `soak`, `bench`,
/// `tune --system`, campaigns, `lbmpc.simulate` in Python and Octave).
#include <Eigen/Dense>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lbmpc/design/design.hpp"
#include "lbmpc/learning/ekf_oracle.hpp"
#include "lbmpc/learning/rls_oracle.hpp"
#include "lbmpc/sim/flight.hpp"
#include "lbmpc/sim/kalman_estimator.hpp"
#include "lbmpc/sim/quadrotor_plant.hpp"
#include "lbmpc/sim/simulation.hpp"

namespace lbmpc {

/// How an additive noise is drawn, once per period and per state.
enum class NoiseKind {
  None,      ///< no noise
  Gaussian,  ///< zero mean, standard deviation `std` per state
  Uniform,   ///< uniform in the box [lower, upper] per state
};

/// An additive noise of the plant (process noise) or of its measurement.
struct NoiseSpec {
  NoiseKind kind = NoiseKind::None;  ///< how it is drawn; default none
  Eigen::VectorXd std;               ///< Gaussian: standard deviation per state (n), >= 0
  Eigen::VectorXd lower, upper;      ///< Uniform: the box per state (n each), lower <= upper
};

/// A term added to the true plant's state equation on a schedule: the offset during steps
/// start <= k < end, and again every `every` steps after that when `every` > 0 (a daily
/// occupancy), e.g. a drop in the outside temperature or a gust.
struct DisturbanceEvent {
  std::string name;        ///< label for the docs and the summary
  int start = 0;           ///< first step it acts on, >= 0
  int end = -1;            ///< first step it no longer acts on (> start), -1: to the end of the run
  int every = 0;           ///< > 0: repeats with this period (then end - start <= every); 0: once
  Eigen::VectorXd offset;  ///< added to x+ (n), in the states' units per period
  /// Whether it acts on step k.
  [[nodiscard]] bool active(int k) const;
};

/// Which references the loop tracks (the xstar of every stage; ustar is not set).
enum class ReferenceKind {
  Constant,  ///< one target for the whole run
  Schedule,  ///< a target from each listed step on
  Random,    ///< a target drawn uniformly in [lower, upper] every `every` steps, from `seed`
};

/// The references of a system.
struct ReferenceSpec {
  ReferenceKind kind = ReferenceKind::Constant;  ///< default constant
  Eigen::VectorXd target;                        ///< Constant: the target (n)
  std::vector<int> starts;                       ///< Schedule: first step of each target, increasing, from 0
  std::vector<Eigen::VectorXd> targets;          ///< Schedule: one target (n) per start
  Eigen::VectorXd lower, upper;                  ///< Random: the box targets are drawn in (n each)
  int every = 100;                               ///< Random: steps between draws, >= 1
  unsigned seed = 1;                             ///< Random: seed of the draws (independent of the noise)
};

/// Which plant is simulated.
enum class SystemPlantKind {
  Linear,     ///< x+ = (A + dA) x + (B + dB) u + (s + ds) + noise + schedule (SystemPlant)
  Quadrotor,  ///< the nonlinear simulated quadrotor of quadrotor_plant.hpp (n = 10, m = 3)
};

/// Everything one system file holds (docs/systems.md). Fields follow the JSON keys.
struct SystemSpec {
  std::string name;                       ///< name: label for logs and reports
  std::string source;                     ///< the file it was read from (messages), empty if none
  std::vector<std::string> state_names;   ///< names.states (n), default x0, x1, ...
  std::vector<std::string> input_names;   ///< names.inputs (m), default u0, u1, ...
  /// design: the design spec the problem is made from (inline or by path); empty when `problem`
  /// or the built-in quadrotor is used instead.
  std::optional<design::DesignSpec> design;
  /// problem: a problem file (e.g. from `lbmpc design`), already read; empty otherwise.
  std::optional<Problem> problem;
  bool builtin_quadrotor = false;         ///< problem: "quadrotor", the paper's instance (quadrotor::problem)
  int N = 0;                              ///< horizon; 0: the design's horizon or the problem file's (default 5 for the built-in)
  /// soft: true flies the soft variant (a design is designed with "soft" rows, the built-in
  /// quadrotor is quadrotor::soft_problem); default false (a file's own soft rows count).
  bool soft = false;

  SystemPlantKind plant_kind = SystemPlantKind::Linear;  ///< plant.kind: "linear" (default) or "quadrotor"
  /// The true plant's deviation from the nominal model: plant.A - A etc., or the mismatch's
  /// entries; zero for the nominal plant. Scaled by `mismatch_scale` when flown.
  Eigen::MatrixXd plant_dA, plant_dB;
  Eigen::VectorXd plant_ds;
  double mismatch_scale = 1;              ///< plant.mismatch_scale: multiplies dA, dB, ds, >= 0 (campaign axis)
  NoiseSpec process_noise;                ///< plant.process_noise
  NoiseSpec measurement_noise;            ///< plant.measurement_noise (Gaussian or none)
  double noise_scale = 1;                 ///< plant.noise_scale: multiplies the process noise, >= 0
  double measurement_noise_scale = 1;     ///< plant.measurement_noise_scale, >= 0
  std::vector<DisturbanceEvent> disturbances;  ///< plant.schedule
  double schedule_scale = 1;              ///< plant.schedule_scale: multiplies every schedule offset, >= 0 (campaign axis)
  QuadrotorPlantSettings quadrotor;       ///< plant kind "quadrotor": the vehicle (plant.* flight keys)
  double period = 1;                      ///< period, seconds per step, > 0

  /// learning.oracle: none (L = M = t = 0), constant (the priors), rls or ekf. Default rls.
  OracleKind oracle = OracleKind::Rls;
  bool learning = true;                   ///< learning.enabled: false keeps the estimate at the priors
  ParameterStructure structure;           ///< learning.parameters: learned entries, bounds, priors
  RlsSettings rls;                        ///< learning.rls
  EkfSettings ekf;                        ///< learning.ekf

  /// estimator.kind: "none" (x_hat = the measurement, default) or "kalman" (KalmanEstimator on
  /// the learned model, from the `kalman.measured` states only).
  EstimatorKind estimator = EstimatorKind::None;
  KalmanSettings kalman;                  ///< estimator.measured, process_std, measurement_std, initial_std
  /// estimator.initial_estimate (n): the filter starts there; empty: from the first measurement,
  /// unmeasured states 0.
  Eigen::VectorXd initial_estimate;

  ReferenceSpec references;               ///< references
  Eigen::VectorXd x0;                     ///< initial_state (n)
  int steps = 1000;                       ///< steps: periods flown, >= 1
  unsigned seed = 1;                      ///< seed: of the process and measurement noise
  SafeControllerSettings safety;          ///< fallback policy (not in the file: the CLI's)

  /// States n and inputs m of the nominal model.
  [[nodiscard]] int num_states() const { return static_cast<int>(plant_dA.rows()); }
  [[nodiscard]] int num_inputs() const { return static_cast<int>(plant_dB.cols()); }
  /// Every check of the file that does not need the design: shapes, ranges, bounds and priors,
  /// names, schedule. The message names the field by its JSON path.
  [[nodiscard]] Error validate() const;
};

/// Parses a system from JSON text (`"format": "lbmpc-system", "version": 1`) and checks it; a
/// "design" or "problem" given by path is read relative to `base_dir`. Throws InputError with one
/// line naming the field ("plant.A: expected 6 rows, got 5", "learning.parameters[2].row: 7 is
/// outside the model's 6 states", "plant.noize: unknown key (known: ...)").
SystemSpec system_from_json(const std::string& text, const std::string& base_dir = ".");
/// Reads a system file (its directory is the base of the paths in it; the path is added to errors).
SystemSpec read_system_file(const std::string& path);

/// The problem the system flies, for its N and soft setting (the design runs here). `report`
/// receives the design's report when the problem was designed (its guarantee).
Problem system_problem(const SystemSpec& system, design::DesignReport* report = nullptr);

/// The nominal model (A, B, s) of the system, before any design.
struct NominalModel {
  Eigen::MatrixXd A, B;
  Eigen::VectorXd s;
};
NominalModel system_model(const SystemSpec& system);

/// Makes the system's plant its nominal model: linear (also for a quadrotor file), no mismatch,
/// schedule, process or measurement noise (`--nominal-plant`, `scenario --system`).
void use_nominal_plant(SystemSpec& system);

/// The library's oracle of the system (learning.oracle), on `problem`'s nominal model.
std::unique_ptr<Oracle> make_system_oracle(const SystemSpec& system, const Problem& problem);
/// The simulated plant of the system (plant.*), seeded with `system.seed`.
std::unique_ptr<Plant> make_system_plant(const SystemSpec& system, const Problem& problem);
/// The reference of step k.
Eigen::VectorXd system_reference(const SystemSpec& system, int k);

/// How `fly_system` runs beyond the file.
struct SystemFlightSettings {
  SolverOptions solver;  ///< the solver driving the loop (default: sparse IPM)
  /// Replaces the library's oracle (Python and C++ users' own); it must estimate the system's
  /// structure. Not owned; may be null.
  Oracle* oracle = nullptr;
  /// Replaces the simulated plant; not owned; may be null.
  Plant* plant = nullptr;
  /// The problem to fly instead of system_problem's (the CLI designs once for many flights).
  const Problem* problem = nullptr;
  std::function<void(int)> on_step;                            ///< progress; may be empty
  std::function<void(int k, const StepData& step)> on_step_data;  ///< --record; may be empty
};

/// Figures of a system's flight beyond the log's counters.
struct SystemMetrics {
  /// Mean over the run of (x - x*)' Qt (x - x*), true state x, x* the step's reference.
  double tracking_cost = 0;
  /// The same mean over the second half of every stretch of steps with one reference: how well
  /// the loop holds a target once the transient of reaching it is over (an unlearned mismatch
  /// shows here as a steady-state error).
  double settled_tracking_cost = 0;
  /// The true value of each learned entry: the plant's deviation from the nominal model at that
  /// entry (the scaled mismatch; the schedule and the noise are not in it). Linear plants only.
  Eigen::VectorXd true_parameters;
  /// max |last estimate - true value| over the learned entries (linear plants; 0 without entries).
  double final_parameter_error = 0;
  /// Steps the disturbance schedule acted on.
  int disturbed_steps = 0;
};

/// One flight of a system.
struct SystemFlight {
  SimulationLog log;      ///< every step
  SystemMetrics metrics;  ///< the figures
};

/// Flies the system's closed loop (simulate() with its plant, oracle, references and x0).
/// Throws InputError on a bad system or settings.
SystemFlight fly_system(const SystemSpec& system, const SystemFlightSettings& settings);

/// The figures of a flight as a JSON object (the campaign's and summary.json's entries): the log's
/// counters and solve-time statistics as `flight_figures_to_json`, the tracking cost, the learned
/// parameters' truth and final error, the names.
std::string system_figures_to_json(const SystemSpec& system, const SystemFlight& flight, double deadline_us);

/// The flight's figures as the statistics of the reference loops (scenario.hpp), so `scenario`,
/// `soak` and `tune` report a system's loop as they report the quadrotor's: times, iterations,
/// counters, per-step records (x before every step is the true state); auto's paths are counted
/// but not listed per step; final_z is 0.
ScenarioResult scenario_result(const SystemFlight& flight);

/// Every solver on the same closed loop of a system: the loop is flown once by `solvers[0]`
/// (recording every step's data), then every solver solves the recorded steps in order
/// (replay_steps), so all see the same QPs and their u0 can be compared.
struct SystemBench {
  SystemFlight flight;                  ///< the loop flown by the first solver
  std::vector<ScenarioResult> results;  ///< one per solver, in order (max_u0_difference against the first)
};
/// Throws InputError on a bad system or an empty solver list. `on_step` reports replayed steps.
SystemBench bench_system(const SystemSpec& system, const Problem& problem, const std::vector<SolverOptions>& solvers,
                         const std::function<void(int)>& on_step = {});

}  // namespace lbmpc
