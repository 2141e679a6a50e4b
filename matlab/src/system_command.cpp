// lbmpc.simulate in Octave/MATLAB: a system's closed loop with the file's plant and oracle.
#include "system_command.hpp"

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "convert.hpp"
#include "lbmpc/sim/system.hpp"

namespace lbmpc::matlab {

namespace {

// A SimulationLog's columns as one row per step (steps x size), the MATLAB layout of a time series.
mxArray* per_step(const Eigen::MatrixXd& columns) { return to_array(Eigen::MatrixXd(columns.transpose())); }

mxArray* cell_of(const std::vector<std::string>& names) {
  mxArray* c = mxCreateCellMatrix(static_cast<mwSize>(names.size()), 1);
  for (std::size_t i = 0; i < names.size(); ++i) mxSetCell(c, static_cast<mwIndex>(i), mxCreateString(names[i].c_str()));
  return c;
}

// jsondecode names a JSON key that is a MATLAB keyword "x<Key>" (plant.schedule's "end" becomes
// "xEnd"): a struct from jsondecode of a system file has them back.
void restore_keywords(nlohmann::json& value) {
  if (value.is_array())
    for (nlohmann::json& item : value) restore_keywords(item);
  if (!value.is_object()) return;
  if (value.contains("xEnd") && !value.contains("end")) {
    value["end"] = value["xEnd"];
    value.erase("xEnd");
  }
  for (auto& [key, item] : value.items()) restore_keywords(item);
}

constexpr const char* kOptions =
    "oracle, steps, seed, N, soft, learning, mismatch_scale, noise_scale, measurement_noise_scale, schedule_scale, "
    "and the solver options ";

}  // namespace

mxArray* run_simulate_command(int count, const mxArray* const* args) {
  SystemSpec system;
  try {
    if (is_text(args[0])) {
      system = read_system_file(read_string(args[0], "simulate: system"));
    } else if (mxIsStruct(args[0])) {
      nlohmann::json contents = json_from_array(args[0], "system");
      restore_keywords(contents);
      system = system_from_json(contents.dump());
    } else {
      throw BadInput("simulate: system: expected the path of a system file or a struct of its contents");
    }
  } catch (const InputError& e) {
    throw BadInput(std::string("simulate: ") + e.what());  // the file's JSON paths, 0-based as in the file
  }
  if ((count - 1) % 2 != 0) throw BadInput("simulate: expected name-value pairs after the system");
  std::vector<const mxArray*> solver_args;
  for (int i = 1; i < count; i += 2) {
    const std::string key = read_string(args[i], "simulate: option name");
    const mxArray* value = args[i + 1];
    const std::string at = "simulate." + key;
    if (key == "oracle") {
      const std::string name = read_string(value, at);
      const auto kind = oracle_kind_from_string(name);
      if (!kind) throw BadInput(at + ": expected 'none', 'constant', 'rls' or 'ekf', got '" + name + "'");
      system.oracle = *kind;
    } else if (key == "steps") {
      system.steps = read_int(value, at, 1, 10000000);
    } else if (key == "seed") {
      system.seed = static_cast<unsigned>(read_int(value, at, 0, 2147483647));
    } else if (key == "N") {
      system.N = read_int(value, at, 1, 100000);
    } else if (key == "soft") {
      system.soft = read_bool(value, at);
    } else if (key == "learning") {
      system.learning = read_bool(value, at);
    } else if (key == "mismatch_scale" || key == "noise_scale" || key == "measurement_noise_scale" || key == "schedule_scale") {
      const double x = read_scalar(value, at);
      if (!(x >= 0)) throw BadInput(at + ": must be >= 0");
      (key == "mismatch_scale" ? system.mismatch_scale : key == "noise_scale" ? system.noise_scale
                                : key == "schedule_scale"                   ? system.schedule_scale
                                                                            : system.measurement_noise_scale) = x;
    } else if (is_solver_option(key)) {
      solver_args.push_back(args[i]);
      solver_args.push_back(value);
    } else {
      throw BadInput("simulate: unknown option '" + key + "' (known: " + kOptions + solver_option_names() + ")");
    }
  }
  SystemFlightSettings settings;
  settings.solver = solver_options(static_cast<int>(solver_args.size()), solver_args.data(), "simulate");
  SystemFlight flight;
  try {
    flight = fly_system(system, settings);
  } catch (const InputError& e) {
    throw BadInput(std::string("simulate: ") + e.what());
  }
  const SimulationLog& log = flight.log;
  // The figures of `lbmpc simulate --system` (summary.json), then the logs.
  nlohmann::json figures = nlohmann::json::parse(system_figures_to_json(system, flight, 25000));
  figures["state_names"] = system.state_names;
  figures["input_names"] = system.input_names;
  mxArray* s = array_from_json(figures);
  const auto add = [&](const char* name, mxArray* value) {
    mxAddField(s, name);
    mxSetField(s, 0, name, value);
  };
  add("x_true", per_step(log.x_true));
  add("x_hat", per_step(log.x_hat));
  add("reference", per_step(log.reference));
  add("u", per_step(log.u));
  add("parameters", per_step(log.parameters));
  Eigen::VectorXd time(log.steps), iterations(log.steps);
  std::vector<std::string> status, source;
  for (int k = 0; k < log.steps; ++k) {
    time(k) = k * log.period;
    iterations(k) = log.iterations[static_cast<std::size_t>(k)];
    status.emplace_back(to_string(log.status[static_cast<std::size_t>(k)]));
    source.emplace_back(to_string(log.source[static_cast<std::size_t>(k)]));
  }
  add("time", to_array(time));
  add("solve_us_per_step", to_array(Eigen::Map<const Eigen::VectorXd>(log.solve_us.data(), log.steps).eval()));
  add("iterations", to_array(iterations));
  add("status", cell_of(status));
  add("source", cell_of(source));
  add("x_final", to_array(log.x_final));
  return s;
}

}  // namespace lbmpc::matlab
