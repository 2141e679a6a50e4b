#include "lbmpc/settings.hpp"

#include <cmath>
#include <string>

namespace lbmpc {
namespace {
bool positive_finite(double v) { return std::isfinite(v) && v > 0; }
}  // namespace

const char* IpmSettings::first_invalid() const noexcept {
  if (max_iterations < 1) return "settings.max_iterations: must be >= 1";
  if (!(std::isfinite(time_limit_us) && time_limit_us >= 0)) return "settings.time_limit_us: must be finite and >= 0";
  if (!positive_finite(eps_dual)) return "settings.eps_dual: must be finite and > 0";
  if (!positive_finite(eps_primal)) return "settings.eps_primal: must be finite and > 0";
  if (!positive_finite(eps_mu)) return "settings.eps_mu: must be finite and > 0";
  if (!positive_finite(eps_mu_acceptable)) return "settings.eps_mu_acceptable: must be finite and > 0";
  if (!(step_fraction >= 0.9 && step_fraction < 1.0)) return "settings.step_fraction: must be in [0.9, 1)";
  if (!(std::isfinite(regularization) && regularization >= 0 && regularization < 1e-2))
    return "settings.regularization: must be in [0, 1e-2)";
  if (!(std::isfinite(warm_start_margin) && warm_start_margin > 0))
    return "settings.warm_start_margin: must be finite and > 0";
  if (!positive_finite(eps_infeasible)) return "settings.eps_infeasible: must be finite and > 0";
  return nullptr;
}

Error IpmSettings::validate() const {
  const char* invalid = first_invalid();
  return invalid ? Error::settings(invalid) : Error::none();
}

IpmSettings IpmSettings::single_precision() {
  IpmSettings s;
  s.eps_dual = 1e-5;
  s.eps_primal = 1e-5;
  s.eps_mu = 1e-7;
  s.regularization = 1e-7;
  s.eps_infeasible = 1e-4;
  s.polish = false;
  s.early_polish = false;
  return s;
}

Error ActiveSetSettings::validate() const {
  if (max_iterations < 1) return Error::settings("settings.max_iterations: must be >= 1");
  if (!(std::isfinite(time_limit_us) && time_limit_us >= 0))
    return Error::settings("settings.time_limit_us: must be finite and >= 0");
  if (!positive_finite(eps_primal)) return Error::settings("settings.eps_primal: must be finite and > 0");
  if (!positive_finite(eps_dual)) return Error::settings("settings.eps_dual: must be finite and > 0");
  if (!(std::isfinite(theta_regularization) && theta_regularization > 0 && theta_regularization <= 1))
    return Error::settings("settings.theta_regularization: must be in (0, 1]");
  if (max_theta_rounds < 1) return Error::settings("settings.max_theta_rounds: must be >= 1");
  return Error::none();
}

Error AutoSettings::validate() const {
  if (max_riccati_changes < 0) return Error::settings("settings.max_riccati_changes: must be >= 0");
  if (max_riccati_working_set < 1) return Error::settings("settings.max_riccati_working_set: must be >= 1");
  if (riccati_batch_rows < 0) return Error::settings("settings.riccati_batch_rows: must be >= 0");
  if (!(std::isfinite(row_tolerance) && row_tolerance >= 0 && row_tolerance <= 1e-3))
    return Error::settings("settings.row_tolerance: must be in [0, 1e-3]");
  if (constrained != AutoConstrained::Calibrate && constrained != AutoConstrained::SparseIpm &&
      constrained != AutoConstrained::DenseActiveSet)
    return Error::settings("settings.constrained: unknown value");
  if (!(std::isfinite(dense_preference) && dense_preference > 0 && dense_preference <= 10))
    return Error::settings("settings.dense_preference: must be in (0, 10]");
  if (calibration_solves < 1 || calibration_solves > 100)
    return Error::settings("settings.calibration_solves: must be in [1, 100]");
  if (max_dense_variables < 0) return Error::settings("settings.max_dense_variables: must be >= 0");
  return Error::none();
}

}  // namespace lbmpc
