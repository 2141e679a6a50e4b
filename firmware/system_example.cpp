// The smallest firmware that flies a designed system (docs/embedded.md, "Any designed system on
// board"): the problem from the exported header, the automatic solver in static memory, set up
// once, then each control period the state estimate, oracle and reference, one solve, and the
// input to apply - or a safe input when the solve does not end Solved. Here the "plant" is the
// nominal model and the periods are the targets loop of system_loops.hpp (its data from the host's
// reference header: on a board the estimator, the learning and the mission fill them). Its size is
// what the solver costs a firmware for this system (scripts/firmware_test.sh prints it). It fails
// on a failed solve, or when its last state is not the host's double loop's to 1e-3.
#include <cmath>

#include "board.hpp"
#include "semihosting.hpp"
#include "system_reference.hpp"
#include "system_solvers.hpp"

namespace {

namespace sys = system_problem;
constexpr int n = sys::n, m = sys::m, N = sys::N;

// In static memory, constructed once: nothing is allocated, ever.
firmware::SystemAuto g_solver;

// Step data the estimator and the learning would fill each period.
float g_x_hat[n], g_L[n * n], g_M[n * m], g_t[n], g_xstar[n * N];

// What to apply when a solve fails: here no force, a stand-in for an input known to be safe.
void safe_input(float* u) {
  for (int i = 0; i < m; ++i) u[i] = 0.0f;
}

}  // namespace

int main() {
  lbmpc::embedded::FixedAutoSettings settings = lbmpc::embedded::FixedAutoSettings::single_precision();
  settings.ipm.warm_start = lbmpc::WarmStart::Shifted;  // the default, written out: a hand-over after
                                                        // a hand-over starts from its plan
  if (const lbmpc::embedded::Check c = g_solver.setup(sys::problem, settings); !c.ok()) {
    firmware::Line line;
    line << "setup: " << c.field << ": " << c.reason;
    line.end();
    return 1;
  }
  const firmware::SystemLoopData& d = system_reference::loop;
  for (int i = 0; i < n; ++i) g_x_hat[i] = float(d.x0[i]);
  int failures = 0;
  for (int k = 0; k < d.steps; ++k) {  // one control period
    firmware::system_oracle(d, firmware::SystemLoop::Targets, k, g_L, g_M, g_t);
    const double* target = firmware::system_target(d, k);
    for (int i = 0; i < N; ++i)
      for (int r = 0; r < n; ++r) g_xstar[r + n * i] = float(target[r]);
    float u[m];
    const lbmpc::embedded::StepView<float> step{g_x_hat, g_L, g_M, g_t, g_xstar, nullptr};
    if (g_solver.update(step).ok() && g_solver.solve() == lbmpc::SolveStatus::Solved) {
      for (int i = 0; i < m; ++i) u[i] = g_solver.solution().u(i, 0);
    } else {
      ++failures;
      safe_input(u);
    }
    firmware::system_advance(n, m, sys::A, sys::B, sys::s, u, g_x_hat);  // the system moves
  }
  double largest = 0;  // of the last state against the host's, relative to max(1, |x|)
  for (int i = 0; i < n; ++i) {
    const double host = system_reference::targets_final_x[i];
    largest = std::fmax(largest, std::fabs(g_x_hat[i] - host) / std::fmax(1.0, std::fabs(host)));
  }
  firmware::Line line;
  line << "example controller (" << system_reference::name << "): " << d.steps << " periods, " << failures
       << " failed solves, last state ";
  line.number(largest, 2);
  line << " from the host's";
  line.end();
  return failures == 0 && largest <= 1e-3 ? 0 : 1;
}
