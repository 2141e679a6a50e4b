// Solvers, their settings, the common interface, and the safe controller. solve() and compute()
// release the GIL, so other Python threads run while a solve is in progress.
#include "bindings.hpp"
#include "lbmpc/auto_solver.hpp"
#include "lbmpc/dense_active_set.hpp"
#include "lbmpc/safe_controller.hpp"
#include "lbmpc/sparse_ipm.hpp"

namespace lbmpc::python {

namespace {

template <class Settings>
py::class_<Settings> settings_class(py::module_& m, const char* name, const char* doc) {
  py::class_<Settings> c(m, name, doc);
  c.def(py::init<>()).def("validate", [](const Settings& s) { raise_if_error(s.validate()); },
                          "raises ValueError naming the field");
  return c;
}

// Constructor with optional immediate setup, and the setup/update_settings/settings members.
template <class Solver, class Settings>
void solver_members(py::class_<Solver, QpSolver>& c) {
  c.def(py::init<>())
      .def(py::init([](const Problem& p, const Settings& s) {
             auto solver = std::make_unique<Solver>();
             raise_if_error(solver->setup(p, s));
             return solver;
           }),
           py::arg("problem"), py::arg("settings") = Settings{}, "set up at once (validates, allocates)")
      .def("setup", [](Solver& self, const Problem& p, const Settings& s) { raise_if_error(self.setup(p, s)); },
           py::arg("problem"), py::arg("settings") = Settings{})
      .def("update_settings", [](Solver& self, const Settings& s) { raise_if_error(self.update_settings(s)); })
      .def_property_readonly("settings", &Solver::settings);
}

}  // namespace

void bind_solvers(py::module_& m) {
  py::enum_<WarmStart>(m, "WarmStart", "starting point of the sparse solver")
      .value("Cold", WarmStart::Cold)
      .value("Shifted", WarmStart::Shifted)
      .value("Previous", WarmStart::Previous);
  py::enum_<ColdStart>(m, "ColdStart").value("Centred", ColdStart::Centred).value("Mehrotra", ColdStart::Mehrotra);
  py::enum_<ActiveSetWarmStart>(m, "ActiveSetWarmStart", "starting working set of the dense solver")
      .value("Cold", ActiveSetWarmStart::Cold)
      .value("Previous", ActiveSetWarmStart::Previous)
      .value("Shifted", ActiveSetWarmStart::Shifted);
  py::enum_<SolverKind> kind(m, "SolverKind", "str() gives the CLI name");
  kind.value("SparseIpm", SolverKind::SparseIpm)
      .value("DenseActiveSet", SolverKind::DenseActiveSet)
      .value("Auto", SolverKind::Auto);
  kind.attr("__str__") = py::cpp_function([](SolverKind k) { return std::string(to_string(k)); },
                                          py::name("__str__"), py::is_method(kind));

  py::enum_<Precision>(m, "Precision", "arithmetic of the sparse solver, chosen at setup")
      .value("Double", Precision::Double)
      .value("Single", Precision::Single);
  settings_class<IpmSettings>(m, "IpmSettings", "Settings of SparseIpmSolver (settings.hpp documents every field)")
      .def_static("single_precision", &IpmSettings::single_precision, "defaults for float arithmetic")
      .def_readwrite("max_iterations", &IpmSettings::max_iterations)
      .def_readwrite("time_limit_us", &IpmSettings::time_limit_us)
      .def_readwrite("eps_dual", &IpmSettings::eps_dual)
      .def_readwrite("eps_primal", &IpmSettings::eps_primal)
      .def_readwrite("eps_mu", &IpmSettings::eps_mu)
      .def_readwrite("eps_mu_acceptable", &IpmSettings::eps_mu_acceptable)
      .def_readwrite("polish", &IpmSettings::polish)
      .def_readwrite("early_polish", &IpmSettings::early_polish)
      .def_readwrite("step_fraction", &IpmSettings::step_fraction)
      .def_readwrite("regularization", &IpmSettings::regularization)
      .def_readwrite("warm_start", &IpmSettings::warm_start)
      .def_readwrite("cold_start", &IpmSettings::cold_start)
      .def_readwrite("warm_start_margin", &IpmSettings::warm_start_margin)
      .def_readwrite("eps_infeasible", &IpmSettings::eps_infeasible);
  settings_class<ActiveSetSettings>(m, "ActiveSetSettings", "Settings of DenseActiveSetSolver (settings.hpp)")
      .def_readwrite("max_iterations", &ActiveSetSettings::max_iterations)
      .def_readwrite("time_limit_us", &ActiveSetSettings::time_limit_us)
      .def_readwrite("eps_primal", &ActiveSetSettings::eps_primal)
      .def_readwrite("theta_regularization", &ActiveSetSettings::theta_regularization)
      .def_readwrite("eps_dual", &ActiveSetSettings::eps_dual)
      .def_readwrite("max_theta_rounds", &ActiveSetSettings::max_theta_rounds)
      .def_readwrite("warm_start", &ActiveSetSettings::warm_start);
  py::enum_<AutoConstrained>(m, "AutoConstrained", "constrained solver behind AutoSolver")
      .value("Calibrate", AutoConstrained::Calibrate)
      .value("SparseIpm", AutoConstrained::SparseIpm)
      .value("DenseActiveSet", AutoConstrained::DenseActiveSet);
  settings_class<AutoSettings>(m, "AutoSettings", "Settings of AutoSolver (settings.hpp)")
      .def_readwrite("unconstrained_first", &AutoSettings::unconstrained_first)
      .def_readwrite("max_riccati_changes", &AutoSettings::max_riccati_changes)
      .def_readwrite("max_riccati_working_set", &AutoSettings::max_riccati_working_set)
      .def_readwrite("riccati_hot_start", &AutoSettings::riccati_hot_start)
      .def_readwrite("riccati_batch_rows", &AutoSettings::riccati_batch_rows)
      .def_readwrite("row_tolerance", &AutoSettings::row_tolerance)
      .def_readwrite("constrained", &AutoSettings::constrained)
      .def_readwrite("dense_preference", &AutoSettings::dense_preference)
      .def_readwrite("calibration_solves", &AutoSettings::calibration_solves)
      .def_readwrite("max_dense_variables", &AutoSettings::max_dense_variables);

  py::class_<QpSolver>(m, "QpSolver", "What every solver does each control step.")
      .def_property_readonly("kind", &QpSolver::kind)
      .def("update", [](QpSolver& s, const StepData& step) { raise_if_error(s.update(step)); }, py::arg("step"),
           "validates and copies the step (ValueError naming the field)")
      .def("solve", &QpSolver::solve, py::call_guard<py::gil_scoped_release>(),
           "solves the QP of the last update; releases the GIL; returns the SolveStatus")
      .def_property_readonly("solution", &QpSolver::solution, "Solution of the last solve (a copy)")
      .def_property_readonly("info", &QpSolver::info, "SolveInfo of the last solve (a copy)")
      .def("reset_warm_start", &QpSolver::reset_warm_start);

  py::class_<SparseIpmSolver, QpSolver> sparse(m, "SparseIpmSolver", "Riccati-based Mehrotra interior point");
  solver_members<SparseIpmSolver, IpmSettings>(sparse);
  // the precision argument (only this solver has one) overloads the generic constructor and setup
  sparse
      .def(py::init([](const Problem& p, const IpmSettings& s, Precision precision) {
             auto solver = std::make_unique<SparseIpmSolver>();
             raise_if_error(solver->setup(p, s, precision));
             return solver;
           }),
           py::arg("problem"), py::arg("settings"), py::arg("precision"),
           "set up at once in double or single precision (Precision.Single: pass IpmSettings.single_precision())")
      .def("setup",
           [](SparseIpmSolver& self, const Problem& p, const IpmSettings& s, Precision precision) {
             raise_if_error(self.setup(p, s, precision));
           },
           py::arg("problem"), py::arg("settings"), py::arg("precision"))
      .def_property_readonly("precision", &SparseIpmSolver::precision, "arithmetic chosen at setup");
  py::class_<DenseActiveSetSolver, QpSolver> dense(m, "DenseActiveSetSolver",
                                                   "Goldfarb-Idnani active set on the condensed QP");
  solver_members<DenseActiveSetSolver, ActiveSetSettings>(dense);
  dense.def_property_readonly("num_active", &DenseActiveSetSolver::num_active);

  py::class_<SolverOptions>(m, "SolverOptions", "Which solver, and the settings of each")
      .def(py::init<>())
      .def(py::init([](SolverKind k) {
             SolverOptions o;
             o.kind = k;
             return o;
           }),
           py::arg("kind"))
      .def_readwrite("kind", &SolverOptions::kind)
      .def_readwrite("ipm", &SolverOptions::ipm)
      .def_readwrite("ipm_precision", &SolverOptions::ipm_precision)
      .def_readwrite("active_set", &SolverOptions::active_set)
      .def_readwrite("automatic", &SolverOptions::automatic);

  py::enum_<AutoPath>(m, "AutoPath", "which path produced AutoSolver's last solution")
      .value("None_", AutoPath::None)
      .value("Unconstrained", AutoPath::Unconstrained)
      .value("RiccatiActiveSet", AutoPath::RiccatiActiveSet)
      .value("SparseIpm", AutoPath::SparseIpm)
      .value("DenseActiveSet", AutoPath::DenseActiveSet);
  py::class_<RiccatiStats>(m, "RiccatiStats", "what AutoSolver's Riccati active set did in the last solve")
      .def_readonly("changes", &RiccatiStats::changes)
      .def_readonly("drops", &RiccatiStats::drops)
      .def_readonly("hot_start_rows", &RiccatiStats::hot_start_rows)
      .def_readonly("batch_rows", &RiccatiStats::batch_rows)
      .def_readonly("active_rows", &RiccatiStats::active_rows)
      .def_readonly("active_terminal_rows", &RiccatiStats::active_terminal_rows)
      .def_readonly("theta_rounds", &RiccatiStats::theta_rounds);
  py::enum_<RiccatiOutcome>(m, "RiccatiOutcome", "what AutoSolver's Riccati paths found in the last solve")
      .value("NotRun", RiccatiOutcome::NotRun)
      .value("Solved", RiccatiOutcome::Solved)
      .value("ActiveSetOff", RiccatiOutcome::ActiveSetOff)
      .value("TooManyChanges", RiccatiOutcome::TooManyChanges)
      .value("WorkingSetFull", RiccatiOutcome::WorkingSetFull)
      .value("Infeasible", RiccatiOutcome::Infeasible)
      .value("NoTheta", RiccatiOutcome::NoTheta)
      .value("NotFinite", RiccatiOutcome::NotFinite)
      .value("TimeLimit", RiccatiOutcome::TimeLimit);
  py::class_<AutoCalibration>(m, "AutoCalibration", "what AutoSolver's calibration measured (us) and chose")
      .def_readonly("sparse_ipm_us", &AutoCalibration::sparse_ipm_us)
      .def_readonly("dense_refactor_us", &AutoCalibration::dense_refactor_us)
      .def_readonly("dense_cached_us", &AutoCalibration::dense_cached_us)
      .def_readonly("dense_available", &AutoCalibration::dense_available)
      .def_readonly("dense_when_oracle_changes", &AutoCalibration::dense_when_oracle_changes)
      .def_readonly("dense_when_oracle_constant", &AutoCalibration::dense_when_oracle_constant);
  py::class_<AutoSolver, QpSolver>(m, "AutoSolver", "unconstrained Riccati pass first, then the calibrated solver")
      .def(py::init<>())
      .def(py::init([](const Problem& p, const SolverOptions& o, const std::optional<StepData>& calibration_step) {
             auto solver = std::make_unique<AutoSolver>();
             raise_if_error(solver->setup(p, o, calibration_step ? &*calibration_step : nullptr));
             return solver;
           }),
           py::arg("problem"), py::arg("options") = SolverOptions{SolverKind::Auto, {}, {}, {}, {}},
           py::arg("calibration_step") = py::none(),
           "set up at once (validates, allocates; calibrates on calibration_step, else at the first update)")
      .def("setup",
           [](AutoSolver& self, const Problem& p, const SolverOptions& o, const std::optional<StepData>& calibration_step) {
             raise_if_error(self.setup(p, o, calibration_step ? &*calibration_step : nullptr));
           },
           py::arg("problem"), py::arg("options") = SolverOptions{SolverKind::Auto, {}, {}, {}, {}},
           py::arg("calibration_step") = py::none())
      .def("update_settings",
           [](AutoSolver& self, const IpmSettings& ipm, const ActiveSetSettings& active_set) {
             raise_if_error(self.update_settings(ipm, active_set));
           },
           py::arg("ipm"), py::arg("active_set"))
      .def_property_readonly("last_path", &AutoSolver::last_path)
      .def_property_readonly("riccati_outcome", &AutoSolver::riccati_outcome)
      .def_property_readonly("riccati_drops", &AutoSolver::riccati_drops)
      .def_property_readonly("riccati_stats", &AutoSolver::riccati_stats)
      .def_property_readonly("calibration", &AutoSolver::calibration)
      .def_property_readonly("unconstrained_solves", &AutoSolver::unconstrained_solves)
      .def_property_readonly("constrained_solves", &AutoSolver::constrained_solves)
      .def_property_readonly("unconstrained_factorizations", &AutoSolver::unconstrained_factorizations);
  m.def(
      "make_solver",
      [](const Problem& p, const SolverOptions& o) {
        std::unique_ptr<QpSolver> solver;
        raise_if_error(make_solver(p, o, solver));
        return solver;
      },
      py::arg("problem"), py::arg("options") = SolverOptions{}, "a set-up solver of options.kind");

  py::enum_<FallbackPolicy>(m, "FallbackPolicy")
      .value("ShiftedPlan", FallbackPolicy::ShiftedPlan)
      .value("NominalFeedback", FallbackPolicy::NominalFeedback);
  py::enum_<ControlSource>(m, "ControlSource")
      .value("Solver", ControlSource::Solver)
      .value("Softened", ControlSource::Softened)
      .value("ShiftedPlan", ControlSource::ShiftedPlan)
      .value("NominalFeedback", ControlSource::NominalFeedback);
  settings_class<SafeControllerSettings>(m, "SafeControllerSettings", "Fallback policy of SafeController")
      .def_readwrite("policy", &SafeControllerSettings::policy)
      .def_readwrite("input_tolerance", &SafeControllerSettings::input_tolerance);
  py::class_<SafeController>(m, "SafeController", "A solver with a safe fallback input (safe_controller.hpp)")
      .def(py::init([](const Problem& p, const SolverOptions& o, const SafeControllerSettings& s) {
             auto c = std::make_unique<SafeController>();
             raise_if_error(c->setup(p, o, s));
             return c;
           }),
           py::arg("problem"), py::arg("options") = SolverOptions{}, py::arg("settings") = SafeControllerSettings{})
      .def("update", [](SafeController& c, const StepData& s) { raise_if_error(c.update(s)); }, py::arg("step"))
      .def("compute", &SafeController::compute, py::call_guard<py::gil_scoped_release>(),
           "solves and chooses the input; returns its ControlSource")
      .def_property_readonly("input", &SafeController::input, "the input to apply (a copy)")
      .def_property_readonly("source", &SafeController::source)
      .def_property_readonly("projected", &SafeController::projected)
      .def_property_readonly("steps_since_solution", &SafeController::steps_since_solution)
      .def_property_readonly("fell_back", &SafeController::fell_back, "the input came from the fallback, not a solve")
      .def_property_readonly("solver", py::overload_cast<>(&SafeController::solver),
                             py::return_value_policy::reference_internal);
}

}  // namespace lbmpc::python
