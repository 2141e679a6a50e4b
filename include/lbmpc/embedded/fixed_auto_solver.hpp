#pragma once
/// \file fixed_auto_solver.hpp
/// The automatic solver with every size bounded at compile time: `AutoSolver`'s Riccati paths (the
/// unconstrained LQ solution, the dual active set on the same factorisation, the theta search;
/// the same code, lbmpc/detail/auto/lq_active_set.hpp) with the sparse interior point
/// (`FixedIpmSolver`) as the hand-over when they do not end with the QP's optimum. The object holds
/// all its memory: it allocates nothing from construction to destruction, throws nothing and needs
/// no RTTI (docs/embedded.md).
///
///     // n = 10, m = 3, horizon up to 5, up to 20 + 6 rows per stage, 36 terminal rows, float
///     static lbmpc::embedded::FixedAutoSolver<float, 10, 3, 5, 20, 6, 36> solver;
///     if (!solver.setup(problem_view, lbmpc::embedded::FixedAutoSettings::single_precision()).ok()) ...
///     solver.update(step_view);   // every control period
///     solver.solve();             // then solver.solution().u.col(0)
///
/// Unlike `AutoSolver` it has no dense active set to choose from (its memory grows as (N m)^2):
/// the interior point takes every step the Riccati paths hand over. Where RAM and flash are
/// scarcer than time, `HandOver::None` leaves the interior point out (docs/embedded.md): a step
/// the paths do not solve then ends with their status and the last plan shifted.
#include <algorithm>
#include <chrono>
#include <type_traits>

#include "lbmpc/detail/auto/lq_active_set.hpp"
#include "lbmpc/detail/auto/lq_active_set_impl.hpp"
#include "lbmpc/embedded/fixed_ipm_solver.hpp"
#include "lbmpc/riccati_outcome.hpp"

namespace lbmpc::embedded {

/// Settings of `FixedAutoSolver`: the Riccati paths' fields of `AutoSettings` (same names, same
/// meaning) and the interior point's. All take effect at setup.
struct FixedAutoSettings {
  /// Working-set changes (rows added plus dropped) the dual active set may make before the
  /// interior point takes over; 0: the unconstrained solution only. Default 200, range >= 0.
  int max_riccati_changes = 200;
  /// Rows the active set may hold at once, terminal rows included (capped at N m + m); more hand
  /// the step over (RiccatiOutcome::WorkingSetFull). 0: the solver's MaxWorkingSet. Default 0,
  /// range 0..MaxWorkingSet (setup refuses more).
  int max_riccati_working_set = 0;
  /// Start the active set from the last solve's working set shifted one stage. Default true.
  bool riccati_hot_start = true;
  /// When at least this many rows are violated after the hot start, all of them join the
  /// working set at once (AutoSettings::riccati_batch_rows). 0: off. Default 2 (the host's
  /// AutoSettings: 8), range >= 0. Lower than the host's because a change one row at a time
  /// costs a row simulation and a forward pass, and the board's worst steps have fewer than 8
  /// rows violated after the hot start: on the Cortex-M4F steps loop (docs/embedded.md) 8 -> 2
  /// took the worst step at N = 30 from 1 014 440 to 565 720 instructions (N = 15: 517 600 ->
  /// 316 320; N = 5: 105 480 -> 96 200), the medians unchanged.
  int riccati_batch_rows = 2;
  /// A row of the Riccati paths' solution holds when F z - f <= row_tolerance (1 + |f|).
  /// Default 1e-9 (1e-5 in single_precision()), range [0, 1e-3].
  double row_tolerance = 1e-9;
  /// The interior point's settings (the hand-over). Its time_limit_us, when > 0, bounds the whole
  /// solve: the Riccati paths stop at it, the interior point gets what they leave. Its warm start
  /// (Shifted by default) is used only on a hand-over that follows a hand-over.
  IpmSettings ipm;

