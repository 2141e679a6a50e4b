#include "lbmpc/problem.hpp"

#include <algorithm>
#include <numeric>
#include <string>

#include "detail/checks.hpp"

namespace lbmpc {
using detail::check_matrix;
using detail::check_spd;
using detail::check_vector;

Dimensions Dimensions::uniform(int n, int m, int N, int lx, int lu, int lt, int j) {
  Dimensions d;
  d.n = n;
  d.m = m;
  d.N = N;
  d.lx.assign(static_cast<std::size_t>(std::max(N, 0)), lx);
  d.lu.assign(static_cast<std::size_t>(std::max(N, 0)), lu);
  d.lt = lt;
  d.j = j;
  return d;
}

int Dimensions::total_inequalities() const {
  return std::accumulate(lx.begin(), lx.end(), 0) + std::accumulate(lu.begin(), lu.end(), 0) + lt;
}

Error Dimensions::validate() const {
  if (n < 1) return Error::dimensions("n: must be >= 1, got " + std::to_string(n));
  if (m < 1) return Error::dimensions("m: must be >= 1, got " + std::to_string(m));
  if (N < 1) return Error::dimensions("N: must be >= 1, got " + std::to_string(N));
  if (static_cast<int>(lx.size()) != N)
    return Error::dimensions("lx: expected " + std::to_string(N) + " stage counts, got " + std::to_string(lx.size()));
  if (static_cast<int>(lu.size()) != N)
    return Error::dimensions("lu: expected " + std::to_string(N) + " stage counts, got " + std::to_string(lu.size()));
  for (int i = 0; i < N; ++i) {
    if (lx[i] < 0) return Error::dimensions("lx[" + std::to_string(i) + "]: must be >= 0");
    if (lu[i] < 0) return Error::dimensions("lu[" + std::to_string(i) + "]: must be >= 0");
  }
  if (lt < 0) return Error::dimensions("lt: must be >= 0");
  if (j < 1 || j > N)
    return Error::dimensions("terminal.j: must satisfy 1 <= j <= N = " + std::to_string(N) + ", got " + std::to_string(j));
  return Error::none();
}

Problem Problem::zeros(const Dimensions& d) {
  Problem p;
  p.dims = d;
  p.A = Eigen::MatrixXd::Zero(d.n, d.n);
  p.B = Eigen::MatrixXd::Zero(d.n, d.m);
  p.s = Eigen::VectorXd::Zero(d.n);
  p.K = Eigen::MatrixXd::Zero(d.m, d.n);
  p.Qt = Eigen::MatrixXd::Identity(d.n, d.n);
  p.Qtf = Eigen::MatrixXd::Identity(d.n, d.n);
  p.R = Eigen::MatrixXd::Identity(d.m, d.m);
  p.stages.resize(static_cast<std::size_t>(std::max(d.N, 0)));
  for (int i = 0; i < d.N; ++i) {
    auto& st = p.stages[i];
    const int lx = i < static_cast<int>(d.lx.size()) ? d.lx[i] : 0;
    const int lu = i < static_cast<int>(d.lu.size()) ? d.lu[i] : 0;
    st.Fx = Eigen::MatrixXd::Zero(lx, d.n);
    st.fx = Eigen::VectorXd::Zero(lx);
    st.Fu = Eigen::MatrixXd::Zero(lu, d.m);
    st.fu = Eigen::VectorXd::Zero(lu);
  }
  p.terminal.F_xTheta = Eigen::MatrixXd::Zero(d.lt, d.n);
  p.terminal.F_theta = Eigen::MatrixXd::Zero(d.lt, d.m);
  p.terminal.f_xTheta = Eigen::VectorXd::Zero(d.lt);
  return p;
}

Error Problem::validate(double tol) const {
  LBMPC_RETURN_IF_ERROR(dims.validate());
  const int n = dims.n, m = dims.m;
  LBMPC_RETURN_IF_ERROR(check_matrix("A", A, n, n));
  LBMPC_RETURN_IF_ERROR(check_matrix("B", B, n, m));
  LBMPC_RETURN_IF_ERROR(check_vector("s", s, n));
  LBMPC_RETURN_IF_ERROR(check_matrix("K", K, m, n));
  LBMPC_RETURN_IF_ERROR(check_matrix("Qt", Qt, n, n));
  LBMPC_RETURN_IF_ERROR(check_matrix("Qtf", Qtf, n, n));
  LBMPC_RETURN_IF_ERROR(check_matrix("R", R, m, m));
  LBMPC_RETURN_IF_ERROR(check_spd("Qt", Qt, tol));
  LBMPC_RETURN_IF_ERROR(check_spd("Qtf", Qtf, tol));
  LBMPC_RETURN_IF_ERROR(check_spd("R", R, tol));
  if (static_cast<int>(stages.size()) != dims.N)
    return Error::dimensions("stages: expected " + std::to_string(dims.N) + " entries, got " + std::to_string(stages.size()));
  for (int i = 0; i < dims.N; ++i) {
    const std::string p = "stages[" + std::to_string(i) + "].";
    const auto& st = stages[i];
    LBMPC_RETURN_IF_ERROR(check_matrix(p + "Fx", st.Fx, dims.lx[i], n));
    LBMPC_RETURN_IF_ERROR(check_vector(p + "fx", st.fx, dims.lx[i]));
    LBMPC_RETURN_IF_ERROR(check_matrix(p + "Fu", st.Fu, dims.lu[i], m));
    LBMPC_RETURN_IF_ERROR(check_vector(p + "fu", st.fu, dims.lu[i]));
  }
  LBMPC_RETURN_IF_ERROR(check_matrix("terminal.F_xTheta", terminal.F_xTheta, dims.lt, n));
  LBMPC_RETURN_IF_ERROR(check_matrix("terminal.F_theta", terminal.F_theta, dims.lt, m));
  LBMPC_RETURN_IF_ERROR(check_vector("terminal.f_xTheta", terminal.f_xTheta, dims.lt));
  // theta has no cost; without full column rank of F_theta some direction of theta would be
  // entirely free and the Newton matrix singular.
  const int rank = detail::column_rank(terminal.F_theta);
  if (dims.lt < m || rank < m)
    return Error::value("terminal.F_theta: must have full column rank " + std::to_string(m) + " (rank " +
                        std::to_string(rank) + ")");
  return Error::none();
}

Problem Problem::with_horizon(int N) const {
  Dimensions d = dims;
  d.N = N;
  d.lx.assign(static_cast<std::size_t>(std::max(N, 0)), dims.lx.empty() ? 0 : dims.lx[0]);
  d.lu.assign(static_cast<std::size_t>(std::max(N, 0)), dims.lu.empty() ? 0 : dims.lu[0]);
  d.j = std::clamp(dims.j, 1, std::max(N, 1));
  Problem p = *this;
  p.dims = d;
  if (!stages.empty()) p.stages.assign(static_cast<std::size_t>(std::max(N, 0)), stages[0]);
  return p;
}

}  // namespace lbmpc
