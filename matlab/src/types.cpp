// Problem, step, solution and solver options <-> MATLAB structs (convert.hpp, docs/matlab.md).
#include <string>
#include <vector>

#include <cmath>

#include "convert.hpp"
#include "lbmpc/error.hpp"
#include "lbmpc/solver_flags.hpp"

namespace lbmpc::matlab {

namespace {

// The i-th stage struct of a struct array (1 or N entries) or cell array; nullptr past the end.
const mxArray* stage_at(const mxArray* stages, std::size_t i, bool& is_struct_array) {
  is_struct_array = mxIsStruct(stages);
  if (is_struct_array) return stages;  // fields are read with mxGetField(stages, i, ...)
  return mxGetCell(stages, static_cast<mwIndex>(i));
}

const mxArray* stage_field(const mxArray* stages, std::size_t i, const char* name, const std::string& where) {
  bool struct_array = false;
  const mxArray* s = stage_at(stages, i, struct_array);
  if (!struct_array) {
    if (s == nullptr || !mxIsStruct(s) || mxGetNumberOfElements(s) != 1)
      throw BadInput(where + ": expected a struct");
    return required_field(s, name, where);
  }
  const mxArray* f = mxGetFieldNumber(s, name) < 0 ? nullptr : mxGetField(s, static_cast<mwIndex>(i), name);
  if (f == nullptr) throw BadInput(where + ": missing field '" + name + "'");
  return f;
}

void check_stage_fields(const mxArray* stages, const std::string& where) {
  const auto check = [&](const mxArray* s) {
    for (int k = 0; k < mxGetNumberOfFields(s); ++k) {
      const std::string name = mxGetFieldNameByNumber(s, k);
      if (name != "Fx" && name != "fx" && name != "Fu" && name != "fu" && name != "soft_x")
        throw BadInput(where + ": unknown field '" + name + "' (known: Fx, fx, Fu, fu, soft_x)");
    }
  };
  if (mxIsStruct(stages)) check(stages);
  else
    for (std::size_t i = 0; i < mxGetNumberOfElements(stages); ++i)
      if (const mxArray* s = mxGetCell(stages, static_cast<mwIndex>(i)); s != nullptr && mxIsStruct(s)) check(s);
}

long rows_of(const mxArray* a, const std::string& where) {
  if (a == nullptr || !mxIsDouble(a)) throw BadInput(where + ": expected a double matrix");
  return static_cast<long>(mxGetM(a));
}

void raise_if_error(const Error& e, const std::string& prefix) {
  if (!e.ok()) throw BadInput(prefix + with_matlab_indices(e.message));
}

// Soft rows (docs/matlab.md): struct('rows', 1-based indices or 'all', 'l1', scalar or one per row,
// 'l2', likewise); [] or absent: every row hard. For the terminal set (F_xTheta given) 'all' is
// every row on the state. Problem::validate checks the indices and weights.
SoftRows soft_from_struct(const mxArray* a, const std::string& where, int count, const Eigen::MatrixXd* F_xTheta) {
  SoftRows soft;
  if (a == nullptr || (mxIsDouble(a) && mxGetNumberOfElements(a) == 0)) return soft;
  check_struct(a, where, {"rows", "l1", "l2"});
  const mxArray* rows = required_field(a, "rows", where);
  if (mxIsChar(rows)) {
    if (read_string(rows, where + ".rows") != "all") throw BadInput(where + ".rows: expected indices or 'all'");
    for (int r = 0; r < count; ++r)
      if (!F_xTheta || F_xTheta->row(r).cwiseAbs().maxCoeff() > 0) soft.rows.push_back(r);
  } else {
    const Eigen::VectorXd one_based = read_vector(rows, where + ".rows", -1);
    for (Eigen::Index k = 0; k < one_based.size(); ++k) {
      const double r = one_based[k];
      if (!(r >= 1 && r <= count && r == std::floor(r)))
        throw BadInput(where + ".rows(" + std::to_string(k + 1) + "): expected a row index in 1.." + std::to_string(count));
      soft.rows.push_back(static_cast<int>(r) - 1);
    }
  }
  const Eigen::Index size = static_cast<Eigen::Index>(soft.rows.size());
  const auto weights = [&](const char* key) -> Eigen::VectorXd {
    const mxArray* w = optional_field(a, key);
    if (w == nullptr) return Eigen::VectorXd::Zero(size);
    const std::string at = where + "." + key;
    if (mxIsDouble(w) && mxGetNumberOfElements(w) == 1) return Eigen::VectorXd::Constant(size, read_scalar(w, at));
    return read_vector(w, at, size);
  };
  if (optional_field(a, "l1") == nullptr && optional_field(a, "l2") == nullptr)
    throw BadInput(where + ": missing field 'l1' or 'l2' (the soft rows' weights)");
  soft.l1 = weights("l1");
  soft.l2 = weights("l2");
  return soft;
}

// The soft rows as the reader takes them (1-based indices); [] when none.
mxArray* soft_to_struct(const SoftRows& soft) {
  if (soft.empty()) return mxCreateDoubleMatrix(0, 0, mxREAL);
  mxArray* s = new_struct({"rows", "l1", "l2"});
  Eigen::VectorXd rows(soft.size());
  for (int k = 0; k < soft.size(); ++k) rows[k] = soft.rows[static_cast<std::size_t>(k)] + 1;
  mxSetField(s, 0, "rows", to_array(rows));
  mxSetField(s, 0, "l1", to_array(soft.l1));
  mxSetField(s, 0, "l2", to_array(soft.l2));
  return s;
}

// The stage's soft_x field, or nullptr when it has none.
const mxArray* stage_soft(const mxArray* stages, std::size_t i) {
  bool struct_array = false;
  const mxArray* s = stage_at(stages, i, struct_array);
  if (s == nullptr || !mxIsStruct(s) || mxGetFieldNumber(s, "soft_x") < 0) return nullptr;
  return mxGetField(s, struct_array ? static_cast<mwIndex>(i) : 0, "soft_x");
}

}  // namespace

Problem problem_from_struct(const mxArray* s) {
  check_struct(s, "problem", {"format", "version", "n", "m", "N", "A", "B", "s", "K", "Qt", "Qtf", "R", "stages",
                              "terminal", "metadata"});
  if (const mxArray* f = optional_field(s, "format"); f != nullptr && read_string(f, "problem.format") != "lbmpc-problem")
    throw BadInput("problem.format: expected 'lbmpc-problem'");
  if (const mxArray* f = optional_field(s, "version"); f != nullptr && read_int(f, "problem.version", 0, 1000000) != 1)
    throw BadInput("problem.version: only version 1 is known");
  if (const mxArray* f = optional_field(s, "metadata"); f != nullptr && !mxIsStruct(f))
    throw BadInput("problem.metadata: expected a struct (it is carried along and ignored)");
  const Eigen::MatrixXd A = read_matrix(required_field(s, "A", "problem"), "problem.A", -1, -1);
  const long n = static_cast<long>(A.rows());
  if (n < 1 || A.cols() != n) throw BadInput("problem.A: expected a square matrix with at least one row, got " +
                                             std::to_string(A.rows()) + "x" + std::to_string(A.cols()));
  const Eigen::MatrixXd B = read_matrix(required_field(s, "B", "problem"), "problem.B", n, -1);
  const long m = static_cast<long>(B.cols());
  if (m < 1) throw BadInput("problem.B: needs at least one column");
  if (const mxArray* f = optional_field(s, "n"); f != nullptr && read_int(f, "problem.n", 1, 100000) != n)
    throw BadInput("problem.n: " + std::to_string(read_int(f, "problem.n", 1, 100000)) + " but A is " +
                   std::to_string(n) + "x" + std::to_string(n));
  if (const mxArray* f = optional_field(s, "m"); f != nullptr && read_int(f, "problem.m", 1, 100000) != m)
    throw BadInput("problem.m: " + std::to_string(read_int(f, "problem.m", 1, 100000)) + " but B has " +
                   std::to_string(m) + " columns");

  const mxArray* stages = required_field(s, "stages", "problem");
  if (!mxIsStruct(stages) && !mxIsCell(stages))
    throw BadInput("problem.stages: expected a struct array (one entry, or one per stage) or a cell array of structs");
  check_stage_fields(stages, "problem.stages");
  const auto given = static_cast<int>(mxGetNumberOfElements(stages));
  if (given < 1) throw BadInput("problem.stages: expected at least one stage");
  const mxArray* N_field = optional_field(s, "N");
  const int N = N_field != nullptr ? read_int(N_field, "problem.N", 1, 100000) : given;
  if (given != 1 && given != N)
    throw BadInput("problem.stages: expected 1 or N = " + std::to_string(N) + " entries, got " + std::to_string(given));

  const mxArray* terminal = required_field(s, "terminal", "problem");
  check_struct(terminal, "problem.terminal", {"F_xTheta", "F_theta", "f_xTheta", "j", "soft"});
  const mxArray* j_field = optional_field(terminal, "j");
  const int j = j_field != nullptr ? read_int(j_field, "problem.terminal.j", 1, N) : 1;

  Dimensions dims;
  dims.n = static_cast<int>(n);
  dims.m = static_cast<int>(m);
  dims.N = N;
  dims.j = j;
  dims.lt = static_cast<int>(rows_of(required_field(terminal, "F_xTheta", "problem.terminal"), "problem.terminal.F_xTheta"));
  for (int i = 0; i < N; ++i) {
    const std::size_t k = given == 1 ? 0 : static_cast<std::size_t>(i);
    const std::string where = "problem.stages(" + std::to_string(k + 1) + ")";
    dims.lx.push_back(static_cast<int>(rows_of(stage_field(stages, k, "Fx", where), where + ".Fx")));
    dims.lu.push_back(static_cast<int>(rows_of(stage_field(stages, k, "Fu", where), where + ".Fu")));
  }
  Problem p = Problem::zeros(dims);
  p.A = A;
  p.B = B;
  if (const mxArray* f = optional_field(s, "s")) p.s = read_vector(f, "problem.s", n);
  p.K = read_matrix(required_field(s, "K", "problem"), "problem.K", m, n);
  p.Qt = read_matrix(required_field(s, "Qt", "problem"), "problem.Qt", n, n);
  p.Qtf = read_matrix(required_field(s, "Qtf", "problem"), "problem.Qtf", n, n);
  p.R = read_matrix(required_field(s, "R", "problem"), "problem.R", m, m);
  for (int i = 0; i < N; ++i) {
    const std::size_t k = given == 1 ? 0 : static_cast<std::size_t>(i);
    const std::string where = "problem.stages(" + std::to_string(k + 1) + ")";
    StageConstraints& st = p.stages[static_cast<std::size_t>(i)];
    st.Fx = read_matrix(stage_field(stages, k, "Fx", where), where + ".Fx", dims.lx[i], n);
    st.fx = read_vector(stage_field(stages, k, "fx", where), where + ".fx", dims.lx[i]);
    st.Fu = read_matrix(stage_field(stages, k, "Fu", where), where + ".Fu", dims.lu[i], m);
    st.fu = read_vector(stage_field(stages, k, "fu", where), where + ".fu", dims.lu[i]);
    st.soft_x = soft_from_struct(stage_soft(stages, k), where + ".soft_x", dims.lx[i], nullptr);
  }
  p.terminal.F_xTheta = read_matrix(required_field(terminal, "F_xTheta", "problem.terminal"), "problem.terminal.F_xTheta", dims.lt, n);
  p.terminal.F_theta = read_matrix(required_field(terminal, "F_theta", "problem.terminal"), "problem.terminal.F_theta", dims.lt, m);
  p.terminal.f_xTheta = read_vector(required_field(terminal, "f_xTheta", "problem.terminal"), "problem.terminal.f_xTheta", dims.lt);
  p.terminal.soft = soft_from_struct(optional_field(terminal, "soft"), "problem.terminal.soft", dims.lt, &p.terminal.F_xTheta);
  raise_if_error(p.validate(), "problem.");
  return p;
}

mxArray* problem_to_struct(const Problem& p) {
  mxArray* s = new_struct({"n", "m", "N", "A", "B", "s", "K", "Qt", "Qtf", "R", "stages", "terminal"});
  mxSetField(s, 0, "n", to_array(p.dims.n));
  mxSetField(s, 0, "m", to_array(p.dims.m));
  mxSetField(s, 0, "N", to_array(p.dims.N));
  mxSetField(s, 0, "A", to_array(p.A));
  mxSetField(s, 0, "B", to_array(p.B));
  mxSetField(s, 0, "s", to_array(p.s));
  mxSetField(s, 0, "K", to_array(p.K));
  mxSetField(s, 0, "Qt", to_array(p.Qt));
  mxSetField(s, 0, "Qtf", to_array(p.Qtf));
  mxSetField(s, 0, "R", to_array(p.R));
  // soft_x and soft only for a problem with soft rows: a hard problem's struct is as before
  const bool soft = p.has_soft_rows();
  const char* stage_fields[] = {"Fx", "fx", "Fu", "fu", "soft_x"};
  mxArray* stages = mxCreateStructMatrix(1, p.stages.size(), soft ? 5 : 4, stage_fields);
  for (std::size_t i = 0; i < p.stages.size(); ++i) {
    mxSetField(stages, i, "Fx", to_array(p.stages[i].Fx));
    mxSetField(stages, i, "fx", to_array(p.stages[i].fx));
    mxSetField(stages, i, "Fu", to_array(p.stages[i].Fu));
    mxSetField(stages, i, "fu", to_array(p.stages[i].fu));
    if (soft) mxSetField(stages, i, "soft_x", soft_to_struct(p.stages[i].soft_x));
  }
  mxSetField(s, 0, "stages", stages);
  mxArray* t = soft ? new_struct({"F_xTheta", "F_theta", "f_xTheta", "j", "soft"})
                    : new_struct({"F_xTheta", "F_theta", "f_xTheta", "j"});
  mxSetField(t, 0, "F_xTheta", to_array(p.terminal.F_xTheta));
  mxSetField(t, 0, "F_theta", to_array(p.terminal.F_theta));
  mxSetField(t, 0, "f_xTheta", to_array(p.terminal.f_xTheta));
  mxSetField(t, 0, "j", to_array(p.dims.j));
  if (soft) mxSetField(t, 0, "soft", soft_to_struct(p.terminal.soft));
  mxSetField(s, 0, "terminal", t);
  return s;
}

Dimensions bin_dimensions_from_struct(const mxArray* s) {
  check_struct(s, "dims", {"n", "m", "N", "lx", "lu", "lt", "j"});
  const auto get = [&](const char* name, int lo) {
    return read_int(required_field(s, name, "dims"), std::string("dims.") + name, lo, 100000);
  };
  const int N = get("N", 1);
  const mxArray* j = optional_field(s, "j");
  Dimensions d = Dimensions::uniform(get("n", 1), get("m", 1), N, get("lx", 0), get("lu", 0), get("lt", 0),
                                     j != nullptr ? read_int(j, "dims.j", 1, N) : 1);
  raise_if_error(d.validate(), "dims.");
  return d;
}

void step_from_struct(const mxArray* s, const Dimensions& dims, StepData& step) {
  check_struct(s, "step", {"x_hat", "L", "M", "t", "xstar", "ustar"});
  copy_into(required_field(s, "x_hat", "step"), "step.x_hat", step.x_hat);
  const mxArray* L = optional_field(s, "L");
  const mxArray* M = optional_field(s, "M");
  const mxArray* t = optional_field(s, "t");
  if (L != nullptr) copy_into(L, "step.L", step.L); else step.L.setZero();
  if (M != nullptr) copy_into(M, "step.M", step.M); else step.M.setZero();
  if (t != nullptr) copy_into(t, "step.t", step.t); else step.t.setZero();
  // One column for every stage, or N columns; a row vector also counts as the one column.
  const auto references = [&](const mxArray* a, const char* where, Eigen::MatrixXd& out) {
    if (mxIsDouble(a) && (mxGetN(a) == 1 || mxGetM(a) == 1) && mxGetNumberOfElements(a) == static_cast<std::size_t>(out.rows())) {
      copy_into(a, where, out.col(0));
      for (Eigen::Index i = 1; i < out.cols(); ++i) out.col(i) = out.col(0);
    } else {
      copy_into(a, where, out);
    }
  };
  references(required_field(s, "xstar", "step"), "step.xstar", step.xstar);
  const mxArray* ustar = optional_field(s, "ustar");
  step.has_ustar = ustar != nullptr && !(mxIsDouble(ustar) && mxGetM(ustar) == 0 && mxGetN(ustar) == 0);  // [] = none
  if (step.has_ustar) references(ustar, "step.ustar", step.ustar);
  raise_if_error(step.validate(dims), "");
}

mxArray* step_to_struct(const StepData& step) {
  mxArray* s = step.has_ustar ? new_struct({"x_hat", "L", "M", "t", "xstar", "ustar"})
                              : new_struct({"x_hat", "L", "M", "t", "xstar"});
  mxSetField(s, 0, "x_hat", to_array(step.x_hat));
  mxSetField(s, 0, "L", to_array(step.L));
  mxSetField(s, 0, "M", to_array(step.M));
  mxSetField(s, 0, "t", to_array(step.t));
  mxSetField(s, 0, "xstar", to_array(step.xstar));
  if (step.has_ustar) mxSetField(s, 0, "ustar", to_array(step.ustar));
  return s;
}

mxArray* solve_result(const Solution& sol, const SolveInfo& info, const std::string& path) {
  mxArray* r = new_struct({"status", "solved", "u0", "c", "u", "theta", "xt", "xb", "objective", "iterations",
                           "solve_time_us", "primal_residual", "dual_residual", "path", "slack", "max_slack",
                           "softened", "multipliers"});
  mxSetField(r, 0, "status", to_array(std::string(to_string(info.status))));
  mxSetField(r, 0, "solved", mxCreateLogicalScalar(info.status == SolveStatus::Solved));
  mxSetField(r, 0, "u0", to_array(Eigen::MatrixXd(sol.u.col(0))));
  mxSetField(r, 0, "c", to_array(sol.c));
  mxSetField(r, 0, "u", to_array(sol.u));
  mxSetField(r, 0, "theta", to_array(sol.theta));
  mxSetField(r, 0, "xt", to_array(sol.xt));
  mxSetField(r, 0, "xb", to_array(sol.xb));
  mxSetField(r, 0, "objective", to_array(info.objective));
  mxSetField(r, 0, "iterations", to_array(info.iterations));
  mxSetField(r, 0, "solve_time_us", to_array(info.solve_time_us));
  mxSetField(r, 0, "primal_residual", to_array(info.primal_residual));
  mxSetField(r, 0, "dual_residual", to_array(info.dual_residual));
  mxSetField(r, 0, "path", to_array(path));
  // soft rows (docs/problem.md): each soft row's slack (empty without), the largest, and whether
  // the answer violates one; the multipliers of every row
  mxSetField(r, 0, "slack", to_array(sol.slack));
  mxSetField(r, 0, "max_slack", to_array(info.max_slack));
  mxSetField(r, 0, "softened", mxCreateLogicalScalar(info.softened));
  mxSetField(r, 0, "multipliers", to_array(sol.multipliers));
  return r;
}

namespace {

// Applies one option `name` = `value`: the solver kind, or the CLI flag of the same name
// (lbmpc::SolverFlags), whose values lbmpc::solver_options then checks and maps.
void apply_option(SolverKind& kind, SolverFlags& flags, const std::string& name, const mxArray* value,
                  const std::string& where) {
  const std::string at = where + "." + name;
  if (name == "solver") {
    const std::string text = read_string(value, at);
    const auto k = solver_kind_from_string(text);
    if (!k) throw BadInput(at + ": unknown solver '" + text + "' (known: sparse-ipm, dense-active-set, auto)");
    kind = *k;
  } else if (name == "precision") {
    flags.precision = read_string(value, at);
  } else if (name == "warm_start") {
    flags.warm_start = read_string(value, at);
  } else if (name == "max_iterations") {
    flags.max_iterations = read_int(value, at, 1, 100000000);
  } else if (name == "eps") {
    flags.eps = read_scalar(value, at);
    if (flags.eps <= 0) throw BadInput(at + ": must be > 0");
  } else if (name == "time_limit_us") {
    flags.time_limit_us = read_scalar(value, at);
    if (flags.time_limit_us < 0) throw BadInput(at + ": must be >= 0 (0: no limit)");
  } else if (name == "auto_constrained") {
    flags.auto_constrained = read_string(value, at);
  } else if (name == "unconstrained_first") {
    flags.no_unconstrained_first = !read_bool(value, at);
  } else if (name == "hot_start") {
    flags.no_hot_start = !read_bool(value, at);
  } else if (name == "batch_start") {
    flags.no_batch_start = !read_bool(value, at);
  } else {
    throw BadInput(where + ": unknown option '" + name + "' (known: " + solver_option_names() + ")");
  }
}

constexpr const char* kSolverOptions[] = {"solver",        "precision",        "warm_start",
                                          "max_iterations", "eps",             "time_limit_us",
                                          "auto_constrained", "unconstrained_first", "hot_start",
                                          "batch_start"};

}  // namespace

bool is_solver_option(const std::string& name) {
  for (const char* o : kSolverOptions)
    if (name == o) return true;
  return false;
}

std::string solver_option_names() {
  std::string list;
  for (const char* o : kSolverOptions) list += (list.empty() ? "" : ", ") + std::string(o);
  return list;
}

SolverOptions solver_options(int count, const mxArray* const* args, const std::string& where) {
  SolverKind kind = SolverOptions{}.kind;
  SolverFlags flags;
  if (count == 1 && mxIsStruct(args[0])) {
    if (mxGetNumberOfElements(args[0]) != 1) throw BadInput(where + ": expected a 1x1 struct");
    for (int i = 0; i < mxGetNumberOfFields(args[0]); ++i)
      apply_option(kind, flags, mxGetFieldNameByNumber(args[0], i), mxGetFieldByNumber(args[0], 0, i), where);
  } else {
    if (count % 2 != 0) throw BadInput(where + ": expected name-value pairs or one options struct");
    for (int i = 0; i < count; i += 2) apply_option(kind, flags, read_string(args[i], where + " name"), args[i + 1], where);
  }
  try {
    return lbmpc::solver_options(kind, flags);
  } catch (const InputError& e) {
    throw BadInput(where + "." + e.what());
  }
}

}  // namespace lbmpc::matlab
