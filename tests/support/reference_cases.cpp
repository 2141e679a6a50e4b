#include "support/reference_cases.hpp"

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>

#include "lbmpc/io.hpp"

namespace lbmpc::test {

namespace {
Eigen::VectorXd to_vector(const nlohmann::json& j) {
  Eigen::VectorXd v(j.size());
  for (std::size_t i = 0; i < j.size(); ++i) v[i] = j[i].get<double>();
  return v;
}
}  // namespace

std::vector<ReferenceCase> load_cases(const std::string& file_prefix) {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(LBMPC_TEST_DATA_DIR)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(file_prefix, 0) == 0 && e.path().extension() == ".json") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  std::vector<ReferenceCase> cases;
  for (const auto& f : files) {
    const auto doc = nlohmann::json::parse(read_text_file(f));
    ReferenceCase c;
    c.name = std::filesystem::path(f).stem().string();
    c.problem = problem_from_json(doc.at("problem").dump());
    c.step = step_from_json(doc.at("step").dump(), c.problem.dims);
    const auto& ex = doc.at("expected");
    c.status = ex.at("status").get<std::string>();
    if (c.status == "solved") {
      c.u0 = to_vector(ex.at("u0"));
      const auto& cj = ex.at("c");
      c.c.resize(c.problem.dims.m, static_cast<Eigen::Index>(cj.size()));
      for (std::size_t k = 0; k < cj.size(); ++k) c.c.col(static_cast<Eigen::Index>(k)) = to_vector(cj[k]);
      c.objective = ex.at("objective").get<double>();
      c.terminal_active = ex.value("terminal_active", 0);
      if (ex.contains("slack")) c.slack = to_vector(ex.at("slack"));
      c.penalty = ex.value("penalty", 0.0);
      c.hard_max_multiplier = ex.value("hard_max_multiplier", 0.0);
    }
    cases.push_back(std::move(c));
  }
  return cases;
}

std::vector<ReferenceCase> load_reference_cases(const std::string& prefix) { return load_cases("ref_" + prefix); }
std::vector<ReferenceCase> load_soft_cases(const std::string& prefix) { return load_cases("soft_" + prefix); }

double relative_difference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max(1.0, b.norm());
}

double max_constraint_violation(const Problem& p, const StepData& step, const Solution& sol) {
  const int N = p.dims.N;
  double worst = -1e300;
  for (int k = 0; k < N; ++k) {
    const auto& st = p.stages[k];
    if (st.Fu.rows()) worst = std::max(worst, (st.Fu * sol.u.col(k) - st.fu).maxCoeff());
    if (st.Fx.rows()) worst = std::max(worst, (st.Fx * sol.xb.col(k) - st.fx).maxCoeff());
  }
  const Eigen::VectorXd xbj = sol.xb.col(p.dims.j - 1);
  worst = std::max(worst, (p.terminal.F_xTheta * xbj + p.terminal.F_theta * sol.theta - p.terminal.f_xTheta).maxCoeff());
  (void)step;
  return worst;
}

namespace {
bool listed(const SoftRows& soft, int row) {
  return std::find(soft.rows.begin(), soft.rows.end(), row) != soft.rows.end();
}
}  // namespace

double max_hard_violation(const Problem& p, const Solution& sol) {
  double worst = -1e300;
  for (int k = 0; k < p.dims.N; ++k) {
    const auto& st = p.stages[k];
    if (st.Fu.rows()) worst = std::max(worst, (st.Fu * sol.u.col(k) - st.fu).maxCoeff());
    for (Eigen::Index r = 0; r < st.Fx.rows(); ++r)
      if (!listed(st.soft_x, static_cast<int>(r))) worst = std::max(worst, st.Fx.row(r).dot(sol.xb.col(k)) - st.fx[r]);
  }
  const Eigen::VectorXd row = p.terminal.F_xTheta * sol.xb.col(p.dims.j - 1) + p.terminal.F_theta * sol.theta -
                              p.terminal.f_xTheta;
  for (Eigen::Index r = 0; r < row.size(); ++r)
    if (!listed(p.terminal.soft, static_cast<int>(r))) worst = std::max(worst, row[r]);
  return worst;
}

Eigen::VectorXd soft_slacks(const Problem& p, const Solution& sol) {
  Eigen::VectorXd out(p.soft_row_count());
  int k = 0;
  for (int i = 0; i < p.dims.N; ++i) {
    const auto& st = p.stages[i];
    for (int r : st.soft_x.rows) out[k++] = std::max(0.0, st.Fx.row(r).dot(sol.xb.col(i)) - st.fx[r]);
  }
  const Eigen::VectorXd row = p.terminal.F_xTheta * sol.xb.col(p.dims.j - 1) + p.terminal.F_theta * sol.theta -
                              p.terminal.f_xTheta;
  for (int r : p.terminal.soft.rows) out[k++] = std::max(0.0, row[r]);
  return out;
}

