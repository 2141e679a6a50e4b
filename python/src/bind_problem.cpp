// Problem data: Dimensions, Problem (stages, terminal set), StepData, Solution, SolveInfo.
// Matrix fields are NumPy views of the C++ storage (so `p.A[0, 1] = 2` works); assigning a whole
// array checks its shape against the current one and raises ValueError naming the field.
#include <sstream>

#include "bindings.hpp"
#include "lbmpc/solution.hpp"
#include "lbmpc/status.hpp"
#include "lbmpc/step_data.hpp"

namespace lbmpc::python {

namespace {

std::string shape_text(Eigen::Index r, Eigen::Index c) {
  std::ostringstream s;
  s << r << " x " << c;
  return s.str();
}

// A read-write matrix (or vector) field whose size is fixed by the dimensions.
template <class Class, class Owner, class Value>
void sized_field(py::class_<Owner>& cls, const char* name, Value Class::*member, const char* doc) {
  cls.def_property(
      name, [member](Owner& self) -> Value& { return self.*member; },
      [member, name](Owner& self, const Value& value) {
        Value& target = self.*member;
        if (value.rows() != target.rows() || value.cols() != target.cols())
          throw py::value_error(std::string(name) + ": expected " + shape_text(target.rows(), target.cols()) +
                                ", got " + shape_text(value.rows(), value.cols()));
        target = value;
      },
      py::return_value_policy::reference_internal, doc);
}

}  // namespace

void bind_problem(py::module_& m) {
  py::class_<Dimensions>(m, "Dimensions", "Sizes of a QP-LBMPC problem (problem.hpp); per-stage row counts may differ.")
      .def(py::init<>())
      .def(py::init([](int n, int m_, int N, int lx, int lu, int lt, int j) {
             return Dimensions::uniform(n, m_, N, lx, lu, lt, j);
           }),
           py::arg("n"), py::arg("m"), py::arg("N"), py::arg("lx"), py::arg("lu"), py::arg("lt"), py::arg("j") = 1,
           "The same row counts lx, lu at every stage.")
      .def_readwrite("n", &Dimensions::n, "state dimension")
      .def_readwrite("m", &Dimensions::m, "input dimension (also of theta)")
      .def_readwrite("N", &Dimensions::N, "horizon")
      .def_readwrite("lx", &Dimensions::lx, "rows of Fx[i], one entry per stage")
      .def_readwrite("lu", &Dimensions::lu, "rows of Fu[i], one entry per stage")
      .def_readwrite("lt", &Dimensions::lt, "rows of the terminal set")
      .def_readwrite("j", &Dimensions::j, "stage of the terminal set, 1 <= j <= N")
      .def("total_inequalities", &Dimensions::total_inequalities, "all stage rows plus the terminal rows")
      .def("validate", [](const Dimensions& d) { raise_if_error(d.validate()); }, "raises ValueError naming the field")
      .def("__repr__", [](const Dimensions& d) {
        std::ostringstream s;
        s << "Dimensions(n=" << d.n << ", m=" << d.m << ", N=" << d.N << ", lt=" << d.lt << ", j=" << d.j << ")";
        return s.str();
      });

  py::class_<SoftRows>(m, "SoftRows",
                       "Softened rows of a block (docs/problem.md): row r of `rows` reads F_r x <= f_r + sigma, "
                       "sigma >= 0, at the cost l1 sigma + 1/2 l2 sigma^2. Empty: every row hard.")
      .def(py::init<>())
      .def(py::init([](const std::vector<int>& rows, double l1, double l2) {
             SoftRows soft;
             soft.rows = rows;
             soft.l1 = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(rows.size()), l1);
             soft.l2 = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(rows.size()), l2);
             return soft;
           }),
           py::arg("rows"), py::arg("l1") = 0.0, py::arg("l2") = 0.0, "the same weights for every listed row")
      .def(py::init([](const std::vector<int>& rows, const Eigen::VectorXd& l1, const Eigen::VectorXd& l2) {
             return SoftRows{rows, l1, l2};
           }),
           py::arg("rows"), py::arg("l1"), py::arg("l2"), "one weight per listed row")
      .def_static("all", &SoftRows::all, py::arg("count"), py::arg("l1"), py::arg("l2") = 0.0,
                  "rows 0..count-1 softened with the weights l1, l2")
      .def_readwrite("rows", &SoftRows::rows, "indices of the softened rows in the block, strictly increasing")
      .def_readwrite("l1", &SoftRows::l1, "L1 (exact) weight of each listed row, >= 0")
      .def_readwrite("l2", &SoftRows::l2, "L2 (quadratic) weight of each listed row, >= 0; l1 + l2 > 0")
      .def("__len__", &SoftRows::size)
      .def("__repr__", [](const SoftRows& s) { return "SoftRows(" + std::to_string(s.size()) + " rows)"; });

  py::class_<StageConstraints> stage(m, "StageConstraints", "Rows of stage i: Fx xb_{i+1} <= fx, Fu u_i <= fu.");
  sized_field(stage, "Fx", &StageConstraints::Fx, "lx[i] x n, acts on xb_{i+1}");
  sized_field(stage, "fx", &StageConstraints::fx, "lx[i]");
  sized_field(stage, "Fu", &StageConstraints::Fu, "lu[i] x m, acts on u_i = K xb_i + c_i");
  sized_field(stage, "fu", &StageConstraints::fu, "lu[i]");
  stage.def_readwrite("soft_x", &StageConstraints::soft_x, "soft rows of Fx (SoftRows; the input rows Fu stay hard)");
  py::bind_vector<std::vector<StageConstraints>>(m, "StageList", "The N stages of a problem (elements are references).");

  py::class_<TerminalSet> terminal(m, "TerminalSet", "F_xTheta xb_j + F_theta theta <= f_xTheta.");
  sized_field(terminal, "F_xTheta", &TerminalSet::F_xTheta, "lt x n");
  sized_field(terminal, "F_theta", &TerminalSet::F_theta, "lt x m, full column rank");
  sized_field(terminal, "f_xTheta", &TerminalSet::f_xTheta, "lt");
  terminal.def_readwrite("soft", &TerminalSet::soft, "soft terminal rows (SoftRows; a row on theta alone stays hard)");

  py::class_<Problem> problem(m, "Problem",
                              "Constant data of a QP-LBMPC problem; Problem(dims) gives every field sized and zero.");
  problem.def(py::init([](const Dimensions& d) {
                raise_if_error(d.validate());
                return Problem::zeros(d);
              }),
              py::arg("dims"))
      .def_property_readonly("dims", [](const Problem& p) { return p.dims; }, "sizes (fixed at construction)");
  sized_field(problem, "A", &Problem::A, "n x n nominal dynamics");
  sized_field(problem, "B", &Problem::B, "n x m nominal input matrix");
  sized_field(problem, "s", &Problem::s, "n nominal affine term");
  sized_field(problem, "K", &Problem::K, "m x n pre-stabilising gain, u = K xb + c");
  sized_field(problem, "Qt", &Problem::Qt, "n x n SPD weight of xt_1..xt_{N-1}");
  sized_field(problem, "Qtf", &Problem::Qtf, "n x n SPD terminal weight of xt_N");
  sized_field(problem, "R", &Problem::R, "m x m SPD input weight");
  problem.def_property_readonly("stages", [](Problem& p) -> std::vector<StageConstraints>& { return p.stages; },
                                py::return_value_policy::reference_internal, "the N StageConstraints")
      .def_property_readonly("terminal", [](Problem& p) -> TerminalSet& { return p.terminal; },
                             py::return_value_policy::reference_internal, "the terminal set at stage dims.j")
      .def("validate", [](const Problem& p) { raise_if_error(p.validate()); },
           "shapes, finiteness, SPD weights, rank of F_theta; raises ValueError naming the field")
      .def("with_horizon", &Problem::with_horizon, py::arg("N"), "the same problem with stage 0's blocks repeated N times")
      .def("softened", &Problem::softened, py::arg("l1"), py::arg("l2") = 0.0,
           "the same problem with every state row and every terminal row on the state soft")
      .def("hardened", &Problem::hardened, "the same problem with every row hard")
      .def("has_soft_rows", &Problem::has_soft_rows)
      .def("soft_row_count", &Problem::soft_row_count, "soft rows of all stages and the terminal set");

  py::class_<StepData> step(m, "StepData", "Per-step data: x_hat, oracle L, M, t, references. StepData(dims) is zero.");
  step.def(py::init([](const Dimensions& d) { return StepData::zeros(d); }), py::arg("dims"));
  sized_field(step, "x_hat", &StepData::x_hat, "n, state estimate");
  sized_field(step, "L", &StepData::L, "n x n oracle state correction, At = A + L");
  sized_field(step, "M", &StepData::M, "n x m oracle input correction, Bt = B + M");
  sized_field(step, "t", &StepData::t, "n oracle offset, tt = s + t");
  sized_field(step, "xstar", &StepData::xstar, "n x N, column i is the target of xt_{i+1}");
  sized_field(step, "ustar", &StepData::ustar, "m x N input references (used when has_ustar)");
  step.def_readwrite("has_ustar", &StepData::has_ustar, "when false, ustar = pinv(Bt)(xstar - At xstar - tt)")
      .def("set_constant_reference", &StepData::set_constant_reference, py::arg("x"), "every column of xstar = x")
      .def("validate", [](const StepData& s, const Dimensions& d) { raise_if_error(s.validate(d)); }, py::arg("dims"));

  py::class_<Solution>(m, "Solution", "The optimiser of the QP (copies).")
      .def_readonly("c", &Solution::c, "m x N decision variables")
      .def_readonly("u", &Solution::u, "m x N inputs u_i = K xb_i + c_i")
      .def_readonly("theta", &Solution::theta, "m, terminal-set parameter (not unique)")
      .def_readonly("xt", &Solution::xt, "n x N learned-model predictions xt_1..xt_N")
      .def_readonly("xb", &Solution::xb, "n x N nominal-model predictions xb_1..xb_N")
      .def_readonly("objective", &Solution::objective, "cost including constant terms and the soft rows' penalty")
      .def_readonly("slack", &Solution::slack,
                    "the slack max(0, F_r xb - f_r) of every soft row, in problem order (empty without soft rows)")
      .def_readonly("multipliers", &Solution::multipliers, "lambda >= 0 of every inequality row, in problem order")
      .def_property_readonly("max_slack", &Solution::max_slack, "the largest slack (0 without soft rows)")
      .def_property_readonly("u0", &Solution::u0, "the input to apply now");

  py::enum_<SolveStatus> status(m, "SolveStatus", "Outcome of solve(); str() gives the CLI/JSON name");
  status.value("NotRun", SolveStatus::NotRun)
      .value("Solved", SolveStatus::Solved)
      .value("MaxIterations", SolveStatus::MaxIterations)
      .value("PrimalInfeasible", SolveStatus::PrimalInfeasible)
      .value("TimeLimit", SolveStatus::TimeLimit)
      .value("NumericalFailure", SolveStatus::NumericalFailure);
  // enum_ defines __str__ itself; .def() would not replace it (pybind11 2.10), assigning does.
  status.attr("__str__") = py::cpp_function([](SolveStatus s) { return std::string(to_string(s)); },
                                            py::name("__str__"), py::is_method(status));

  py::class_<SolveInfo>(m, "SolveInfo", "Figures of the last solve.")
      .def_readonly("status", &SolveInfo::status)
      .def_readonly("iterations", &SolveInfo::iterations)
      .def_readonly("primal_residual", &SolveInfo::primal_residual)
      .def_readonly("dual_residual", &SolveInfo::dual_residual)
      .def_readonly("complementarity", &SolveInfo::complementarity)
      .def_readonly("objective", &SolveInfo::objective)
      .def_readonly("solve_time_us", &SolveInfo::solve_time_us, "wall clock of solve() in microseconds")
      .def_readonly("polished", &SolveInfo::polished, "the interior point's answer was polished (exact active set)")
      .def_readonly("polish_attempts", &SolveInfo::polish_attempts, "polishes the interior point tried, each about one iteration's cost")
      .def_readonly("max_slack", &SolveInfo::max_slack, "largest slack of a soft row (0 without soft rows)")
      .def_readonly("softened", &SolveInfo::softened, "some soft row's slack exceeds 1e-6 (1 + |f|)");
}

}  // namespace lbmpc::python
