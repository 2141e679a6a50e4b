// Systems and their closed loop in Python (docs/systems.md, docs/python.md): lbmpc.System, the
// learning structure and the library's oracles, and simulate() with the user's own oracle and
// plant as Python objects. The loop runs without the GIL; a Python callback takes it back for its
// call, and an exception it raises stops the loop and reaches the caller with its traceback.
#include <pybind11/numpy.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>

#include "bindings.hpp"
#include "lbmpc/design/design.hpp"
#include "lbmpc/io.hpp"
#include "lbmpc/sim/system.hpp"
#include "lbmpc/sim/system_plant.hpp"

namespace lbmpc::python {

namespace {

Eigen::VectorXd to_vector(const py::handle& value, Eigen::Index size, const std::string& what) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
  } catch (const py::error_already_set&) {
    throw py::value_error(what + ": expected an array of numbers");
  }
  if (!a) throw py::value_error(what + ": expected an array of numbers, got " + std::string(py::str(value.get_type())));
  if (a.size() != size)
    throw py::value_error(what + ": expected " + std::to_string(size) + " values, got " + std::to_string(a.size()));
  Eigen::VectorXd v(size);
  for (Eigen::Index i = 0; i < size; ++i) {
    v(i) = a.data()[i];
    if (!std::isfinite(v(i))) throw py::value_error(what + "[" + std::to_string(i) + "]: not a finite number");
  }
  return v;
}

Eigen::MatrixXd to_matrix(const py::handle& value, Eigen::Index rows, Eigen::Index cols, const std::string& what) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a =
      py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
  if (!a) throw py::value_error(what + ": expected an array of numbers");
  const bool shape_ok = (a.ndim() == 2 && a.shape(0) == rows && a.shape(1) == cols) ||
                        (a.ndim() == 1 && (rows == 1 || cols == 1) && a.shape(0) == rows * cols);
  if (!shape_ok) {
    std::string shape;
    for (py::ssize_t d = 0; d < a.ndim(); ++d) shape += (d ? " x " : "") + std::to_string(a.shape(d));
    throw py::value_error(what + ": expected shape " + std::to_string(rows) + " x " + std::to_string(cols) + ", got " + shape);
  }
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i)
    for (Eigen::Index j = 0; j < cols; ++j) {
      m(i, j) = a.data()[i * cols + j];
      if (!std::isfinite(m(i, j)))
        throw py::value_error(what + "[" + std::to_string(i) + ", " + std::to_string(j) + "]: not a finite number");
    }
  return m;
}

// A Python object with observe(x, u, x_next) as the loop's oracle. Its answer (L, M, t returned,
// or set as attributes) is read at the structure's entries and clamped into their bounds, so the
// guarantee does not depend on the learner; a nonzero entry outside the structure is an error.
class PythonOracle final : public Oracle {
 public:
  PythonOracle(py::object object, const ParameterStructure& structure, const Problem& problem)
      : Oracle(structure, problem.A, problem.B, problem.s), object_(std::move(object)) {
    py::gil_scoped_acquire gil;
    name_ = py::hasattr(object_, "name") ? std::string(py::str(object_.attr("name"))) : "python";
  }
  ~PythonOracle() override {
    py::gil_scoped_acquire gil;
    object_ = py::object();
  }
  void reset() override {
    Oracle::reset();
    py::gil_scoped_acquire gil;
    if (py::hasattr(object_, "reset")) object_.attr("reset")();
  }
  void observe(const Transition& t) override {
    py::gil_scoped_acquire gil;
    const py::object answer = object_.attr("observe")(t.x_prev, t.u_prev, t.x_now);
    const int n = structure_.n, m = structure_.m;
    py::object L, M, off;
    if (answer.is_none()) {
      L = py::getattr(object_, "L", py::none());
      M = py::getattr(object_, "M", py::none());
      off = py::getattr(object_, "t", py::none());
    } else {
      const py::tuple parts = py::reinterpret_borrow<py::object>(answer).cast<py::tuple>();
      if (parts.size() != 3) throw py::value_error("oracle.observe: return (L, M, t) or None, got " + std::to_string(parts.size()) + " values");
      L = parts[0];
      M = parts[1];
      off = parts[2];
    }
    const Eigen::MatrixXd Lm = L.is_none() ? Eigen::MatrixXd::Zero(n, n) : to_matrix(L, n, n, "oracle L");
    const Eigen::MatrixXd Mm = M.is_none() ? Eigen::MatrixXd::Zero(n, m) : to_matrix(M, n, m, "oracle M");
    const Eigen::VectorXd tv = off.is_none() ? Eigen::VectorXd::Zero(n) : to_vector(off, n, "oracle t");
    Eigen::MatrixXd Lrest = Lm, Mrest = Mm;
    Eigen::VectorXd trest = tv;
    for (int i = 0; i < structure_.size(); ++i) {
      const LearnedParameter& p = structure_.parameters[static_cast<std::size_t>(i)];
      double& entry = p.kind == ParameterKind::A ? Lrest(p.row, p.col) : p.kind == ParameterKind::B ? Mrest(p.row, p.col) : trest(p.row);
      estimate_(i) = entry;
      entry = 0;
    }
    const auto check_rest = [](const auto& rest, const char* name) {
      for (Eigen::Index r = 0; r < rest.rows(); ++r)
        for (Eigen::Index c = 0; c < rest.cols(); ++c)
          if (rest(r, c) != 0)
            throw py::value_error(std::string("oracle ") + name + "[" + std::to_string(r) +
                                  (rest.cols() > 1 ? ", " + std::to_string(c) : std::string()) +
                                  "]: nonzero, but not a learned entry of the system (learning.parameters): only "
                                  "those are bounded, so only those may be learned");
    };
    check_rest(Lrest, "L");
    check_rest(Mrest, "M");
    check_rest(trest, "t");
    clip_estimate();
  }
  [[nodiscard]] std::string name() const override { return name_; }

