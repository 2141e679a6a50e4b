// The smallest firmware that flies the solver (docs/embedded.md, "Into a firmware"): the problem
// from a generated header, the solver in static memory, set up once, then each control period the
// new state estimate, oracle and reference, one solve, and the input to apply - or a safe input
// when the solve does not end Solved. Here the "plant" is the nominal model and the period loop
// runs 200 times; on a vehicle it is a timer interrupt or an RTOS task. Its size is what the
// solver costs a real firmware (scripts/firmware_test.sh prints it).
// The solver is the automatic one without an interior point (HandOver::None): the smallest in RAM
// and flash; a step its Riccati paths do not solve (none on this loop) ends unsolved and the safe
// input flies it. With LBMPC_FIRMWARE_HAND_OVER (lbmpc_firmware_example_hand_over) the interior
// point takes such steps instead, at its cost in RAM and flash.
// With LBMPC_FIRMWARE_SOFT (lbmpc_firmware_example_soft): the soft variant (the terminal rows
// soft, docs/problem.md, with the interior point) flies the gust loop of loops.hpp, whose hard
// problem turns infeasible.
#include "board.hpp"
#include "firmware_solvers.hpp"
#include "loops.hpp"
#include "semihosting.hpp"
#if LBMPC_FIRMWARE_SOFT
#include "quad_N5_soft.hpp"
namespace quad = quad_N5_soft;
#else
#include "quad_N5.hpp"
namespace quad = quad_N5;
#endif

namespace {

using firmware::Scalar;  // float, or double on a double-precision FPU (firmware_config.hpp)
using Quad = firmware::QuadrotorLoop<Scalar>;
constexpr int n = quad::n, m = quad::m, N = quad::N;
#if LBMPC_FIRMWARE_SOFT
constexpr firmware::Loop kLoop = firmware::Loop::Gust;
#else
constexpr firmware::Loop kLoop = firmware::Loop::Hover;
#endif

// In static memory, constructed once: nothing is allocated, ever. The automatic solver: the
// Riccati paths, and (hand-over and soft variants) the interior point for the steps they hand over.
#if LBMPC_FIRMWARE_SOFT
firmware::AutoSoftN5 g_solver;
#elif LBMPC_FIRMWARE_HAND_OVER
firmware::AutoN5 g_solver;
#else
firmware::AutoLeanN5 g_solver;
#endif

// Step data the estimator and the learning would fill each period.
Scalar g_x_hat[n], g_L[n * n], g_M[n * m], g_t[n], g_xstar[n * N];

// What to apply when a solve fails: here level attitude and about the hover thrust (the hover
// step's u0 is 11.09), a stand-in for an input known to be safe for the vehicle. lbmpc's
// SafeController does better on the host: the last good plan, shifted, then a projection onto
// Fu u <= fu.
void safe_input(Scalar* u) {
  u[0] = u[1] = Scalar(0);
  u[2] = Scalar(11);
}

}  // namespace

int main() {
  // FixedAutoSettings::single_precision() in float, the defaults in double (firmware_solvers.hpp)
  lbmpc::embedded::FixedAutoSettings settings = firmware::auto_settings();
  settings.ipm.warm_start = lbmpc::WarmStart::Shifted;  // the default, written out: a hand-over after
                                                        // a hand-over starts from its plan
  if (const lbmpc::embedded::Check c = g_solver.setup(quad::problem, settings); !c.ok()) {
    firmware::Line line;
    line << "setup: " << c.field << ": " << c.reason;
    line.end();
    return 1;
  }
  int failures = 0;
  Quad::initial_state(kLoop, g_x_hat);
  for (int k = 0; k < 200; ++k) {  // one control period
    Scalar target[n];
    Quad::disturb(kLoop, k, g_x_hat);
    Quad::oracle(1.0, g_L, g_M, g_t);
    Quad::target(kLoop, k, target);
    for (int i = 0; i < N; ++i)
      for (int r = 0; r < n; ++r) g_xstar[r + n * i] = target[r];
    Scalar u[m];
    const lbmpc::embedded::StepView<Scalar> step{g_x_hat, g_L, g_M, g_t, g_xstar, nullptr};
    if (g_solver.update(step).ok() && g_solver.solve() == lbmpc::SolveStatus::Solved) {
      for (int i = 0; i < m; ++i) u[i] = g_solver.solution().u(i, 0);
    } else {
      ++failures;
      safe_input(u);
    }
    Quad::advance(quad::A, quad::B, quad::s, u, g_x_hat);  // the vehicle moves
  }
  firmware::Line line;
  // in whole millimetres: the example's one number printed, without double formatting (whose code
  // would count in the controller's flash)
  const Scalar millimetres = g_x_hat[8] * Scalar(1000);
  line << "example controller: 200 periods, " << failures << " failed solves, altitude "
       << static_cast<long>(millimetres + (millimetres < 0 ? Scalar(-0.5) : Scalar(0.5))) << " mm (target -1000)";
  line.end();
#if LBMPC_FIRMWARE_SOFT
  // The gust pushes the vehicle down to z = -0.17 m at step 80; the way back rings slowly at
  // N = 5: the host's double loop (the library's AutoSolver on the same problem) is at
  // z = -1.147 m after 200 periods. With the rows hard, steps 69..75 have no solution.
  return failures == 0 && g_x_hat[8] > -1.167f && g_x_hat[8] < -1.127f ? 0 : 1;
#else
  // The descent from 2 m is slow at N = 5: the host's hover loop (lbmpc scenario hover --N 5
  // --steps 200 --solver sparse-ipm) is at z = -1.108 m after 200 periods.
  return failures == 0 && g_x_hat[8] > -1.13f && g_x_hat[8] < -1.09f ? 0 : 1;
#endif
}
