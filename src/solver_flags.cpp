// SolverFlags -> SolverOptions (solver_flags.hpp): the CLI's flags and the Octave options.
#include "lbmpc/solver_flags.hpp"

#include "lbmpc/error.hpp"

namespace lbmpc {

SolverOptions solver_options(SolverKind kind, const SolverFlags& flags) {
  if (!flags.warm_start.empty() && flags.warm_start != "cold" && flags.warm_start != "shifted" &&
      flags.warm_start != "previous")
    throw InputError("warm_start: expected cold, shifted or previous, got '" + flags.warm_start + "'");
  if (flags.precision != "double" && flags.precision != "float")
    throw InputError("precision: expected double or float, got '" + flags.precision + "'");
  if (flags.auto_constrained != "calibrate" && flags.auto_constrained != "sparse-ipm" &&
      flags.auto_constrained != "dense-active-set")
    throw InputError("auto_constrained: expected calibrate, sparse-ipm or dense-active-set, got '" +
                     flags.auto_constrained + "'");
  if (flags.max_iterations < 0) throw InputError("max_iterations: must be >= 1 (0: each solver's)");
  if (!(flags.eps >= 0)) throw InputError("eps: must be > 0 (0: each solver's)");
  if (!(flags.time_limit_us >= 0)) throw InputError("time_limit_us: must be >= 0 (0: none)");
  SolverOptions o;
  o.kind = kind;
  if (flags.precision == "float") {
    o.ipm = IpmSettings::single_precision();
    o.ipm_precision = Precision::Single;
  }
  if (flags.max_iterations > 0) o.ipm.max_iterations = o.active_set.max_iterations = flags.max_iterations;
  if (flags.eps > 0) {
    o.ipm.eps_primal = o.ipm.eps_dual = o.ipm.eps_mu = flags.eps;
    o.active_set.eps_primal = o.active_set.eps_dual = flags.eps;
  }
  o.ipm.time_limit_us = o.active_set.time_limit_us = flags.time_limit_us;
  if (flags.warm_start == "cold") {
    o.ipm.warm_start = WarmStart::Cold;
    o.active_set.warm_start = ActiveSetWarmStart::Cold;
  } else if (flags.warm_start == "shifted") {
    o.ipm.warm_start = WarmStart::Shifted;
    o.active_set.warm_start = ActiveSetWarmStart::Shifted;
  } else if (flags.warm_start == "previous") {
    o.ipm.warm_start = WarmStart::Previous;
    o.active_set.warm_start = ActiveSetWarmStart::Previous;
  }
  o.automatic.unconstrained_first = !flags.no_unconstrained_first;
  o.automatic.riccati_hot_start = !flags.no_hot_start;
  if (flags.no_batch_start) o.automatic.riccati_batch_rows = 0;
  if (flags.auto_constrained == "sparse-ipm") o.automatic.constrained = AutoConstrained::SparseIpm;
  if (flags.auto_constrained == "dense-active-set") o.automatic.constrained = AutoConstrained::DenseActiveSet;
  throw_if_error(o.ipm.validate());
  throw_if_error(o.active_set.validate());
  throw_if_error(o.automatic.validate());
  return o;
}

}  // namespace lbmpc
