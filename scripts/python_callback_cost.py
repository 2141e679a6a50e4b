#!/usr/bin/python3
"""What a Python oracle and plant cost per step of lbmpc.simulate (docs/systems.md).

Flies the same closed loop four ways: the library's oracle and plant; a Python oracle that learns
with the library's RLS and returns its (L, M, t); a Python plant that advances the library's plant
(step, measure, state: three calls); both. The logs are the same bit for bit (checked here), so the
solves are the same and the difference in wall time per step is what the callbacks cost: the calls
into Python with the GIL taken back, and the NumPy conversions of x, u, x_next, L, M, t.

Usage: PYTHONPATH=build/python taskset -c 1 /usr/bin/python3 scripts/python_callback_cost.py [--steps K] [--repeat R]
"""
import argparse
import os
import statistics
import time

import numpy as np

import lbmpc

HERE = os.path.dirname(os.path.abspath(__file__))


class Oracle:
    def __init__(self, inner):
        self.inner = inner

    def observe(self, x, u, x_next):
        self.inner.observe(x, u, x_next)
        return self.inner.matrices()


class Plant:
    def __init__(self, inner):
        self.inner = inner

    def reset(self, x0):
        self.inner.reset(x0)

    def step(self, u):
        self.inner.step(u)

    def measure(self):
        return self.inner.measure()

    def state(self):
        return self.inner.state()


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--system", default=os.path.join(HERE, "..", "examples", "systems", "double_integrator.system.json"))
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    system = lbmpc.System(args.system)
    system.problem()  # designed once, outside the timing
    ways = {
        "library oracle and plant": lambda: (None, None),
        "Python oracle": lambda: (Oracle(system.make_oracle()), None),
        "Python plant": lambda: (None, Plant(system.make_plant())),
        "Python oracle and plant": lambda: (Oracle(system.make_oracle()), Plant(system.make_plant())),
    }
    per_step, reference = {}, None
    for _ in range(args.repeat):
        for name, make in ways.items():  # interleaved, so a slow moment hits every way alike
            oracle, plant = make()
            start = time.perf_counter()
            log = lbmpc.simulate(system, oracle=oracle, plant=plant, steps=args.steps)
            per_step.setdefault(name, []).append((time.perf_counter() - start) / args.steps * 1e6)
            if reference is None:
                reference = log
            assert all(np.array_equal(log[k], reference[k]) for k in ("x_true", "u", "parameters")), name
    base = statistics.median(per_step["library oracle and plant"])
    print(f"{system!r}, {args.steps} steps, median of {args.repeat} runs (us per step)")
    for name, values in per_step.items():
        m = statistics.median(values)
        print(f"  {name:<26} {m:8.2f}   callbacks {m - base:+7.2f}")


if __name__ == "__main__":
    main()
