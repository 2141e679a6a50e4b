#pragma once
/// \file views.hpp
/// Problem and step data as views of caller-owned arrays, for code that has no heap: the
/// compile-time-sized solver (fixed_ipm_solver.hpp) reads them at setup and update, copying what
/// it needs. Every matrix is column-major (Eigen's default), with the shape given in its comment.
/// `lbmpc export` (or scripts/export_header.py) writes a problem as a C++ header of such arrays
/// (docs/embedded.md).
namespace lbmpc::embedded {

/// Softened rows of a block (the fields of `lbmpc::SoftRows`): row `rows[k]` of the block is
/// `F x <= f + sigma`, sigma >= 0, at the cost `l1[k] sigma + 1/2 l2[k] sigma^2`.
template <class T>
struct SoftView {
  int count = 0;             ///< soft rows (0: every row of the block hard)
  const int* rows = nullptr; ///< count indices into the block, strictly increasing
  const T* l1 = nullptr;     ///< count L1 weights, >= 0
  const T* l2 = nullptr;     ///< count L2 weights, >= 0 (l1 + l2 > 0 row by row)
};

/// Constraints of one stage i: `Fx xb_{i+1} <= fx` (lx rows), `Fu u_i <= fu` (lu rows).
template <class T>
struct StageView {
  int lx = 0;              ///< rows of Fx
  int lu = 0;              ///< rows of Fu
  const T* Fx = nullptr;   ///< lx x n
  const T* fx = nullptr;   ///< lx
  const T* Fu = nullptr;   ///< lu x m
  const T* fu = nullptr;   ///< lu
  SoftView<T> soft_x;      ///< soft rows of Fx (default none)
};

/// The constant data of a QP-LBMPC problem (the fields of `lbmpc::Problem`, docs/problem.md).
template <class T>
struct ProblemView {
  int n = 0;                        ///< states
  int m = 0;                        ///< inputs
  int N = 0;                        ///< horizon, >= 1
  int j = 1;                        ///< stage of the terminal set, 1 <= j <= N
  int lt = 0;                       ///< terminal rows
  const T* A = nullptr;             ///< n x n nominal dynamics
  const T* B = nullptr;             ///< n x m
  const T* s = nullptr;             ///< n
  const T* K = nullptr;             ///< m x n
  const T* Qt = nullptr;            ///< n x n SPD
  const T* Qtf = nullptr;           ///< n x n SPD
  const T* R = nullptr;             ///< m x m SPD
  const StageView<T>* stages = nullptr;  ///< N entries
  const T* F_xTheta = nullptr;      ///< lt x n
  const T* F_theta = nullptr;       ///< lt x m
  const T* f_xTheta = nullptr;      ///< lt
  SoftView<T> terminal_soft;        ///< soft terminal rows (default none)
};

/// The per-step data (the fields of `lbmpc::StepData`).
template <class T>
struct StepView {
  const T* x_hat = nullptr;  ///< n, state estimate
  const T* L = nullptr;      ///< n x n oracle state correction
  const T* M = nullptr;      ///< n x m oracle input correction
  const T* t = nullptr;      ///< n oracle offset
  const T* xstar = nullptr;  ///< n x N state references, column i for xt_{i+1}
  const T* ustar = nullptr;  ///< m x N input references; nullptr: computed from the learned model
};

}  // namespace lbmpc::embedded
