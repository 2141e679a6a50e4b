// lbmpc simulate: the paper's experiments on the simulated quadrotor, with learning (docs/simulation.md);
// lbmpc plot: the PNGs of a simulate output directory (scripts/plot_sim.py).
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "commands.hpp"
#include "lbmpc/quadrotor.hpp"
#include "lbmpc/sim/flight.hpp"
#include "lbmpc/sim/flight_json.hpp"
#include "record.hpp"
#include "report.hpp"
#include "solver_flags.hpp"
#include "system_commands.hpp"

namespace lbmpc::cli {

namespace {

constexpr double kDeadlineUs = 25000;  // the paper's period

nlohmann::ordered_json flight_json(const SimulationLog& log, const FlightMetrics& m, const std::string& csv) {
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(flight_figures_to_json(log, m, kDeadlineUs));
  j["csv"] = csv;
  return j;
}

void print_flight(const SimulationLog& log, const FlightMetrics& m, bool steps_scenario) {
  std::cout << std::fixed << std::setprecision(1) << "solver " << to_string(log.solver) << ", oracle " << log.oracle
            << ", N = " << log.N << ", " << log.steps << " steps\n"
            << "  solve time (us): median " << log.timing.median << ", p99 " << log.timing.p99 << ", max "
            << log.timing.max << "\n"
            << "  failures " << log.failures << ", fallbacks " << log.fallbacks << ", softened " << log.softened_steps
            << " (largest slack " << std::setprecision(3) << log.max_slack << ")" << std::setprecision(1)
            << ", violations: input " << log.input_violations << ", state (true plant) " << log.state_violations
            << " (worst " << std::setprecision(3) << log.max_state_violation << std::setprecision(1) << "), prediction "
            << log.prediction_violations << "\n"
            << std::setprecision(4) << "  steady-state altitude error " << m.steady_state_altitude_error
            << " m, tracking cost " << m.tracking_cost << "\n"
            << "  hover thrust: true " << m.true_hover_thrust << " N, learned " << m.learned_hover_thrust << " N\n";
  if (log.solver == SolverKind::Auto)
    std::cout << "  "
              << auto_paths_text(log.unconstrained_steps, log.riccati_active_set_steps, log.handed_over_steps, log.steps);
  if (steps_scenario) {
    double worst = 0, worst_closest = 0;
    for (double e : m.segment_end_error) worst = std::max(worst, e);
    for (double e : m.segment_min_error) worst_closest = std::max(worst_closest, e);
    std::cout << "  steps reached within 5 cm (y): " << m.segments_reached << " of " << m.segment_min_error.size()
              << " (farthest closest approach " << worst_closest << " m; largest error at a step's end " << worst
              << " m); largest altitude deviation " << m.max_altitude_deviation << " m\n";
  }
}

}  // namespace

Action add_simulate(CLI::App& app) {
  struct Options {
    std::string estimator = "none";
    std::string scenario = "hover", oracle = "rls", solver = "auto", solvers = "all", out, record;
    SolverFlags flags;
    int N = 5, steps = 0;
    unsigned seed = 1, reference_seed = 1;
    double thrust_efficiency = QuadrotorPlantSettings{}.thrust_efficiency, drag = QuadrotorPlantSettings{}.drag;
    double mass = QuadrotorPlantSettings{}.mass, ground_effect_radius = QuadrotorPlantSettings{}.rotor_radius;
    double disturbance = 1, measurement_noise = 1;
    double rls_forgetting = RlsSettings{}.forgetting_factor, rls_prior = RlsSettings{}.prior_weight;
    double ekf_initial = EkfSettings{}.initial_std_fraction, ekf_walk = EkfSettings{}.random_walk_fraction;
    double ekf_noise = EkfSettings{}.measurement_std_default;
    bool nominal_plant = false, no_ground_effect = false, no_noise = false, no_plot = false, json = false;
    bool soft = false, no_learning = false;
    SystemOptions system;
  };
  auto o = std::make_shared<Options>();
  std::vector<CLI::Option*>& quadrotor_only = o->system.quadrotor_only;
  const auto only_quadrotor = [&](CLI::Option* opt) { quadrotor_only.push_back(opt); };
  only_quadrotor(app.add_option("--scenario", o->scenario,
                 "hover (2 m -> 1 m, ground effect), steps (1 m left/right x 10), random (random targets) or "
                 "compare (steps per solver)")
      ->check(CLI::IsMember({"hover", "steps", "random", "compare"})));
  CLI::Option* oracle = app.add_option("--oracle", o->oracle, "none, constant, rls or ekf (--system: default the file's)")
                           ->check(CLI::IsMember({"none", "constant", "rls", "ekf"}));
  app.add_option("--solver", o->solver, "solver flying hover and steps: " + solver_names() + " (default auto)");
  only_quadrotor(app.add_option("--estimator", o->estimator, "none (x_hat = noisy full-state measurement) or kalman (from x, pitch, y, roll, z)")
      ->check(CLI::IsMember({"none", "kalman"})));
  only_quadrotor(app.add_option("--solvers", o->solvers, "compare: comma-separated solvers, or all"));
  CLI::Option* horizon = app.add_option("--N", o->N, "horizon (--system: default the file's)")->check(CLI::Range(1, 10000));
  CLI::Option* steps = app.add_option("--steps", o->steps, "periods to fly (0: the scenario's or the file's default)")
                           ->check(CLI::Range(0, 10000000));
  CLI::Option* seed = app.add_option("--seed", o->seed, "seed of the plant's noise (--system: default the file's)");
  only_quadrotor(app.add_option("--reference-seed", o->reference_seed, "seed of the random scenario's targets"));
  only_quadrotor(app.add_option("--thrust-efficiency", o->thrust_efficiency, "true thrust efficiency (the model assumes 0.91)")
      ->check(CLI::PositiveNumber & kFinite));
  only_quadrotor(app.add_option("--drag", o->drag, "linear drag on the velocities, 1/s")->check(CLI::NonNegativeNumber & kFinite));
  only_quadrotor(app.add_option("--mass", o->mass, "true mass, kg (the model assumes 1.3)")->check(CLI::PositiveNumber & kFinite));
  only_quadrotor(app.add_option("--ground-effect-radius", o->ground_effect_radius, "rotor radius of the ground-effect model, m (0: off)")
      ->check(CLI::NonNegativeNumber & kFinite));
  only_quadrotor(app.add_option("--disturbance", o->disturbance, "process noise, a multiple of the default")
      ->check(CLI::NonNegativeNumber & kFinite));
  only_quadrotor(app.add_option("--measurement-noise", o->measurement_noise, "measurement noise, a multiple of the default")
      ->check(CLI::NonNegativeNumber & kFinite));
  CLI::Option* rls_forgetting = app.add_option("--rls-forgetting", o->rls_forgetting, "RLS forgetting factor in (0, 1]")->check(kFinite);
  CLI::Option* rls_prior = app.add_option("--rls-prior-weight", o->rls_prior, "RLS prior weight (> 0)")->check(kFinite);
  CLI::Option* ekf_initial = app.add_option("--ekf-initial-std", o->ekf_initial, "EKF initial std, fraction of each parameter's half range")->check(kFinite);
  CLI::Option* ekf_walk = app.add_option("--ekf-random-walk", o->ekf_walk, "EKF random walk std per step, fraction of the half range")->check(kFinite);
  CLI::Option* ekf_noise = app.add_option("--ekf-noise", o->ekf_noise, "EKF one-step residual noise std per state")->check(kFinite);
  app.add_flag("--nominal-plant", o->nominal_plant,
               "fly the nominal model without noise (the reference scenarios' plant; --system: without mismatch, "
               "schedule or noise)");
  app.add_flag("--no-learning", o->no_learning, "--system: the oracle keeps its priors (learning.enabled false)");
  app.add_flag("--soft", o->soft,
               "fly the quadrotor's soft variant: soft state and terminal rows, answered with slack where the hard "
               "problem has no solution (docs/problem.md); --system: the file's design with soft rows");
  only_quadrotor(app.add_flag("--no-ground-effect", o->no_ground_effect, "turn the ground effect off"));
  app.add_flag("--no-noise", o->no_noise, "no process or measurement noise");
  app.add_option("--out", o->out, "output directory (log_<solver>.csv, summary.json, PNGs)")->required();
  app.add_flag("--no-plot", o->no_plot, "skip the PNG plots");
  app.add_flag("--json", o->json, "print summary.json to stdout instead of the text summary");
  add_solver_flags(app, o->flags);
  add_record_option(app, o->record);
  add_system_options(app, o->system);
  return [o, oracle, horizon, steps, seed, rls_forgetting, rls_prior, ekf_initial, ekf_walk, ekf_noise]() {
    if (o->no_learning && !o->system.given()) throw InputError("--no-learning: only with --system (or --oracle none)");
    if (o->system.given()) {
      SystemSpec system = load_system(o->system);
      if (oracle->count() > 0) system.oracle = *oracle_kind_from_string(o->oracle);
      if (horizon->count() > 0) system.N = o->N;
      if (steps->count() > 0 && o->steps > 0) system.steps = o->steps;
      if (seed->count() > 0) system.seed = o->seed;
      if (o->soft) system.soft = true;
      if (o->no_learning) system.learning = false;
      if (o->nominal_plant) use_nominal_plant(system);
      if (o->no_noise) {
        system.noise_scale = 0;
        system.measurement_noise_scale = 0;
        system.quadrotor.noise = false;
      }
      if (rls_forgetting->count() > 0) system.rls.forgetting_factor = o->rls_forgetting;
      if (rls_prior->count() > 0) system.rls.prior_weight = o->rls_prior;
      if (ekf_initial->count() > 0) system.ekf.initial_std_fraction = o->ekf_initial;
      if (ekf_walk->count() > 0) system.ekf.random_walk_fraction = o->ekf_walk;
      if (ekf_noise->count() > 0) system.ekf.measurement_std_default = o->ekf_noise;
      throw_if_error(system.validate());
      SystemSimulateArgs args;
      args.out = o->out;
      args.record = o->record;
      args.solver = solver_options(parse_solver(o->solver), o->flags);
      args.json = o->json;
      args.no_plot = o->no_plot;
      return simulate_system(system, args);
    }
    FlightSettings s;
    s.scenario = *flight_scenario_from_string(o->scenario);
    s.oracle = *oracle_kind_from_string(o->oracle);
    s.estimator = *estimator_kind_from_string(o->estimator);
    s.N = o->N;
    s.steps = o->steps;
    s.nominal_plant = o->nominal_plant;
    s.soft = o->soft;
    s.plant.seed = o->seed;
    s.reference_seed = o->reference_seed;
    s.plant.thrust_efficiency = o->thrust_efficiency;
    s.plant.mass = o->mass;
    s.plant.ground_effect = !o->no_ground_effect && o->ground_effect_radius > 0;
    if (o->ground_effect_radius > 0) s.plant.rotor_radius = o->ground_effect_radius;
    s.plant.process_noise_std = o->disturbance * QuadrotorPlantSettings::default_process_noise_std();
    s.plant.measurement_noise_std = o->measurement_noise * QuadrotorPlantSettings::default_measurement_noise_std();
    s.plant.drag = o->drag;
    s.rls.forgetting_factor = o->rls_forgetting;
    s.rls.prior_weight = o->rls_prior;
    s.ekf.initial_std_fraction = o->ekf_initial;
    s.ekf.random_walk_fraction = o->ekf_walk;
    s.ekf.measurement_std_default = o->ekf_noise;
    s.plant.noise = !o->no_noise;
    s.solvers.clear();
    if (s.scenario == FlightScenario::Compare) {
      for (SolverKind kind : parse_solver_list(o->solvers)) s.solvers.push_back(solver_options(kind, o->flags));
      std::set<SolverKind> unique;
      for (const SolverOptions& so : s.solvers)
        if (!unique.insert(so.kind).second) throw InputError("--solvers: each solver at most once");
    } else {
      s.solvers.push_back(solver_options(parse_solver(o->solver), o->flags));
    }
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::create_directories(o->out, ec);
    if (ec || !fs::is_directory(o->out)) throw InputError("--out: cannot create directory '" + o->out + "'");

    const auto recorder = open_recorder(o->record);  // compare: the first solver's flight
    s.on_step_data = record_hook(recorder);
    const FlightResult result = fly(s);
    finish_recording(recorder);

    std::vector<std::string> states, inputs;
    for (int i = 0; i < quadrotor::kStates; ++i) states.emplace_back(quadrotor::state_name(i));
    for (int i = 0; i < quadrotor::kInputs; ++i) inputs.emplace_back(quadrotor::input_name(i));
    nlohmann::ordered_json summary;
    summary["scenario"] = o->scenario;
    summary["oracle"] = o->oracle;
    summary["estimator"] = o->estimator;
    summary["N"] = o->N;
    summary["seed"] = o->seed;
    if (s.scenario == FlightScenario::Random) summary["reference_seed"] = o->reference_seed;
    summary["plant"] = o->nominal_plant ? "nominal" : "quadrotor";
    summary["period_s"] = quadrotor::kPeriod;
    summary["deadline_us"] = kDeadlineUs;
    summary["segment_starts"] = result.segment_starts;
    {
      const Problem model = quadrotor::problem(1);  // the nominal altitude model, for the plots
      summary["model_B_9_2"] = model.B(9, 2);
      summary["model_s_9"] = model.s(9);
    }
    summary["flights"] = nlohmann::ordered_json::array();
    for (std::size_t f = 0; f < result.logs.size(); ++f) {
      const SimulationLog& log = result.logs[f];
      const std::string csv = "log_" + std::string(to_string(log.solver)) + ".csv";
      std::ofstream file(fs::path(o->out) / csv);
      if (!file) throw InputError("--out: cannot write '" + (fs::path(o->out) / csv).string() + "'");
      write_csv(log, file, states, inputs);
      summary["flights"].push_back(flight_json(log, result.metrics[f], csv));
    }
    summary["build"] = build_json();
    {
      std::ofstream file(fs::path(o->out) / "summary.json");
      if (!file) throw InputError("--out: cannot write summary.json in '" + o->out + "'");
      file << summary.dump(2) << "\n";
    }
    if (o->json) {
      std::cout << summary.dump() << "\n";
    } else {
      std::cout << "scenario " << o->scenario << " on the " << (o->nominal_plant ? "nominal" : "simulated") << " quadrotor\n";
      for (std::size_t f = 0; f < result.logs.size(); ++f)
        print_flight(result.logs[f], result.metrics[f], s.scenario != FlightScenario::Hover);
      if (s.scenario == FlightScenario::Compare)
        for (std::size_t f = 1; f < result.logs.size(); ++f)
          std::cout << "largest position difference " << to_string(result.logs[f].solver) << " vs "
                    << to_string(result.logs[0].solver) << ": " << result.metrics[f].max_position_difference << " m\n";
    }
    if (!o->no_plot) {
      const int rc = run_script("plot_sim.py", "LBMPC_PLOT_SIM_SCRIPT", {o->out});
      if (rc != 0)
        std::cerr << "lbmpc simulate: warning: plots not made ("
                  << (rc < 0 ? "plot script or python3 not found" : "plot script failed") << "); rerun with lbmpc plot "
                  << o->out << "\n";
    }
    return kExitOk;
  };
}

Action add_plot(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  app.add_option("DIR", *dir, "output directory of lbmpc simulate")->required();
  return [dir]() {
    if (!std::filesystem::exists(std::filesystem::path(*dir) / "summary.json"))
      throw InputError("DIR: no summary.json in '" + *dir + "' (run lbmpc simulate --out DIR first)");
    const int rc = run_script("plot_sim.py", "LBMPC_PLOT_SIM_SCRIPT", {*dir});
    if (rc < 0) throw InputError("plot: scripts/plot_sim.py or python3 not found");
    return rc == 0 ? kExitOk : kExitInternal;
  };
}

}  // namespace lbmpc::cli
