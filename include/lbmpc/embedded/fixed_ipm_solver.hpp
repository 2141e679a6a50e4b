#pragma once
/// \file fixed_ipm_solver.hpp
/// The sparse interior-point solver with every size bounded at compile time: the object holds all
/// its memory, so it can live in static memory on a board without a heap. It allocates nothing
/// from construction to destruction (setup included), throws nothing and needs no RTTI; its
/// answers are those of `SparseIpmSolver` (same algorithm, same code: docs/embedded.md).
///
///     // n = 10, m = 3, horizon up to 30, up to 20 + 6 rows per stage, 36 terminal rows, float
///     static lbmpc::embedded::FixedIpmSolver<float, 10, 3, 30, 20, 6, 36> solver;
///     if (!solver.setup(problem_view, lbmpc::IpmSettings::single_precision()).ok()) ...
///     solver.update(step_view);   // every control period
///     solver.solve();             // then solver.solution().u.col(0)
///
/// The object is large (about 12 KB per stage in double at the quadrotor's sizes): make it
/// static or global, not a local variable on a small stack.
#include <cmath>
#include <type_traits>

#include "lbmpc/detail/ipm/core.hpp"
#include "lbmpc/detail/ipm/iterations_impl.hpp"
#include "lbmpc/detail/ipm/riccati_impl.hpp"
#include "lbmpc/detail/ipm/setup_impl.hpp"
#include "lbmpc/detail/value_checks.hpp"
#include "lbmpc/embedded/problem_views.hpp"
#include "lbmpc/error.hpp"
#include "lbmpc/settings.hpp"
#include "lbmpc/status.hpp"

namespace lbmpc::embedded {

/// Outcome of setup/update: what is wrong, as static strings (nothing is allocated).
struct Check {
  ErrorCode code = ErrorCode::Ok;  ///< kind of error; Ok when none
  const char* field = "";          ///< the offending field, e.g. "stages[k].Fx" or "Qt"
  const char* reason = "";         ///< what is wrong with it, e.g. "not positive definite"
  int stage = -1;                  ///< k of a per-stage field, else -1
  [[nodiscard]] bool ok() const noexcept { return code == ErrorCode::Ok; }
};

/// `Scalar` float or double; NX, NU the state and input sizes (exact); MaxN the largest horizon;
/// MaxLX, MaxLU the largest Fx, Fu row counts of a stage; MaxLT the largest terminal row count;
/// MaxSoft the most soft rows in all (docs/problem.md, "Soft constraints"; default 0: hard
/// problems only, at no cost in memory).
template <class Scalar, int NX, int NU, int MaxN, int MaxLX, int MaxLU, int MaxLT, int MaxSoft = 0>
class FixedIpmSolver {
 public:
  using Core = detail::IpmCore<Scalar, NX, NU, detail::Capacity<MaxN, MaxLX, MaxLU, MaxLT, MaxSoft>>;
  /// Solution in the solver's scalar: c, u (NU x N), theta, xt, xb (NX x N), objective.
  using Result = typename Core::Result;
  /// The largest horizon the solver holds (MaxN).
  static constexpr int max_horizon = MaxN;

  /// Validates the problem against the capacities (sizes, finiteness, SPD weights, rank of
  /// F_theta) and the settings, then copies the problem in. Discards any warm start.
  template <class T>
  Check setup(const ProblemView<T>& problem, const IpmSettings& settings = IpmSettings{}) noexcept {
    ready_ = false;
    if (const char* invalid = settings.first_invalid())
      return {ErrorCode::InvalidSettings, "settings", invalid};
    if (Check c = validate(problem); !c.ok()) return c;
    core_.setup(problem, settings);
    N_ = problem.N;
    ready_ = true;
    return {};
  }
  /// The same from an `lbmpc::Problem` (host code and tests). Its matrices' shapes must agree
  /// with each other (n, m, rows per stage; the view takes its sizes from them).
  Check setup(const Problem& problem, const IpmSettings& settings = IpmSettings{}) noexcept {
    ready_ = false;
    if (Check c = check_shapes(problem); !c.ok()) return c;
    StageView<double> stages[MaxN];
    return setup(problem_view(problem, stages), settings);
  }

  /// Checks the step for finite numbers and copies it in. Call after a successful setup.
  template <class T>
  Check update(const StepView<T>& step) noexcept {
    if (!ready_) return {ErrorCode::NotSetUp, "solver", "update() before a successful setup()"};
    if (Check c = check_step(step, N_); !c.ok()) return c;
    core_.update(step);
    return {};
  }
  /// The same from an `lbmpc::StepData` of the problem's sizes (its shapes are checked).
  Check update(const StepData& step) noexcept {
    if (Check c = check_shapes(step, N_); !c.ok()) return c;
    return update(step_view(step));
  }

