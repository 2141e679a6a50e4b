#include "lbmpc/settings.hpp"

#include <cmath>
#include <string>

namespace lbmpc {
namespace {
bool positive_finite(double v) { return std::isfinite(v) && v > 0; }
}  // namespace

Error IpmSettings::validate() const {
  if (max_iterations < 1) return Error::settings("settings.max_iterations: must be >= 1");
  if (!(std::isfinite(time_limit_us) && time_limit_us >= 0))
    return Error::settings("settings.time_limit_us: must be finite and >= 0");
  if (!positive_finite(eps_dual)) return Error::settings("settings.eps_dual: must be finite and > 0");
  if (!positive_finite(eps_primal)) return Error::settings("settings.eps_primal: must be finite and > 0");
  if (!positive_finite(eps_mu)) return Error::settings("settings.eps_mu: must be finite and > 0");
  if (!(step_fraction >= 0.9 && step_fraction < 1.0))
    return Error::settings("settings.step_fraction: must be in [0.9, 1)");
  if (!(std::isfinite(regularization) && regularization >= 0 && regularization < 1e-2))
    return Error::settings("settings.regularization: must be in [0, 1e-2)");
  if (!(std::isfinite(warm_start_margin) && warm_start_margin > 0))
    return Error::settings("settings.warm_start_margin: must be finite and > 0");
  if (!positive_finite(eps_infeasible))
    return Error::settings("settings.eps_infeasible: must be finite and > 0");
  return Error::none();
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

}  // namespace lbmpc
