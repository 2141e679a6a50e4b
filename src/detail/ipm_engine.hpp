#pragma once
// The engines behind SparseIpmSolver: the interior-point core (lbmpc/detail/ipm/core.hpp) in
// double or float, with the quadrotor's 10 x 3 blocks at fixed size or any size dynamic, behind
// one virtual interface. Problem, step and solution stay double at this interface.
#include <memory>
#include <vector>

#include "lbmpc/detail/ipm/core.hpp"
#include "lbmpc/embedded/problem_views.hpp"
#include "lbmpc/problem.hpp"
#include "lbmpc/settings.hpp"
#include "lbmpc/solution.hpp"
#include "lbmpc/status.hpp"
#include "lbmpc/step_data.hpp"

namespace lbmpc::detail {

// What SparseIpmSolver needs of an engine, whatever its scalar and compile-time sizes.
class IpmEngineBase {
 public:
  virtual ~IpmEngineBase() = default;
  // The step has been validated against the problem's dimensions.
  virtual void update(const StepData& step) = 0;
  virtual SolveStatus solve() noexcept = 0;
  virtual IpmSettings& settings() = 0;
  virtual void reset_warm_start() noexcept = 0;
  const Solution& solution() const { return solution_; }
  const SolveInfo& info() const { return info_; }

 protected:
  Solution solution_;
  SolveInfo info_;
};

// Builds the engine of `precision`, with fixed sizes when the problem matches an instantiated
// size, else dynamic. The problem and settings have been validated.
std::unique_ptr<IpmEngineBase> make_ipm_engine(const Problem& problem, const IpmSettings& settings,
                                               Precision precision);

template <class S, int NX, int NU>
class IpmEngine final : public IpmEngineBase {
 public:
  IpmEngine(const Problem& problem, const IpmSettings& settings) {
    std::vector<embedded::StageView<double>> stages(problem.dims.N);
    core_.setup(embedded::problem_view(problem, stages.data()), settings);
    const int n = problem.dims.n, m = problem.dims.m, N = problem.dims.N;
    solution_.c.setZero(m, N);
    solution_.u.setZero(m, N);
    solution_.theta.setZero(m);
    solution_.xt.setZero(n, N);
    solution_.xb.setZero(n, N);
    solution_.slack.setZero(problem.soft_row_count());
    solution_.multipliers.setZero(problem.dims.total_inequalities());
  }
  void update(const StepData& step) override {
    core_.update(embedded::step_view(step));
    info_ = core_.info();
  }
  SolveStatus solve() noexcept override {
    const SolveStatus status = core_.solve();
    const auto& r = core_.result();
    // same sizes: Eigen assigns in place (cast is a no-op in double)
    solution_.c = r.c.template cast<double>();
    solution_.u = r.u.template cast<double>();
    solution_.theta = r.theta.template cast<double>();
    solution_.xt = r.xt.template cast<double>();
    solution_.xb = r.xb.template cast<double>();
    solution_.slack = r.slack.template cast<double>();
    solution_.multipliers = core_.multipliers().template cast<double>();
    solution_.objective = r.objective;
    info_ = core_.info();
    return status;
  }
  IpmSettings& settings() override { return core_.settings; }
  void reset_warm_start() noexcept override { core_.have_previous = false; core_.have_certificate = false; }

 private:
  IpmCore<S, NX, NU> core_;
};

}  // namespace lbmpc::detail
