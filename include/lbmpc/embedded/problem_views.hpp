#pragma once
/// \file problem_views.hpp
/// Views of an `lbmpc::Problem` and `lbmpc::StepData` (no copy, no allocation) for the solvers
/// that read views. The views point into the objects: keep them alive while a view is used.
#include "lbmpc/embedded/views.hpp"
#include "lbmpc/problem.hpp"
#include "lbmpc/step_data.hpp"

namespace lbmpc::embedded {

/// View of soft rows (no copy).
inline SoftView<double> soft_view(const SoftRows& soft) noexcept {
  return {soft.size(), soft.rows.data(), soft.l1.data(), soft.l2.data()};
}

/// View of `problem`; `stage_storage` must hold `problem.dims.N` entries (filled here). Sizes are
/// taken from the matrices, so a view of an unvalidated problem has the shapes it really has.
inline ProblemView<double> problem_view(const Problem& problem, StageView<double>* stage_storage) noexcept {
  ProblemView<double> v;
  v.n = problem.dims.n;
  v.m = problem.dims.m;
  v.N = problem.dims.N;
  v.j = problem.dims.j;
  v.lt = static_cast<int>(problem.terminal.F_xTheta.rows());
  v.A = problem.A.data();
  v.B = problem.B.data();
  v.s = problem.s.data();
  v.K = problem.K.data();
  v.Qt = problem.Qt.data();
  v.Qtf = problem.Qtf.data();
  v.R = problem.R.data();
  for (int k = 0; k < v.N && k < static_cast<int>(problem.stages.size()); ++k) {
    const StageConstraints& st = problem.stages[k];
    stage_storage[k] = {static_cast<int>(st.Fx.rows()), static_cast<int>(st.Fu.rows()), st.Fx.data(),
                        st.fx.data(),  st.Fu.data(), st.fu.data(), soft_view(st.soft_x)};
  }
  v.stages = stage_storage;
  v.F_xTheta = problem.terminal.F_xTheta.data();
  v.F_theta = problem.terminal.F_theta.data();
  v.f_xTheta = problem.terminal.f_xTheta.data();
  v.terminal_soft = soft_view(problem.terminal.soft);
  return v;
}

/// View of `step` (ustar only when `step.has_ustar`).
inline StepView<double> step_view(const StepData& step) noexcept {
  return {step.x_hat.data(), step.L.data(), step.M.data(), step.t.data(), step.xstar.data(),
          step.has_ustar ? step.ustar.data() : nullptr};
}

/// The problem a view describes, as an `lbmpc::Problem` (allocates; for host code and tests).
template <class T>
Problem to_problem(const ProblemView<T>& v) {
  using Map = Eigen::Map<const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>>;
  const auto dense = [](const T* data, int rows, int cols) -> Eigen::MatrixXd {
    if (rows == 0 || cols == 0) return Eigen::MatrixXd::Zero(rows, cols);
    return Map(data, rows, cols).template cast<double>();
  };
  Dimensions d;
  d.n = v.n;
  d.m = v.m;
  d.N = v.N;
  d.j = v.j;
  d.lt = v.lt;
  for (int k = 0; k < v.N; ++k) {
    d.lx.push_back(v.stages[k].lx);
    d.lu.push_back(v.stages[k].lu);
  }
  Problem p = Problem::zeros(d);
  p.A = dense(v.A, v.n, v.n);
  p.B = dense(v.B, v.n, v.m);
  p.s = dense(v.s, v.n, 1);
  p.K = dense(v.K, v.m, v.n);
  p.Qt = dense(v.Qt, v.n, v.n);
  p.Qtf = dense(v.Qtf, v.n, v.n);
  p.R = dense(v.R, v.m, v.m);
  const auto soft = [&dense](const SoftView<T>& s) {
    SoftRows rows;
    if (s.count <= 0) return rows;
    rows.rows.assign(s.rows, s.rows + s.count);
    rows.l1 = dense(s.l1, s.count, 1);
    rows.l2 = dense(s.l2, s.count, 1);
    return rows;
  };
  for (int k = 0; k < v.N; ++k) {
    const StageView<T>& st = v.stages[k];
    p.stages[k] = {dense(st.Fx, st.lx, v.n), dense(st.fx, st.lx, 1), dense(st.Fu, st.lu, v.m), dense(st.fu, st.lu, 1),
                   soft(st.soft_x)};
  }
  p.terminal = {dense(v.F_xTheta, v.lt, v.n), dense(v.F_theta, v.lt, v.m), dense(v.f_xTheta, v.lt, 1),
                soft(v.terminal_soft)};
  return p;
}

}  // namespace lbmpc::embedded
