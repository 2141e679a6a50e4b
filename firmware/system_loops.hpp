#pragma once
// The closed loops of any designed system on board (docs/embedded.md, "Any designed system on
// board"), written with plain arrays so that one definition serves the firmware (float,
// system_main.cpp) and the host program that computes its reference answers in double
// (system_reference.cpp, which also checks them against the library's lbmpc::fly_system, so that
// this file cannot drift from it). The host reads the system file and writes what the loops need
// into the reference header as a SystemLoopData: the initial state, the references of every step
// (as runs of one target) and the learned entries of the oracle.
//
//   targets:          the system's references from its initial state, on the nominal model
//                     (`lbmpc scenario --system`'s reference loop), the oracle constant at the
//                     system's priors;
//   targets-varying:  the same with every learned entry moving inside its bounds,
//                     (lower + upper) / 2 + 0.8 (upper - lower) / 2 sin(2 pi k / 100): the
//                     learned model, hence the factorisation, changes every step, as in flight.
// Plant: x_{k+1} = A x_k + B u_k + s (the nominal model), no noise.
#include <cmath>

namespace firmware {

enum class SystemLoop { Targets, TargetsVarying };
inline constexpr SystemLoop kSystemLoops[] = {SystemLoop::Targets, SystemLoop::TargetsVarying};
inline constexpr int kSystemLoopCount = sizeof(kSystemLoops) / sizeof(kSystemLoops[0]);
// tables written in kSystemLoops' order are indexed by SystemLoop
static_assert(kSystemLoops[0] == SystemLoop::Targets && kSystemLoops[1] == SystemLoop::TargetsVarying);

constexpr const char* system_loop_name(SystemLoop loop) {
  return loop == SystemLoop::Targets ? "targets" : "targets-varying";
}

// Which matrix a learned entry corrects (lbmpc::ParameterKind's order).
enum class Entry { L = 0, M = 1, t = 2 };

// A system's loop data (the host's reference header defines one as `loop`).
struct SystemLoopData {
  int n = 0, m = 0;
  int steps = 0;                    // steps flown per loop
  const double* x0 = nullptr;       // n: the state the loops start from
  int target_runs = 0;              // runs of one reference
  const int* run_starts = nullptr;  // target_runs, increasing from 0: first step of each run
  const double* targets = nullptr;  // n x target_runs, column-major: the run's target
  int parameters = 0;               // learned entries
  const int* entry = nullptr;       // parameters: an Entry
  const int* row = nullptr;         // parameters
  const int* col = nullptr;         // parameters (unused for t)
  const double* lower = nullptr;    // parameters: bounds of each entry
  const double* upper = nullptr;
  const double* prior = nullptr;    // parameters: the constant oracle's value
};

// The target of step k (every stage of the horizon gets the same one).
inline const double* system_target(const SystemLoopData& d, int k) {
  int run = 0;
  while (run + 1 < d.target_runs && d.run_starts[run + 1] <= k) ++run;
  return d.targets + d.n * run;
}

// The value of learned entry i at step k of `loop`.
inline double system_entry(const SystemLoopData& d, SystemLoop loop, int i, int k) {
  if (loop == SystemLoop::Targets) return d.prior[i];
  constexpr double kPi = 3.14159265358979323846;
  return 0.5 * (d.lower[i] + d.upper[i]) + 0.8 * 0.5 * (d.upper[i] - d.lower[i]) * std::sin(2.0 * kPi * k / 100.0);
}

// The oracle at step k of `loop`: L (n x n), M (n x m) column-major, t.
template <class S>
void system_oracle(const SystemLoopData& d, SystemLoop loop, int k, S* L, S* M, S* t) {
  for (int i = 0; i < d.n * d.n; ++i) L[i] = S(0);
  for (int i = 0; i < d.n * d.m; ++i) M[i] = S(0);
  for (int i = 0; i < d.n; ++i) t[i] = S(0);
  for (int i = 0; i < d.parameters; ++i) {
    const S value = S(system_entry(d, loop, i, k));
    switch (static_cast<Entry>(d.entry[i])) {
      case Entry::L: L[d.row[i] + d.n * d.col[i]] = value; break;
      case Entry::M: M[d.row[i] + d.n * d.col[i]] = value; break;
      case Entry::t: t[d.row[i]] = value; break;
    }
  }
}

// x <- A x + B u + s (A, B column-major, as in the problem views); n, m at most kMaxSize.
inline constexpr int kMaxSize = 64;
template <class T, class S>
void system_advance(int n, int m, const T* A, const T* B, const T* s, const S* u, S* x) {
  S next[kMaxSize];
  for (int r = 0; r < n; ++r) {
    S sum = S(s[r]);
    for (int c = 0; c < n; ++c) sum += S(A[r + n * c]) * x[c];
    for (int c = 0; c < m; ++c) sum += S(B[r + n * c]) * u[c];
    next[r] = sum;
  }
  for (int r = 0; r < n; ++r) x[r] = next[r];
}

}  // namespace firmware
