#pragma once
// The figures every closed-loop log reports in JSON (flight_json.cpp's quadrotor flights and
// system.cpp's system flights): the counts, auto's paths, the solve-time statistics and the
// deadline misses, in one order.
#include <algorithm>
#include <nlohmann/json.hpp>

#include "lbmpc/sim/simulation.hpp"

namespace lbmpc::detail {

inline void log_figures_to_json(const SimulationLog& log, double deadline_us, nlohmann::ordered_json& j) {
  j["failures"] = log.failures;
  j["fallbacks"] = log.fallbacks;
  j["softened_steps"] = log.softened_steps;
  j["max_slack"] = log.max_slack;
  j["max_state_violation"] = log.max_state_violation;
  j["input_violations"] = log.input_violations;
  j["state_violations"] = log.state_violations;
  j["prediction_violations"] = log.prediction_violations;
  if (log.solver == SolverKind::Auto)
    j["auto_paths"] = {{"unconstrained", log.unconstrained_steps},
                       {"riccati_active_set", log.riccati_active_set_steps},
                       {"handed_over", log.handed_over_steps}};
  j["solve_us"] = {{"median", log.timing.median}, {"mean", log.timing.mean}, {"p99", log.timing.p99}, {"max", log.timing.max}};
  j["deadline_us"] = deadline_us;
  j["deadline_misses"] = std::count_if(log.solve_us.begin(), log.solve_us.end(), [&](double t) { return t > deadline_us; });
}

}  // namespace lbmpc::detail
