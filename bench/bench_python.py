#!/usr/bin/python3
"""Python overhead per solve: solve() timed from Python against the solver's own C++ time.

Usage: PYTHONPATH=build/python /usr/bin/python3 bench/bench_python.py [--N 5] [--solves 5000]
Each solve re-solves the quadrotor hover step (N = 5 by default) cold; the Python time is
time.perf_counter_ns() around solver.solve() (the call, the GIL release and re-acquire, the
status conversion); the C++ time is solver.info.solve_time_us measured inside solve(). Prints
median and p99 of both and of their difference, per solver.
"""
import argparse
import time

import numpy as np

import lbmpc


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--N", type=int, default=5)
    parser.add_argument("--solves", type=int, default=5000)
    args = parser.parse_args()
    p = lbmpc.quadrotor.problem(args.N)
    step = lbmpc.StepData(p.dims)
    lbmpc.quadrotor.set_constant_oracle(step)
    step.x_hat = lbmpc.quadrotor.hover_state(-2.0)
    step.set_constant_reference(lbmpc.quadrotor.hover_state(-1.0))
    print(f"N = {args.N}, {args.solves} solves each; build {lbmpc.build_info()}")
    for kind in [lbmpc.SolverKind.SparseIpm, lbmpc.SolverKind.DenseActiveSet]:
        options = lbmpc.SolverOptions(kind)
        options.active_set.warm_start = lbmpc.ActiveSetWarmStart.Cold
        options.ipm.warm_start = lbmpc.WarmStart.Cold
        solver = lbmpc.make_solver(p, options)
        solver.update(step)
        python_us, cpp_us = np.empty(args.solves), np.empty(args.solves)
        for i in range(args.solves):
            t0 = time.perf_counter_ns()
            solver.solve()
            python_us[i] = (time.perf_counter_ns() - t0) / 1000.0
            cpp_us[i] = solver.info.solve_time_us
        overhead = python_us - cpp_us
        q = lambda a: f"median {np.median(a):8.2f} us, p99 {np.percentile(a, 99):8.2f} us"
        print(f"{str(kind):17s} python {q(python_us)} | c++ {q(cpp_us)} | overhead {q(overhead)}")


if __name__ == "__main__":
    main()