  /// The checks of setup() on the problem alone (sizes against the capacities, finiteness, SPD
  /// weights, soft rows, rank of F_theta), without copying it (FixedAutoSolver without an
  /// interior point runs them too).
  template <class T>
  static Check check_problem(const ProblemView<T>& problem) noexcept {
    return validate(problem);
  }
  /// The checks of update(): every array given, every number finite (N the problem's horizon).
  template <class T>
  static Check check_step(const StepView<T>& step, int N) noexcept {
    if (!step.x_hat || !step.L || !step.M || !step.t || !step.xstar)
      return {ErrorCode::InvalidDimensions, "step", "x_hat, L, M, t and xstar must be given"};
    const char* bad = !finite(step.x_hat, NX) ? "step.x_hat"
                      : !finite(step.L, NX * NX) ? "step.L"
                      : !finite(step.M, NX * NU) ? "step.M"
                      : !finite(step.t, NX)      ? "step.t"
                      : !finite(step.xstar, NX * N) ? "step.xstar"
                      : (step.ustar && !finite(step.ustar, NU * N)) ? "step.ustar"
                                                                     : nullptr;
    if (bad) return {ErrorCode::InvalidValue, bad, "not a finite number"};
    return {};
  }
  /// The shapes of a StepData against NX, NU and the horizon N.
  static Check check_shapes(const StepData& step, int N) noexcept {
    if (step.x_hat.size() != NX || step.L.rows() != NX || step.L.cols() != NX || step.M.rows() != NX ||
        step.M.cols() != NU || step.t.size() != NX || step.xstar.rows() != NX || step.xstar.cols() != N ||
        (step.has_ustar && (step.ustar.rows() != NU || step.ustar.cols() != N)))
      return {ErrorCode::InvalidDimensions, "step", "shapes do not match the problem"};
    return {};
  }
  /// The checks of setup(Problem): the horizon within MaxN and the matrices' shapes agree.
  static Check check_shapes(const Problem& problem) noexcept {
    if (problem.dims.N < 1 || problem.dims.N > MaxN || static_cast<int>(problem.stages.size()) != problem.dims.N)
      return {ErrorCode::InvalidDimensions, "N", "must be in 1..MaxN with one stages entry per stage"};
    return shapes_agree(problem);
  }
  /// Solves the QP of the last update (NotRun before one). Never allocates.
  SolveStatus solve() noexcept { return ready_ ? core_.solve() : SolveStatus::NotRun; }

  /// Solution of the last solve (the best iterate unless the status is Solved).
  [[nodiscard]] const Result& solution() const noexcept { return core_.result(); }
  /// Status, iterations, residuals, objective and time of the last solve.
  [[nodiscard]] const SolveInfo& info() const noexcept { return core_.info(); }
  /// Settings in force.
  [[nodiscard]] const IpmSettings& settings() const noexcept { return core_.settings; }
  /// Replaces the settings (take effect at the next solve).
  // Not inlined: g++ 12 folds the float and double versions (the same code) and, inlining the
  // double one into a float solver's solve(), warns of an out-of-bounds access that is not there.
  [[gnu::noinline]] Check update_settings(const IpmSettings& settings) noexcept {
    if (const char* invalid = settings.first_invalid()) return {ErrorCode::InvalidSettings, "settings", invalid};
    core_.settings = settings;
    return {};
  }
  /// The next solve starts cold even with a warm start set.
  void reset_warm_start() noexcept { core_.have_previous = false; core_.have_certificate = false; }
  /// The interior-point core (lbmpc::detail; FixedAutoSolver's Riccati paths read the problem's
  /// rows that it copied at setup).
  [[nodiscard]] const Core& core() const noexcept { return core_; }

 private:
  Core core_;
  bool ready_ = false;
  int N_ = 0;