  /// The first field out of range, as "field: must be ...", or nullptr when all are valid.
  [[nodiscard]] const char* first_invalid() const noexcept {
    if (const char* riccati = first_invalid_riccati()) return riccati;
    return ipm.first_invalid();
  }
  /// The same for a solver without the interior point (HandOver::None): of `ipm`, only
  /// time_limit_us is used, and checked (the rest's checks stay out of its firmware).
  [[nodiscard]] const char* first_invalid_riccati() const noexcept {
    if (max_riccati_changes < 0) return "max_riccati_changes: must be >= 0";
    if (max_riccati_working_set < 0) return "max_riccati_working_set: must be >= 0";
    if (riccati_batch_rows < 0) return "riccati_batch_rows: must be >= 0";
    if (!(row_tolerance >= 0 && row_tolerance <= 1e-3)) return "row_tolerance: must be in [0, 1e-3]";
    if (!(ipm.time_limit_us >= 0 && ipm.time_limit_us <= 1e300))
      return "ipm.time_limit_us: must be finite and >= 0";
    return nullptr;
  }
  /// For float arithmetic: row_tolerance 1e-5 and IpmSettings::single_precision(). The batch
  /// start is on, as in double: in float its answer to the far reference at N = 30
  /// (tests/data/ref_quad_far_N30) was 1.9e-4 from CVXOPT's in u0 until 2026-12-24, when a round
  /// of refinement of the final working set's equality solution brought it to 6.6e-5 (one row at
  /// a time: 6.3e-5; the tests ask 1e-4).
  [[nodiscard]] static FixedAutoSettings single_precision() {
    FixedAutoSettings s;
    s.row_tolerance = 1e-5;
    s.ipm = IpmSettings::single_precision();
    return s;
  }
};

/// What a FixedAutoSolver does with a step its Riccati paths do not solve (a working set over
/// its cap, too many changes, the time limit, an infeasible QP).
enum class HandOver {
  /// The sparse interior point (FixedIpmSolver, inside the object) solves it.
  InteriorPoint,
  /// No interior point (about 40 % of the RAM and half the flash at N = 5): the solve ends with
  /// the paths' status (MaxIterations, TimeLimit, PrimalInfeasible or NumericalFailure) and
  /// solution() is the last Solved plan shifted one stage (its last input repeated), evaluated
  /// on the new step; before any Solved solve, all zeros. Apply a safe input then, as after any
  /// failed solve.
  None,
};

/// Which path produced the last solution of a FixedAutoSolver.
enum class FixedAutoPath {
  None,              ///< no solve yet
  Unconstrained,     ///< the unconstrained LQ solution satisfied every row
  RiccatiActiveSet,  ///< the dual active set on the Riccati factorisation
  InteriorPoint,     ///< handed over to the interior point (riccati_outcome() says why)
  ShiftedPlan,       ///< HandOver::None: not solved, the last plan shifted (riccati_outcome() says why)
};

/// `Scalar` float or double; NX, NU the state and input sizes (exact); MaxN the largest horizon;
/// MaxLX, MaxLU the largest Fx, Fu row counts of a stage; MaxLT the largest terminal row count;
/// MaxWorkingSet the rows the active set can hold at once (default (MaxN + 1) NU, the most
/// independent rows there can be; smaller saves (MaxN + 1) NU + MaxWorkingSet scalars a row);
/// MaxSoft the most soft rows in all (default 0: hard problems only). Soft rows with an L2 weight
/// can hold more rows active than (MaxN + 1) NU: size MaxWorkingSet for them. Fallback: what takes
/// the steps the Riccati paths do not solve (HandOver; default the interior point).
template <class Scalar, int NX, int NU, int MaxN, int MaxLX, int MaxLU, int MaxLT, int MaxWorkingSet = (MaxN + 1) * NU,
          int MaxSoft = 0, HandOver Fallback = HandOver::InteriorPoint>
class FixedAutoSolver {
  static_assert(MaxWorkingSet >= 1, "FixedAutoSolver: MaxWorkingSet >= 1");
  static constexpr bool kInteriorPoint = Fallback == HandOver::InteriorPoint;

 public:
  /// The interior point of the same capacities (a member only with HandOver::InteriorPoint; its
  /// checks serve both).
  using Ipm = FixedIpmSolver<Scalar, NX, NU, MaxN, MaxLX, MaxLU, MaxLT, MaxSoft>;
  /// The Riccati paths; without the interior point they keep their own copy of the problem.
  using Paths = detail::LqActiveSet<Scalar, NX, NU, detail::Capacity<MaxN, MaxLX, MaxLU, MaxLT, MaxSoft>,
                                    MaxWorkingSet, !kInteriorPoint>;
  /// Solution in the solver's scalar: c, u (NU x N), theta, xt, xb (NX x N), objective.
  using Result = typename Ipm::Result;
  /// The largest horizon the solver holds (MaxN).
  static constexpr int max_horizon = MaxN;
  /// What takes the steps the Riccati paths do not solve (the template's Fallback).
  static constexpr HandOver hand_over = Fallback;
  static_assert(std::is_same_v<Result, typename Paths::Result>, "both paths return the same type");

