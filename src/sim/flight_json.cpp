// A flight in JSON and its figures (flight_json.hpp). Every defect of the input is a one-line
// InputError naming the key; unknown keys are errors (a misspelt axis of a campaign must not
// silently fly the default).
#include "lbmpc/sim/flight_json.hpp"

#include <algorithm>
#include <filesystem>
#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>
#include <string>

#include "detail/json_fields.hpp"
#include "detail/log_json.hpp"
#include "lbmpc/solver_flags.hpp"

namespace lbmpc {
namespace {

using json = nlohmann::json;
using namespace detail::json_fields;

std::string path(const std::string& key) { return "flight." + key; }

double number_at_least(const json& v, const std::string& key, double lo, bool strict) {
  const double x = read_number(v, path(key));
  if (strict ? !(x > lo) : !(x >= lo))
    fail(path(key) + ": must be " + (strict ? "> " : ">= ") + json(lo).dump() + ", got " + v.dump());
  return x;
}

long long integer(const json& v, const std::string& key, long long lo, long long hi) {
  const double x = read_number(v, path(key));
  if (std::floor(x) != x) fail(path(key) + ": expected an integer, got " + v.dump());
  if (x < static_cast<double>(lo) || x > static_cast<double>(hi))
    fail(path(key) + ": must be in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " + v.dump());
  return static_cast<long long>(x);
}

std::string text(const json& v, const std::string& key) {
  if (!v.is_string()) fail(path(key) + ": expected a string, got " + v.type_name());
  return v.get<std::string>();
}

bool boolean(const json& v, const std::string& key) {
  if (!v.is_boolean()) fail(path(key) + ": expected true or false, got " + v.dump());
  return v.get<bool>();
}

}  // namespace

const std::vector<std::string>& flight_keys() {
  static const std::vector<std::string> keys = {
      "scenario", "N", "steps", "seed", "reference_seed", "oracle", "estimator", "solver", "warm_start",
      "max_iterations", "eps", "time_limit_us", "precision", "auto_constrained", "unconstrained_first", "hot_start",
      "batch_start",
      "soft", "nominal_plant", "noise", "disturbance", "measurement_noise", "mass", "thrust_efficiency",
      "ground_effect_radius", "drag", "rls_forgetting", "rls_prior_weight", "ekf_initial_std", "ekf_random_walk",
      "ekf_noise", "deadline_us", "system", "mismatch_scale", "noise_scale", "measurement_noise_scale",
      "schedule_scale"};
  return keys;
}

namespace {

// The solver of a flight: the CLI's flags, one mapping (solver_flags.hpp). auto's calibration
// times the machine, so its choice (and the flight) could differ between two runs: a campaign
// fixes it unless the flight asks for "calibrate".
SolverOptions read_solver(const json& root) {
  const auto get = [&](const char* key) { return optional(root, key); };
  SolverKind kind = SolverKind::Auto;
  if (const json* v = get("solver")) {
    const std::string name = text(*v, "solver");
    const auto k = solver_kind_from_string(name);
    if (!k) fail(path("solver") + ": expected sparse-ipm, dense-active-set or auto, got '" + name + "'");
    kind = *k;
  }
  SolverFlags flags;
  flags.auto_constrained = "sparse-ipm";
  if (const json* v = get("warm_start")) flags.warm_start = text(*v, "warm_start");
  if (const json* v = get("max_iterations")) flags.max_iterations = static_cast<int>(integer(*v, "max_iterations", 1, 100000));
  if (const json* v = get("eps")) flags.eps = number_at_least(*v, "eps", 0, true);
  if (const json* v = get("time_limit_us")) flags.time_limit_us = number_at_least(*v, "time_limit_us", 0, false);
  if (const json* v = get("precision")) flags.precision = text(*v, "precision");
  if (const json* v = get("auto_constrained")) flags.auto_constrained = text(*v, "auto_constrained");
  if (const json* v = get("unconstrained_first")) flags.no_unconstrained_first = !boolean(*v, "unconstrained_first");
  if (const json* v = get("hot_start")) flags.no_hot_start = !boolean(*v, "hot_start");
  if (const json* v = get("batch_start")) flags.no_batch_start = !boolean(*v, "batch_start");
  try {
    return solver_options(kind, flags);
  } catch (const InputError& e) {
    fail(path(e.what()));
  }
}

json parse_flight(const std::string& input) {
  json root;
  try {
    root = json::parse(input);
  } catch (const json::exception& e) {
    fail(std::string("flight: invalid JSON: ") + e.what());
  }
  require_object(root, "flight");
  for (const auto& [key, value] : root.items()) {
    if (std::find(flight_keys().begin(), flight_keys().end(), key) == flight_keys().end()) {
      std::string known;
      for (const std::string& k : flight_keys()) known += (known.empty() ? "" : ", ") + k;
      fail(path(key) + ": unknown key (known: " + known + ")");
    }
  }
  return root;
}

// The keys of a quadrotor flight that a system flight takes from its file instead.
constexpr const char* kQuadrotorOnlyKeys[] = {"scenario", "reference_seed", "estimator", "nominal_plant", "noise",
                                              "disturbance", "measurement_noise", "mass", "thrust_efficiency",
                                              "ground_effect_radius", "drag"};

}  // namespace

bool is_system_flight(const std::string& text) {
  try {
    const json root = json::parse(text);
    return root.is_object() && root.contains("system");
  } catch (const json::exception&) {
    return false;
  }
}

SystemFlightJob system_flight_from_json(const std::string& input, const std::string& base_dir) {
  const json root = parse_flight(input);
  const auto get = [&](const char* key) { return optional(root, key); };
  for (const char* key : kQuadrotorOnlyKeys)
    if (root.contains(key))
      fail(path(key) + ": a key of the built-in quadrotor's flights; a system flight takes its plant and references "
                       "from the system file (axes: N, steps, seed, oracle, soft, mismatch_scale, noise_scale, "
                       "measurement_noise_scale, schedule_scale, the solver's keys)");
  SystemFlightJob job;
  const json& system = require(root, "system", "flight");
  try {
    if (system.is_string()) {
      const std::filesystem::path file(system.get<std::string>());
      job.system = read_system_file(file.is_absolute() ? file.string() : (std::filesystem::path(base_dir) / file).string());
    } else {
      require_object(system, path("system"));
      job.system = system_from_json(system.dump(), base_dir);
    }
  } catch (const InputError& e) {
    fail(path("system") + ": " + e.what());
  }
  SystemSpec& s = job.system;
  if (const json* v = get("N")) s.N = static_cast<int>(integer(*v, "N", 1, 100000));
  if (const json* v = get("steps")) s.steps = static_cast<int>(integer(*v, "steps", 1, 10000000));
  if (const json* v = get("seed")) s.seed = static_cast<unsigned>(integer(*v, "seed", 0, 2147483647LL));
  if (const json* v = get("oracle")) {
    const std::string name = text(*v, "oracle");
    const auto kind = oracle_kind_from_string(name);
    if (!kind) fail(path("oracle") + ": expected none, constant, rls or ekf, got '" + name + "'");
    s.oracle = *kind;
  }
  if (const json* v = get("soft")) s.soft = boolean(*v, "soft");
  if (const json* v = get("mismatch_scale")) s.mismatch_scale = number_at_least(*v, "mismatch_scale", 0, false);
  if (const json* v = get("noise_scale")) s.noise_scale = number_at_least(*v, "noise_scale", 0, false);
  if (const json* v = get("measurement_noise_scale"))
    s.measurement_noise_scale = number_at_least(*v, "measurement_noise_scale", 0, false);
  if (const json* v = get("schedule_scale")) s.schedule_scale = number_at_least(*v, "schedule_scale", 0, false);
  if (const json* v = get("rls_forgetting")) s.rls.forgetting_factor = read_number(*v, path("rls_forgetting"));
  if (const json* v = get("rls_prior_weight")) s.rls.prior_weight = read_number(*v, path("rls_prior_weight"));
  if (const json* v = get("ekf_initial_std")) s.ekf.initial_std_fraction = read_number(*v, path("ekf_initial_std"));
  if (const json* v = get("ekf_random_walk")) s.ekf.random_walk_fraction = read_number(*v, path("ekf_random_walk"));
  if (const json* v = get("ekf_noise")) s.ekf.measurement_std_default = read_number(*v, path("ekf_noise"));
  if (const json* v = get("deadline_us")) job.deadline_us = number_at_least(*v, "deadline_us", 0, true);
  job.solver = read_solver(root);
  if (Error e = s.validate(); !e.ok()) fail(path(e.message));
  return job;
}

FlightSettings flight_settings_from_json(const std::string& input, double* deadline_us) {
  const json root = parse_flight(input);
  if (root.contains("system"))
    fail(path("system") + ": a system flight (system_flight_from_json), not one of the built-in quadrotor");
  for (const char* key : {"mismatch_scale", "noise_scale", "measurement_noise_scale", "schedule_scale"})
    if (root.contains(key))
      fail(path(key) + ": a key of system flights (with \"system\"); the quadrotor's are thrust_efficiency, mass, "
                       "disturbance, measurement_noise");
  FlightSettings s;
  s.scenario = FlightScenario::Steps;
  s.solvers.clear();
  const auto get = [&](const char* key) { return optional(root, key); };
  if (const json* v = get("scenario")) {
    const std::string name = text(*v, "scenario");
    const auto scenario = flight_scenario_from_string(name);
    if (!scenario || *scenario == FlightScenario::Compare)
      fail(path("scenario") + ": expected hover, steps or random, got '" + name + "'");
    s.scenario = *scenario;
  }
  if (const json* v = get("N")) s.N = static_cast<int>(integer(*v, "N", 1, 10000));
  if (const json* v = get("steps")) s.steps = static_cast<int>(integer(*v, "steps", 0, 10000000));
  if (const json* v = get("seed")) s.plant.seed = static_cast<unsigned>(integer(*v, "seed", 0, 4294967295LL));
  if (const json* v = get("reference_seed"))
    s.reference_seed = static_cast<unsigned>(integer(*v, "reference_seed", 0, 4294967295LL));
  if (const json* v = get("oracle")) {
    const std::string name = text(*v, "oracle");
    const auto kind = oracle_kind_from_string(name);
    if (!kind) fail(path("oracle") + ": expected none, constant, rls or ekf, got '" + name + "'");
    s.oracle = *kind;
  }
  if (const json* v = get("estimator")) {
    const std::string name = text(*v, "estimator");
    const auto kind = estimator_kind_from_string(name);
    if (!kind) fail(path("estimator") + ": expected none or kalman, got '" + name + "'");
    s.estimator = *kind;
  }

  s.solvers.push_back(read_solver(root));

  if (const json* v = get("soft")) s.soft = boolean(*v, "soft");
  // The plant.
  if (const json* v = get("nominal_plant")) s.nominal_plant = boolean(*v, "nominal_plant");
  if (const json* v = get("noise")) s.plant.noise = boolean(*v, "noise");
  if (const json* v = get("mass")) s.plant.mass = number_at_least(*v, "mass", 0, true);
  if (const json* v = get("thrust_efficiency")) s.plant.thrust_efficiency = number_at_least(*v, "thrust_efficiency", 0, true);
  if (const json* v = get("drag")) s.plant.drag = number_at_least(*v, "drag", 0, false);
  if (const json* v = get("ground_effect_radius")) {
    const double r = number_at_least(*v, "ground_effect_radius", 0, false);
    s.plant.ground_effect = r > 0;
    if (r > 0) s.plant.rotor_radius = r;
  }
  const json* disturbance = get("disturbance");
  const json* measurement = get("measurement_noise");
  if (disturbance != nullptr || measurement != nullptr) {
    // Multiples of the plant's default noise.
    if (disturbance != nullptr)
      s.plant.process_noise_std = number_at_least(*disturbance, "disturbance", 0, false) *
                                  QuadrotorPlantSettings::default_process_noise_std();
    if (measurement != nullptr)
      s.plant.measurement_noise_std = number_at_least(*measurement, "measurement_noise", 0, false) *
                                      QuadrotorPlantSettings::default_measurement_noise_std();
  }
  if (const json* v = get("rls_forgetting")) s.rls.forgetting_factor = read_number(*v, path("rls_forgetting"));
  if (const json* v = get("rls_prior_weight")) s.rls.prior_weight = read_number(*v, path("rls_prior_weight"));
  if (const json* v = get("ekf_initial_std")) s.ekf.initial_std_fraction = read_number(*v, path("ekf_initial_std"));
  if (const json* v = get("ekf_random_walk")) s.ekf.random_walk_fraction = read_number(*v, path("ekf_random_walk"));
  if (const json* v = get("ekf_noise")) s.ekf.measurement_std_default = read_number(*v, path("ekf_noise"));
  double deadline = 25000;
  if (const json* v = get("deadline_us")) deadline = number_at_least(*v, "deadline_us", 0, true);
  if (deadline_us != nullptr) *deadline_us = deadline;
  if (Error e = s.validate(); !e.ok()) fail(path(e.message));
  return s;
}

std::string flight_figures_to_json(const SimulationLog& log, const FlightMetrics& m, double deadline_us) {
  nlohmann::ordered_json j;
  j["solver"] = std::string(to_string(log.solver));
  j["oracle"] = log.oracle;
  j["N"] = log.N;
  j["steps"] = log.steps;
  detail::log_figures_to_json(log, deadline_us, j);
  j["steady_state_altitude_error_m"] = m.steady_state_altitude_error;
  j["tracking_cost"] = m.tracking_cost;
  j["segment_end_error_m"] = m.segment_end_error;
  j["segment_min_error_m"] = m.segment_min_error;
  j["segments_reached"] = m.segments_reached;
  j["max_altitude_deviation_m"] = m.max_altitude_deviation;
  j["max_position_difference_m"] = m.max_position_difference;
  j["true_thrust_correction"] = m.true_thrust_correction;
  j["true_hover_thrust_N"] = m.true_hover_thrust;
  j["learned_hover_thrust_N"] = m.learned_hover_thrust;
  j["parameter_names"] = log.parameter_names;
  j["parameter_lower"] = std::vector<double>(log.parameter_lower.data(), log.parameter_lower.data() + log.parameter_lower.size());
  j["parameter_upper"] = std::vector<double>(log.parameter_upper.data(), log.parameter_upper.data() + log.parameter_upper.size());
  return j.dump();
}

std::string fly_json(const std::string& text) {
  if (is_system_flight(text)) {
    const SystemFlightJob job = system_flight_from_json(text);
    SystemFlightSettings settings;
    settings.solver = job.solver;
    return system_figures_to_json(job.system, fly_system(job.system, settings), job.deadline_us);
  }
  double deadline_us = 25000;
  const FlightSettings settings = flight_settings_from_json(text, &deadline_us);
  const FlightResult result = fly(settings);
  return flight_figures_to_json(result.logs.front(), result.metrics.front(), deadline_us);
}

}  // namespace lbmpc
