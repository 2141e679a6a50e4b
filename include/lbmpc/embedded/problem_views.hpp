#pragma once
/// \file problem_views.hpp
/// Views of an `lbmpc::Problem` and `lbmpc::StepData` (no copy, no allocation) for the solvers
/// that read views. The views point into the objects: keep them alive while a view is used.
#include "lbmpc/embedded/views.hpp"
#include "lbmpc/problem.hpp"
#include "lbmpc/step_data.hpp"

namespace lbmpc::embedded {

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
                        st.fx.data(), st.Fu.data(), st.fu.data()};
  }
  v.stages = stage_storage;
  v.F_xTheta = problem.terminal.F_xTheta.data();
  v.F_theta = problem.terminal.F_theta.data();
  v.f_xTheta = problem.terminal.f_xTheta.data();
  return v;
}

/// View of `step` (ustar only when `step.has_ustar`).
inline StepView<double> step_view(const StepData& step) noexcept {
  return {step.x_hat.data(), step.L.data(), step.M.data(), step.t.data(), step.xstar.data(),
          step.has_ustar ? step.ustar.data() : nullptr};
}

}  // namespace lbmpc::embedded
