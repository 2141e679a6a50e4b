#!/usr/bin/env python3
"""Issue #35's speed targets for soft rows on the disturbed loop (a benchmark, not a test: run it
on an idle machine, pinned to one core).

Usage: scripts/soft_steps.py BUILD/lbmpc --out DIR [--pin CPU] [--steps 2000] [--seeds 1,2,3,4,5]
                             [--horizons 5,30,240]

For each seed and N it flies `lbmpc scenario disturbed` once with the hard quadrotor and auto (the
fallback flies its infeasible steps) and records every step (`--record`), then replays that one QP
sequence four times, one solver per process (`lbmpc bench --replay`, warm starts carried over):
auto on the hard problem, auto on the soft quadrotor (`--soft`), and the interior point started
cold on each. The steps are split by the hard auto's status: on the feasible ones (Solved) the
issue asks for soft auto's median and p99 at most 1.2x the hard auto's; on the infeasible ones
(PrimalInfeasible), for soft auto's p99 at most 1/4 of the hard interior point's cold median there
(what those steps cost before: proving infeasibility). It also prints the interior point's time
per iteration soft against hard (the cost of the slacks), and writes DIR/soft_steps.json and
DIR/soft_steps.md.
"""
import argparse
import csv
import json
import os
import statistics
import subprocess


def run(cmd, pin):
    if pin is not None:
        cmd = ["taskset", "-c", pin] + cmd
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def replay(cli, record, directory, solver, soft, pin):
    cmd = [cli, "bench", "--replay", record, "--solvers", solver, "--out", directory, "--quiet", "--no-plot"]
    if solver == "sparse-ipm":
        cmd += ["--warm-start", "cold"]
    if soft:
        cmd.append("--soft")
    run(cmd, pin)
    with open(os.path.join(directory, "solves.csv"), newline="") as f:
        return [(row["status"], float(row["solve_us"]), int(row["iterations"])) for row in csv.DictReader(f)]


