// The design spec's JSON reader (docs/design.md). Every defect is a one-line InputError naming
// the field by its JSON path; no nlohmann exception escapes. Unknown keys are ignored.
#include "lbmpc/design/spec.hpp"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "detail/checks.hpp"
#include "detail/json_fields.hpp"
#include "detail/json_values.hpp"
#include "lbmpc/design/lqr.hpp"
#include "lbmpc/io.hpp"

namespace lbmpc::design {
namespace {

using json = nlohmann::json;
using namespace detail::json_fields;
using namespace detail::json_values;

// A weight: a square matrix or a vector (its diagonal).
Eigen::MatrixXd read_weight(const json& v, const std::string& path, long size) {
  // a list of numbers, or (size > 1, so not a square matrix) that list as one row [[...]]
  const bool diagonal = v.is_array() && !v.empty() && (v[0].is_number() || (v.size() == 1 && size > 1 && v[0].is_array()));
  if (diagonal) return read_vector(v, path, size).asDiagonal();
  return read_matrix(v, path, size, size);
}

// {"lower": [...], "upper": [...]} (null entries: unbounded) or {"H": [[...]], "h": [...]}.
Polytope read_set(const json& v, const std::string& path, long dim) {
  require_object(v, path);
  const bool has_box = v.contains("lower") || v.contains("upper");
  const bool has_h = v.contains("H") || v.contains("h");
  if (has_box == has_h) fail(path + ": give either \"lower\" and \"upper\" or \"H\" and \"h\"");
  if (has_box) {
    const double inf = std::numeric_limits<double>::infinity();
    const Eigen::VectorXd lo = read_vector(require(v, "lower", path), child(path, "lower"), dim, -inf);
    const Eigen::VectorXd hi = read_vector(require(v, "upper", path), child(path, "upper"), dim, inf);
    for (Eigen::Index i = 0; i < lo.size(); ++i)
      if (lo[i] > hi[i]) fail(child(path, "lower") + "[" + std::to_string(i) + "]: above upper");
    return Polytope::box(lo, hi);
  }
  Polytope P;
  P.H = read_matrix(require(v, "H", path), child(path, "H"), -1, dim);
  P.h = read_vector(require(v, "h", path), child(path, "h"), P.H.rows());
  return P;
}

}  // namespace

std::string_view to_string(TerminalSetMethod method) {
  return method == TerminalSetMethod::Maximal ? "maximal" : "one-step";
}
std::optional<TerminalSetMethod> terminal_set_method_from_string(std::string_view name) {
  if (name == "one-step") return TerminalSetMethod::OneStep;
  if (name == "maximal") return TerminalSetMethod::Maximal;
  return std::nullopt;
}
std::string_view to_string(TerminalWeight weight) {
  return weight == TerminalWeight::ClosedLoopDare ? "closed-loop-dare" : "dare";
}
std::optional<TerminalWeight> terminal_weight_from_string(std::string_view name) {
  if (name == "dare") return TerminalWeight::Dare;
  if (name == "closed-loop-dare") return TerminalWeight::ClosedLoopDare;
  return std::nullopt;
}

Error DesignSpec::validate() const {
  const Eigen::Index n = A.rows(), m = B.cols();
  if (n < 1) return Error::dimensions("model.A: needs at least one state");
  if (m < 1) return Error::dimensions("model.B: needs at least one input");
  LBMPC_RETURN_IF_ERROR(detail::check_matrix("model.A", A, n, n));
  LBMPC_RETURN_IF_ERROR(detail::check_matrix("model.B", B, n, m));
  LBMPC_RETURN_IF_ERROR(detail::check_vector("model.s", s, n));
  if (C.cols() != n) return Error::dimensions("model.C: expected " + std::to_string(n) + " columns, got " + std::to_string(C.cols()));
  LBMPC_RETURN_IF_ERROR(detail::check_finite("model.C", C));
  LBMPC_RETURN_IF_ERROR(detail::check_matrix("weights.Q", Q, n, n));
  LBMPC_RETURN_IF_ERROR(detail::check_spd("weights.Q", Q, 1e-9));
  LBMPC_RETURN_IF_ERROR(detail::check_matrix("weights.R", R, m, m));
  LBMPC_RETURN_IF_ERROR(detail::check_spd("weights.R", R, 1e-9));
  if (Qt.size() != 0) {
    LBMPC_RETURN_IF_ERROR(detail::check_matrix("weights.Qt", Qt, n, n));
    LBMPC_RETURN_IF_ERROR(detail::check_spd("weights.Qt", Qt, 1e-9));
  }
  if (!(R_scale > 0) || !std::isfinite(R_scale)) return Error::value("weights.R_scale: must be a finite number > 0");
  if (!(terminal_gain_R_scale > 0) || !std::isfinite(terminal_gain_R_scale))
    return Error::value("weights.terminal_gain_R_scale: must be a finite number > 0");
  LBMPC_RETURN_IF_ERROR(X.validate("constraints.state"));
  LBMPC_RETURN_IF_ERROR(U.validate("constraints.input"));
  if (X.dim() != n) return Error::dimensions("constraints.state: expected dimension " + std::to_string(n));
  if (U.dim() != m) return Error::dimensions("constraints.input: expected dimension " + std::to_string(m));
  LBMPC_RETURN_IF_ERROR(detail::check_vector("constraints.disturbance.lower", w_lower, n));
  LBMPC_RETURN_IF_ERROR(detail::check_vector("constraints.disturbance.upper", w_upper, n));
  for (Eigen::Index i = 0; i < n; ++i)
    if (w_lower[i] > w_upper[i]) return Error::value("constraints.disturbance.lower[" + std::to_string(i) + "]: above upper");
  if (horizon < 1) return Error::value("horizon: must be >= 1");
  if (terminal_stage < 1 || terminal_stage > horizon)
    return Error::value("terminal.stage: must be in 1..N (N = " + std::to_string(horizon) + "), got " + std::to_string(terminal_stage));
  if (Error e = maximal.validate(); !e.ok()) return Error::settings("terminal." + e.message);
  if (soft) {
    if (!soft->state && !soft->terminal) return Error::value("soft: softens neither the state nor the terminal rows");
    if (soft->l1 && !(std::isfinite(*soft->l1) && *soft->l1 >= 0))
      return Error::value("soft.l1: must be a finite number >= 0 or \"auto\"");
    if (!(std::isfinite(soft->l2) && soft->l2 >= 0)) return Error::value("soft.l2: must be a finite number >= 0");
    if (soft->l1 && *soft->l1 == 0 && soft->l2 == 0)
      return Error::value("soft: l1 and l2 are both 0 (a soft row needs a weight)");
    LBMPC_RETURN_IF_ERROR(soft->sampling.validate());
  }
  if (theta_basis.size() != 0) {
    if (theta_basis.rows() != n + m || theta_basis.cols() < 1)
      return Error::dimensions("terminal.theta_basis: expected " + std::to_string(n + m) + " rows ([Lambda; Psi])");
    LBMPC_RETURN_IF_ERROR(detail::check_finite("terminal.theta_basis", theta_basis));
  }
  // Eigenvalues of a Jordan block at 1 (an integrator chain) come out perturbed by ~1e-8, so the
  // PBH test looks at every |lambda| >= 1 - 1e-6 with a rank tolerance to match.
  if (!is_stabilisable(A, B, 1e-6, 1e-7)) return Error::value("model: (A, B) is not stabilisable");
  return Error::none();
}

DesignSpec design_spec_from_json(const std::string& text) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {
    fail(std::string("spec: invalid JSON: ") + e.what());
  }
  require_object(root, "spec");
  if (const json* f = optional(root, "format"); f != nullptr && (!f->is_string() || *f != "lbmpc-design"))
    fail("format: expected \"lbmpc-design\"");
  if (const json* v = optional(root, "version"); v != nullptr && read_int(*v, "version", 0, 1000000) != 1)
    fail("version: only version 1 is known");
  DesignSpec spec;
  const json& model = require(root, "model", "spec");
  require_object(model, "model");
  spec.A = read_matrix(require(model, "A", "model"), "model.A", -1, -1);
  const long n = static_cast<long>(spec.A.rows());
  if (n < 1 || spec.A.cols() != n) fail("model.A: must be square with at least one row");
  spec.B = read_matrix(require(model, "B", "model"), "model.B", n, -1);
  const long m = static_cast<long>(spec.B.cols());
  if (m < 1) fail("model.B: needs at least one column");
  spec.s = optional(model, "s") != nullptr ? read_vector(model["s"], "model.s", n) : Eigen::VectorXd::Zero(n);
  spec.C = optional(model, "C") != nullptr ? read_matrix(model["C"], "model.C", -1, n) : Eigen::MatrixXd::Identity(n, n);

