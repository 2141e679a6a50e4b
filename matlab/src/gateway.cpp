// The one MEX function of the MATLAB/Octave interface: lbmpc_mex(command, ...). The +lbmpc
// package (matlab/+lbmpc) wraps it; docs/matlab.md lists the commands. Built with
// `mkoctfile --mex` for Octave (matlab/CMakeLists.txt) or `mex` for MATLAB.
//
// Solvers live in a table of sessions keyed by a numeric handle; the MEX file stays locked
// (mexLock) while any exists, so `clear functions` cannot unload it under a live handle.
// Every error is a C++ exception inside `run`; mexFunction turns it into a MATLAB error only
// after every C++ object is gone, because MATLAB's error exit does not unwind C++ frames.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "convert.hpp"
#include "system_command.hpp"
#include "lbmpc/auto_solver.hpp"
#include "lbmpc/build_info.hpp"
#include "lbmpc/design/design.hpp"
#include "lbmpc/design/spec.hpp"
#include "lbmpc/error.hpp"
#include "lbmpc/io.hpp"
#include "lbmpc/quadrotor.hpp"
#include "lbmpc/scenario.hpp"

namespace lbmpc::matlab {
namespace {

// One solver handle: the problem, the solver set up for it and the step it was last given.
struct Session {
  Problem problem;
  std::unique_ptr<QpSolver> solver;
  StepData step;  // sized at creation: `update` writes into it, allocating nothing
  bool has_step = false;
};

std::map<double, std::unique_ptr<Session>>& sessions() {
  static std::map<double, std::unique_ptr<Session>> table;
  return table;
}

// Handles are not reused, not even after the MEX file was unloaded (munlock + clear functions)
// and its table forgotten: numbering starts from the clock, so an old handle finds nothing.
double next_handle = static_cast<double>(
    std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch()).count() %
    (std::int64_t{1} << 50));

void free_all_sessions() { sessions().clear(); }

// Input arguments past the command.
struct Args {
  int count;
  const mxArray* const* v;
  const char* command;
  const mxArray* at(int i) const {
    if (i >= count) throw BadInput(std::string(command) + ": expected at least " + std::to_string(i + 1) + " argument(s) after the command");
    return v[i];
  }
};

// How many inputs (after the command) and outputs each command takes; -1: any number of inputs.
struct Arity {
  const char* command;
  int min_inputs, max_inputs, max_outputs;
};
constexpr Arity kArities[] = {
    {"new", 1, -1, 1},           {"delete", 1, 1, 0},        {"update", 2, 2, 0},
    {"solve", 1, 2, 1},          {"reset", 1, 1, 0},         {"info", 1, 1, 1},
    {"problem", 1, 1, 1},        {"zero_step", 1, 1, 1},     {"read_problem", 1, 2, 1},
    {"write_problem", 2, 2, 0},  {"read_step", 2, 2, 1},     {"quadrotor", 1, 2, 1},
    {"quadrotor_step", 1, 2, 1}, {"hover_state", 1, 1, 1},   {"design", 1, 2, 2},
    {"scenario", 1, -1, 1},      {"build_info", 0, 0, 1},    {"live_handles", 0, 0, 1},
    {"simulate", 1, -1, 1},
};

void check_arity(const std::string& command, int inputs, int outputs) {
  for (const Arity& a : kArities) {
    if (command != a.command) continue;
    if (inputs < a.min_inputs || (a.max_inputs >= 0 && inputs > a.max_inputs))
      throw BadInput(command + ": expected " +
                     (a.max_inputs < 0 ? "at least " + std::to_string(a.min_inputs)
                      : a.min_inputs == a.max_inputs ? std::to_string(a.min_inputs)
                                                     : std::to_string(a.min_inputs) + " to " + std::to_string(a.max_inputs)) +
                     " argument(s) after the command, got " + std::to_string(inputs));
    // nlhs is 1 for a call whose result goes to `ans`, even for a command that returns nothing
    if (outputs > std::max(1, a.max_outputs))
      throw BadInput(command + ": returns " + (a.max_outputs == 0 ? std::string("nothing") : "at most " + std::to_string(a.max_outputs) + " output(s)") +
                     ", " + std::to_string(outputs) + " requested");
    return;
  }
  throw BadInput("unknown command '" + command + "' (docs/matlab.md)");
}

double session_id(const mxArray* h) {
  if (!mxIsDouble(h) || mxIsComplex(h) || mxIsSparse(h) || mxGetNumberOfElements(h) != 1)
    throw BadInput("handle: expected the double scalar that lbmpc_mex('new', ...) returned");
  return mxGetScalar(h);
}

Session& session(const Args& a) {
  const mxArray* h = a.at(0);
  if (mxIsDouble(h) && mxIsEmpty(h)) throw BadInput(std::string(a.command) + ": the solver was deleted");
  const auto it = sessions().find(session_id(h));
  if (it == sessions().end()) throw BadInput(std::string(a.command) + ": not a live solver handle (deleted or never created)");
  return *it->second;
}

// The design spec's fields (src/design/spec.cpp): a struct from MATLAB must not have others, so a
// misspelt one is an error, not silently ignored as in a JSON file. Leaves have no children.
struct SpecField {
  const char* name;
  std::vector<SpecField> children;
};

const std::vector<SpecField>& spec_schema() {
  static const std::vector<SpecField> set = {{"lower", {}}, {"upper", {}}, {"H", {}}, {"h", {}}};
  static const std::vector<SpecField> schema = {
      {"format", {}}, {"version", {}}, {"note", {}}, {"horizon", {}},
      {"model", {{"A", {}}, {"B", {}}, {"s", {}}, {"C", {}}}},
      {"weights", {{"Q", {}}, {"R", {}}, {"R_scale", {}}, {"terminal_gain_R_scale", {}}, {"Qt", {}}, {"terminal_weight", {}}}},
      {"constraints", {{"state", set}, {"input", set}, {"disturbance", {{"lower", {}}, {"upper", {}}}}}},
      {"terminal", {{"stage", {}}, {"set", {}}, {"max_iterations", {}}, {"steady_state_margin", {}}, {"include_s", {}},
                    {"theta_basis", {{"Lambda", {}}, {"Psi", {}}}}}},
  };
  return schema;
}

void check_spec_fields(const mxArray* s, const std::vector<SpecField>& fields, const std::string& where) {
  if (!mxIsStruct(s)) return;  // the reader names a wrong type
  if (mxGetNumberOfElements(s) != 1) throw BadInput(where + ": expected a 1x1 struct");
  for (int i = 0; i < mxGetNumberOfFields(s); ++i) {
    const std::string name = mxGetFieldNameByNumber(s, i);
    const SpecField* known = nullptr;
    std::string list;
    for (const SpecField& f : fields) {
      if (name == f.name) known = &f;
      list += (list.empty() ? "" : ", ") + std::string(f.name);
    }
    if (known == nullptr) throw BadInput(where + ": unknown field '" + name + "' (known: " + list + ")");
    if (!known->children.empty())
      if (const mxArray* v = mxGetFieldByNumber(s, 0, i)) check_spec_fields(v, known->children, where + "." + name);
  }
}

// "spec." before a library message about the spec, unless it already starts with "spec".
std::string spec_message(const std::string& message) {
  const std::string m = with_matlab_indices(message);
  return m.rfind("spec", 0) == 0 ? m : "spec." + m;
}

// The step struct into the session's step (no allocation), then to the solver. A rejected step
// leaves the solver with the last good one.
void update(Session& s, const mxArray* step) {
  step_from_struct(step, s.problem.dims, s.step);
  if (const Error e = s.solver->update(s.step); !e.ok()) throw BadInput(with_matlab_indices(e.message));
  s.has_step = true;
}

Problem problem_argument(const mxArray* a) {
  if (is_text(a)) return read_problem_file(read_string(a, "problem"));  // JSON; .bin: read_problem(path, dims)
  return problem_from_struct(a);
}

mxArray* dims_struct(const Dimensions& d) {
  mxArray* s = new_struct({"n", "m", "N", "lx", "lu", "lt", "j"});
  mxSetField(s, 0, "n", to_array(d.n));
  mxSetField(s, 0, "m", to_array(d.m));
  mxSetField(s, 0, "N", to_array(d.N));
  Eigen::VectorXd lx(d.N), lu(d.N);
  for (int i = 0; i < d.N; ++i) lx(i) = d.lx[static_cast<std::size_t>(i)], lu(i) = d.lu[static_cast<std::size_t>(i)];
  mxSetField(s, 0, "lx", to_array(lx));
  mxSetField(s, 0, "lu", to_array(lu));
  mxSetField(s, 0, "lt", to_array(d.lt));
  mxSetField(s, 0, "j", to_array(d.j));
  return s;
}

std::string auto_path(const QpSolver& solver) {
  const auto* automatic = dynamic_cast<const AutoSolver*>(&solver);
  return automatic != nullptr ? std::string(to_string(automatic->last_path())) : std::string();
}

// steps x k array from per-step vectors.
mxArray* stack(const std::vector<Eigen::VectorXd>& rows) {
  const Eigen::Index cols = rows.empty() ? 0 : rows.front().size();
  Eigen::MatrixXd x(static_cast<Eigen::Index>(rows.size()), cols);
  for (std::size_t i = 0; i < rows.size(); ++i) x.row(static_cast<Eigen::Index>(i)) = rows[i].transpose();
  return to_array(x);
}

template <class T, class Name>
mxArray* cell_of_names(const std::vector<T>& items, Name&& name) {
  mxArray* c = mxCreateCellMatrix(items.size(), 1);
  for (std::size_t i = 0; i < items.size(); ++i) mxSetCell(c, i, to_array(std::string(name(items[i]))));
  return c;
}

mxArray* scenario_result(const ScenarioResult& r) {
  mxArray* s = new_struct({"solver", "N", "steps", "median_us", "mean_us", "p99_us", "max_us", "mean_iterations",
                           "max_iterations", "failures", "fallbacks", "projections", "input_violations", "final_z",
                           "x", "u0", "applied", "solve_us", "iterations", "status", "paths",
                           "unconstrained_steps", "riccati_active_set_steps", "handed_over_steps", "softened_steps",
                           "max_slack", "slack", "state_violations", "max_state_violation", "tracking_cost"});
  mxSetField(s, 0, "solver", to_array(std::string(to_string(r.solver))));
  mxSetField(s, 0, "N", to_array(r.N));
  mxSetField(s, 0, "steps", to_array(r.steps));
  mxSetField(s, 0, "median_us", to_array(r.median_us));
  mxSetField(s, 0, "mean_us", to_array(r.mean_us));
  mxSetField(s, 0, "p99_us", to_array(r.p99_us));
  mxSetField(s, 0, "max_us", to_array(r.max_us));
  mxSetField(s, 0, "mean_iterations", to_array(r.mean_iterations));
  mxSetField(s, 0, "max_iterations", to_array(r.max_iterations));
  mxSetField(s, 0, "failures", to_array(r.failures));
  mxSetField(s, 0, "fallbacks", to_array(r.fallbacks));
  mxSetField(s, 0, "projections", to_array(r.projections));
  mxSetField(s, 0, "input_violations", to_array(r.input_violations));
  mxSetField(s, 0, "final_z", to_array(r.final_z));
  mxSetField(s, 0, "x", stack(r.x));
  mxSetField(s, 0, "u0", stack(r.u0));
  mxSetField(s, 0, "applied", stack(r.applied));
  mxSetField(s, 0, "solve_us", to_array(Eigen::Map<const Eigen::VectorXd>(r.solve_us.data(), static_cast<Eigen::Index>(r.solve_us.size())).eval()));
  Eigen::VectorXd iterations(static_cast<Eigen::Index>(r.iterations.size()));
  for (std::size_t i = 0; i < r.iterations.size(); ++i) iterations(static_cast<Eigen::Index>(i)) = r.iterations[i];
  mxSetField(s, 0, "iterations", to_array(iterations));
  mxSetField(s, 0, "status", cell_of_names(r.status, [](SolveStatus x) { return to_string(x); }));
  mxSetField(s, 0, "paths", cell_of_names(r.paths, [](AutoPath x) { return to_string(x); }));
  mxSetField(s, 0, "unconstrained_steps", to_array(r.unconstrained_steps));
  mxSetField(s, 0, "riccati_active_set_steps", to_array(r.riccati_active_set_steps));
  mxSetField(s, 0, "handed_over_steps", to_array(r.handed_over_steps));
  mxSetField(s, 0, "softened_steps", to_array(r.softened_steps));
  mxSetField(s, 0, "max_slack", to_array(r.max_slack));
  mxSetField(s, 0, "slack", to_array(Eigen::Map<const Eigen::VectorXd>(r.slack.data(), static_cast<Eigen::Index>(r.slack.size())).eval()));
  mxSetField(s, 0, "state_violations", to_array(r.state_violations));
  mxSetField(s, 0, "max_state_violation", to_array(r.max_state_violation));
  mxSetField(s, 0, "tracking_cost", to_array(r.tracking_cost));
  return s;
}

// A scenario keeps every step's records in memory and cannot be interrupted: 10^6 steps (7 hours of
// flight at 25 ms, about 200 MB) is the most one call runs.
constexpr int kMaxScenarioSteps = 1000000;

// lbmpc_mex('scenario', name, 'N', 30, 'steps', 1000, ..., solver options): one closed loop.
mxArray* run_scenario_command(const Args& a) {
  ScenarioSettings settings;
  bool horizon_given = false;
  const std::string name = read_string(a.at(0), "scenario: name");
  const auto scenario = scenario_from_string(name);
  if (!scenario) throw BadInput("scenario: unknown scenario '" + name + "' (known: hover, steps, disturbed)");
  settings.scenario = *scenario;
  if ((a.count - 1) % 2 != 0) throw BadInput("scenario: expected name-value pairs after the scenario's name");
  std::vector<const mxArray*> solver_args;
  for (int i = 1; i < a.count; i += 2) {
    const std::string key = read_string(a.v[i], "scenario: option name");
    const mxArray* value = a.v[i + 1];
    const std::string at = "scenario." + key;
    // steps: every step's state, inputs and times are kept, about 200 bytes a step
    if (key == "N") settings.N = read_int(value, at, 1, 100000), horizon_given = true;
    else if (key == "steps") settings.steps = read_int(value, at, 1, kMaxScenarioSteps);
    else if (key == "seed") settings.seed = static_cast<unsigned>(read_int(value, at, 0, 2147483647));
    else if (key == "hold_steps") settings.hold_steps = read_int(value, at, 1, 100000000);
    else if (key == "disturbance_fraction") settings.disturbance_fraction = read_scalar(value, at);
    else if (key == "problem") settings.problem = problem_argument(value);
    else if (key == "soft") settings.soft = read_bool(value, at);
    else if (key == "oracle") {
      const std::string mode = read_string(value, at);
      const auto m = oracle_mode_from_string(mode);
      if (!m) throw BadInput(at + ": expected 'constant' or 'varying', got '" + mode + "'");
      settings.oracle = *m;
    } else if (is_solver_option(key)) {
      solver_args.push_back(a.v[i]);
      solver_args.push_back(value);
    } else {
      throw BadInput("scenario: unknown option '" + key + "' (known: N, steps, oracle, seed, hold_steps, "
                     "disturbance_fraction, problem, soft, and the solver options " + solver_option_names() + ")");
    }
  }
  settings.solver = solver_options(static_cast<int>(solver_args.size()), solver_args.data(), "scenario");
  // as the CLI's `scenario --problem FILE --N k`: N re-sizes the given problem
  if (settings.problem && horizon_given) settings.problem = settings.problem->with_horizon(settings.N);
  try {
    return scenario_result(run_scenario(settings));
  } catch (const InputError& e) {
    const std::string m = with_matlab_indices(e.what());
    throw BadInput(m.rfind("scenario", 0) == 0 ? m : "scenario." + m);
  }
}

void run(int nlhs, mxArray* plhs[], int nrhs, const mxArray* prhs[]) {
  if (nrhs < 1 || !is_text(prhs[0])) throw BadInput("the first argument is a command name (docs/matlab.md)");
  const std::string command = read_string(prhs[0], "command");
  check_arity(command, nrhs - 1, nlhs);
  const Args a{nrhs - 1, prhs + 1, command.c_str()};

  if (command == "new") {
    auto s = std::make_unique<Session>();
    s->problem = problem_argument(a.at(0));
    const SolverOptions options = solver_options(a.count - 1, a.v + 1, "options");
    if (const Error e = make_solver(s->problem, options, s->solver); !e.ok())
      throw BadInput(with_matlab_indices(e.message));
    s->step = StepData::zeros(s->problem.dims);
    const double id = next_handle++;
    if (sessions().empty()) mexLock();
    sessions().emplace(id, std::move(s));
    plhs[0] = to_array(id);
  } else if (command == "delete") {
    const mxArray* h = a.at(0);
    if (!(mxIsDouble(h) && mxIsEmpty(h)) && sessions().erase(session_id(h)) > 0 && sessions().empty()) mexUnlock();
  } else if (command == "update") {
    update(session(a), a.at(1));
  } else if (command == "solve") {
    Session& s = session(a);
    if (a.count > 1) update(s, a.at(1));
    if (!s.has_step) throw BadInput("solve: no step yet: call update(step) or solve(step) first");
    s.solver->solve();
    plhs[0] = solve_result(s.solver->solution(), s.solver->info(), auto_path(*s.solver));
  } else if (command == "reset") {
    session(a).solver->reset_warm_start();
  } else if (command == "info") {
    Session& s = session(a);
    mxArray* info = new_struct({"solver", "dims"});
    mxSetField(info, 0, "solver", to_array(std::string(to_string(s.solver->kind()))));
    mxSetField(info, 0, "dims", dims_struct(s.problem.dims));
    plhs[0] = info;
  } else if (command == "problem") {
    plhs[0] = problem_to_struct(session(a).problem);
  } else if (command == "zero_step") {
    const Problem p = problem_argument(a.at(0));
    plhs[0] = step_to_struct(StepData::zeros(p.dims));
  } else if (command == "read_problem") {
    const std::string path = read_string(a.at(0), "read_problem: path");
    plhs[0] = problem_to_struct(a.count > 1 ? read_bin_problem(path, bin_dimensions_from_struct(a.at(1)))
                                            : read_problem_file(path));
  } else if (command == "write_problem") {
    const Problem p = problem_argument(a.at(0));
    const std::string path = read_string(a.at(1), "write_problem: path");
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (f == nullptr) throw BadInput("write_problem: " + path + ": cannot write");
    const std::string text = problem_to_json(p);
    const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
    if (std::fclose(f) != 0 || !ok) throw BadInput("write_problem: " + path + ": write failed");
  } else if (command == "read_step") {
    const std::string path = read_string(a.at(0), "read_step: path");
    plhs[0] = step_to_struct(read_step_file(path, problem_argument(a.at(1)).dims));
  } else if (command == "quadrotor") {
    const int N = read_int(a.at(0), "quadrotor: N", 1, 100000);
    const bool soft = a.count > 1 && read_string(a.at(1), "quadrotor: variant") == "soft";
    if (a.count > 1 && !soft) throw BadInput("quadrotor: the variant is 'soft' or none");
    plhs[0] = problem_to_struct(soft ? quadrotor::soft_problem(N) : quadrotor::problem(N));
  } else if (command == "quadrotor_step") {
    const int N = read_int(a.at(0), "quadrotor_step: N", 1, 100000);
    StepData step = StepData::zeros(quadrotor::problem(N).dims);
    quadrotor::set_constant_oracle(step, a.count > 1 ? read_scalar(a.at(1), "quadrotor_step: factor") : 1.0);
    plhs[0] = step_to_struct(step);
  } else if (command == "hover_state") {
    plhs[0] = to_array(quadrotor::hover_state(read_scalar(a.at(0), "hover_state: z")));
  } else if (command == "design") {
    const mxArray* spec = a.at(0);
    const int N = a.count > 1 ? read_int(a.at(1), "design: N", 0, 100000) : 0;
    design::DesignReport report;
    if (is_text(spec)) {  // the file's path is in every message
      plhs[0] = problem_to_struct(design::design_problem(design::read_design_spec_file(read_string(spec, "spec")), N, &report));
    } else {
      if (!mxIsStruct(spec)) throw BadInput("spec: expected a struct or the path of a spec file");
      check_spec_fields(spec, spec_schema(), "spec");
      try {
        plhs[0] = problem_to_struct(design::design_problem(design::design_spec_from_json(json_from_array(spec, "spec").dump()), N, &report));
      } catch (const InputError& e) {
        throw BadInput(spec_message(e.what()));
      }
    }
    if (nlhs > 1) plhs[1] = array_from_json(nlohmann::json::parse(design::design_report_to_json(report)));
  } else if (command == "scenario") {
    plhs[0] = run_scenario_command(a);
  } else if (command == "simulate") {
    plhs[0] = run_simulate_command(a.count, a.v);
  } else if (command == "build_info") {
    const BuildInfo b = build_info();
    mxArray* s = new_struct({"version", "compiler", "flags", "build_type"});
    mxSetField(s, 0, "version", to_array(std::string(b.version)));
    mxSetField(s, 0, "compiler", to_array(std::string(b.compiler)));
    mxSetField(s, 0, "flags", to_array(std::string(b.flags)));
    mxSetField(s, 0, "build_type", to_array(std::string(b.build_type)));
    plhs[0] = s;
  } else if (command == "live_handles") {
    plhs[0] = to_array(static_cast<double>(sessions().size()));
  }
}

}  // namespace
}  // namespace lbmpc::matlab