  // Shapes of a Problem's matrices against n = A.rows() and m = B.cols() (no allocation).
  static Check shapes_agree(const Problem& p) {
    const Eigen::Index n = p.A.rows(), m = p.B.cols();
    const auto is = [](const Eigen::MatrixXd& x, Eigen::Index rows, Eigen::Index cols) {
      return x.rows() == rows && x.cols() == cols;
    };
    const char* bad = !is(p.A, n, n) ? "A" : !is(p.B, n, m) ? "B" : p.s.size() != n ? "s" : !is(p.K, m, n) ? "K"
                      : !is(p.Qt, n, n) ? "Qt" : !is(p.Qtf, n, n) ? "Qtf" : !is(p.R, m, m) ? "R" : nullptr;
    if (bad) return {ErrorCode::InvalidDimensions, bad, "shape disagrees with n = rows of A, m = columns of B"};
    for (int k = 0; k < p.dims.N; ++k) {
      const StageConstraints& st = p.stages[k];
      bad = st.Fx.cols() != n ? "stages[k].Fx" : st.fx.size() != st.Fx.rows() ? "stages[k].fx"
            : st.Fu.cols() != m ? "stages[k].Fu" : st.fu.size() != st.Fu.rows() ? "stages[k].fu"
            : (st.soft_x.l1.size() != st.soft_x.size() || st.soft_x.l2.size() != st.soft_x.size()) ? "stages[k].soft_x"
                                                                                                       : nullptr;
      if (bad) return {ErrorCode::InvalidDimensions, bad, "shape disagrees with n, m or its matrix's rows", k};
    }
    const TerminalSet& ts = p.terminal;
    const Eigen::Index lt = ts.F_xTheta.rows();
    bad = ts.F_xTheta.cols() != n ? "terminal.F_xTheta" : !is(ts.F_theta, lt, m) ? "terminal.F_theta"
          : ts.f_xTheta.size() != lt ? "terminal.f_xTheta"
          : (ts.soft.l1.size() != ts.soft.size() || ts.soft.l2.size() != ts.soft.size()) ? "terminal.soft" : nullptr;
    if (bad) return {ErrorCode::InvalidDimensions, bad, "shape disagrees with n, m or the rows of F_xTheta"};
    return {};
  }

  template <class T>
  static bool finite(const T* x, int count) noexcept {
    for (int i = 0; i < count; ++i)
      if (!std::isfinite(x[i])) return false;
    return true;
  }

  // The checks of Problem::validate, on fixed-size copies (no heap), with static messages.
  template <class T>
  static Check validate(const ProblemView<T>& p) {
    using Dim = ErrorCode;
    if (p.n != NX) return {Dim::InvalidDimensions, "n", "differs from the solver's NX"};
    if (p.m != NU) return {Dim::InvalidDimensions, "m", "differs from the solver's NU"};
    if (p.N < 1 || p.N > MaxN) return {Dim::InvalidDimensions, "N", "must be in 1..MaxN"};
    if (p.j < 1 || p.j > p.N) return {Dim::InvalidDimensions, "j", "must be in 1..N"};
    if (p.lt < NU || p.lt > MaxLT) return {Dim::InvalidDimensions, "lt", "must be in m..MaxLT"};
    if (!p.A || !p.B || !p.s || !p.K || !p.Qt || !p.Qtf || !p.R || !p.stages || !p.F_xTheta || !p.F_theta ||
        !p.f_xTheta)
      return {Dim::InvalidDimensions, "problem", "a data pointer is null"};
    struct Field {
      const char* name;
      const T* data;
      int count;
    };
    const Field fields[] = {{"A", p.A, NX * NX},   {"B", p.B, NX * NU},       {"s", p.s, NX},
                            {"K", p.K, NU * NX},   {"Qt", p.Qt, NX * NX},     {"Qtf", p.Qtf, NX * NX},
                            {"R", p.R, NU * NU},   {"terminal.F_xTheta", p.F_xTheta, p.lt * NX},
                            {"terminal.F_theta", p.F_theta, p.lt * NU}, {"terminal.f_xTheta", p.f_xTheta, p.lt}};
    for (const Field& f : fields)
      if (!finite(f.data, f.count)) return {Dim::InvalidValue, f.name, "not a finite number"};
    for (int k = 0; k < p.N; ++k) {
      const StageView<T>& st = p.stages[k];
      if (st.lx < 0 || st.lx > MaxLX) return {Dim::InvalidDimensions, "stages[k].lx", "must be in 0..MaxLX", k};
      if (st.lu < 0 || st.lu > MaxLU) return {Dim::InvalidDimensions, "stages[k].lu", "must be in 0..MaxLU", k};
      if ((st.lx > 0 && (!st.Fx || !st.fx)) || (st.lu > 0 && (!st.Fu || !st.fu)))
        return {Dim::InvalidDimensions, "stages[k]", "a data pointer is null", k};
      if (st.lx > 0 && !finite(st.Fx, st.lx * NX)) return {Dim::InvalidValue, "stages[k].Fx", "not a finite number", k};
      if (st.lx > 0 && !finite(st.fx, st.lx)) return {Dim::InvalidValue, "stages[k].fx", "not a finite number", k};
      if (st.lu > 0 && !finite(st.Fu, st.lu * NU)) return {Dim::InvalidValue, "stages[k].Fu", "not a finite number", k};
      if (st.lu > 0 && !finite(st.fu, st.lu)) return {Dim::InvalidValue, "stages[k].fu", "not a finite number", k};
      if (Check c = check_soft(st.soft_x, st.lx, static_cast<const T*>(nullptr), "stages[k].soft_x", k); !c.ok()) return c;
    }
    if (Check c = check_soft(p.terminal_soft, p.lt, p.F_xTheta, "terminal.soft", -1); !c.ok()) return c;
    int soft = p.terminal_soft.count;
    for (int k = 0; k < p.N; ++k) soft += p.stages[k].soft_x.count;
    if (soft > MaxSoft) return {Dim::InvalidDimensions, "soft rows", "more than the solver's MaxSoft"};
    // one check at a time, each with its copy in its own frame: the stack holds one of them at
    // once (setup's stack is the solver's deepest on a board)
    if (Check c = spd<NX>("Qt", p.Qt); !c.ok()) return c;
    if (Check c = spd<NX>("Qtf", p.Qtf); !c.ok()) return c;
    if (Check c = spd<NU>("R", p.R); !c.ok()) return c;
    return full_column_rank(p.F_theta, p.lt);
  }

