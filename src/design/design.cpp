// Spec -> Problem. The order follows the original design scripts (quadrotor.md): K from dlqr with
// the scaled R, Qtf from a Riccati equation, K_t from dlqr with the terminal-gain scale, the
// steady states, the terminal set, and the boxes as the per-stage constraints.
#include "lbmpc/design/design.hpp"

#include <chrono>
#include <cstdio>
#include <string>

namespace lbmpc::design {
namespace {

std::string fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

LqrResult lqr_or_throw(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                       const Eigen::MatrixXd& R, const std::string& what) {
  LqrResult r = dlqr(A, B, Q, R);
  if (r.status != DareStatus::Solved)
    throw InputError(what + ": no stabilising Riccati solution (" + std::string(to_string(r.status)) +
                     ", residual " + fmt(r.residual) + "); check that (A, B) is stabilisable and Q, R are SPD");
  return r;
}

}  // namespace

std::string DesignReport::summary() const {
  std::string s;
  s += "K: spectral radius of A + B K " + fmt(K_spectral_radius) + ", DARE residual " + fmt(K_residual) + "\n";
  s += "Qtf: DARE residual " + fmt(Qtf_residual) + "\n";
  s += "K_t: spectral radius of A + B K_t " + fmt(K_t_spectral_radius) + ", DARE residual " + fmt(K_t_residual) + "\n";
  s += "steady states: theta dimension " + std::to_string(steady.Lambda.cols()) + ", residual " +
       fmt(steady_state_residual) + "\n";
  s += "terminal set: " + std::string(to_string(method)) + ", " + std::to_string(terminal_rows) + " rows";
  if (method == TerminalSetMethod::Maximal)
    s += ", " + std::string(to_string(maximal_status)) + " after " + std::to_string(maximal_iterations) + " iterations";
  s += "\ntime: " + fmt(seconds) + " s\n";
  return s;
}

Problem design_problem(const DesignSpec& spec, int N, DesignReport* report) {
  const auto t0 = std::chrono::steady_clock::now();
  DesignSpec sp = spec;
  if (N > 0) sp.horizon = N;
  if (sp.terminal_stage > sp.horizon)
    throw InputError("terminal.stage: " + std::to_string(sp.terminal_stage) + " exceeds the horizon N = " +
                     std::to_string(sp.horizon));
  throw_if_error(sp.validate());
  DesignReport rep;
  const Eigen::Index n = sp.A.rows(), m = sp.B.cols();
  const Eigen::MatrixXd R_stage = sp.R_scale * sp.R;

  const LqrResult lqr = lqr_or_throw(sp.A, sp.B, sp.Q, R_stage, "weights");
  rep.K_spectral_radius = lqr.spectral_radius;
  rep.K_residual = lqr.residual;
  Eigen::MatrixXd Qtf;
  if (sp.terminal_weight == TerminalWeight::Dare) {
    Qtf = lqr.P;
    rep.Qtf_residual = lqr.residual;
  } else {
    const DareResult d = solve_dare(sp.A + sp.B * lqr.K, sp.B, sp.Q, R_stage);
    if (d.status != DareStatus::Solved)
      throw InputError("weights.terminal_weight: the closed-loop Riccati equation has no solution (" +
                       std::string(to_string(d.status)) + ")");
    Qtf = d.P;
    rep.Qtf_residual = d.residual;
  }
  const LqrResult lqr_t = lqr_or_throw(sp.A, sp.B, sp.Q, sp.terminal_gain_R_scale * sp.R, "weights.terminal_gain_R_scale");
  rep.K_t_spectral_radius = lqr_t.spectral_radius;
  rep.K_t_residual = lqr_t.residual;

  SteadyState ss = steady_state_parameterisation(sp.A, sp.B, sp.s, sp.C);
  if (ss.Lambda.cols() != m)
    throw InputError("model.C: the steady states have " + std::to_string(ss.Lambda.cols()) +
                     " degrees of freedom; the problem needs theta of dimension m = " + std::to_string(m) +
                     " (give as many outputs as inputs)");
  if (sp.theta_basis.size() != 0) {
    if (sp.theta_basis.cols() != m)
      throw InputError("terminal.theta_basis: expected " + std::to_string(m) + " columns");
    SteadyState given = ss;
    given.Lambda = sp.theta_basis.topRows(n);
    given.Psi = sp.theta_basis.bottomRows(m);
    // It must span the same null space: a full-rank d x d T with [Lambda; Psi] = V T.
    Eigen::MatrixXd V(n + m, m);
    V << ss.Lambda, ss.Psi;
    const Eigen::MatrixXd T = V.colPivHouseholderQr().solve(sp.theta_basis);
    const double fit = (V * T - sp.theta_basis).cwiseAbs().maxCoeff();
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(T);
    const Eigen::VectorXd sv = svd.singularValues();
    if (fit > 1e-9 * std::max(1.0, sp.theta_basis.cwiseAbs().maxCoeff()) || sv[sv.size() - 1] <= 1e-9 * sv[0])
      throw InputError("terminal.theta_basis: does not span the null space of [A - I, B; C, 0] (fit error " +
                       fmt(fit) + ")");
    ss = given;
  }
  rep.steady = ss;
  rep.steady_state_residual = steady_state_residual(sp.A, sp.B, sp.s, ss);

  TrackingSystem sys{sp.A, sp.B, sp.s, lqr_t.K, ss, sp.X, sp.U, sp.w_lower, sp.w_upper, sp.terminal_include_s};
  Polytope terminal;
  rep.method = sp.terminal_set;
  if (sp.terminal_set == TerminalSetMethod::OneStep) {
    terminal = one_step_tracking_set(sys, sp.maximal.polytope);
    if (is_empty(terminal)) throw InputError("terminal.set: the one-step terminal set is empty (W too large?)");
  } else {
    const MaximalSetResult r = maximal_tracking_set(sys, sp.maximal);
    rep.maximal_status = r.status;
    rep.maximal_iterations = r.iterations;
    if (r.status != MaximalSetStatus::Converged)
      throw InputError("terminal.set: the maximal set iteration ended " + std::string(to_string(r.status)) + " after " +
                       std::to_string(r.iterations) + " iterations (last iterate " + std::to_string(r.set.rows()) +
                       " rows); raise terminal.max_iterations or terminal.steady_state_margin, or use \"one-step\"");
    terminal = r.set;
  }
  rep.terminal_rows = terminal.rows();

  Dimensions dims = Dimensions::uniform(static_cast<int>(n), static_cast<int>(m), sp.horizon, sp.X.rows(), sp.U.rows(),
                                        terminal.rows(), sp.terminal_stage);
  Problem p = Problem::zeros(dims);
  p.A = sp.A;
  p.B = sp.B;
  p.s = sp.s;
  p.K = lqr.K;
  p.Qt = sp.Qt.size() != 0 ? sp.Qt : sp.Q;
  p.Qtf = 0.5 * (Qtf + Qtf.transpose());
  p.R = R_stage;
  for (StageConstraints& st : p.stages) {
    st.Fx = sp.X.H;
    st.fx = sp.X.h;
    st.Fu = sp.U.H;
    st.fu = sp.U.h;
  }
  p.terminal.F_xTheta = terminal.H.leftCols(n);
  p.terminal.F_theta = terminal.H.rightCols(m);
  p.terminal.f_xTheta = terminal.h;
  throw_if_error(p.validate());
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (report != nullptr) *report = rep;
  return p;
}

}  // namespace lbmpc::design
