#!/usr/bin/env python3
"""Soft QPs far outside their feasible set, every solver (docs/dense.md, "Its cost"): the example
systems (examples/systems/*.problem.json) with every state and terminal row softened (l1 = 1e4,
l2 0 and 5), at states drawn uniformly within 1.5 times their state box's half widths and targets
within half of it. Prints, per system and l2, the solves that did not end Solved, the dense
solver's working-set changes (median, max), how many of them ran past 1000 (its default before
soft rows) and the largest relative u0 differences between the solvers.

Usage: PYTHONPATH=BUILD/python /usr/bin/python3 scripts/soft_far_states.py [--states 60] [--seed 35]
"""
import argparse
import glob
import os

import numpy as np

import lbmpc


def state_box(problem):
    """The box that stage 0's rows on a single state give (1 where a side is open)."""
    n = problem.dims.n
    upper, lower = np.ones(n), -np.ones(n)
    F, f = problem.stages[0].Fx, problem.stages[0].fx
    for r in range(F.shape[0]):
        nonzero = np.nonzero(F[r])[0]
        if len(nonzero) != 1:
            continue
        i = nonzero[0]
        if F[r, i] > 0:
            upper[i] = f[r] / F[r, i]
        else:
            lower[i] = f[r] / F[r, i]
    return 0.5 * (upper + lower), 0.5 * (upper - lower)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--states", type=int, default=60)
    parser.add_argument("--seed", type=int, default=35)
    args = parser.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    for path in sorted(glob.glob(os.path.join(root, "examples", "systems", "*.problem.json"))):
        hard = lbmpc.read_problem_file(path)
        centre, half = state_box(hard)
        for l2 in (0.0, 5.0):
            p = hard.softened(1e4, l2)
            # the sampled states are unrelated: every solve from scratch (the interior point's
            # default warm start would start from the last state's solution)
            cold = lbmpc.IpmSettings()
            cold.warm_start = lbmpc.WarmStart.Cold
            auto_options = lbmpc.SolverOptions(lbmpc.SolverKind.Auto)
            auto_options.ipm.warm_start = lbmpc.WarmStart.Cold
            solvers = [lbmpc.SparseIpmSolver(p, cold), lbmpc.DenseActiveSetSolver(p), lbmpc.AutoSolver(p, auto_options)]
            rng = np.random.default_rng(args.seed)
            unsolved, changes, softened = [], [], 0
            worst = {"dense-active-set": 0.0, "auto": 0.0}
            for k in range(args.states):
                step = lbmpc.StepData(p.dims)
                step.x_hat = centre + 1.5 * half * rng.uniform(-1, 1, len(centre))
                step.set_constant_reference(centre + 0.5 * half * rng.uniform(-1, 1, len(centre)))
                answers = []
                for s in solvers:
                    s.update(step)
                    answers.append((s.solve(), s.solution.u0.copy()))
                changes.append(solvers[1].info.iterations)
                if any(status != lbmpc.SolveStatus.Solved for status, _ in answers):
                    unsolved.append((k, [str(status) for status, _ in answers]))
                    continue
                softened += solvers[0].info.softened
                scale = max(1.0, np.abs(answers[0][1]).max())
                for name, (_, u0) in zip(worst, answers[1:]):
                    worst[name] = max(worst[name], np.abs(u0 - answers[0][1]).max() / scale)
            print(f"{os.path.basename(path)} l2 {l2:g}: {p.soft_row_count()} soft rows, {len(unsolved)} of "
                  f"{args.states} not solved {unsolved[:3]}, softened {softened}; dense changes median "
                  f"{int(np.median(changes))} max {max(changes)} (past 1000: {sum(c > 1000 for c in changes)}); "
                  f"u0 vs the interior point: dense {worst['dense-active-set']:.1e}, auto {worst['auto']:.1e}")


if __name__ == "__main__":
    main()
