#pragma once
/// \file soft_weights.hpp
/// An L1 weight for soft rows (docs/design.md, "Soft rows"): a soft row's penalty is exact, the soft
/// optimum the hard one whenever the hard problem is feasible, when its L1 weight exceeds the row's
/// multiplier in the hard problem. The multipliers depend on the state, the reference and the
/// learned model, and are not bounded over the whole feasible set (they grow without bound towards
/// its edge), so the weight is taken from a sample of the QPs a loop meets, with a margin.
#include "lbmpc/error.hpp"
#include "lbmpc/problem.hpp"

namespace lbmpc::design {

/// How `suggest_soft_weight` samples the hard problem's multipliers.
struct SoftWeightSettings {
  /// QPs sampled, >= 1. Default 2000 (on the quadrotor at N = 5, 140 of them are feasible, and
  /// in 16 of those a state or terminal row binds).
  int samples = 2000;
  /// The suggested L1 weight is this times the 90th percentile of the multipliers of the samples
  /// where a softened row binds, >= 1. Default 10.
  double margin = 10;
  /// Seed of the samples. Default 1.
  unsigned seed = 1;
  /// Checks ranges; the message names the field.
  [[nodiscard]] Error validate() const;
};

/// What the sample gave.
struct SoftWeightSuggestion {
  /// The largest multiplier of a row that the soft variant softens (every stage state row and
  /// every terminal row on the state), over the samples the hard problem solved. It grows with the
  /// sample (the multipliers are unbounded towards the edge of the feasible set), so the weight is
  /// taken from the percentile below.
  double largest_multiplier = 0;
  /// The 90th percentile (nearest rank) of the largest multipliers of the samples where such a row
  /// binds (its multiplier above 1e-6 of the largest): most samples bind none, and the largest
  /// grows with the sample while this stays within a factor 1.4 (on the quadrotor at N = 5: 1042,
  /// 848, 758 for 2000, 5000, 20000 samples; the largest 1365, 5856, 21027).
  double p90_multiplier = 0;
  /// margin x max(p90_multiplier, 1): the suggested L1 weight (with no binding sample, the margin
  /// itself: the weight of a unit multiplier).
  double l1 = 0;
  /// The fraction of the solved samples whose largest multiplier is at most l1: those whose soft
  /// answer is the hard one (on the others it violates a row by a little to save more cost).
  double exact_fraction = 0;
  double margin = 0;   ///< the margin used
  int samples = 0;     ///< QPs sampled
  int solved = 0;      ///< of them, those the hard problem solved (the others are infeasible)
  int binding = 0;     ///< of those, the ones where a row the soft variant softens binds
};

/// Samples `settings.samples` QPs of `problem` with its rows hard: x_hat and one constant reference
/// drawn uniformly in the stage-0 state set {x : Fx[0] x <= fx[0]} (rejection inside its bounding
/// box, found by LP; an unbounded coordinate is sampled in [-1, 1] x 1e3), no learned correction
/// (L, M, t = 0). Each is solved by the sparse interior point; the multipliers of the rows the soft
/// variant softens make the statistics. Throws InputError when the problem is invalid, the state set
/// is empty or no sample is feasible.
SoftWeightSuggestion suggest_soft_weight(const Problem& problem, const SoftWeightSettings& settings = {});

}  // namespace lbmpc::design