  // The checks of Problem::validate on a block's soft rows (rows of F_xTheta given: the terminal
  // set, whose rows on theta alone stay hard).
  template <class T>
  static Check check_soft(const SoftView<T>& soft, int rows, const T* F_xTheta, const char* field, int stage) {
    using Dim = ErrorCode;
    if (soft.count < 0 || soft.count > rows) return {Dim::InvalidDimensions, field, "count must be in 0..rows", stage};
    if (soft.count == 0) return {};
    // a solver without soft rows refuses any (and its firmware carries none of the checks)
    if constexpr (MaxSoft == 0) return {Dim::InvalidDimensions, "soft rows", "more than the solver's MaxSoft"};
    if (!soft.rows || !soft.l1 || !soft.l2) return {Dim::InvalidDimensions, field, "a data pointer is null", stage};
    for (int k = 0; k < soft.count; ++k) {
      const int r = soft.rows[k];
      if (r < 0 || r >= rows) return {Dim::InvalidDimensions, field, "a row index is out of range", stage};
      if (k > 0 && r <= soft.rows[k - 1]) return {Dim::InvalidValue, field, "rows must be strictly increasing", stage};
      if (!std::isfinite(soft.l1[k]) || !std::isfinite(soft.l2[k]))
        return {Dim::InvalidValue, field, "a weight is not a finite number", stage};
      if (soft.l1[k] < 0 || soft.l2[k] < 0) return {Dim::InvalidValue, field, "a weight is negative", stage};
      if (soft.l1[k] == 0 && soft.l2[k] == 0)
        return {Dim::InvalidValue, field, "a soft row has both weights 0", stage};
      if (F_xTheta) {
        bool on_state = false;
        for (int c = 0; c < NX; ++c) on_state = on_state || F_xTheta[r + c * rows] != T(0);
        if (!on_state) return {Dim::InvalidValue, field, "a row on theta alone stays hard", stage};
      }
    }
    return {};
  }

  // The rank and SPD checks run in the view's own scalar: a float view (a firmware's header) is
  // checked in float, which keeps double arithmetic, and its code, off a single-precision board;
  // the rank threshold is then float's (1e-5 relative, about 100 roundings), else 1e-10.
  template <class T>
  [[gnu::noinline]] static Check full_column_rank(const T* F_theta, int lt) {
    using TermU = Eigen::Matrix<T, Eigen::Dynamic, NU, Eigen::ColMajor, MaxLT, NU>;
    const TermU F = Eigen::Map<const Eigen::Matrix<T, Eigen::Dynamic, NU>>(F_theta, lt, NU);
    if (detail::column_rank(F, std::is_same_v<T, float> ? 1e-5 : 1e-10) < NU)
      return {ErrorCode::InvalidValue, "terminal.F_theta", "must have full column rank m"};
    return {};
  }

  template <int Size, class T>
  [[gnu::noinline]] static Check spd(const char* field, const T* values) {
    const Eigen::Matrix<T, Size, Size> x = Eigen::Map<const Eigen::Matrix<T, Size, Size>>(values);
    switch (detail::spd_defect(x, 1e-9)) {
      case detail::SpdDefect::None: return {};
      case detail::SpdDefect::NotSymmetric: return {ErrorCode::InvalidValue, field, "not symmetric"};
      case detail::SpdDefect::NotPositiveDefinite: return {ErrorCode::InvalidValue, field, "not positive definite"};
      case detail::SpdDefect::IllConditioned:
        return {ErrorCode::InvalidValue, field, "not positive definite (condition number above 1e16)"};
    }
    return {};
  }
};

}  // namespace lbmpc::embedded
