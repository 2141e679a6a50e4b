#pragma once
/// \file lqr.hpp
/// Discrete-time LQR tools: the algebraic Riccati equation (structured doubling algorithm with a
/// residual check), `dlqr` with this project's sign convention (u = K x, i.e. MATLAB's
/// `K = -dlqr(...)`), stabilisability (PBH test) and Schur stability.
#include <Eigen/Dense>
#include <string_view>

#include "lbmpc/error.hpp"

namespace lbmpc::design {

/// Settings of the Riccati solver.
struct DareSettings {
  int max_iterations = 100;            ///< doubling steps (each squares the convergence factor), >= 1
  double tolerance = 1e-14;            ///< stop when ||P_{k+1} - P_k||_max <= tolerance * ||P_{k+1}||_max
  double residual_tolerance = 1e-9;    ///< accept P when the relative DARE residual is below this
  /// Checks the ranges; the message names the field.
  [[nodiscard]] Error validate() const;
};

/// Outcome of a Riccati solve.
enum class DareStatus {
  Solved,              ///< converged and the residual is below `residual_tolerance`
  NotConverged,        ///< `max_iterations` doubling steps without convergence
  ResidualTooLarge,    ///< converged, but P does not satisfy the equation (ill-conditioned data)
  NumericalFailure,    ///< a singular system or a non-finite iterate (no stabilising solution)
};
/// Lower-case name ("solved", "not_converged", "residual_too_large", "numerical_failure").
std::string_view to_string(DareStatus status);

/// Solution of P = A'PA - A'PB (R + B'PB)^{-1} B'PA + Q.
struct DareResult {
  DareStatus status = DareStatus::NumericalFailure;  ///< outcome
  Eigen::MatrixXd P;        ///< the stabilising solution (symmetric), valid when Solved
  int iterations = 0;       ///< doubling steps taken
  /// ||A'PA - P - A'PB (R + B'PB)^{-1} B'PA + Q||_F / max(1, ||P||_F).
  double residual = 0;
};

/// Solves the DARE for (A, B, Q, R) by the structured doubling algorithm (Chu, Fan, Lin 2005),
/// which converges quadratically to the stabilising solution when (A, B) is stabilisable and
/// (Q^{1/2}, A) detectable. Throws InputError on wrong shapes or non-finite data (field names
/// A, B, Q, R); a non-convergent or inaccurate solve is a status, not an exception.
DareResult solve_dare(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                      const Eigen::MatrixXd& R, const DareSettings& settings = {});

/// Relative residual of P in the DARE (as in `DareResult::residual`).
double dare_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                     const Eigen::MatrixXd& R, const Eigen::MatrixXd& P);

/// The LQR gain and its Riccati solution.
struct LqrResult {
  DareStatus status = DareStatus::NumericalFailure;  ///< status of the Riccati solve
  Eigen::MatrixXd K;        ///< m x n gain, u = K x: K = -(R + B'PB)^{-1} B'PA
  Eigen::MatrixXd P;        ///< Riccati solution (cost-to-go x'Px)
  double spectral_radius = 0;  ///< of A + B K (< 1 when status is Solved)
  int iterations = 0;       ///< doubling steps
  double residual = 0;      ///< relative DARE residual
};
/// The infinite-horizon LQR gain for x+ = A x + B u, cost sum x'Qx + u'Ru, with u = K x (the
/// negative of MATLAB's dlqr). Status Solved also requires A + B K to be Schur stable.
LqrResult dlqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
               const Eigen::MatrixXd& R, const DareSettings& settings = {});

/// Largest |eigenvalue| of a square matrix.
double spectral_radius(const Eigen::MatrixXd& M);
/// True when every eigenvalue of M lies strictly inside the circle of radius 1 - margin.
bool is_schur_stable(const Eigen::MatrixXd& M, double margin = 0);
/// PBH test: rank [A - lambda I, B] = n for every eigenvalue with |lambda| >= 1 - margin, rank
/// decided by singular values relative to `rank_tolerance` times the largest.
bool is_stabilisable(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double margin = 0,
                     double rank_tolerance = 1e-10);

}  // namespace lbmpc::design
