#!/usr/bin/env python3
"""Issue #35's loops, hard against soft (figures of the flights, not timing: run it anywhere).

Usage: scripts/soft_loops.py BUILD/lbmpc --out DIR [--seeds 1,2,3,4,5] [--flights 20]
                             [--horizons 5,15,30] [--steps 2000]

1. `lbmpc scenario disturbed --N N --steps STEPS --seed S` (auto) with the hard quadrotor and with
   its soft variant (`--soft`), for each N and seed: steps with no solution (failures), fallbacks,
   softened steps, the largest slack, the steps whose nominal state leaves the state box (and the
   worst such violation) and the tracking cost.
2. `lbmpc simulate --scenario steps --oracle ORACLE --disturbance 10 --thrust-efficiency 0.82
   --seed S` (the true plant, learning on), S = 1..FLIGHTS, for the oracles ekf, rls and none, hard
   and soft: flights with fallbacks and their steps, flights whose true state left a state
   constraint and those steps (and the worst violation), softened steps, the mean tracking cost.

It writes DIR/soft_loops.json and DIR/soft_loops.md (the tables of docs/reliability.md, "Soft rows").
"""
import argparse
import json
import os
import statistics
import subprocess


def scenario(cli, N, steps, seed, soft):
    cmd = [cli, "scenario", "disturbed", "--N", str(N), "--steps", str(steps), "--seed", str(seed), "--json"]
    if soft:
        cmd.append("--soft")
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)


def simulate(cli, out, oracle, seed, soft):
    directory = os.path.join(out, f"sim_{oracle}_{seed}_{'soft' if soft else 'hard'}")
    cmd = [cli, "simulate", "--scenario", "steps", "--oracle", oracle, "--disturbance", "10",
           "--thrust-efficiency", "0.82", "--seed", str(seed), "--out", directory, "--no-plot", "--json"]
    if soft:
        cmd.append("--soft")
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)["flights"][0]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("cli")
    parser.add_argument("--out", required=True)
    parser.add_argument("--seeds", default="1,2,3,4,5")
    parser.add_argument("--flights", type=int, default=20)
    parser.add_argument("--horizons", default="5,15,30")
    parser.add_argument("--steps", type=int, default=2000)
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    seeds = [int(s) for s in args.seeds.split(",")]
    lines = ["| N | seed | failures hard / soft | fallbacks hard / soft | softened steps | largest slack "
             "| state violations hard / soft (worst) | tracking cost hard / soft |",
             "|---|---|---|---|---|---|---|---|"]
    loops = []
    for N in [int(n) for n in args.horizons.split(",")]:
        for seed in seeds:
            hard, soft = scenario(args.cli, N, args.steps, seed, False), scenario(args.cli, N, args.steps, seed, True)
            loops.append({"N": N, "seed": seed, "hard": hard, "soft": soft})
            lines.append(f"| {N} | {seed} | {hard['failures']} / {soft['failures']} | {hard['fallbacks']} / "
                         f"{soft['fallbacks']} | {soft['softened_steps']} | {soft['max_slack']:.3g} | "
                         f"{hard['state_violations']} ({hard['max_state_violation']:.3g}) / "
                         f"{soft['state_violations']} ({soft['max_state_violation']:.3g}) | "
                         f"{hard['tracking_cost']:.1f} / {soft['tracking_cost']:.1f} |")
    lines += ["", "| oracle | variant | flights with fallbacks (steps) | flights with true-state violations (steps, "
              "worst) | softened steps | tracking cost mean |", "|---|---|---|---|---|---|"]
    flights = []
    for oracle in ("ekf", "rls", "none"):
        for soft in (False, True):
            runs = [simulate(args.cli, args.out, oracle, s, soft) for s in range(1, args.flights + 1)]
            flights.append({"oracle": oracle, "soft": soft, "flights": runs})
            fell = [r for r in runs if r["fallbacks"] > 0]
            left = [r for r in runs if r["state_violations"] > 0]
            worst = max((r["max_state_violation"] for r in runs), default=0.0)
            lines.append(f"| {oracle} | {'soft' if soft else 'hard'} | {len(fell)} ({sum(r['fallbacks'] for r in runs)}) | "
                         f"{len(left)} ({sum(r['state_violations'] for r in runs)}, {worst:.3g}) | "
                         f"{sum(r['softened_steps'] for r in runs)} | "
                         f"{statistics.mean(r['tracking_cost'] for r in runs):.2f} |")
    with open(os.path.join(args.out, "soft_loops.json"), "w") as f:
        json.dump({"loops": loops, "flights": flights}, f, indent=1)
    with open(os.path.join(args.out, "soft_loops.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
