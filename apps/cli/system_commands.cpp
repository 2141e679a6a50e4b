// `--system FILE`: the options every command shares and `simulate --system` (docs/systems.md).
#include "system_commands.hpp"

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "record.hpp"
#include "report.hpp"

namespace lbmpc::cli {

namespace {

constexpr double kDefaultDeadlineUs = 25000;

std::vector<std::string> default_names(const std::vector<std::string>& given, int count, const char* prefix) {
  if (!given.empty()) return given;
  std::vector<std::string> names;
  for (int i = 0; i < count; ++i) names.push_back(prefix + std::to_string(i));
  return names;
}

void print_system_flight(const SystemSpec& system, const SystemFlight& flight) {
  const SimulationLog& log = flight.log;
  const SystemMetrics& m = flight.metrics;
  std::cout << std::fixed << std::setprecision(1) << "system " << (system.name.empty() ? system.source : system.name)
            << ": solver " << to_string(log.solver) << ", oracle " << log.oracle << (system.learning ? "" : " (learning off)")
            << ", N = " << log.N << ", " << log.steps << " steps of " << std::setprecision(4) << log.period << " s\n"
            << std::setprecision(1) << "  solve time (us): median " << log.timing.median << ", p99 " << log.timing.p99
            << ", max " << log.timing.max << "\n"
            << "  failures " << log.failures << ", fallbacks " << log.fallbacks << ", softened " << log.softened_steps
            << " (largest slack " << std::setprecision(3) << log.max_slack << ")" << std::setprecision(1)
            << ", violations: input " << log.input_violations << ", state (true plant) " << log.state_violations
            << " (worst " << std::setprecision(3) << log.max_state_violation << std::setprecision(1) << "), prediction "
            << log.prediction_violations << "\n"
            << std::setprecision(4) << "  tracking cost " << m.tracking_cost << " (settled " << m.settled_tracking_cost << ")";
  if (m.disturbed_steps > 0) std::cout << ", steps under the disturbance schedule " << m.disturbed_steps;
  if (m.true_parameters.size() > 0) std::cout << ", learned entries' final error (max) " << m.final_parameter_error;
  std::cout << "\n";
  if (log.solver == SolverKind::Auto)
    std::cout << "  " << auto_paths_text(log.unconstrained_steps, log.riccati_active_set_steps, log.handed_over_steps, log.steps);
}

}  // namespace

void add_system_options(CLI::App& app, SystemOptions& options) {
  options.system = app.add_option("--system", options.file,
                                  "fly this system file (docs/systems.md: design, true plant, learning, references) "
                                  "instead of the built-in quadrotor");
  options.mismatch = app.add_option("--mismatch-scale", options.mismatch_scale,
                                    "--system: multiply the plant's deviation from the nominal model (0: the nominal plant)")
                         ->check(CLI::NonNegativeNumber);
  options.noise = app.add_option("--noise-scale", options.noise_scale, "--system: multiply the plant's process noise")
                      ->check(CLI::NonNegativeNumber);
  options.schedule = app.add_option("--schedule-scale", options.schedule_scale,
                                    "--system: multiply the offsets of the plant's disturbance schedule (0: none)")
                         ->check(CLI::NonNegativeNumber);
  for (CLI::Option* opt : {options.mismatch, options.noise, options.schedule}) opt->needs(options.system);
}

SystemSpec load_system(const SystemOptions& options) {
  for (const CLI::Option* opt : options.quadrotor_only)
    if (opt->count() > 0)
      throw InputError(opt->get_name() + ": an option of the built-in quadrotor's loops; with --system the plant, "
                                         "learning and references are the file's (docs/systems.md)");
  SystemSpec system = read_system_file(options.file);
  if (options.mismatch->count() > 0) system.mismatch_scale = options.mismatch_scale;
  if (options.noise->count() > 0) system.noise_scale = options.noise_scale;
  if (options.schedule->count() > 0) system.schedule_scale = options.schedule_scale;
  return system;
}

void make_reference_loop(SystemSpec& system) {
  use_nominal_plant(system);
  system.learning = false;
  if (system.oracle != OracleKind::None) system.oracle = OracleKind::Constant;
}

int simulate_system(const SystemSpec& system, const SystemSimulateArgs& args) {
  namespace fs = std::filesystem;
  const Problem problem = system_problem(system);  // bad input fails here, before --out exists
  std::error_code ec;
  fs::create_directories(args.out, ec);
  if (ec || !fs::is_directory(args.out)) throw InputError("--out: cannot create directory '" + args.out + "'");

  SystemFlightSettings settings;
  settings.solver = args.solver;
  settings.problem = &problem;
  const auto recorder = open_recorder(args.record);
  settings.on_step_data = record_hook(recorder);
  const SystemFlight flight = fly_system(system, settings);
  finish_recording(recorder);

  const std::vector<std::string> states = default_names(system.state_names, system.num_states(), "x");
  const std::vector<std::string> inputs = default_names(system.input_names, system.num_inputs(), "u");
  const std::string csv = "log_" + std::string(to_string(flight.log.solver)) + ".csv";
  {
    std::ofstream file(fs::path(args.out) / csv);
    if (!file) throw InputError("--out: cannot write '" + (fs::path(args.out) / csv).string() + "'");
    write_csv(flight.log, file, states, inputs);
  }
  nlohmann::ordered_json summary;
  summary["kind"] = "system";
  summary["system"] = system.name;
  summary["file"] = system.source;
  summary["plant"] = system.plant_kind == SystemPlantKind::Quadrotor ? "quadrotor" : "linear";
  summary["N"] = problem.dims.N;
  summary["seed"] = system.seed;
  summary["period_s"] = system.period;
  summary["deadline_us"] = kDefaultDeadlineUs;
  summary["state_names"] = states;
  summary["input_names"] = inputs;
  // The box of stage 0 for the plots: each state/input row with one nonzero entry is a bound.
  const auto bounds = [](const Eigen::MatrixXd& F, const Eigen::VectorXd& f, Eigen::Index size) {
    std::vector<double> lower(static_cast<std::size_t>(size), -1e300), upper(static_cast<std::size_t>(size), 1e300);
    for (Eigen::Index r = 0; r < F.rows(); ++r) {
      Eigen::Index col = -1, nonzeros = 0;
      for (Eigen::Index c = 0; c < F.cols(); ++c)
        if (F(r, c) != 0) ++nonzeros, col = c;
      if (nonzeros != 1) continue;
      const double bound = f(r) / F(r, col);
      auto& side = F(r, col) > 0 ? upper : lower;
      double& entry = side[static_cast<std::size_t>(col)];
      entry = F(r, col) > 0 ? std::min(entry, bound) : std::max(entry, bound);
    }
    nlohmann::ordered_json j = {{"lower", nlohmann::ordered_json::array()}, {"upper", nlohmann::ordered_json::array()}};
    for (std::size_t i = 0; i < lower.size(); ++i) {
      j["lower"].push_back(lower[i] > -1e299 ? nlohmann::ordered_json(lower[i]) : nlohmann::ordered_json(nullptr));
      j["upper"].push_back(upper[i] < 1e299 ? nlohmann::ordered_json(upper[i]) : nlohmann::ordered_json(nullptr));
    }
    return j;
  };
  if (system.design) {
    summary["state_box"] = bounds(system.design->X.H, system.design->X.h, system.num_states());
    summary["input_box"] = bounds(system.design->U.H, system.design->U.h, system.num_inputs());
  } else {
    summary["state_box"] = bounds(problem.stages[0].Fx, problem.stages[0].fx, system.num_states());
    summary["input_box"] = bounds(problem.stages[0].Fu, problem.stages[0].fu, system.num_inputs());
  }
  nlohmann::ordered_json figures = nlohmann::ordered_json::parse(system_figures_to_json(system, flight, kDefaultDeadlineUs));
  figures["csv"] = csv;
  summary["flights"] = nlohmann::ordered_json::array({figures});
  summary["build"] = build_json();
  {
    std::ofstream file(fs::path(args.out) / "summary.json");
    if (!file) throw InputError("--out: cannot write summary.json in '" + args.out + "'");
    file << summary.dump(2) << "\n";
  }
  if (args.json)
    std::cout << summary.dump() << "\n";
  else
    print_system_flight(system, flight);
  if (!args.no_plot) {
    const int rc = run_script("plot_sim.py", "LBMPC_PLOT_SIM_SCRIPT", {args.out});
    if (rc != 0)
      std::cerr << "lbmpc simulate: warning: plots not made ("
                << (rc < 0 ? "plot script or python3 not found" : "plot script failed") << "); rerun with lbmpc plot "
                << args.out << "\n";
  }
  return kExitOk;
}

}  // namespace lbmpc::cli
