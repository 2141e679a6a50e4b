// The recursive-feasibility conditions of guarantee.hpp, one LP per row. Every violation is taken
// on rows scaled to unit norm, so it is a distance in the units of the row's variables.
#include "lbmpc/design/guarantee.hpp"

#include <cmath>
#include <limits>
#include <algorithm>
#include <string>
#include <vector>

#include "detail/checks.hpp"
#include "detail/row_lp.hpp"

namespace lbmpc::design {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

class Tally {
 public:
  explicit Tally(GuaranteeCheck& out) : out_(out) { out_.worst_violation = -kInf; }
  // Records (value - rhs) / norm for one row.
  void add(double excess, GuaranteeCondition cond, const std::string& row) {
    if (excess > out_.worst_violation) {
      out_.worst_violation = excess;
      out_.worst_condition = cond;
      out_.worst_row = row;
    }
  }
  // Maximises a'v over the LP and records the row; `offset` is added to the optimum.
  void maximise(const Polytope& P, const Eigen::VectorXd& a, double offset, double rhs, GuaranteeCondition cond,
                const std::string& row) {
    const double norm = a.norm();
    ++out_.lps;
    if (norm == 0) {
      add(offset - rhs, cond, row);
      return;
    }
    const LpResult r = detail::maximise_over_rows(P.H, P.h, a);
    if (r.status == LpStatus::Unbounded) return add(kInf, cond, row);
    if (r.status == LpStatus::Infeasible) return;  // an empty inner set is contained in anything
    if (r.status != LpStatus::Optimal) throw std::runtime_error("check_guarantee: LP failed at " + row);
    add((r.value + offset - rhs) / norm, cond, row);
  }

 private:
  GuaranteeCheck& out_;
};

bool same_rows(const Eigen::MatrixXd& A, const Eigen::VectorXd& a, const Eigen::MatrixXd& B, const Eigen::VectorXd& b) {
  return A.rows() == B.rows() && A.cols() == B.cols() && A == B && a == b;
}

}  // namespace

std::string_view to_string(GuaranteeCondition condition) {
  switch (condition) {
    case GuaranteeCondition::None: return "none";
    case GuaranteeCondition::EmptyTerminalSet: return "empty_terminal_set";
    case GuaranteeCondition::TerminalInvariance: return "terminal_invariance";
    case GuaranteeCondition::NominalInvariance: return "nominal_invariance";
    case GuaranteeCondition::TerminalInputs: return "terminal_inputs";
    case GuaranteeCondition::TerminalStates: return "terminal_states";
    case GuaranteeCondition::StateTube: return "state_tube";
    case GuaranteeCondition::InputTube: return "input_tube";
  }
  return "none";
}

