#pragma once
/// \file flight.hpp
/// The paper's experiments on the simulated quadrotor (`lbmpc simulate`, docs/simulation.md):
/// - `hover`: from 2 m to 1 m near the floor (ground effect, less thrust than modelled), with or
///   without learning: learning should remove the steady-state altitude error;
/// - `steps`: 5 s of hover at 1 m (the learning settles), then 1 m left and back, ten times, 80
///   periods (2 s) each, learning on;
/// - `compare`: `steps` flown once per solver, each in its own closed loop with the same noise;
///   the position difference against the first solver (the paper's Fig. 1);
/// - `random`: as `steps`, but each 80-period segment after the hover goes to a random target
///   (quadrotor::random_target, seeded by `reference_seed`), the soak's references on the
///   simulated vehicle.
#include <optional>
#include <string_view>
#include <vector>

#include "lbmpc/learning/ekf_oracle.hpp"
#include "lbmpc/learning/rls_oracle.hpp"
#include "lbmpc/sim/kalman_estimator.hpp"
#include "lbmpc/sim/quadrotor_plant.hpp"
#include "lbmpc/sim/simulation.hpp"

namespace lbmpc {

/// Which experiment.
enum class FlightScenario { Hover, Steps, Compare, Random };
/// How the controller gets its state.
enum class EstimatorKind {
  None,    ///< x_hat = the plant's measurement of every state (noise included)
  Kalman,  ///< KalmanEstimator on the learned model from the measured x, pitch, y, roll, z only
};
std::string_view to_string(EstimatorKind kind);
std::optional<EstimatorKind> estimator_kind_from_string(std::string_view name);

/// Which oracle flies.
enum class OracleKind {
  None,      ///< L = M = t = 0: the nominal model only
  Constant,  ///< the constant oracle of lbmpc-qp.md (no learning)
  Rls,       ///< recursive least squares (RlsOracle)
  Ekf,       ///< extended Kalman filter over the parameters (EkfOracle)
};
std::string_view to_string(FlightScenario scenario);
std::optional<FlightScenario> flight_scenario_from_string(std::string_view name);
std::string_view to_string(OracleKind kind);
std::optional<OracleKind> oracle_kind_from_string(std::string_view name);

/// What to fly.
struct FlightSettings {
  FlightScenario scenario = FlightScenario::Hover;  ///< experiment
  int N = 5;                                        ///< horizon (the paper flew N = 5), >= 1
  /// Solvers: the first drives `hover` and `steps`; `compare` flies each. Default: sparse IPM.
  std::vector<SolverOptions> solvers = {SolverOptions{}};
  OracleKind oracle = OracleKind::Rls;              ///< oracle
  RlsSettings rls;                                  ///< used by OracleKind::Rls
  EkfSettings ekf;                                  ///< used by OracleKind::Ekf
  QuadrotorPlantSettings plant;                     ///< the simulated vehicle (seed included)
  /// State estimate. Kalman: measured x, pitch, y, roll, z with the plant's measurement noise;
  /// process noise 1e-3 (positions, angles) and 1e-2 (velocities, rates) per period. Default None.
  EstimatorKind estimator = EstimatorKind::None;
  /// true: the plant is the nominal model without noise (the reference scenarios' plant).
  bool nominal_plant = false;
  /// true: fly the soft variant, quadrotor::soft_problem(N) (docs/problem.md): state and terminal
  /// rows soft, so a step the hard problem cannot solve is still answered. Default false.
  bool soft = false;
  /// Periods to fly; 0: the experiment's default (hover 1000 = 25 s; steps and compare 200 of
  /// hover, then 10 x (80 left + 80 back) = 1800).
  int steps = 0;
  /// Seed of the `random` scenario's targets (independent of the plant's noise seed); default 1.
  unsigned reference_seed = 1;
  SafeControllerSettings safety;                    ///< fallback policy
  std::function<void(int)> on_step;                 ///< progress callback; may be empty
  /// Called before every step of the first flight is solved (compare: the first solver's) with
  /// its index and data, as SimulationSettings::on_step_data; may be empty.
  std::function<void(int k, const StepData& step)> on_step_data;
  /// Checks ranges; the message names the field.
  [[nodiscard]] Error validate() const;
};

/// Figures of one flight.
struct FlightMetrics {
  /// Mean |z - z_ref| over the last 40 % of the flight (hover), metres.
  double steady_state_altitude_error = 0;
  /// Mean over the flight of (x - x*)' Qt (x - x*) of the true state.
  double tracking_cost = 0;
  /// Lateral error |y - y_ref| (the axis of the 1 m steps, metres) at the end of each reference
  /// segment (steps; `random`: the position error |p - p_ref| over x, y, z).
  std::vector<double> segment_end_error;
  /// Smallest lateral error during each reference segment (steps): how close the vehicle came.
  std::vector<double> segment_min_error;
  /// Largest |z - z_ref| after the initial hover (steps, random): the altitude lost in the manoeuvres
  /// (tilting the thrust, which the nominal model ignores, costs lift until it is learned).
  double max_altitude_deviation = 0;
  /// Segments in which the vehicle came within 5 cm of the target (segment_min_error <= 0.05).
  /// With the paper's weights and N = 5 the response overshoots by about 16 cm even on the
  /// nominal model and has not settled within 5 cm after 2 s: `segment_end_error` shows that.
  int segments_reached = 0;
  /// Largest position difference |p - p of the first solver's flight| over time (compare), m.
  double max_position_difference = 0;
  /// The true correction M(9,2) of the thrust effectiveness at the hover reference height.
  double true_thrust_correction = 0;
  /// Hover thrust, newtons: what the true vehicle needs at the final reference, and what the
  /// learned model (last estimate) predicts.
  double true_hover_thrust = 0, learned_hover_thrust = 0;
};

/// One flight per solver (`hover`, `steps`: one flight by the first solver).
struct FlightResult {
  std::vector<SimulationLog> logs;     ///< per flight
  std::vector<FlightMetrics> metrics;  ///< per flight
  int total_steps = 0;                 ///< periods per flight
  std::vector<int> segment_starts;     ///< first step of each reference segment
};

/// Flies the experiment. Throws InputError on bad settings.
FlightResult fly(const FlightSettings& settings);

}  // namespace lbmpc
