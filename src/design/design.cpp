// Spec -> Problem. The order follows the original design scripts (quadrotor.md): K from dlqr with
// the scaled R, Qtf from a Riccati equation, K_t from dlqr with the terminal-gain scale, the
// steady states, the terminal set, and the boxes as the per-stage constraints.
#include "lbmpc/design/design.hpp"

#include <chrono>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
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

// The tube of the nominal gain: for each row of a constraint set, the tightening sum_{l<k} of the
// support of (map (A + B K)^l W) along the row, for k = 0..kmax.
Eigen::MatrixXd tube_tightening(const Eigen::MatrixXd& rows, const Eigen::MatrixXd& map, const Eigen::MatrixXd& Acl,
                                const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, int kmax) {
  Eigen::MatrixXd t = Eigen::MatrixXd::Zero(rows.rows(), kmax + 1);
  Eigen::MatrixXd M = map;  // map (A + B K)^l
  for (int k = 1; k <= kmax; ++k) {
    for (Eigen::Index r = 0; r < rows.rows(); ++r)
      t(r, k) = t(r, k - 1) + box_support(M.transpose() * rows.row(r).transpose(), lo, hi);
    M = M * Acl;
  }
  return t;
}

// Everything the guaranteed terminal set of a given disturbance box needs.
struct TubeDesign {
  TrackingSystem sys;      // X, U tightened for stage j, disturbance (A + B K)^(j-1)
  Eigen::MatrixXd tx, tu;  // tightenings of the X and U rows, columns k = 0..j
};

TubeDesign tube_design(const DesignSpec& sp, const Eigen::MatrixXd& K, const TrackingSystem& base, double w_scale) {
  const Eigen::Index n = sp.A.rows();
  const int j = sp.terminal_stage;
  const Eigen::MatrixXd Acl = sp.A + sp.B * K;
  const Eigen::VectorXd lo = w_scale * sp.w_lower, hi = w_scale * sp.w_upper;
  TubeDesign t;
  t.tx = tube_tightening(sp.X.H, Eigen::MatrixXd::Identity(n, n), Acl, lo, hi, j);
  t.tu = tube_tightening(sp.U.H, K, Acl, lo, hi, j);
  t.sys = base;
  t.sys.w_lower = lo;
  t.sys.w_upper = hi;
  t.sys.X.h = sp.X.h - t.tx.col(j);
  t.sys.U.h = sp.U.h - t.tu.col(j - 1);
  Eigen::MatrixXd D = Eigen::MatrixXd::Identity(n, n);
  for (int l = 1; l < j; ++l) D = Acl * D;
  t.sys.disturbance_map = D;
  return t;
}