 private:
  py::object object_;
  std::string name_;
};

// A Python object with step(u) and measure() (and optionally reset(x0), state()) as the plant.
class PythonPlant final : public Plant {
 public:
  PythonPlant(py::object object, int n, int m) : object_(std::move(object)), n_(n), m_(m), x_(Eigen::VectorXd::Zero(n)) {
    py::gil_scoped_acquire gil;
    for (const char* method : {"step", "measure"})
      if (!py::hasattr(object_, method)) throw py::value_error(std::string("plant: has no method ") + method + "()");
    has_state_ = py::hasattr(object_, "state");
    has_reset_ = py::hasattr(object_, "reset");
  }
  ~PythonPlant() override {
    py::gil_scoped_acquire gil;
    object_ = py::object();
  }
  [[nodiscard]] int num_states() const override { return n_; }
  [[nodiscard]] int num_inputs() const override { return m_; }
  void reset(const Eigen::VectorXd& x0) override {
    py::gil_scoped_acquire gil;
    if (has_reset_) object_.attr("reset")(x0);
    x_ = has_state_ ? to_vector(object_.attr("state")(), n_, "plant.state()") : x0;
  }
  void step(const Eigen::VectorXd& u) override {
    py::gil_scoped_acquire gil;
    object_.attr("step")(u);
    if (has_state_) x_ = to_vector(object_.attr("state")(), n_, "plant.state()");
  }
  [[nodiscard]] const Eigen::VectorXd& state() const override { return x_; }
  void measure(Eigen::VectorXd& y) override {
    py::gil_scoped_acquire gil;
    y = to_vector(object_.attr("measure")(), n_, "plant.measure()");
    if (!has_state_) x_ = y;  // without state(), the logs and counts use the measurement
  }

 private:
  py::object object_;
  int n_, m_;
  bool has_state_ = false, has_reset_ = false;
  Eigen::VectorXd x_;
};

py::array_t<double> rows_of(const Eigen::MatrixXd& columns) {
  // steps x size: one row per step
  py::array_t<double> out({static_cast<py::ssize_t>(columns.cols()), static_cast<py::ssize_t>(columns.rows())});
  auto a = out.mutable_unchecked<2>();
  for (Eigen::Index k = 0; k < columns.cols(); ++k)
    for (Eigen::Index i = 0; i < columns.rows(); ++i) a(k, i) = columns(i, k);
  return out;
}

