// Files, the built-in quadrotor, the closed loops (scenarios, soak), condensing and build info.
#include <pybind11/numpy.h>

#include <fstream>

#include "bindings.hpp"
#include "lbmpc/build_info.hpp"
#include "lbmpc/condensed_qp.hpp"
#include "lbmpc/design/design.hpp"
#include "lbmpc/design/soft_weights.hpp"
#include "lbmpc/io.hpp"
#include "lbmpc/quadrotor.hpp"
#include "lbmpc/scenario.hpp"
#include "lbmpc/sim/flight_json.hpp"

namespace lbmpc::python {

namespace {

// steps x size array from per-step vectors.
py::array_t<double> stack(const std::vector<Eigen::VectorXd>& rows) {
  const py::ssize_t cols = rows.empty() ? 0 : rows.front().size();
  py::array_t<double> out({static_cast<py::ssize_t>(rows.size()), cols});
  auto a = out.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < static_cast<py::ssize_t>(rows.size()); ++i)
    for (py::ssize_t k = 0; k < cols; ++k) a(i, k) = rows[i](k);
  return out;
}

}  // namespace

void bind_tools(py::module_& m) {
  m.def("fly_json", &fly_json, py::arg("flight_json"), py::call_guard<py::gil_scoped_release>(),
        "flies one simulated quadrotor flight described in JSON (docs/campaigns.md, flight keys) and returns its "
        "figures as JSON text; ValueError naming the key on bad input. lbmpc.fly(dict) wraps it.");
  m.def("flight_keys", &flight_keys, "every key a flight's JSON may have (docs/campaigns.md)");
  m.def(
      "check_flight_json",
      [](const std::string& text) {
        if (is_system_flight(text))
          (void)system_flight_from_json(text);
        else
          (void)flight_settings_from_json(text);
      },
      py::arg("flight_json"), "raises ValueError naming the key if the flight's JSON is not a valid flight");
  m.def(
      "design",
      [](const std::string& spec_json, int N) {
        design::DesignReport report;
        const Problem p = design::design_problem(design::design_spec_from_json(spec_json), N, &report);
        const py::object loads = py::module_::import("json").attr("loads");
        return py::make_tuple(p, loads(design::design_report_to_json(report)));
      },
      py::arg("spec_json"), py::arg("N") = 0,
      "what `lbmpc design` does, from the spec's JSON text: (problem, report). The report is a dict "
      "(docs/design.md): report['invariant'] says whether every QP of the loop stays feasible for any "
      "w in W and any learned model; ValueError naming the field on a bad spec or when no set exists");
  m.def("problem_from_json", &problem_from_json, py::arg("text"), "parses and validates a problem (ValueError)");
  m.def("problem_to_json", &problem_to_json, py::arg("problem"), py::arg("metadata_json") = std::string());
  m.def("step_from_json", &step_from_json, py::arg("text"), py::arg("dims"));
  m.def("step_to_json", &step_to_json, py::arg("step"));
  m.def("solution_to_json", &solution_to_json, py::arg("solution"), py::arg("info"),
        "the object `lbmpc solve` prints");
  m.def("read_problem_file", &read_problem_file, py::arg("path"));
  m.def("read_step_file", &read_step_file, py::arg("path"), py::arg("dims"));
  m.def("step_record_to_json", &step_record_to_json, py::arg("step"), py::arg("k"),
        "one line of a step record file (JSONL, no newline): the step plus its index k");
  m.def(
      "read_step_records", [](const std::string& path, const Dimensions& d) { return read_step_records(path, d); },
      py::arg("path"), py::arg("dims"),
      "the steps of a record file (--record), a list of StepData; ValueError naming file, line and field");
  m.def("recorded_horizon", &recorded_horizon, py::arg("path"), "the horizon N a record file was recorded with");
  m.def(
      "read_bin_problem", [](const std::string& path, const Dimensions& d) { return read_bin_problem(path, d); },
      py::arg("path"), py::arg("dims"), "the original LBmpcIPM .bin format (dimensions given)");
  m.def(
      "save_problem_file",
      [](const Problem& p, const std::string& path) {
        std::ofstream out(path);
        if (!out) throw py::value_error(path + ": cannot write");
        out << problem_to_json(p);
      },
      py::arg("problem"), py::arg("path"));
  m.def(
      "save_step_file",
      [](const StepData& s, const std::string& path) {
        std::ofstream out(path);
        if (!out) throw py::value_error(path + ": cannot write");
        out << step_to_json(s);
      },
      py::arg("step"), py::arg("path"));

  m.def(
      "suggest_soft_weight",
      [](const Problem& p, int samples, double margin, unsigned seed) {
        design::SoftWeightSettings settings;
        settings.samples = samples;
        settings.margin = margin;
        settings.seed = seed;
        const design::SoftWeightSuggestion g = design::suggest_soft_weight(p, settings);
        py::dict d;
        d["l1"] = g.l1;
        d["p90_multiplier"] = g.p90_multiplier;
        d["largest_multiplier"] = g.largest_multiplier;
        d["exact_fraction"] = g.exact_fraction;
        d["margin"] = g.margin;
        d["samples"] = g.samples;
        d["feasible_samples"] = g.solved;
        d["binding_samples"] = g.binding;
        return d;
      },
      py::arg("problem"), py::arg("samples") = 2000, py::arg("margin") = 10.0, py::arg("seed") = 1u,
      "an L1 weight for soft rows from sampled multipliers of the hard problem (docs/design.md): l1 = margin "
      "x the 90th percentile of the largest multiplier of the state and terminal rows where one binds");
  py::module_ quad = m.def_submodule("quadrotor", "The paper's quadrotor (quad_N5.bin, compiled in)");
  quad.def("problem", &quadrotor::problem, py::arg("N"), "the instance with horizon N");
  quad.def("soft_problem", &quadrotor::soft_problem, py::arg("N"),
           "its soft variant: state and terminal rows soft with weights SOFT_L1, SOFT_L2 (docs/problem.md)");
  quad.attr("SOFT_L1") = quadrotor::kSoftL1;
  quad.attr("SOFT_L2") = quadrotor::kSoftL2;
  quad.def("set_constant_oracle", &quadrotor::set_constant_oracle, py::arg("step"), py::arg("factor") = 1.0,
           "the constant oracle of lbmpc-qp.md, every entry times factor");
  quad.def("hover_state", &quadrotor::hover_state, py::arg("z"), "hover at altitude z (negative up)");

  py::enum_<Scenario>(m, "Scenario")
      .value("Hover", Scenario::Hover)
      .value("Steps", Scenario::Steps)
      .value("Disturbed", Scenario::Disturbed);
  py::enum_<OracleMode>(m, "OracleMode").value("Constant", OracleMode::Constant).value("Varying", OracleMode::Varying);
  py::class_<ScenarioSettings>(m, "ScenarioSettings", "A reference closed loop of lbmpc-qp.md")
      .def(py::init<>())
      .def_readwrite("scenario", &ScenarioSettings::scenario)
      .def_readwrite("oracle", &ScenarioSettings::oracle)
      .def_readwrite("N", &ScenarioSettings::N)
      .def_readwrite("steps", &ScenarioSettings::steps)
      .def_readwrite("solver", &ScenarioSettings::solver)
      .def_readwrite("safety", &ScenarioSettings::safety)
      .def_readwrite("soft", &ScenarioSettings::soft, "fly the soft variant (quadrotor.soft_problem)")
      .def_readwrite("seed", &ScenarioSettings::seed, "seed of the targets and the noise (Scenario.Disturbed)")
      .def_readwrite("hold_steps", &ScenarioSettings::hold_steps, "steps between target jumps (Scenario.Disturbed)")
      .def_readwrite("disturbance_fraction", &ScenarioSettings::disturbance_fraction,
                     "noise bound as a fraction of W, in [0, 1] (Scenario.Disturbed)")
      .def_readwrite("on_step_data", &ScenarioSettings::on_step_data,
                     "called as f(k, step) before every step is solved (a copy of the step), e.g. to record it");
  py::class_<ClosedLoopSettings>(m, "ClosedLoopSettings", "A closed loop on any problem (nominal plant + noise)")
      .def(py::init<>())
      .def_readwrite("steps", &ClosedLoopSettings::steps)
      .def_readwrite("disturbance", &ClosedLoopSettings::disturbance)
      .def_readwrite("seed", &ClosedLoopSettings::seed)
      .def_readwrite("safety", &ClosedLoopSettings::safety);
  py::class_<SoakSettings>(m, "SoakSettings", "The randomised soak loop (scenario.hpp)")
      .def(py::init<>())
      .def_readwrite("N", &SoakSettings::N)
      .def_readwrite("soft", &SoakSettings::soft, "fly quadrotor.soft_problem(N)")
      .def_readwrite("steps", &SoakSettings::steps)
      .def_readwrite("solver", &SoakSettings::solver)
      .def_readwrite("safety", &SoakSettings::safety)
      .def_readwrite("disturbance_fraction", &SoakSettings::disturbance_fraction)
      .def_readwrite("hold_steps", &SoakSettings::hold_steps)
      .def_readwrite("seed", &SoakSettings::seed);
  py::class_<ScenarioResult>(m, "ScenarioResult", "Statistics and per-step records of a closed loop")
      .def_readonly("solver", &ScenarioResult::solver)
      .def_readonly("N", &ScenarioResult::N)
      .def_readonly("steps", &ScenarioResult::steps)
      .def_readonly("median_us", &ScenarioResult::median_us)
      .def_readonly("mean_us", &ScenarioResult::mean_us)
      .def_readonly("p99_us", &ScenarioResult::p99_us)
      .def_readonly("max_us", &ScenarioResult::max_us)
      .def_readonly("mean_iterations", &ScenarioResult::mean_iterations)
      .def_readonly("max_iterations", &ScenarioResult::max_iterations)
      .def_readonly("failures", &ScenarioResult::failures)
      .def_readonly("fallbacks", &ScenarioResult::fallbacks)
      .def_readonly("softened_steps", &ScenarioResult::softened_steps, "solved steps whose answer violated a soft row")
      .def_readonly("max_slack", &ScenarioResult::max_slack)
      .def_readonly("state_violations", &ScenarioResult::state_violations, "steps whose state violated Fx[0] x <= fx[0]")
      .def_readonly("max_state_violation", &ScenarioResult::max_state_violation)
      .def_readonly("tracking_cost", &ScenarioResult::tracking_cost, "mean (x - x*)' Qt (x - x*)")
      .def_property_readonly("slack", [](const ScenarioResult& r) { return py::array_t<double>(py::cast(r.slack)); },
                             "the largest slack of every step's answer")
      .def_readonly("projections", &ScenarioResult::projections)
      .def_readonly("input_violations", &ScenarioResult::input_violations)
      .def_readonly("final_z", &ScenarioResult::final_z)
      .def_readonly("max_u0_difference", &ScenarioResult::max_u0_difference)
      .def_property_readonly("solve_us", [](const ScenarioResult& r) { return py::array_t<double>(py::cast(r.solve_us)); })
      .def_property_readonly("iterations", [](const ScenarioResult& r) { return py::array_t<int>(py::cast(r.iterations)); })
      .def_readonly("status", &ScenarioResult::status)
      .def_readonly("source", &ScenarioResult::source)
      .def_property_readonly("u0", [](const ScenarioResult& r) { return stack(r.u0); }, "steps x m, the solver's u0")
      .def_property_readonly("applied", [](const ScenarioResult& r) { return stack(r.applied); }, "steps x m")
      .def_property_readonly("x", [](const ScenarioResult& r) { return stack(r.x); }, "steps x n, state before each step");
  const auto run_guard = py::call_guard<py::gil_scoped_release>();
  m.def("run_scenario", &run_scenario, py::arg("settings"), run_guard);
  m.def("run_scenario_with", &run_scenario_with, py::arg("settings"), py::arg("solvers"), run_guard,
        "every solver solves every step; the first drives the plant");
  m.def("run_closed_loop", &run_closed_loop, py::arg("problem"), py::arg("step"), py::arg("settings"),
        py::arg("solvers"), run_guard);
  m.def("run_soak", &run_soak, py::arg("settings"), run_guard);
  m.def(
      "replay_steps",
      [](const Problem& p, const std::vector<StepData>& steps, const std::vector<SolverOptions>& solvers,
         const SafeControllerSettings& safety) { return replay_steps(p, steps, solvers, safety); },
      py::arg("problem"), py::arg("steps"), py::arg("solvers"), py::arg("safety") = SafeControllerSettings{},
      run_guard, "solves recorded steps in order with every solver (open loop, warm starts carried over)");

  py::class_<Condenser>(m, "Condenser", "The dense QP in w = [c; theta]: 0.5 w'Hw + g'w + constant, G w <= b")
      .def(py::init([](const Problem& p) {
             auto c = std::make_unique<Condenser>();
             raise_if_error(c->setup(p));
             return c;
           }),
           py::arg("problem"))
      .def("update", [](Condenser& c, const StepData& s) { raise_if_error(c.update(s)); }, py::arg("step"))
      .def_property_readonly("H", &Condenser::H)
      .def_property_readonly("g", &Condenser::g)
      .def_property_readonly("constant", &Condenser::constant)
      .def_property_readonly("G", &Condenser::G)
      .def_property_readonly("b", &Condenser::b)
      .def_property_readonly("hessian_changed", &Condenser::hessian_changed);

  m.def("build_info", [] {
    const BuildInfo b = build_info();
    py::dict d;
    d["compiler"] = std::string(b.compiler);
    d["flags"] = std::string(b.flags);
    d["build_type"] = std::string(b.build_type);
    d["version"] = std::string(b.version);
    return d;
  });
  m.attr("__version__") = std::string(build_info().version);
}

}  // namespace lbmpc::python
