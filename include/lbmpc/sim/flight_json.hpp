#pragma once
/// \file flight_json.hpp
/// One flight of `fly` described in JSON, and its figures in JSON: the unit of a campaign
/// (`lbmpc campaign`, docs/campaigns.md) and the per-flight entries of `lbmpc simulate`'s
/// summary.json. The keys are those of docs/campaigns.md ("Flight keys"); every one is optional.
#include <string>
#include <vector>

#include "lbmpc/sim/flight.hpp"
#include "lbmpc/sim/system.hpp"

namespace lbmpc {

/// Every key a flight's JSON may have, in the order of docs/campaigns.md.
const std::vector<std::string>& flight_keys();

/// The settings of a flight from its JSON object, e.g. `{"scenario": "steps", "oracle": "rls",
/// "seed": 3, "thrust_efficiency": 0.85, "disturbance": 2}`. `compare` is not a flight (it is
/// several); the solver keys are `lbmpc simulate`'s flags (SolverFlags). Throws InputError naming
/// the key (`flight.thrust_efficiency: must be > 0, got -1`, `flight.mas: unknown key`).
/// `deadline_us`, if given, is returned through `deadline_us` (default 25 000, the paper's period).
FlightSettings flight_settings_from_json(const std::string& text, double* deadline_us = nullptr);

/// The figures of one flight as a JSON object: solver, oracle, N, steps, failures, fallbacks,
/// violations, auto's paths, solve-time statistics (us) and the deadline misses (solves longer
/// than `deadline_us`), and the tracking figures of FlightMetrics.
std::string flight_figures_to_json(const SimulationLog& log, const FlightMetrics& metrics, double deadline_us);

/// A flight of a system file (a flight with the key "system": a path, relative to `base_dir`, or
/// the system's object): the system with the flight's N, steps, seed, oracle, soft,
/// mismatch_scale, noise_scale, measurement_noise_scale, schedule_scale and RLS/EKF keys applied,
/// and its solver.
struct SystemFlightJob {
  SystemSpec system;           ///< the system, overrides applied
  SolverOptions solver;        ///< the flight's solver keys
  double deadline_us = 25000;  ///< deadline_us (default 25 000)
};
/// Whether `text` is a JSON object with the key "system".
bool is_system_flight(const std::string& text);
/// Parses a system flight; throws InputError naming the key (a quadrotor-only key such as "mass"
/// is an error: the plant is the file's).
SystemFlightJob system_flight_from_json(const std::string& text, const std::string& base_dir = ".");

/// flight_settings_from_json, fly, flight_figures_to_json: the figures of the flight `text`; a
/// system flight (key "system") is flown by fly_system and reported by system_figures_to_json.
std::string fly_json(const std::string& text);

}  // namespace lbmpc
