#!/usr/bin/env python3
"""Issue #7's timing targets against one run of `lbmpc bench` (a benchmark, not a test: run it on
an idle machine, pinned to one core).

Usage: scripts/perf_targets.py BUILD/lbmpc --out DIR [--pin CPU] [--steps 1000] [--solver auto]
                               [--horizons 5,10,15,30,60,120,240]

Runs `lbmpc bench` on the three scenarios of the issue (hover, hover with a varying oracle, steps)
over N = 5..240, once with the chosen solver alone and once with the sparse interior point alone
(in the same run, one after the other: a bench of several solvers interleaves them every step, and
their caches then evict each other's data). It prints, per scenario and N, the solver's median and
p99 beside the target the issue derives from the reference solvers it measured on this machine
kind (HPIPM, qpOASES, OSQP and the original LBmpcIPM, none of which Debian packages, so they
cannot be re-run here: the targets are the issue's published figures), and the ratio to the
interior point.
"""
import argparse
import json
import os
import subprocess
import sys

HORIZONS = [5, 10, 15, 30, 60, 120, 240]
# Best median of the reference solvers in issue #7's hover table (us), per N; the target is half.
HOVER_BEST = {5: 5.8, 10: 11.3, 15: 19.2, 30: 13, 60: 27, 120: 60, 240: 123}
# The stated targets where it gives them (median us, p99 us or None).
VARYING_TARGET = {5: (9, None), 30: (140, None), 240: (1300, None)}
STEPS_TARGET = {5: (4.4, 24), 30: (46, 585), 240: (2500, 6100)}


def run_bench(cli, out, scenario, oracle, steps, pin, horizons, solver):
    directory = os.path.join(out, f"{scenario}-{oracle}-{solver}")
    cmd = [cli, "bench", "--scenario", scenario, "--oracle", oracle, "--solvers", solver, "--horizons",
           ",".join(map(str, horizons)), "--steps", str(steps), "--out", directory, "--quiet"]
    if pin is not None:
        cmd = ["taskset", "-c", pin] + cmd
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(os.path.join(directory, "results.json")) as f:
        return json.load(f)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("cli")
    parser.add_argument("--out", required=True)
    parser.add_argument("--pin", default=None, help="taskset CPU list, e.g. 1")
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--solver", default="auto")
    parser.add_argument("--horizons", default=",".join(map(str, HORIZONS)))
    args = parser.parse_args()
    horizons = [int(x) for x in args.horizons.split(",")]

    met = missed = 0
    for scenario, oracle in [("hover", "constant"), ("hover", "varying"), ("steps", "constant")]:
        results = run_bench(args.cli, args.out, scenario, oracle, args.steps, args.pin, horizons, args.solver)
        reference = run_bench(args.cli, args.out, scenario, oracle, args.steps, args.pin, horizons, "sparse-ipm")
        rows = {(r["solver"], r["N"]): r for r in results["results"] + reference["results"]}
        print(f"\n### {scenario}, {oracle} oracle ({args.solver}; {results['steps']} steps per N)\n")
        print("| N | median us | p99 us | p99/median | target median / p99 | met | failures |"
              " vs sparse-ipm (same run) |")
        print("|---:|---:|---:|---:|---:|:---:|---:|---:|")
        for N in horizons:
            r = rows.get((args.solver, N))
            if r is None:
                continue
            if scenario == "hover" and oracle == "constant":
                target = (HOVER_BEST[N] / 2, None) if N in HOVER_BEST else None
            elif scenario == "hover":
                target = VARYING_TARGET.get(N)
            else:
                target = STEPS_TARGET.get(N)
            ok = None
            text = "-"
            if target:
                ok = r["median_us"] <= target[0] and (target[1] is None or r["p99_us"] <= target[1])
                ok = ok and r["failures"] == 0
                text = f"{target[0]:g}" + (f" / {target[1]:g}" if target[1] else "")
                met += ok
                missed += not ok
            ipm = rows.get(("sparse-ipm", N))
            speedup = f"{ipm['median_us'] / r['median_us']:.0f}x" if ipm else "-"
            print(f"| {N} | {r['median_us']:.1f} | {r['p99_us']:.1f} | {r['p99_us'] / r['median_us']:.2f} | {text} |"
                  f" {'-' if ok is None else ('yes' if ok else 'NO')} | {r['failures']} | {speedup} |")
    print(f"\ntargets met: {met}, missed: {missed}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