py::dict log_arrays(const SystemSpec& system, const SystemFlight& flight) {
  const SimulationLog& log = flight.log;
  py::dict d;
  d["x_true"] = rows_of(log.x_true);
  d["x_hat"] = rows_of(log.x_hat);
  d["reference"] = rows_of(log.reference);
  d["u"] = rows_of(log.u);
  d["parameters"] = rows_of(log.parameters);
  d["parameter_names"] = log.parameter_names;
  d["solve_us"] = py::array_t<double>(static_cast<py::ssize_t>(log.solve_us.size()), log.solve_us.data());
  d["iterations"] = py::array_t<int>(static_cast<py::ssize_t>(log.iterations.size()), log.iterations.data());
  py::list status, source;
  for (SolveStatus s : log.status) status.append(std::string(to_string(s)));
  for (ControlSource s : log.source) source.append(std::string(to_string(s)));
  d["status"] = status;
  d["source"] = source;
  d["x_final"] = log.x_final;
  py::array_t<double> time(log.steps);
  {
    auto t = time.mutable_unchecked<1>();
    for (int k = 0; k < log.steps; ++k) t(k) = k * log.period;
  }
  d["time"] = time;
  const py::object loads = py::module_::import("json").attr("loads");
  d["figures"] = loads(system_figures_to_json(system, flight, 25000));
  return d;
}

SolverOptions solver_from(const py::object& solver) {
  if (solver.is_none()) {
    SolverOptions o;
    o.kind = SolverKind::Auto;
    return o;
  }
  if (py::isinstance<py::str>(solver)) {
    const std::string name = solver.cast<std::string>();
    const auto kind = solver_kind_from_string(name);
    if (!kind) throw py::value_error("solver: expected sparse-ipm, dense-active-set or auto, got '" + name + "'");
    SolverOptions o;
    o.kind = *kind;
    return o;
  }
  return solver.cast<SolverOptions>();
}

}  // namespace