void mexFunction(int nlhs, mxArray* plhs[], int nrhs, const mxArray* prhs[]) {
  // The message outlives every C++ object of the call: mexErrMsgIdAndTxt below does not return.
  static char message[4096];
  const char* id = nullptr;
  {
    static bool registered = false;
    if (!registered) {
      mexAtExit(lbmpc::matlab::free_all_sessions);
      registered = true;
    }
    std::string text;
    try {
      lbmpc::matlab::run(nlhs, plhs, nrhs, prhs);
    } catch (const lbmpc::matlab::BadInput& e) {
      id = "lbmpc:badInput";
      text = e.what();
    } catch (const lbmpc::InputError& e) {  // the library's readers and checks: 0-based indices
      id = "lbmpc:badInput";
      text = lbmpc::matlab::with_matlab_indices(e.what());
    } catch (const std::bad_alloc&) {
      id = "lbmpc:outOfMemory";
      text = "out of memory";
    } catch (const std::exception& e) {
      id = "lbmpc:internal";
      text = std::string("internal error (please report): ") + e.what();
    } catch (...) {  // nothing may escape into MATLAB, which would crash
      id = "lbmpc:internal";
      text = "internal error (please report): an unknown exception";
    }
    if (id != nullptr) std::snprintf(message, sizeof message, "%s", text.c_str());
  }
  if (id != nullptr) mexErrMsgIdAndTxt(id, "%s", message);
}
