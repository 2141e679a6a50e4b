#pragma once
// The closed loops the bare-metal test flies (docs/embedded.md, "A bare-metal Cortex-M4F"): the
// scenarios of lbmpc-qp.md on the quadrotor's nominal model, written with plain arrays so that the
// same definitions serve the firmware (float) and the host program that computes its reference
// answers in double (reference.cpp, which also checks them against lbmpc::quadrotor and the
// library's scenarios, so that this file cannot drift from them).
//
//   hover:          from hover at 2 m to hover at 1 m, constant oracle;
//   steps:          from hover at 1 m, 1 m left for 80 steps, back for 80, ...; roll saturates;
//   hover-varying:  hover with the varying oracle (factor 1 + 0.2 sin(2 pi k / 100)): the
//                   learned model, hence the factorisation, changes every step, as in flight;
//   gust:           hover at 1 m, and at step 40 a downdraft adds 2 m/s to vz: on the way back
//                   the hard problem is infeasible at steps 69..75 (N = 5); the soft variant (the
//                   terminal rows soft) answers them with slack. Flown by the solvers with soft rows.
// Plant: x_{k+1} = A x_k + B u_k + s (the nominal model), no noise but the gust.
#include <cmath>

namespace firmware {

enum class Loop { Hover, Steps, HoverVarying, Gust };
inline constexpr Loop kLoops[] = {Loop::Hover, Loop::Steps, Loop::HoverVarying};
inline constexpr int kLoopCount = sizeof(kLoops) / sizeof(kLoops[0]);
// kLoops lists the loops in the enum's order: tables written in kLoops' order are indexed by Loop.
static_assert(kLoops[0] == Loop::Hover && kLoops[1] == Loop::Steps && kLoops[2] == Loop::HoverVarying && kLoopCount == 3);
// The loops of the solvers with soft rows: the three above (their soft answers are the hard ones)
// and the gust, in the enum's order as well.
inline constexpr Loop kSoftLoops[] = {Loop::Hover, Loop::Steps, Loop::HoverVarying, Loop::Gust};
inline constexpr int kSoftLoopCount = sizeof(kSoftLoops) / sizeof(kSoftLoops[0]);
static_assert(kSoftLoops[3] == Loop::Gust && kSoftLoopCount == 4);

constexpr const char* loop_name(Loop loop) {
  return loop == Loop::Hover ? "hover" : loop == Loop::Steps ? "steps" : loop == Loop::Gust ? "gust" : "hover-varying";
}

// Steps flown per loop: hover settles within about 100 steps; steps covers two left-and-back
// cycles (four target changes).
constexpr int loop_steps(Loop loop) { return loop == Loop::Steps ? 320 : 120; }
// The longest loop (sizes the firmware's per-step buffers).
constexpr int max_loop_steps() {
  int longest = 0;
  for (Loop loop : kSoftLoops) longest = loop_steps(loop) > longest ? loop_steps(loop) : longest;
  return longest;
}
// The gust: its step and the vz it adds (m/s, north-east-down: down).
inline constexpr int kGustStep = 40;
inline constexpr double kGustVz = 2.0;
inline constexpr int kMaxLoopSteps = max_loop_steps();

template <class S>
struct QuadrotorLoop {
  static constexpr int n = 10, m = 3;
  static constexpr int kZ = 8, kY = 4;  // state indices of z (down) and y (east)
  static constexpr double kPi = 3.14159265358979323846;

  static constexpr int kVz = 9;          // state index of vz (down)
  // The state the loop starts from.
  static void initial_state(Loop loop, S* x) {
    for (int i = 0; i < n; ++i) x[i] = S(0);
    x[kZ] = loop == Loop::Steps || loop == Loop::Gust ? S(-1) : S(-2);
  }
  // What the loop's weather does to the state before step k is solved (the gust).
  static void disturb(Loop loop, int k, S* x) {
    if (loop == Loop::Gust && k == kGustStep) x[kVz] += S(kGustVz);
  }
  // The hover point tracked at step k (every stage of the horizon gets the same one).
  static void target(Loop loop, int k, S* x) {
    for (int i = 0; i < n; ++i) x[i] = S(0);
    x[kZ] = S(-1);
    if (loop == Loop::Steps && (k / 80) % 2 == 0) x[kY] = S(-1);
  }
  // The oracle factor at step k (1 for the constant oracle).
  static double oracle_factor(Loop loop, int k) {
    return loop == Loop::HoverVarying ? 1.0 + 0.2 * std::sin(2.0 * kPi * k / 100.0) : 1.0;
  }
  // The quadrotor's oracle of lbmpc-qp.md scaled by `factor`: L (n x n), M (n x m) column-major, t.
  static void oracle(double factor, S* L, S* M, S* t) {
    for (int i = 0; i < n * n; ++i) L[i] = S(0);
    for (int i = 0; i < n * m; ++i) M[i] = S(0);
    for (int i = 0; i < n; ++i) t[i] = S(0);
    const auto l = [&](int r, int c) -> S& { return L[r + n * c]; };
    const auto mm = [&](int r, int c) -> S& { return M[r + n * c]; };
    l(3, 2) = l(3, 3) = l(7, 6) = l(7, 7) = S(0.01 * factor);
    mm(3, 0) = mm(7, 1) = S(0.001 * factor);
    mm(9, 2) = S(1e-5 * factor);
    t[1] = t[3] = t[5] = t[7] = S(1e-3 * factor);
    t[8] = S(1e-5 * factor);
    t[9] = S(80 * 1e-5 * factor);
  }
  // x <- A x + B u + s (A, B column-major, as in the problem views).
  template <class T>
  static void advance(const T* A, const T* B, const T* s, const S* u, S* x) {
    S next[n];
    for (int r = 0; r < n; ++r) {
      S sum = S(s[r]);
      for (int c = 0; c < n; ++c) sum += S(A[r + n * c]) * x[c];
      for (int c = 0; c < m; ++c) sum += S(B[r + n * c]) * u[c];
      next[r] = sum;
    }
    for (int r = 0; r < n; ++r) x[r] = next[r];
  }
};

}  // namespace firmware
