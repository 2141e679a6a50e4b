// GLPK behind DesignLp (src/detail/design_lp.hpp). GLPK aborts the process on misuse, so every
// input is checked before it is handed over; its terminal output is switched off once per process.
#include <glpk.h>

#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>

#include "detail/design_lp.hpp"

namespace lbmpc::detail {
namespace {

void silence_glpk() {
  static std::once_flag once;
  std::call_once(once, [] { glp_term_out(GLP_OFF); });
}

design::LpStatus status_of(glp_prob* lp) {
  switch (glp_get_status(lp)) {
    case GLP_OPT: return design::LpStatus::Optimal;
    case GLP_UNBND: return design::LpStatus::Unbounded;
    case GLP_NOFEAS: return design::LpStatus::Infeasible;
    default: return design::LpStatus::Failed;
  }
}

}  // namespace

DesignLp::DesignLp(const Eigen::MatrixXd& H, const Eigen::VectorXd& h) : n_(static_cast<int>(H.cols())) {
  if (H.rows() != h.size()) throw std::invalid_argument("DesignLp: H and h disagree in rows");
  if (!H.allFinite() || !h.allFinite()) throw std::invalid_argument("DesignLp: non-finite data");
  silence_glpk();
  lp_ = glp_create_prob();
  glp_set_obj_dir(lp_, GLP_MAX);
  const int m = static_cast<int>(H.rows());
  scale_.resize(static_cast<std::size_t>(m));
  rhs_.resize(static_cast<std::size_t>(m));
  if (n_ > 0) glp_add_cols(lp_, n_);
  for (int j = 1; j <= n_; ++j) glp_set_col_bnds(lp_, j, GLP_FR, 0.0, 0.0);
  if (m > 0) glp_add_rows(lp_, m);
  std::vector<int> ia{0}, ja{0};
  std::vector<double> ar{0.0};
  for (int i = 0; i < m; ++i) {
    const double norm = H.row(i).norm();
    const double sc = norm > 0 ? 1.0 / norm : 0.0;
    scale_[static_cast<std::size_t>(i)] = sc;
    // A zero row reads 0 <= h_i: kept as it is (infeasible when h_i < 0).
    rhs_[static_cast<std::size_t>(i)] = norm > 0 ? h[i] * sc : h[i];
    glp_set_row_bnds(lp_, i + 1, GLP_UP, 0.0, rhs_[static_cast<std::size_t>(i)]);
    for (int j = 0; j < n_; ++j)
      if (H(i, j) != 0.0) {
        ia.push_back(i + 1);
        ja.push_back(j + 1);
        ar.push_back(H(i, j) * sc);
      }
  }
  if (ia.size() > 1) glp_load_matrix(lp_, static_cast<int>(ia.size() - 1), ia.data(), ja.data(), ar.data());
}

DesignLp::~DesignLp() {
  if (lp_ != nullptr) glp_delete_prob(lp_);
}

void DesignLp::set_active(int i, bool active) {
  const auto k = static_cast<std::size_t>(i);
  if (active)
    glp_set_row_bnds(lp_, i + 1, GLP_UP, 0.0, rhs_[k]);
  else
    glp_set_row_bnds(lp_, i + 1, GLP_FR, 0.0, 0.0);
}

int DesignLp::add_row(const Eigen::VectorXd& a, double b) {
  if (a.size() != n_) throw std::invalid_argument("DesignLp: row has the wrong size");
  if (!a.allFinite() || !std::isfinite(b)) throw std::invalid_argument("DesignLp: non-finite row");
  const double norm = a.norm();
  const double sc = norm > 0 ? 1.0 / norm : 0.0;
  const int i = glp_add_rows(lp_, 1);
  scale_.push_back(sc);
  rhs_.push_back(norm > 0 ? b * sc : b);
  glp_set_row_bnds(lp_, i, GLP_UP, 0.0, rhs_.back());
  std::vector<int> ind{0};
  std::vector<double> val{0.0};
  for (int j = 0; j < n_; ++j)
    if (a[j] != 0.0) {
      ind.push_back(j + 1);
      val.push_back(a[j] * sc);
    }
  glp_set_mat_row(lp_, i, static_cast<int>(ind.size() - 1), ind.data(), val.data());
  return i - 1;
}

void DesignLp::set_rhs(int i, double rhs) {
  const auto k = static_cast<std::size_t>(i);
  rhs_[k] = scale_[k] > 0 ? rhs * scale_[k] : rhs;
  glp_set_row_bnds(lp_, i + 1, GLP_UP, 0.0, rhs_[k]);
}

LpResult DesignLp::maximise(const Eigen::VectorXd& c) {
  if (c.size() != n_) throw std::invalid_argument("DesignLp: objective has the wrong size");
  if (!c.allFinite()) throw std::invalid_argument("DesignLp: non-finite objective");
  LpResult result;
  // The objective is scaled to unit norm too, so GLPK's tolerances mean the same for every row.
  const double cnorm = c.norm();
  const double cs = cnorm > 0 ? 1.0 / cnorm : 1.0;
  for (int j = 0; j < n_; ++j) glp_set_obj_coef(lp_, j + 1, c[j] * cs);
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.presolve = GLP_OFF;  // presolve hides "unbounded" vs "infeasible" behind one error code
  int rc = glp_simplex(lp_, &parm);
  if (rc != 0 || status_of(lp_) == design::LpStatus::Failed) {
    // A singular or ill-conditioned warm basis: start again from the standard basis, dual simplex.
    glp_std_basis(lp_);
    parm.meth = GLP_DUALP;
    rc = glp_simplex(lp_, &parm);
  }
  if (rc != 0 || status_of(lp_) == design::LpStatus::Failed) {
    glp_std_basis(lp_);
    rc = glp_exact(lp_, &parm);
  }
  result.status = rc == 0 ? status_of(lp_) : design::LpStatus::Failed;
  if (result.status == design::LpStatus::Optimal) {
    result.x.resize(n_);
    for (int j = 0; j < n_; ++j) result.x[j] = glp_get_col_prim(lp_, j + 1);
    result.value = c.dot(result.x);
  }
  return result;
}

}  // namespace lbmpc::detail