  const json& weights = require(root, "weights", "spec");
  require_object(weights, "weights");
  spec.Q = read_weight(require(weights, "Q", "weights"), "weights.Q", n);
  spec.R = read_weight(require(weights, "R", "weights"), "weights.R", m);
  if (const json* v = optional(weights, "R_scale")) spec.R_scale = read_number(*v, "weights.R_scale");
  if (const json* v = optional(weights, "terminal_gain_R_scale"))
    spec.terminal_gain_R_scale = read_number(*v, "weights.terminal_gain_R_scale");
  if (const json* v = optional(weights, "Qt")) spec.Qt = read_weight(*v, "weights.Qt", n);
  if (const json* v = optional(weights, "terminal_weight")) {
    const auto w = terminal_weight_from_string(read_string(*v, "weights.terminal_weight"));
    if (!w) fail("weights.terminal_weight: expected \"dare\" or \"closed-loop-dare\", got " + v->dump());
    spec.terminal_weight = *w;
  }

  const json& cons = require(root, "constraints", "spec");
  require_object(cons, "constraints");
  spec.X = read_set(require(cons, "state", "constraints"), "constraints.state", n);
  spec.U = read_set(require(cons, "input", "constraints"), "constraints.input", m);
  const json& dist = require(cons, "disturbance", "constraints");
  require_object(dist, "constraints.disturbance");
  spec.w_lower = read_vector(require(dist, "lower", "constraints.disturbance"), "constraints.disturbance.lower", n);
  spec.w_upper = read_vector(require(dist, "upper", "constraints.disturbance"), "constraints.disturbance.upper", n);