  /// Validates the problem against the capacities and the settings (as FixedIpmSolver), then
  /// copies it in. Discards any warm start and working set.
  template <class T>
  Check setup(const ProblemView<T>& problem, const FixedAutoSettings& settings = FixedAutoSettings{}) noexcept {
    ready_ = have_step_ = have_theta_ = false;
    last_path_ = FixedAutoPath::None;
    outcome_ = RiccatiOutcome::NotRun;
    if (const char* invalid = kInteriorPoint ? settings.first_invalid() : settings.first_invalid_riccati())
      return {ErrorCode::InvalidSettings, "settings", invalid};
    if (settings.max_riccati_working_set > MaxWorkingSet)
      return {ErrorCode::InvalidSettings, "settings.max_riccati_working_set", "exceeds the solver's MaxWorkingSet"};
    if constexpr (kInteriorPoint) {
      if (Check c = ipm_.setup(problem, settings.ipm); !c.ok()) return c;
    } else {
      if (Check c = Ipm::check_problem(problem); !c.ok()) return c;
    }
    detail::LqActiveSetLimits limits;
    limits.row_tolerance = settings.row_tolerance;
    limits.max_changes = settings.max_riccati_changes;
    limits.max_working_set = settings.max_riccati_working_set > 0 ? settings.max_riccati_working_set : MaxWorkingSet;
    limits.hot_start = settings.riccati_hot_start;
    limits.batch_start_rows = settings.riccati_batch_rows;
    // float's 7 digits: the proximal rounds for theta stop where its rounding does
    if constexpr (std::is_same_v<Scalar, float>) limits.theta_tolerance = 1e-6;
    if constexpr (kInteriorPoint)
      paths_.setup(problem, limits, &ipm_.core());  // the paths read the interior point's copy of the rows
    else
      paths_.setup(problem, limits);
    time_limit_us_ = settings.ipm.time_limit_us;
    if constexpr (kInteriorPoint) {
      hand_over_.settings = settings.ipm;
    } else {
      fallback_.plan.setZero(NU, problem.N);
      fallback_.theta.setZero();
      fallback_.have_plan = false;
    }
    N_ = problem.N;
    ready_ = true;
    return {};
  }
  /// The same from an `lbmpc::Problem` (host code and tests); its shapes must agree.
  Check setup(const Problem& problem, const FixedAutoSettings& settings = FixedAutoSettings{}) noexcept {
    ready_ = false;
    if (Check c = Ipm::check_shapes(problem); !c.ok()) return c;
    StageView<double> stages[MaxN];
    return setup(problem_view(problem, stages), settings);
  }

  /// Checks the step for finite numbers and copies it in. Call after a successful setup.
  template <class T>
  Check update(const StepView<T>& step) noexcept {
    if (!ready_) return {ErrorCode::NotSetUp, "solver", "update() before a successful setup()"};
    if (Check c = Ipm::check_step(step, N_); !c.ok()) return c;
    if constexpr (kInteriorPoint) {
      hand_over_.copy(step, N_);  // the interior point reads it only if a step is handed over
      paths_.update(hand_over_.view());
    } else {
      paths_.update(step);
    }
    have_step_ = true;
    return {};
  }
  /// The same from an `lbmpc::StepData` of the problem's sizes (its shapes are checked).
  Check update(const StepData& step) noexcept {
    if (Check c = Ipm::check_shapes(step, N_); !c.ok()) return c;
    return update(step_view(step));
  }