void bind_system(py::module_& m) {
  py::enum_<ParameterKind>(m, "ParameterKind", "which matrix a learned entry corrects")
      .value("A", ParameterKind::A, "an entry L(row, col)")
      .value("B", ParameterKind::B, "an entry M(row, col)")
      .value("Offset", ParameterKind::Offset, "an entry t(row)");
  py::class_<LearnedParameter>(m, "LearnedParameter", "one learned entry of [L M t] and its bounds")
      .def(py::init<>())
      .def(py::init([](ParameterKind kind, int row, double lower, double upper, int col, double prior, std::string name) {
             return LearnedParameter{kind, row, col, lower, upper, prior, std::move(name)};
           }),
           py::arg("kind"), py::arg("row"), py::arg("lower"), py::arg("upper"), py::arg("col") = 0, py::arg("prior") = 0.0,
           py::arg("name") = "", "an entry and its bounds: LearnedParameter(ParameterKind.B, 1, -0.03, 0.01, col=0)")
      .def_readwrite("kind", &LearnedParameter::kind)
      .def_readwrite("row", &LearnedParameter::row)
      .def_readwrite("col", &LearnedParameter::col)
      .def_readwrite("lower", &LearnedParameter::lower)
      .def_readwrite("upper", &LearnedParameter::upper)
      .def_readwrite("prior", &LearnedParameter::prior)
      .def_readwrite("name", &LearnedParameter::name)
      .def("__repr__", [](const LearnedParameter& p) {
        return "LearnedParameter(" + p.name + " in [" + std::to_string(p.lower) + ", " + std::to_string(p.upper) + "])";
      });
  py::class_<ParameterStructure>(m, "ParameterStructure", "the entries an oracle learns, for n states and m inputs")
      .def(py::init<>())
      .def(py::init([](int n, int m, std::vector<LearnedParameter> parameters) {
             ParameterStructure s{n, m, std::move(parameters)};
             raise_if_error(s.validate());
             return s;
           }),
           py::arg("n"), py::arg("m"), py::arg("parameters"))
      .def_readwrite("n", &ParameterStructure::n)
      .def_readwrite("m", &ParameterStructure::m)
      .def_readwrite("parameters", &ParameterStructure::parameters)
      .def("size", &ParameterStructure::size)
      .def("validate", [](const ParameterStructure& s) { raise_if_error(s.validate()); })
      .def(
          "matrices",
          [](const ParameterStructure& s, const Eigen::VectorXd& values) {
            if (values.size() != s.size()) throw py::value_error("values: expected " + std::to_string(s.size()) + " entries");
            StepData step = StepData::zeros(Dimensions::uniform(s.n, s.m, 1, 0, 0, 0, 1));
            s.write(values, step);
            return py::make_tuple(step.L, step.M, step.t);
          },
          py::arg("values"), "(L, M, t) with the entries `values` and zeros elsewhere");

  py::class_<RlsSettings>(m, "RlsSettings", "recursive least squares (rls_oracle.hpp)")
      .def(py::init<>())
      .def_readwrite("forgetting_factor", &RlsSettings::forgetting_factor)
      .def_readwrite("prior_weight", &RlsSettings::prior_weight)
      .def_readwrite("bound_covariance", &RlsSettings::bound_covariance);
  py::class_<EkfSettings>(m, "EkfSettings", "the parameters' extended Kalman filter (ekf_oracle.hpp)")
      .def(py::init<>())
      .def_readwrite("initial_std_fraction", &EkfSettings::initial_std_fraction)
      .def_readwrite("random_walk_fraction", &EkfSettings::random_walk_fraction)
      .def_readwrite("measurement_std", &EkfSettings::measurement_std)
      .def_readwrite("measurement_std_default", &EkfSettings::measurement_std_default);

  py::class_<Oracle>(m, "Oracle", "the library's oracles: learn L, M, t within the structure's bounds")
      .def("reset", &Oracle::reset)
      .def(
          "observe",
          [](Oracle& o, const Eigen::VectorXd& x, const Eigen::VectorXd& u, const Eigen::VectorXd& x_next) {
            const int n = o.structure().n, mm = o.structure().m;
            if (x.size() != n || x_next.size() != n || u.size() != mm)
              throw py::value_error("observe: x and x_next need " + std::to_string(n) + " entries, u " + std::to_string(mm));
            o.observe(Transition{x, u, x_next});
          },
          py::arg("x"), py::arg("u"), py::arg("x_next"))
      .def_property_readonly("estimate", &Oracle::estimate)
      .def_property_readonly("structure", &Oracle::structure)
      .def_property_readonly("name", &Oracle::name)
      .def_property_readonly("clip_count", &Oracle::clip_count)
      .def("matrices", [](const Oracle& o) {
        StepData step = StepData::zeros(Dimensions::uniform(o.structure().n, o.structure().m, 1, 0, 0, 0, 1));
        o.write(step);
        return py::make_tuple(step.L, step.M, step.t);
      }, "(L, M, t) of the current estimate");
  py::class_<RlsOracle, Oracle>(m, "RlsOracle")
      .def(py::init<ParameterStructure, Eigen::MatrixXd, Eigen::MatrixXd, Eigen::VectorXd, const RlsSettings&>(),
           py::arg("structure"), py::arg("A"), py::arg("B"), py::arg("s"), py::arg("settings") = RlsSettings{});
  py::class_<EkfOracle, Oracle>(m, "EkfOracle")
      .def(py::init<ParameterStructure, Eigen::MatrixXd, Eigen::MatrixXd, Eigen::VectorXd, const EkfSettings&>(),
           py::arg("structure"), py::arg("A"), py::arg("B"), py::arg("s"), py::arg("settings") = EkfSettings{});
  py::class_<ConstantOracle, Oracle>(m, "ConstantOracle")
      .def(py::init<ParameterStructure, Eigen::MatrixXd, Eigen::MatrixXd, Eigen::VectorXd>(), py::arg("structure"),
           py::arg("A"), py::arg("B"), py::arg("s"));

  py::class_<Plant>(m, "Plant", "a simulated plant: reset(x0), step(u), measure(), state()")
      .def("reset", &Plant::reset, py::arg("x0"))
      .def("step", &Plant::step, py::arg("u"))
      .def("measure", [](Plant& p) {
        Eigen::VectorXd y(p.num_states());
        p.measure(y);
        return y;
      })
      .def("state", [](const Plant& p) { return Eigen::VectorXd(p.state()); })
      .def_property_readonly("num_states", &Plant::num_states)
      .def_property_readonly("num_inputs", &Plant::num_inputs);

  py::class_<SystemSpec>(m, "SystemSpec", "a system file's contents (lbmpc.System wraps it)")
      .def_readwrite("name", &SystemSpec::name)
      .def_readonly("source", &SystemSpec::source)
      .def_readwrite("state_names", &SystemSpec::state_names)
      .def_readwrite("input_names", &SystemSpec::input_names)
      .def_readwrite("N", &SystemSpec::N)
      .def_readwrite("soft", &SystemSpec::soft)
      .def_readwrite("mismatch_scale", &SystemSpec::mismatch_scale)
      .def_readwrite("noise_scale", &SystemSpec::noise_scale)
      .def_readwrite("measurement_noise_scale", &SystemSpec::measurement_noise_scale)
      .def_readwrite("schedule_scale", &SystemSpec::schedule_scale)
      .def_readwrite("period", &SystemSpec::period)
      .def_property(
          "oracle", [](const SystemSpec& s) { return std::string(to_string(s.oracle)); },
          [](SystemSpec& s, const std::string& name) {
            const auto kind = oracle_kind_from_string(name);
            if (!kind) throw py::value_error("oracle: expected none, constant, rls or ekf, got '" + name + "'");
            s.oracle = *kind;
          })
      .def_readwrite("learning", &SystemSpec::learning)
      .def_property_readonly("estimator", [](const SystemSpec& s) { return std::string(to_string(s.estimator)); })
      .def_readwrite("structure", &SystemSpec::structure)
      .def_readwrite("rls", &SystemSpec::rls)
      .def_readwrite("ekf", &SystemSpec::ekf)
      .def_readwrite("x0", &SystemSpec::x0)
      .def_readwrite("steps", &SystemSpec::steps)
      .def_readwrite("seed", &SystemSpec::seed)
      .def_property_readonly("n", &SystemSpec::num_states)
      .def_property_readonly("m", &SystemSpec::num_inputs)
      .def("validate", [](const SystemSpec& s) { raise_if_error(s.validate()); })
      .def("copy", [](const SystemSpec& s) { return s; }, "an independent copy (overrides on it leave this one)");

  m.def("system_from_json", &system_from_json, py::arg("text"), py::arg("base_dir") = ".",
        "parses and checks a system (ValueError naming the field); paths in it are relative to base_dir");
  m.def("read_system_file", &read_system_file, py::arg("path"));
  m.def(
      "system_problem",
      [](const SystemSpec& s) {
        design::DesignReport report;
        const Problem p = system_problem(s, &report);
        const py::object loads = py::module_::import("json").attr("loads");
        return py::make_tuple(p, s.design ? loads(design::design_report_to_json(report)) : py::object(py::none()));
      },
      py::arg("system"), "(problem, design report dict or None): the problem the system flies");
  m.def("system_reference", &system_reference, py::arg("system"), py::arg("k"));
  m.def(
      "make_system_oracle", [](const SystemSpec& s, const Problem& p) { return make_system_oracle(s, p); },
      py::arg("system"), py::arg("problem"), "the library's oracle of the file (learning.oracle) on `problem`'s model");
  m.def(
      "make_system_plant", [](const SystemSpec& s, const Problem& p) { return make_system_plant(s, p); },
      py::arg("system"), py::arg("problem"), "the simulated plant of the file (plant.*), seeded with system.seed");
  m.def(
      "simulate_system",
      [](const SystemSpec& system, const Problem& problem, const py::object& oracle, const py::object& plant,
         const py::object& solver) {
        SystemFlightSettings settings;
        settings.solver = solver_from(solver);
        settings.problem = &problem;
        std::unique_ptr<Oracle> python_oracle;
        std::unique_ptr<Plant> python_plant;
        if (!oracle.is_none()) {
          if (py::isinstance<Oracle>(oracle)) {
            settings.oracle = oracle.cast<Oracle*>();
          } else {
            if (!py::hasattr(oracle, "observe")) throw py::value_error("oracle: needs a method observe(x, u, x_next)");
            python_oracle = std::make_unique<PythonOracle>(oracle, system.structure, problem);
            settings.oracle = python_oracle.get();
          }
        }
        if (!plant.is_none()) {
          if (py::isinstance<Plant>(plant)) {
            settings.plant = plant.cast<Plant*>();
          } else {
            python_plant = std::make_unique<PythonPlant>(plant, system.num_states(), system.num_inputs());
            settings.plant = python_plant.get();
          }
        }
        SystemFlight flight;
        {
          py::gil_scoped_release release;  // the loop; Python callbacks take the GIL for their call
          flight = fly_system(system, settings);
        }
        return log_arrays(system, flight);
      },
      py::arg("system"), py::arg("problem"), py::arg("oracle") = py::none(), py::arg("plant") = py::none(),
      py::arg("solver") = py::none(),
      "the closed loop of `system` on `problem` (lbmpc.simulate wraps it): a dict of the logs as arrays, one row "
      "per step, and 'figures'");
}

}  // namespace lbmpc::python