def quantile(values, q):
    if not values:
        return float("nan")
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("cli", help="the lbmpc binary of a Release build")
    parser.add_argument("--out", required=True)
    parser.add_argument("--pin", default="1", help="CPU for taskset (empty: no pinning)")
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--seeds", default="1,2,3,4,5")
    parser.add_argument("--horizons", default="5,30,240")
    args = parser.parse_args()
    pin = args.pin or None
    os.makedirs(args.out, exist_ok=True)
    seeds = [int(s) for s in args.seeds.split(",")]
    results = []
    for N in [int(n) for n in args.horizons.split(",")]:
        feasible = {"hard": [], "soft": []}
        infeasible = {"soft": [], "ipm_hard": [], "ipm_soft": []}
        per_iteration = {"hard": [], "soft": []}
        iterations = {"hard": [], "soft": []}
        unsolved_soft = 0
        for seed in seeds:
            base = os.path.join(args.out, f"N{N}_seed{seed}")
            os.makedirs(base, exist_ok=True)
            record = os.path.join(base, "record.jsonl")
            run([args.cli, "scenario", "disturbed", "--N", str(N), "--steps", str(args.steps), "--seed", str(seed),
                 "--solver", "auto", "--record", record], None)
            hard = replay(args.cli, record, os.path.join(base, "auto_hard"), "auto", False, pin)
            soft = replay(args.cli, record, os.path.join(base, "auto_soft"), "auto", True, pin)
            ipm_hard = replay(args.cli, record, os.path.join(base, "ipm_hard"), "sparse-ipm", False, pin)
            ipm_soft = replay(args.cli, record, os.path.join(base, "ipm_soft"), "sparse-ipm", True, pin)
            for k, (status, us, _) in enumerate(hard):
                unsolved_soft += soft[k][0] != "solved"
                if status == "solved":
                    feasible["hard"].append(us)
                    feasible["soft"].append(soft[k][1])
                elif status == "primal_infeasible":
                    infeasible["soft"].append(soft[k][1])
                    infeasible["ipm_hard"].append(ipm_hard[k][1])
                    infeasible["ipm_soft"].append(ipm_soft[k][1])
            for name, steps in (("hard", ipm_hard), ("soft", ipm_soft)):
                per_iteration[name] += [us / it for status, us, it in steps if it > 0 and status == "solved"]
                iterations[name] += [it for status, us, it in steps if status == "solved"]
        row = {
            "N": N, "seeds": seeds, "steps": args.steps * len(seeds),
            "feasible_steps": len(feasible["hard"]), "infeasible_steps": len(infeasible["soft"]),
            "soft_unsolved": unsolved_soft,
            "hard_median_us": statistics.median(feasible["hard"]), "hard_p99_us": quantile(feasible["hard"], 0.99),
            "soft_median_us": statistics.median(feasible["soft"]), "soft_p99_us": quantile(feasible["soft"], 0.99),
            "infeasible_soft_median_us": statistics.median(infeasible["soft"]) if infeasible["soft"] else None,
            "infeasible_soft_p99_us": quantile(infeasible["soft"], 0.99) if infeasible["soft"] else None,
            "infeasible_soft_max_us": max(infeasible["soft"]) if infeasible["soft"] else None,
            "infeasible_ipm_cold_median_us": statistics.median(infeasible["ipm_hard"]) if infeasible["soft"] else None,
            "infeasible_soft_ipm_cold_median_us": statistics.median(infeasible["ipm_soft"]) if infeasible["soft"] else None,
            "ipm_us_per_iteration_hard": statistics.median(per_iteration["hard"]),
            "ipm_us_per_iteration_soft": statistics.median(per_iteration["soft"]),
            "ipm_mean_iterations_hard": statistics.mean(iterations["hard"]),
            "ipm_mean_iterations_soft": statistics.mean(iterations["soft"]),
        }
        row["median_ratio"] = row["soft_median_us"] / row["hard_median_us"]
        row["p99_ratio"] = row["soft_p99_us"] / row["hard_p99_us"]
        if row["infeasible_steps"]:
            row["infeasible_p99_over_ipm_median"] = row["infeasible_soft_p99_us"] / row["infeasible_ipm_cold_median_us"]
        row["ipm_per_iteration_ratio"] = row["ipm_us_per_iteration_soft"] / row["ipm_us_per_iteration_hard"]
        results.append(row)
        print(json.dumps(row))

    lines = ["| N | feasible steps | auto hard median / p99 (us) | auto soft median / p99 (us) | ratio median / p99 "
             "| infeasible steps | auto soft there: median / p99 / max (us) | hard IPM cold median there (us) "
             "| p99 / IPM median | IPM us per iteration hard / soft (ratio) | IPM iterations hard / soft |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        inf = (f"{r['infeasible_soft_median_us']:.1f} / {r['infeasible_soft_p99_us']:.1f} / "
               f"{r['infeasible_soft_max_us']:.1f} | {r['infeasible_ipm_cold_median_us']:.1f} | "
               f"{r['infeasible_p99_over_ipm_median']:.3f}") if r["infeasible_steps"] else "- | - | -"
        lines.append(f"| {r['N']} | {r['feasible_steps']} | {r['hard_median_us']:.1f} / {r['hard_p99_us']:.1f} | "
                     f"{r['soft_median_us']:.1f} / {r['soft_p99_us']:.1f} | {r['median_ratio']:.2f} / "
                     f"{r['p99_ratio']:.2f} | {r['infeasible_steps']} | {inf} | "
                     f"{r['ipm_us_per_iteration_hard']:.2f} / {r['ipm_us_per_iteration_soft']:.2f} "
                     f"({r['ipm_per_iteration_ratio']:.2f}) | {r['ipm_mean_iterations_hard']:.2f} / "
                     f"{r['ipm_mean_iterations_soft']:.2f} |")
    with open(os.path.join(args.out, "soft_steps.json"), "w") as f:
        json.dump(results, f, indent=1)
    with open(os.path.join(args.out, "soft_steps.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    targets = all(r["median_ratio"] <= 1.2 and r["p99_ratio"] <= 1.2 and r["soft_unsolved"] == 0 and
                  (not r["infeasible_steps"] or r["infeasible_p99_over_ipm_median"] <= 0.25) for r in results)
    print("targets (feasible: soft <= 1.2x hard at the median and p99; infeasible: soft p99 <= 1/4 of the "
          f"cold IPM's median; every soft step solved): {'met' if targets else 'NOT met'}")


if __name__ == "__main__":
    main()