  /// Solves the QP of the last update (NotRun before one): the Riccati paths, and the interior
  /// point when they hand over. Never allocates.
  SolveStatus solve() noexcept {
    if (!ready_ || !have_step_) return SolveStatus::NotRun;
    const auto start = std::chrono::steady_clock::now();
    if (time_limit_us_ > 0) {
      deadline_ = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                              std::chrono::duration<double, std::micro>(time_limit_us_));
      paths_.set_deadline(&expired, &deadline_);
    } else {
      paths_.set_deadline(nullptr, nullptr);
    }
    outcome_ = paths_.solve(have_theta_ ? &theta_ : nullptr);
    if (outcome_ == RiccatiOutcome::Solved) {
      // the interior point's last solution is now a step old: its next hand-over starts cold
      // rather than from that solution shifted by one stage
      if constexpr (kInteriorPoint) ipm_.reset_warm_start();
      from_ipm_ = false;
      theta_ = paths_.result().theta;
      have_theta_ = true;
      last_path_ = paths_.changes() > 0 || paths_.active_rows() > 0 ? FixedAutoPath::RiccatiActiveSet
                                                                     : FixedAutoPath::Unconstrained;
      info_ = SolveInfo{};
      info_.status = SolveStatus::Solved;
      info_.iterations = paths_.changes();
      info_.primal_residual = std::max(0.0, paths_.max_violation());
      info_.max_slack = paths_.max_slack();
      info_.softened = paths_.softened();
      info_.objective = paths_.result().objective;
      info_.solve_time_us = elapsed_us(start);
      if constexpr (!kInteriorPoint) {
        fallback_.plan = paths_.result().u;
        fallback_.theta = theta_;
        fallback_.have_plan = true;
      }
      return info_.status;
    }
    if constexpr (kInteriorPoint) {
      (void)ipm_.update(hand_over_.view());  // checked in update(): cannot fail
      if (time_limit_us_ > 0) {
        // the interior point gets what the Riccati paths left (at least a microsecond, so that it
        // still returns its first iterate)
        hand_over_.settings.time_limit_us = std::max(1.0, time_limit_us_ - elapsed_us(start));
        (void)ipm_.update_settings(hand_over_.settings);
      }
      const SolveStatus status = ipm_.solve();
      from_ipm_ = true;
      have_theta_ = status == SolveStatus::Solved;
      if (have_theta_) theta_ = ipm_.solution().theta;
      last_path_ = FixedAutoPath::InteriorPoint;
      info_ = ipm_.info();
      info_.solve_time_us = elapsed_us(start);
      return status;
    } else {
      return shifted_plan(start);
    }
  }

  /// Solution of the last solve (of the path that produced it).
  [[nodiscard]] const Result& solution() const noexcept {
    if constexpr (kInteriorPoint)
      if (from_ipm_) return ipm_.solution();
    return paths_.result();
  }
  /// Status, iterations (working-set changes, or interior-point iterations), residuals,
  /// objective and time of the last solve.
  [[nodiscard]] const SolveInfo& info() const noexcept { return info_; }
  /// The path of the last solve.
  [[nodiscard]] FixedAutoPath last_path() const noexcept { return last_path_; }
  /// What the Riccati paths found in the last solve (why the interior point ran, if it did).
  [[nodiscard]] RiccatiOutcome riccati_outcome() const noexcept { return outcome_; }
  /// Working-set changes of the last solve's active set, and rows active at its end.
  [[nodiscard]] int riccati_changes() const noexcept { return paths_.changes(); }
  /// Soft rows capped at their L1 weight at the end of the last solve's active set.
  [[nodiscard]] int riccati_capped_rows() const noexcept { return paths_.capped_rows(); }
  [[nodiscard]] int riccati_active_rows() const noexcept { return paths_.active_rows(); }
  /// Rows that joined the last solve's working set at once in its batch start and stayed.
  [[nodiscard]] int riccati_batch_rows() const noexcept { return paths_.batch_rows(); }
  /// Newton steps the last solve's barrier search for theta took (0 when it did not run: no
  /// terminal row violated, or the terminal rows bound from the hot start).
  [[nodiscard]] int riccati_theta_search_steps() const noexcept { return paths_.theta_search_steps(); }
  /// Riccati factorisations since setup (one per change of the oracle).
  [[nodiscard]] long factorizations() const noexcept { return paths_.factorizations(); }
  /// Rows the active set can hold at once (max_riccati_working_set, MaxWorkingSet, N m + m).
  [[nodiscard]] int working_set_capacity() const noexcept { return paths_.working_set_capacity(); }
  /// The next solve starts cold: no working set, theta or interior-point warm start.
  void reset_warm_start() noexcept {
    paths_.reset_working_set();
    if constexpr (kInteriorPoint) ipm_.reset_warm_start();
    have_theta_ = false;
  }