Eigen::MatrixXd unconstrained_inputs(const Problem& p, const StepData& step) {
  // Condensed in u (independent of the solver's Riccati recursion): the learned trajectory is
  // xt = Phi + Gamma u, and the cost sum (u - u*)'R(u - u*) + (xt - x*)'Q(xt - x*) is minimised by
  // one dense Cholesky solve of (Rblk + Gamma' Qblk Gamma) u = Rblk u* + Gamma' Qblk (x* - Phi).
  const int n = p.dims.n, m = p.dims.m, N = p.dims.N;
  const Eigen::MatrixXd At = p.A + step.L, Bt = p.B + step.M;
  const Eigen::VectorXd tt = p.s + step.t;
  Eigen::MatrixXd ustar(m, N);
  if (step.has_ustar) {
    ustar = step.ustar;
  } else {
    const Eigen::MatrixXd pinv = Bt.completeOrthogonalDecomposition().pseudoInverse();
    for (int k = 0; k < N; ++k) ustar.col(k) = pinv * (step.xstar.col(k) - At * step.xstar.col(k) - tt);
  }
  Eigen::MatrixXd Gamma = Eigen::MatrixXd::Zero(n * N, m * N);
  Eigen::VectorXd Phi(n * N);
  Eigen::VectorXd x = step.x_hat;
  for (int k = 0; k < N; ++k) {  // row block k is xt_{k+1}
    x = At * x + tt;
    Phi.segment(k * n, n) = x;
    Gamma.block(k * n, k * m, n, m) = Bt;
    if (k > 0) Gamma.block(k * n, 0, n, k * m) = At * Gamma.block((k - 1) * n, 0, n, k * m);
  }
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m * N, m * N);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(m * N);
  Eigen::MatrixXd QG(n * N, m * N);
  for (int k = 0; k < N; ++k) {
    const Eigen::MatrixXd& Q = (k == N - 1) ? p.Qtf : p.Qt;
    QG.middleRows(k * n, n) = Q * Gamma.middleRows(k * n, n);
    rhs += QG.middleRows(k * n, n).transpose() * (step.xstar.col(k) - Phi.segment(k * n, n));
    H.block(k * m, k * m, m, m) += p.R;
    rhs.segment(k * m, m) += p.R * ustar.col(k);
  }
  H += Gamma.transpose() * QG;
  const Eigen::VectorXd u = H.llt().solve(rhs);
  return Eigen::Map<const Eigen::MatrixXd>(u.data(), m, N);
}

Problem random_loose_problem(int n, int m, int N, int j, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> normal;
  auto randn = [&](int r, int c) {
    Eigen::MatrixXd x(r, c);
    for (int i = 0; i < r; ++i)
      for (int k = 0; k < c; ++k) x(i, k) = normal(gen);
    return x;
  };
  // box rows on xb and u plus a few dense rows, all far away; terminal rows far away too
  const int lx = 2 * n + 1, lu = 2 * m + 1, lt = 2 * m + 2;
  Problem p = Problem::zeros(Dimensions::uniform(n, m, N, lx, lu, lt, j));
  Eigen::MatrixXd A = randn(n, n);
  A *= 0.95 / A.eigenvalues().cwiseAbs().maxCoeff();
  p.A = A;
  p.B = randn(n, m);
  p.s = 0.1 * randn(n, 1);
  // K from a few Riccati iterations (any gain works for the QP; this one is stabilising-ish)
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(n, n);
  for (int it = 0; it < 50; ++it) {
    const Eigen::MatrixXd S = Eigen::MatrixXd::Identity(m, m) + p.B.transpose() * P * p.B;
    const Eigen::MatrixXd K = -S.ldlt().solve(p.B.transpose() * P * A);
    P = Eigen::MatrixXd::Identity(n, n) + A.transpose() * P * (A + p.B * K);
    P = 0.5 * (P + P.transpose());
    p.K = K;
  }
  const Eigen::MatrixXd q = randn(n, n), r = randn(m, m), qf = randn(n, n);
  p.Qt = q * q.transpose() + Eigen::MatrixXd::Identity(n, n);
  p.Qtf = qf * qf.transpose() + Eigen::MatrixXd::Identity(n, n);
  p.R = r * r.transpose() + 0.5 * Eigen::MatrixXd::Identity(m, m);
  for (auto& st : p.stages) {
    st.Fx.topRows(n).setIdentity();
    st.Fx.middleRows(n, n) = -Eigen::MatrixXd::Identity(n, n);
    st.Fx.bottomRows(1) = randn(1, n);
    st.fx.setConstant(1e4);
    st.Fu.topRows(m).setIdentity();
    st.Fu.middleRows(m, m) = -Eigen::MatrixXd::Identity(m, m);
    st.Fu.bottomRows(1) = randn(1, m);
    st.fu.setConstant(1e4);
  }
  p.terminal.F_xTheta = randn(lt, n);
  p.terminal.F_theta = randn(lt, m);
  p.terminal.f_xTheta.setConstant(1e4);
  return p;
}

StepData random_step(const Problem& p, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> normal;
  StepData s = StepData::zeros(p.dims);
  for (int i = 0; i < p.dims.n; ++i) {
    s.x_hat[i] = normal(gen);
    s.t[i] = 0.01 * normal(gen);
    for (int k = 0; k < p.dims.n; ++k) s.L(i, k) = 0.02 * normal(gen);
    for (int k = 0; k < p.dims.m; ++k) s.M(i, k) = 0.02 * normal(gen);
    for (int k = 0; k < p.dims.N; ++k) s.xstar(i, k) = 0.5 * normal(gen);
  }
  return s;
}

}  // namespace lbmpc::test
