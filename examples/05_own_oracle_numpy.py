#!/usr/bin/python3
"""Your own learner in the loop: plain NumPy least squares on the 3-zone building.

The building (examples/systems/building.system.json) heats to the bottom of its 19-24 degC comfort
band. Its model knows a constant 5 degC outside; the true building gets a two-day cold snap and
daily occupancy gains. This oracle fits the unmodelled heat gain of every row (an offset t) by least
squares over a sliding window of the last transitions; the library clamps each estimate into the
bounds of the file's `learning.parameters`, so the design's constraints hold whatever it returns.

Run:  PYTHONPATH=build/python /usr/bin/python3 examples/05_own_oracle_numpy.py
"""
import os

import numpy as np

import lbmpc

HERE = os.path.dirname(os.path.abspath(__file__))


class WindowLeastSquares:
    """t = the mean residual x_next - (A x + B u + s) of each row over the last `window` steps,
    the least-squares fit of a constant offset (only the rows the file learns are returned)."""

    name = "numpy-window-ls"

    def __init__(self, problem, rows, window=8):
        self.A, self.B, self.s = problem.A, problem.B, problem.s
        self.rows = rows
        self.window = window
        self.residuals = []

    def observe(self, x, u, x_next):
        self.residuals.append(x_next - (self.A @ x + self.B @ u + self.s))
        recent = np.array(self.residuals[-self.window:])        # window x n
        ones = np.ones((len(recent), 1))
        fit, *_ = np.linalg.lstsq(ones, recent, rcond=None)      # 1 x n: the offset of each row
        t = np.zeros(self.A.shape[0])
        t[self.rows] = fit[0, self.rows]
        return None, None, t                                     # L and M stay zero


def main():
    building = lbmpc.System(os.path.join(HERE, "systems", "building.system.json"))
    problem = building.problem()
    rows = [p.row for p in building.structure.parameters]
    print(f"{building!r}; the design's guarantee holds: {building.design_report()['invariant']}")
    print(f"{'oracle':<18} {'seed':>4} {'tracking cost':>14} {'settled':>9} {'comfort violations':>19} {'failures':>9}")
    totals = {}
    for seed in range(1, 6):
        for label, oracle in (("none", "none"), ("rls (library)", "rls"),
                              ("numpy window LS", WindowLeastSquares(problem, rows))):
            log = lbmpc.simulate(building, oracle=oracle, seed=seed)
            f = log["figures"]
            totals.setdefault(label, []).append(f["tracking_cost"])
            print(f"{label:<18} {seed:>4} {f['tracking_cost']:>14.3f} {f['settled_tracking_cost']:>9.3f} "
                  f"{f['state_violations']:>19} {f['failures']:>9}")
    base = np.mean(totals["none"])
    for label, costs in totals.items():
        print(f"mean tracking cost {label}: {np.mean(costs):.3f} ({np.mean(costs) / base:.2f} x none)")
    if not np.mean(totals["numpy window LS"]) < 0.5 * base:
        raise SystemExit("the NumPy learner did not halve the tracking cost of the nominal model")


if __name__ == "__main__":
    main()
