#include "lbmpc/problem.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "detail/checks.hpp"

namespace lbmpc {
using detail::check_matrix;
using detail::check_spd;
using detail::check_vector;

namespace {

// The soft rows of a block of `count` rows: indices in range and increasing, one pair of finite,
// non-negative weights per row, not both zero; for the terminal set (`terminal_rows` given) no row
// on theta alone.
Error check_soft_rows(const std::string& field, const SoftRows& soft, int count,
                      const Eigen::MatrixXd* terminal_rows = nullptr) {
  const int rows = soft.size();
  if (soft.l1.size() != rows)
    return Error::dimensions(field + ".l1: expected " + std::to_string(rows) + " entries (one per soft row), got " +
                             std::to_string(soft.l1.size()));
  if (soft.l2.size() != rows)
    return Error::dimensions(field + ".l2: expected " + std::to_string(rows) + " entries (one per soft row), got " +
                             std::to_string(soft.l2.size()));
  for (int k = 0; k < rows; ++k) {
    const std::string at = "[" + std::to_string(k) + "]";
    const int r = soft.rows[static_cast<std::size_t>(k)];
    if (r < 0 || r >= count)
      return Error::dimensions(field + ".rows" + at + ": row " + std::to_string(r) + " out of range 0.." +
                               std::to_string(count - 1) + " (the block has " + std::to_string(count) + " rows)");
    if (k > 0 && r <= soft.rows[static_cast<std::size_t>(k - 1)])
      return Error::value(field + ".rows" + at + ": rows must be strictly increasing, got " + std::to_string(r) +
                          " after " + std::to_string(soft.rows[static_cast<std::size_t>(k - 1)]));
    const double l1 = soft.l1[k], l2 = soft.l2[k];
    if (!std::isfinite(l1)) return Error::value(field + ".l1" + at + ": not a finite number");
    if (!std::isfinite(l2)) return Error::value(field + ".l2" + at + ": not a finite number");
    if (l1 < 0) return Error::value(field + ".l1" + at + ": must be >= 0, got " + std::to_string(l1));
    if (l2 < 0) return Error::value(field + ".l2" + at + ": must be >= 0, got " + std::to_string(l2));
    if (l1 == 0 && l2 == 0)
      return Error::value(field + at + ": row " + std::to_string(r) +
                          " has both weights 0 (a soft row needs l1 > 0 or l2 > 0; leave it out to keep it hard)");
    if (terminal_rows && terminal_rows->row(r).cwiseAbs().maxCoeff() == 0)
      return Error::value(field + ".rows" + at + ": terminal row " + std::to_string(r) +
                          " acts on theta alone (its F_xTheta row is zero) and stays hard");
  }
  return Error::none();
}

}  // namespace

SoftRows SoftRows::all(int count, double l1, double l2) {
  SoftRows soft;
  soft.rows.resize(static_cast<std::size_t>(std::max(count, 0)));
  std::iota(soft.rows.begin(), soft.rows.end(), 0);
  soft.l1 = Eigen::VectorXd::Constant(std::max(count, 0), l1);
  soft.l2 = Eigen::VectorXd::Constant(std::max(count, 0), l2);
  return soft;
}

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
  for (int i = 0; i < dims.N; ++i)
    LBMPC_RETURN_IF_ERROR(check_soft_rows("stages[" + std::to_string(i) + "].soft_x", stages[i].soft_x, dims.lx[i]));
  return check_soft_rows("terminal.soft", terminal.soft, dims.lt, &terminal.F_xTheta);
}

int Problem::soft_row_count() const noexcept {
  int count = terminal.soft.size();
  for (const StageConstraints& st : stages) count += st.soft_x.size();
  return count;
}

Problem Problem::softened(double l1, double l2) const {
  Problem p = *this;
  for (StageConstraints& st : p.stages) st.soft_x = SoftRows::all(static_cast<int>(st.Fx.rows()), l1, l2);
  SoftRows& soft = p.terminal.soft;
  soft = SoftRows{};
  for (Eigen::Index r = 0; r < p.terminal.F_xTheta.rows(); ++r)
    if (p.terminal.F_xTheta.row(r).cwiseAbs().maxCoeff() > 0) soft.rows.push_back(static_cast<int>(r));
  soft.l1 = Eigen::VectorXd::Constant(soft.size(), l1);
  soft.l2 = Eigen::VectorXd::Constant(soft.size(), l2);
  return p;
}

Problem Problem::hardened() const {
  Problem p = *this;
  for (StageConstraints& st : p.stages) st.soft_x = SoftRows{};
  p.terminal.soft = SoftRows{};
  return p;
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
