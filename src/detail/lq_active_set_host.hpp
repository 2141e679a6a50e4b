#pragma once
// AutoSolver's Riccati paths: the core's LqActiveSet (lbmpc/detail/auto/lq_active_set.hpp, one
// implementation for the host and the board) behind a virtual interface, so that AutoSolver picks
// the fixed-size blocks of the quadrotor (n = 10, m = 3) or the dynamic ones at setup. It reads
// the Problem and StepData through views and checks the wall-clock deadline with steady_clock.
#include <chrono>
#include <memory>
#include <vector>

#include "lbmpc/detail/auto/lq_active_set.hpp"
#include "lbmpc/embedded/problem_views.hpp"
#include "lbmpc/problem.hpp"
#include "lbmpc/solution.hpp"
#include "lbmpc/step_data.hpp"

namespace lbmpc::detail {

class LqActiveSetBase {
 public:
  virtual ~LqActiveSetBase() = default;
  // `step` has been validated. On entry `solution.theta` is the candidate theta when
  // `have_theta`. On Solved every field of `solution` and `objective` are the optimum's (theta
  // feasible); on any other outcome `solution` is left as it was.
  virtual RiccatiOutcome solve(const StepData& step, bool have_theta, Solution& solution, double& objective) noexcept = 0;
  // The wall-clock deadline of the next solves (checked after every working-set change; TimeLimit
  // once past it); time_point::max() for none.
  virtual void set_deadline(std::chrono::steady_clock::time_point deadline) noexcept = 0;
  // Forget the working set of the last solve (the next solve starts from an empty one).
  virtual void reset_working_set() noexcept = 0;
  // The counters of LqActiveSet (see there).
  [[nodiscard]] virtual int hot_start_rows() const noexcept = 0;
  [[nodiscard]] virtual int batch_rows() const noexcept = 0;
  [[nodiscard]] virtual int active_rows() const noexcept = 0;
  [[nodiscard]] virtual int active_terminal_rows() const noexcept = 0;
  [[nodiscard]] virtual int theta_rounds() const noexcept = 0;
  [[nodiscard]] virtual long factorizations() const noexcept = 0;
  [[nodiscard]] virtual int changes() const noexcept = 0;
  [[nodiscard]] virtual int drops() const noexcept = 0;
  [[nodiscard]] virtual double max_violation() const noexcept = 0;
  [[nodiscard]] virtual double max_slack() const noexcept = 0;
  [[nodiscard]] virtual bool softened() const noexcept = 0;
  [[nodiscard]] virtual int capped_rows() const noexcept = 0;
};

template <int NX, int NU>
class HostLqActiveSet final : public LqActiveSetBase {
 public:
  using Core = LqActiveSet<double, NX, NU>;

  HostLqActiveSet(const Problem& problem, const LqActiveSetLimits& limits) {
    std::vector<embedded::StageView<double>> stages(static_cast<std::size_t>(problem.dims.N));
    core_.setup(embedded::problem_view(problem, stages.data()), limits);
    theta_.setZero(problem.dims.m);
  }
  RiccatiOutcome solve(const StepData& step, bool have_theta, Solution& solution, double& objective) noexcept override {
    core_.update(embedded::step_view(step));
    if (have_theta) theta_ = solution.theta;  // same size (validated): no allocation
    const RiccatiOutcome outcome = core_.solve(have_theta ? &theta_ : nullptr);
    if (outcome != RiccatiOutcome::Solved) return outcome;
    const typename Core::Result& r = core_.result();
    solution.c = r.c;
    solution.u = r.u;
    solution.theta = r.theta;
    solution.xt = r.xt;
    solution.xb = r.xb;
    solution.slack = r.slack;
    core_.row_multipliers(solution.multipliers);
    solution.objective = objective = r.objective;
    return outcome;
  }
  void set_deadline(std::chrono::steady_clock::time_point deadline) noexcept override {
    deadline_ = deadline;
    core_.set_deadline(deadline == std::chrono::steady_clock::time_point::max() ? nullptr : &expired, &deadline_);
  }
  void reset_working_set() noexcept override { core_.reset_working_set(); }
  int hot_start_rows() const noexcept override { return core_.hot_start_rows(); }
  int batch_rows() const noexcept override { return core_.batch_rows(); }
  int active_rows() const noexcept override { return core_.active_rows(); }
  int active_terminal_rows() const noexcept override { return core_.active_terminal_rows(); }
  int theta_rounds() const noexcept override { return core_.theta_rounds(); }
  long factorizations() const noexcept override { return core_.factorizations(); }
  int changes() const noexcept override { return core_.changes(); }
  int drops() const noexcept override { return core_.drops(); }
  double max_violation() const noexcept override { return core_.max_violation(); }
  double max_slack() const noexcept override { return core_.max_slack(); }
  bool softened() const noexcept override { return core_.softened(); }
  int capped_rows() const noexcept override { return core_.capped_rows(); }

 private:
  static bool expired(const void* deadline) {
    return std::chrono::steady_clock::now() >= *static_cast<const std::chrono::steady_clock::time_point*>(deadline);
  }
  Core core_;
  typename Core::VecM theta_;
  std::chrono::steady_clock::time_point deadline_ = std::chrono::steady_clock::time_point::max();
};

// Fixed-size blocks for the quadrotor's n = 10, m = 3, else dynamic.
std::unique_ptr<LqActiveSetBase> make_lq_active_set(const Problem& problem, const LqActiveSetLimits& limits);

}  // namespace lbmpc::detail
