#pragma once
/// \file steady_state.hpp
/// Steady-state parameterisation for tracking (quadrotor.md): the steady states and inputs of
/// x+ = A x + B u + s with output y = C x are x = Lambda0 + Lambda theta, u = Psi0 + Psi theta,
/// where [Lambda; Psi; *] is a basis of the null space of [A - I, B, 0; C, 0, -I] and
/// [Lambda0; Psi0; *] a particular solution of [A - I, B, 0; C, 0, -I] v = [-s; 0].
#include <Eigen/Dense>

#include "lbmpc/error.hpp"

namespace lbmpc::design {

/// x = Lambda0 + Lambda theta, u = Psi0 + Psi theta.
struct SteadyState {
  Eigen::MatrixXd Lambda;   ///< n x d, d = dimension of the null space (= m for a square plant)
  Eigen::MatrixXd Psi;      ///< m x d
  Eigen::VectorXd Lambda0;  ///< n, the minimum-norm particular solution's state part
  Eigen::VectorXd Psi0;     ///< m, its input part
};

/// Settings of the parameterisation.
struct SteadyStateSettings {
  /// Singular values below rank_tolerance times the largest count as zero (null space).
  double rank_tolerance = 1e-10;
  /// Checks the range; the message names the field.
  [[nodiscard]] Error validate() const;
};

/// Computes the parameterisation with a canonical orthonormal basis: the full null-space vectors
/// [Lambda; Psi; C Lambda] are orthonormal, and the basis is rotated so that it does not depend on
/// the SVD's arbitrary choice within the null space (it is the orthonormalised reduced column
/// echelon form of the basis: for the quadrotor, Lambda's columns are e_x, e_y, e_z / sqrt 2).
/// The particular solution is the minimum-norm one. Throws InputError naming the field on wrong
/// shapes or non-finite data (A, B, s, C), or when [A - I, B; C, 0] loses row rank (no affine
/// family of steady states for every output).
SteadyState steady_state_parameterisation(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                          const Eigen::VectorXd& s, const Eigen::MatrixXd& C,
                                          const SteadyStateSettings& settings = {});

/// The largest residual ||[A - I, B] [Lambda; Psi]||_max and ||(A - I) Lambda0 + B Psi0 + s||_max
/// of a parameterisation (0 for an exact one).
double steady_state_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::VectorXd& s,
                             const SteadyState& ss);

/// The same steady states with the basis Lambda T, Psi T for an invertible d x d T (theta' = T^{-1} theta).
SteadyState change_basis(const SteadyState& ss, const Eigen::MatrixXd& T);

}  // namespace lbmpc::design