 private:
  using VecN = Eigen::Matrix<Scalar, NX, 1>;
  using VecU = Eigen::Matrix<Scalar, NU, 1>;

  static bool expired(const void* deadline) {
    return std::chrono::steady_clock::now() >= *static_cast<const std::chrono::steady_clock::time_point*>(deadline);
  }
  static double elapsed_us(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
  }
  using TrajU = Eigen::Matrix<Scalar, NU, Eigen::Dynamic, Eigen::ColMajor, NU, MaxN>;
  // What the interior point needs for a hand-over: the step as update() was given it (the paths
  // keep only what they derive from it) and its settings, with the time the paths left.
  struct HandOverData {
    VecN x_hat, t;
    Eigen::Matrix<Scalar, NX, NX> L;
    Eigen::Matrix<Scalar, NX, NU> M;
    Eigen::Matrix<Scalar, NX, Eigen::Dynamic, Eigen::ColMajor, NX, MaxN> xstar;
    TrajU ustar;
    bool has_ustar = false;
    IpmSettings settings;
    template <class T>
    void copy(const StepView<T>& step, int N) noexcept {
      using detail::lq_detail::map;
      x_hat = map(step.x_hat, NX, 1).template cast<Scalar>();
      L = map(step.L, NX, NX).template cast<Scalar>();
      M = map(step.M, NX, NU).template cast<Scalar>();
      t = map(step.t, NX, 1).template cast<Scalar>();
      xstar = map(step.xstar, NX, N).template cast<Scalar>();
      has_ustar = step.ustar != nullptr;
      if (has_ustar) ustar = map(step.ustar, NU, N).template cast<Scalar>();
    }
    [[nodiscard]] StepView<Scalar> view() const noexcept {
      return {x_hat.data(), L.data(), M.data(), t.data(), xstar.data(), has_ustar ? ustar.data() : nullptr};
    }
  };
  // HandOver::None: the last Solved plan's inputs and theta.
  struct LastPlan {
    TrajU plan;
    VecU theta;
    bool have_plan = false;
  };
  struct Nothing {};

  // HandOver::None, a step the paths did not solve: the status their outcome means, and the last
  // Solved plan moved one stage ahead, evaluated on this step.
  SolveStatus shifted_plan(std::chrono::steady_clock::time_point start) noexcept {
    LastPlan& f = fallback_;
    if (f.have_plan) {
      for (int i = 0; i + 1 < N_; ++i) f.plan.col(i) = f.plan.col(i + 1);
    }
    paths_.evaluate_plan(f.plan, f.theta);
    from_ipm_ = false;  // theta_ stays the last Solved one: the next solve's candidate
    last_path_ = FixedAutoPath::ShiftedPlan;
    info_ = SolveInfo{};
    info_.status = outcome_ == RiccatiOutcome::TimeLimit    ? SolveStatus::TimeLimit
                   : outcome_ == RiccatiOutcome::Infeasible ? SolveStatus::PrimalInfeasible
                   : outcome_ == RiccatiOutcome::NotFinite  ? SolveStatus::NumericalFailure
                                                            : SolveStatus::MaxIterations;
    info_.iterations = paths_.changes();
    info_.primal_residual = std::max(0.0, paths_.max_violation());
    info_.objective = paths_.result().objective;
    info_.solve_time_us = elapsed_us(start);
    return info_.status;
  }

  Paths paths_;
  std::conditional_t<kInteriorPoint, Ipm, Nothing> ipm_;
  std::conditional_t<kInteriorPoint, HandOverData, Nothing> hand_over_;
  std::conditional_t<kInteriorPoint, Nothing, LastPlan> fallback_;
  double time_limit_us_ = 0;
  std::chrono::steady_clock::time_point deadline_{};
  VecU theta_ = VecU::Zero();
  SolveInfo info_;
  RiccatiOutcome outcome_ = RiccatiOutcome::NotRun;
  FixedAutoPath last_path_ = FixedAutoPath::None;
  int N_ = 0;
  bool ready_ = false, have_step_ = false, have_theta_ = false, from_ipm_ = false;
};

}  // namespace lbmpc::embedded