// Largest s in [0, 1] (to 1/128) for which the maximal set of s W converges; -1 when even s = 0
// fails.
double largest_disturbance_scale(const DesignSpec& sp, const Eigen::MatrixXd& K, const TrackingSystem& base) {
  auto converges = [&](double scale) {
    const TubeDesign t = tube_design(sp, K, base, scale);
    if (is_empty(t.sys.X) || is_empty(t.sys.U)) return false;
    MaximalSetSettings maximal = sp.maximal;
    maximal.minus_disturbance = true;  // as the design does: P ⊖ E_{j-1} must not be empty either
    const MaximalSetResult r = maximal_tracking_set(t.sys, maximal);
    return r.status == MaximalSetStatus::Converged && !is_empty(r.set);
  };
  if (!converges(0)) return -1;
  double lo = 0, hi = 1;
  for (int k = 0; k < 7; ++k) {
    const double mid = 0.5 * (lo + hi);
    (converges(mid) ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace

std::string design_report_to_json(const DesignReport& r) {
  using json = nlohmann::ordered_json;
  auto matrix = [](const Eigen::MatrixXd& M) {
    json rows = json::array();
    for (Eigen::Index i = 0; i < M.rows(); ++i) {
      json row = json::array();
      for (Eigen::Index k = 0; k < M.cols(); ++k) row.push_back(M(i, k));
      rows.push_back(std::move(row));
    }
    return rows;
  };
  auto vector = [](const Eigen::VectorXd& v) {
    json out = json::array();
    for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(v[i]);
    return out;
  };
  auto finite_or_null = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
  json doc;
  doc["format"] = "lbmpc-design-report";
  doc["version"] = 1;
  doc["terminal_set"] = std::string(to_string(r.method));
  doc["terminal_rows"] = r.terminal_rows;
  doc["invariant"] = r.guarantee.holds;
  doc["worst_violation"] = finite_or_null(r.guarantee.worst_violation);
  doc["worst_condition"] = std::string(to_string(r.guarantee.worst_condition));
  doc["worst_row"] = r.guarantee.holds ? json(nullptr) : json(r.guarantee.worst_row);
  doc["check_lps"] = r.guarantee.lps;
  if (r.method == TerminalSetMethod::Maximal) {
    doc["maximal_status"] = std::string(to_string(r.maximal_status));
    doc["maximal_steps"] = r.maximal_iterations;
    doc["maximal_lps"] = r.maximal_lps;
  }
  doc["K_spectral_radius"] = r.K_spectral_radius;
  doc["K_t_spectral_radius"] = r.K_t_spectral_radius;
  doc["K_residual"] = r.K_residual;
  doc["K_t_residual"] = r.K_t_residual;
  doc["Qtf_residual"] = r.Qtf_residual;
  doc["steady_state_residual"] = r.steady_state_residual;
  doc["terminal_law"] = {{"K_t", matrix(r.law.K_t)}, {"G", matrix(r.law.G)}, {"g", vector(r.law.g)}};
  doc["steady_states"] = {{"Lambda", matrix(r.steady.Lambda)}, {"Psi", matrix(r.steady.Psi)},
                          {"Lambda0", vector(r.steady.Lambda0)}, {"Psi0", vector(r.steady.Psi0)}};
  if (r.soft_rows > 0) {
    json soft = {{"rows", r.soft_rows}, {"l1", r.soft_l1}, {"l2", r.soft_l2}, {"l1_suggested", r.soft_l1_suggested}};
    if (r.soft_l1_suggested) {
      const SoftWeightSuggestion& g = r.soft_suggestion;
      soft["margin"] = g.margin;
      soft["p90_multiplier"] = g.p90_multiplier;
      soft["largest_multiplier"] = g.largest_multiplier;
      soft["exact_fraction"] = g.exact_fraction;
      soft["samples"] = g.samples;
      soft["feasible_samples"] = g.solved;
      soft["binding_samples"] = g.binding;
    }
    doc["soft"] = std::move(soft);
  }
  doc["check_seconds"] = r.guarantee_seconds;
  doc["seconds"] = r.seconds;
  return doc.dump(2);
}

std::string DesignReport::summary() const {
  std::string s;
  s += "K: spectral radius of A + B K " + fmt(K_spectral_radius) + ", DARE residual " + fmt(K_residual) + "\n";
  s += "Qtf: DARE residual " + fmt(Qtf_residual) + "\n";
  s += "K_t: spectral radius of A + B K_t " + fmt(K_t_spectral_radius) + ", DARE residual " + fmt(K_t_residual) + "\n";
  s += "steady states: theta dimension " + std::to_string(steady.Lambda.cols()) + ", residual " +
       fmt(steady_state_residual) + "\n";
  s += "terminal set: " + std::string(to_string(method)) + ", " + std::to_string(terminal_rows) + " rows";
  if (method == TerminalSetMethod::Maximal)
    s += ", " + std::string(to_string(maximal_status)) + " after " + std::to_string(maximal_iterations) +
         " steps of look-ahead, " + std::to_string(maximal_lps) + " LPs";
  s += "\ninvariant: " + std::string(guarantee.holds ? "yes" : "no");
  if (guarantee.holds)
    s += " (every QP of the loop stays feasible for any w in W and any learned model; " +
         std::to_string(guarantee.lps) + " LPs)";
  else
    s += " (worst violation " + fmt(guarantee.worst_violation) + ", " + std::string(to_string(guarantee.worst_condition)) +
         " at " + guarantee.worst_row + ")";
  if (soft_rows > 0) {
    s += "\nsoft: " + std::to_string(soft_rows) + " rows, l1 = " + fmt(soft_l1) + ", l2 = " + fmt(soft_l2);
    if (soft_l1_suggested)
      s += " (l1 = " + fmt(soft_suggestion.margin) + " x the 90th percentile " + fmt(soft_suggestion.p90_multiplier) +
           " of the largest multiplier over the " + std::to_string(soft_suggestion.binding) + " sampled QPs where a "
           "state or terminal row binds, of " + std::to_string(soft_suggestion.solved) + " feasible of " +
           std::to_string(soft_suggestion.samples) + "; largest " + fmt(soft_suggestion.largest_multiplier) +
           "; the penalty is exact on " + fmt(100 * soft_suggestion.exact_fraction) + " % of the feasible ones)";
  }
  s += "\ntime: " + fmt(seconds) + " s\n";
  if (!guarantee.holds)
    s += "warning: this terminal set gives no guarantee: a closed loop may turn infeasible even without "
         "disturbance; \"maximal\" builds one that does\n";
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

  TrackingSystem sys{sp.A, sp.B, sp.s, lqr_t.K, ss, sp.X, sp.U, sp.w_lower, sp.w_upper, sp.terminal_include_s, {}};
  rep.law.K_t = lqr_t.K;
  rep.law.G = ss.Psi - lqr_t.K * ss.Lambda;
  rep.law.g = ss.Psi0 - lqr_t.K * ss.Lambda0;
  Polytope terminal;
  rep.method = sp.terminal_set;
  const int j = sp.terminal_stage;
  Eigen::MatrixXd tx = Eigen::MatrixXd::Zero(sp.X.rows(), j + 1), tu = Eigen::MatrixXd::Zero(sp.U.rows(), j + 1);
  if (sp.terminal_set == TerminalSetMethod::OneStep) {
    terminal = one_step_tracking_set(sys, sp.maximal.polytope);
    if (is_empty(terminal)) throw InputError("terminal.set: the one-step terminal set is empty (W too large?)");
  } else {
    const TubeDesign tube = tube_design(sp, lqr.K, sys, 1.0);
    if (is_empty(tube.sys.X))
      throw InputError("constraints.disturbance: the state constraints tightened by the tube of W up to stage " +
                       std::to_string(j) + " are empty (W too large for constraints.state)");
    if (is_empty(tube.sys.U))
      throw InputError("constraints.disturbance: the input constraints tightened by K times the tube of W are empty "
                       "(W too large for constraints.input)");
    MaximalSetSettings maximal = sp.maximal;
    maximal.minus_disturbance = true;  // the terminal set is P ⊖ E_{j-1}, made irredundant once
    const MaximalSetResult r = maximal_tracking_set(tube.sys, maximal);
    rep.maximal_status = r.status;
    rep.maximal_iterations = r.iterations;
    rep.maximal_lps = r.lps;
    if (r.status == MaximalSetStatus::Empty) {
      const double scale = largest_disturbance_scale(sp, lqr.K, sys);
      std::string msg = "terminal.set: no disturbance-invariant terminal set exists for this W (" +
                        (r.iterations == 0 ? std::string("empty from the start: the steady states, tightened by where the "
                                                         "disturbance can push them, leave no room")
                                           : "the maximal set is empty after " + std::to_string(r.iterations) +
                                                 " steps of look-ahead") +
                        "); ";
      if (scale > 0)
        msg += "the largest scaling of constraints.disturbance with one is " + fmt(scale) +
               " (bisection); shrink W, raise terminal.stage (the tube shrinks the disturbance the set sees), or ask for "
               "\"one-step\", the paper's approximation without guarantee";
      else
        msg += "not even without disturbance: lower terminal.steady_state_margin or check that the steady states fit "
               "constraints.state and constraints.input";
      throw InputError(msg);
    }
    if (r.status != MaximalSetStatus::Converged)
      throw InputError("terminal.set: the maximal set ended " + std::string(to_string(r.status)) + " after " +
                       std::to_string(r.iterations) + " steps of look-ahead (" + std::to_string(r.set.rows()) +
                       " rows so far); raise terminal.max_iterations or terminal.steady_state_margin");
    terminal = r.set;
    if (is_empty(terminal)) throw InputError("terminal.set: the maximal set minus the disturbance is empty (W too large)");
    tx = tube.tx;
    tu = tube.tu;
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
  // Stage i constrains xb_{i+1}: X ⊖ R_{min(i, j-1)+1}, and u_i: U ⊖ K R_{min(i, j-1)} (zero
  // tightening for the one-step set, the paper's problem).
  for (int i = 0; i < sp.horizon; ++i) {
    StageConstraints& st = p.stages[static_cast<std::size_t>(i)];
    const int k = std::min(i, j - 1);
    st.Fx = sp.X.H;
    st.fx = sp.X.h - tx.col(k + 1);
    st.Fu = sp.U.H;
    st.fu = sp.U.h - tu.col(k);
  }
  p.terminal.F_xTheta = terminal.H.leftCols(n);
  p.terminal.F_theta = terminal.H.rightCols(m);
  p.terminal.f_xTheta = terminal.h;
  throw_if_error(p.validate());
  const auto t_check = std::chrono::steady_clock::now();
  PolytopeSettings check_tolerance;
  check_tolerance.tolerance = 1e-7;
  rep.guarantee = check_guarantee(p, rep.law, sp.w_lower, sp.w_upper, check_tolerance);
  rep.guarantee_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_check).count();
  if (sp.terminal_set == TerminalSetMethod::Maximal && !rep.guarantee.holds)
    throw InputError("terminal.set: the maximal set failed its own check (" + std::string(to_string(rep.guarantee.worst_condition)) +
                     " at " + rep.guarantee.worst_row + ", violation " + fmt(rep.guarantee.worst_violation) +
                     "); raise terminal.steady_state_margin");
  if (sp.soft) {
    // the rows the guarantee was checked for, softened: the check holds for them as hard rows
    const SoftDesign& soft = *sp.soft;
    double l1 = 0;
    if (soft.l1) {
      l1 = *soft.l1;
    } else {
      rep.soft_suggestion = suggest_soft_weight(p, soft.sampling);
      rep.soft_l1_suggested = true;
      l1 = rep.soft_suggestion.l1;
    }
    const Problem all = p.softened(l1, soft.l2);
    if (soft.state)
      for (std::size_t i = 0; i < p.stages.size(); ++i) p.stages[i].soft_x = all.stages[i].soft_x;
    if (soft.terminal) p.terminal.soft = all.terminal.soft;
    throw_if_error(p.validate());
    rep.soft_rows = p.soft_row_count();
    rep.soft_l1 = l1;
    rep.soft_l2 = soft.l2;
  }
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (report != nullptr) *report = rep;
  return p;
}

}  // namespace lbmpc::design