GuaranteeCheck check_guarantee(const Problem& p, const TerminalLaw& law, const Eigen::VectorXd& w_lower,
                               const Eigen::VectorXd& w_upper, const PolytopeSettings& settings) {
  throw_if_error(p.validate());
  throw_if_error(settings.validate());
  const int n = p.dims.n, m = p.dims.m, N = p.dims.N, j = p.dims.j;
  throw_if_error(detail::check_matrix("law.K_t", law.K_t, m, n));
  throw_if_error(detail::check_matrix("law.G", law.G, m, m));
  throw_if_error(detail::check_vector("law.g", law.g, m));
  throw_if_error(detail::check_vector("w_lower", w_lower, n));
  throw_if_error(detail::check_vector("w_upper", w_upper, n));
  for (int i = 0; i < n; ++i)
    if (w_lower[i] > w_upper[i]) throw InputError("w_lower[" + std::to_string(i) + "]: above w_upper");

  GuaranteeCheck out;
  Tally tally(out);
  const Eigen::MatrixXd Acl = p.A + p.B * p.K;      // the error's dynamics inside the horizon
  const Eigen::MatrixXd Acl_t = p.A + p.B * law.K_t;  // the terminal law's
  Eigen::MatrixXd Ej = Eigen::MatrixXd::Identity(n, n);  // (A + B K)^(j-1)
  for (int l = 1; l < j; ++l) Ej = Acl * Ej;

  // T in z = (x, theta).
  Eigen::MatrixXd TH(p.dims.lt, n + m);
  TH << p.terminal.F_xTheta, p.terminal.F_theta;
  const Eigen::VectorXd& Th = p.terminal.f_xTheta;
  const Polytope T = normalized(Polytope{TH, Th});
  ++out.lps;
  if (detail::maximise_over_rows(T.H, T.h, Eigen::VectorXd::Zero(n + m)).status == LpStatus::Infeasible) {
    out.holds = false;
    out.worst_violation = kInf;
    out.worst_condition = GuaranteeCondition::EmptyTerminalSet;
    out.worst_row = "terminal set";
    return out;
  }
  Eigen::MatrixXd Az = Eigen::MatrixXd::Zero(n + m, n + m);
  Az.topLeftCorner(n, n) = Acl_t;
  Az.topRightCorner(n, m) = p.B * law.G;
  Az.bottomRightCorner(m, m).setIdentity();
  Eigen::VectorXd bz = Eigen::VectorXd::Zero(n + m);
  bz.head(n) = p.B * law.g + p.s;

  // Terminal and nominal invariance: one LP per row of T gives both. The LPs share T, so each
  // starts from the previous one's optimal vertex; the rows are visited in an order where each
  // objective is the nearest (by angle) to the one before, which keeps those starts close.
  std::vector<int> order;
  {
    Eigen::MatrixXd dirs(p.dims.lt, n + m);
    for (int r = 0; r < p.dims.lt; ++r) {
      const Eigen::VectorXd v = Az.transpose() * TH.row(r).transpose();
      dirs.row(r) = v.transpose() / std::max(v.norm(), 1e-300);
    }
    std::vector<bool> used(static_cast<std::size_t>(p.dims.lt), false);
    int cur = 0;
    for (int k = 0; k < p.dims.lt; ++k) {
      order.push_back(cur);
      used[static_cast<std::size_t>(cur)] = true;
      const Eigen::VectorXd score = dirs * dirs.row(cur).transpose();
      int next = -1;
      for (int r = 0; r < p.dims.lt; ++r)
        if (!used[static_cast<std::size_t>(r)] && (next < 0 || score[r] > score[next])) next = r;
      if (next < 0) break;
      cur = next;
    }
  }
  detail::LpWarmStart warm;
  for (int r : order) {
    const Eigen::VectorXd a = TH.row(r).transpose();
    const Eigen::VectorXd aAz = Az.transpose() * a;
    const double norm = a.norm();
    if (norm == 0) continue;
    ++out.lps;
    const LpResult res = detail::maximise_warm(T.H, T.h, aAz, warm);
    const std::string row = "terminal row " + std::to_string(r);
    if (res.status == LpStatus::Unbounded) {
      tally.add(kInf, GuaranteeCondition::NominalInvariance, row);
      continue;
    }
    if (res.status != LpStatus::Optimal) throw std::runtime_error("check_guarantee: LP failed at " + row);
    const double nominal = res.value + a.dot(bz) - Th[r];
    const double tube = box_support(Ej.transpose() * (Acl_t.transpose() * a.head(n)), w_lower, w_upper);
    tally.add(nominal / norm, GuaranteeCondition::NominalInvariance, row);
    tally.add((nominal + tube) / norm, GuaranteeCondition::TerminalInvariance, row);
  }

  // Terminal inputs and states; identical consecutive stages are checked once.
  for (int i = std::max(j - 1, 0); i < N; ++i) {
    const StageConstraints& st = p.stages[static_cast<std::size_t>(i)];
    const bool first = i == j - 1;
    if (i > j - 1 && i > j) {
      const StageConstraints& prev = p.stages[static_cast<std::size_t>(i - 1)];
      if (same_rows(st.Fx, st.fx, prev.Fx, prev.fx) && same_rows(st.Fu, st.fu, prev.Fu, prev.fu)) continue;
    }
    for (Eigen::Index r = 0; r < st.Fu.rows(); ++r) {
      const Eigen::VectorXd gr = st.Fu.row(r).transpose();
      Eigen::VectorXd c(n + m);
      c << law.K_t.transpose() * gr, law.G.transpose() * gr;
      // The law's input rows, with the row's own norm as the unit (the input's units).
      const double norm = gr.norm();
      if (norm == 0) continue;
      const double tube = first ? box_support(Ej.transpose() * (law.K_t.transpose() * gr), w_lower, w_upper) : 0.0;
      ++out.lps;
 const LpResult res = detail::maximise_warm(T.H, T.h, c, warm);
      const std::string row = "Fu[" + std::to_string(i) + "] row " + std::to_string(r);
      if (res.status == LpStatus::Unbounded) {
        tally.add(kInf, GuaranteeCondition::TerminalInputs, row);
        continue;
      }
      if (res.status != LpStatus::Optimal) throw std::runtime_error("check_guarantee: LP failed at " + row);
      tally.add((res.value + gr.dot(law.g) + tube - st.fu[r]) / norm, GuaranteeCondition::TerminalInputs, row);
    }
    for (Eigen::Index r = 0; r < st.Fx.rows(); ++r) {
      Eigen::VectorXd c = Eigen::VectorXd::Zero(n + m);
      c.head(n) = st.Fx.row(r).transpose();
      tally.maximise(T, c, 0.0, st.fx[r], GuaranteeCondition::TerminalStates,
                     "Fx[" + std::to_string(i) + "] row " + std::to_string(r));
    }
  }

  // The tube before the terminal stage.
  Eigen::MatrixXd Ai = Eigen::MatrixXd::Identity(n, n);  // (A + B K)^i
  for (int i = 0; i + 1 < j; ++i) {
    const StageConstraints& st = p.stages[static_cast<std::size_t>(i)];
    const StageConstraints& next = p.stages[static_cast<std::size_t>(i + 1)];
    const Eigen::MatrixXd Ai1 = Acl * Ai;
    const Polytope X_next = normalized(Polytope{next.Fx, next.fx});
    for (Eigen::Index r = 0; r < st.Fx.rows(); ++r) {
      const Eigen::VectorXd F = st.Fx.row(r).transpose();
      tally.maximise(X_next, F, box_support(Ai1.transpose() * F, w_lower, w_upper), st.fx[r],
                     GuaranteeCondition::StateTube, "Fx[" + std::to_string(i) + "] row " + std::to_string(r));
    }
    const Polytope U_next = normalized(Polytope{next.Fu, next.fu});
    const Eigen::MatrixXd KAi = p.K * Ai;
    for (Eigen::Index r = 0; r < st.Fu.rows(); ++r) {
      const Eigen::VectorXd G = st.Fu.row(r).transpose();
      tally.maximise(U_next, G, box_support(KAi.transpose() * G, w_lower, w_upper), st.fu[r],
                     GuaranteeCondition::InputTube, "Fu[" + std::to_string(i) + "] row " + std::to_string(r));
    }
    Ai = Ai1;
  }
  if (out.worst_violation == -kInf) out.worst_violation = 0;
  out.holds = out.worst_violation <= settings.tolerance;
  if (out.holds) {
    out.worst_condition = GuaranteeCondition::None;
  }
  return out;
}

}  // namespace lbmpc::design