  if (const json* v = optional(root, "horizon")) spec.horizon = read_int(*v, "horizon", 1, 100000);
  if (const json* term = optional(root, "terminal")) {
    require_object(*term, "terminal");
    if (const json* v = optional(*term, "stage")) spec.terminal_stage = read_int(*v, "terminal.stage", 1, 100000);
    if (const json* v = optional(*term, "set")) {
      const auto method = terminal_set_method_from_string(read_string(*v, "terminal.set"));
      if (!method) fail("terminal.set: expected \"one-step\" or \"maximal\", got " + v->dump());
      spec.terminal_set = *method;
    }
    if (const json* v = optional(*term, "max_iterations"))
      spec.maximal.max_iterations = read_int(*v, "terminal.max_iterations", 1, 100000);
    if (const json* v = optional(*term, "steady_state_margin"))
      spec.maximal.steady_state_margin = read_number(*v, "terminal.steady_state_margin");
    if (const json* v = optional(*term, "include_s")) {
      if (!v->is_boolean()) fail(std::string("terminal.include_s: expected true or false, got ") + v->type_name());
      spec.terminal_include_s = v->get<bool>();
    }
    if (const json* v = optional(*term, "theta_basis")) {
      require_object(*v, "terminal.theta_basis");
      const Eigen::MatrixXd L = read_matrix(require(*v, "Lambda", "terminal.theta_basis"), "terminal.theta_basis.Lambda", n, -1);
      const Eigen::MatrixXd P = read_matrix(require(*v, "Psi", "terminal.theta_basis"), "terminal.theta_basis.Psi", m, L.cols());
      spec.theta_basis.resize(n + m, L.cols());
      spec.theta_basis << L, P;
    }
  }
  if (const json* soft = optional(root, "soft")) {
    // true (the defaults), false (none), or an object
    if (soft->is_boolean()) {
      if (soft->get<bool>()) spec.soft = SoftDesign{};
    } else {
      require_object(*soft, "soft");
      SoftDesign d;
      const auto flag = [&](const char* key, bool& out) {
        if (const json* v = optional(*soft, key)) {
          if (!v->is_boolean()) fail(std::string("soft.") + key + ": expected true or false, got " + v->type_name());
          out = v->get<bool>();
        }
      };
      flag("state", d.state);
      flag("terminal", d.terminal);
      if (const json* v = optional(*soft, "l1")) {
        if (v->is_string()) {
          if (v->get<std::string>() != "auto") fail("soft.l1: expected a number or \"auto\", got " + v->dump());
        } else {
          d.l1 = read_number(*v, "soft.l1");
        }
      }
      if (const json* v = optional(*soft, "l2")) d.l2 = read_number(*v, "soft.l2");
      if (const json* v = optional(*soft, "samples")) d.sampling.samples = read_int(*v, "soft.samples", 1, 10000000);
      if (const json* v = optional(*soft, "margin")) d.sampling.margin = read_number(*v, "soft.margin");
      if (const json* v = optional(*soft, "seed")) d.sampling.seed = static_cast<unsigned>(read_int(*v, "soft.seed", 0, 2147483647));
      spec.soft = d;
    }
  }
  throw_if_error(spec.validate());
  return spec;
}

DesignSpec read_design_spec_file(const std::string& path) {
  const std::string text = read_text_file(path);
  try {
    return design_spec_from_json(text);
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
}

}  // namespace lbmpc::design
