#!/usr/bin/env python3
"""Issue #16's targets on the disturbed loop (a benchmark, not a test: run it on an idle machine,
pinned to one core).

Usage: scripts/hard_steps.py BUILD/lbmpc --out DIR [--pin CPU] [--steps 2000] [--seeds 1,2,3]
                             [--horizons 5,30,240] [--solvers auto,sparse-ipm,...] [--warm-starts]

For each seed and N it flies `lbmpc scenario disturbed` once with auto and records every step
(`--record`), then replays that one QP sequence through each solver alone (`lbmpc bench --replay`,
one solver per process: solvers interleaved in one process evict each other's caches). It prints,
per N, each solver's median / p99 / max solve time and statuses, auto's paths (unconstrained,
Riccati active set, hand-over) and changes per step, and issue #16's targets: auto's p99 <= 1/4
and its max <= 1/2 of the cold interior point's median in the same run. With --warm-starts the
interior point is also replayed with WarmStart Shifted and Previous, and the dense active set with
its three warm starts (a count of failures over many QPs, as the issue asks).

With --agreement (no timing: run it anywhere) every recording is also replayed once per warm start
(cold, shifted, previous) through all solvers in one process, the first one being the reference
(the dense active set up to --dense-max-N, else auto): statuses of every solver and the largest
|u0 - u0 of the reference| over the steps both solved. Issue #16 asks for no failed solve and
agreement to 1e-6.
"""
import argparse
import csv
import json
import os
import statistics
import subprocess
import sys


def run(cmd, pin):
    if pin is not None:
        cmd = ["taskset", "-c", pin] + cmd
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def replay(cli, record, directory, solver, warm_start, pin, plot):
    cmd = [cli, "bench", "--replay", record, "--solvers", solver, "--out", directory, "--quiet"]
    if warm_start:
        cmd += ["--warm-start", warm_start]
    if not plot:
        cmd.append("--no-plot")
    run(cmd, pin)
    with open(os.path.join(directory, "results.json")) as f:
        result = json.load(f)["results"][0]
    statuses, changes = {}, []
    with open(os.path.join(directory, "solves.csv"), newline="") as f:
        for row in csv.DictReader(f):
            statuses[row["status"]] = statuses.get(row["status"], 0) + 1
            if row["path"] == "riccati-active-set":
                changes.append(int(row["iterations"]))
    result["statuses"] = statuses
    result["changes"] = changes
    return result


def record_loop(args, N, seed, record):
    run([args.cli, "scenario", "disturbed", "--N", str(N), "--steps", str(args.steps), "--seed", str(seed),
         "--solver", "auto", "--record", record], None)


def agreement(args, seeds, horizons):
    print(f"### disturbed loop: {args.steps} steps per seed, seeds {args.seeds}: statuses and u0 agreement\n")
    print("| N | seed | warm start | reference | statuses (solver: status count) | max abs u0 difference to the reference |")
    print("|---:|---:|---|---|---|---|")
    qps, failed, worst = 0, 0, 0.0
    rows = []
    for N in horizons:
        for seed in seeds:
            record = os.path.join(args.out, f"disturbed-N{N}-seed{seed}.jsonl")
            record_loop(args, N, seed, record)
            solvers = (["dense-active-set"] if N <= args.dense_max_N else []) + ["auto", "sparse-ipm"]
            for warm in ("cold", "shifted", "previous"):
                directory = os.path.join(args.out, f"agree-N{N}-seed{seed}-{warm}")
                run([args.cli, "bench", "--replay", record, "--solvers", ",".join(solvers), "--warm-start", warm,
                     "--out", directory, "--quiet", "--no-plot"], None)
                with open(os.path.join(directory, "results.json")) as f:
                    results = json.load(f)["results"]
                statuses = {r["solver"]: {} for r in results}
                with open(os.path.join(directory, "solves.csv"), newline="") as f:
                    for row in csv.DictReader(f):
                        counts = statuses[row["solver"]]
                        counts[row["status"]] = counts.get(row["status"], 0) + 1
                reference_status = statuses[results[0]["solver"]]
                for r in results:
                    qps += r["steps"]
                    # a step is a failure when its status is not the reference's (solved, or
                    # primal infeasible where the loop has left the feasible set: issue #17)
                    for status, count in statuses[r["solver"]].items():
                        if status not in ("solved", "primal_infeasible"):
                            failed += count
                    if statuses[r["solver"]].get("primal_infeasible", 0) != reference_status.get("primal_infeasible", 0):
                        failed += abs(statuses[r["solver"]].get("primal_infeasible", 0) -
                                      reference_status.get("primal_infeasible", 0))
                difference = max(r["max_u0_difference"] for r in results)
                worst = max(worst, difference)
                status_text = "; ".join(r["solver"] + ": " + ", ".join(f"{k} {v}" for k, v in sorted(statuses[r["solver"]].items()))
                                        for r in results)
                print(f"| {N} | {seed} | {warm} | {results[0]['solver']} | {status_text} | {difference:.2g} |", flush=True)
                rows.append({"N": N, "seed": seed, "warm_start": warm, "statuses": statuses,
                             "max_u0_difference": difference})
    print(f"\nQPs solved: {qps}; failed (status other than solved, or infeasibility the reference did not find): "
          f"{failed}; largest u0 difference: {worst:.2g}")
    with open(os.path.join(args.out, "agreement.json"), "w") as f:
        json.dump({"steps": args.steps, "seeds": seeds, "qps": qps, "failed": failed, "max_u0_difference": worst,
                   "rows": rows}, f, indent=1)
    return 0 if failed == 0 else 1


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("cli")
    parser.add_argument("--out", required=True)
    parser.add_argument("--pin", default=None, help="taskset CPU list, e.g. 1")
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--seeds", default="1,2,3")
    parser.add_argument("--horizons", default="5,30,240")
    parser.add_argument("--solvers", default="auto,sparse-ipm,dense-active-set")
    parser.add_argument("--dense-max-N", type=int, default=120, help="skip the dense solver above this N")
    parser.add_argument("--warm-starts", action="store_true", help="also every warm start of the other two")
    parser.add_argument("--plots", action="store_true", help="histograms of every replay (slower)")
    parser.add_argument("--agreement", action="store_true",
                        help="only statuses and u0 agreement of all solvers per warm start (no timing table)")
    args = parser.parse_args()
    seeds = [int(s) for s in args.seeds.split(",")]
    horizons = [int(n) for n in args.horizons.split(",")]
    # the interior point cold (its default is shifted): issue #16's targets are against its cold median
    configs = [(s, "cold" if s == "sparse-ipm" else None) for s in args.solvers.split(",")]
    if args.warm_starts:
        configs += [("sparse-ipm", "shifted"), ("sparse-ipm", "previous"),
                    ("dense-active-set", "cold"), ("dense-active-set", "shifted")]
    os.makedirs(args.out, exist_ok=True)

    summary = {"steps": args.steps, "seeds": seeds, "rows": []}
    met = missed = 0
    if args.agreement:
        return agreement(args, seeds, horizons)
    print(f"### disturbed loop: {args.steps} steps per seed, seeds {args.seeds}; times in us\n")
    print("| N | seed | solver | warm start | median | p99 | max | statuses | auto paths (unc / RAS / hand-over) |"
          " changes per RAS step (median / p99 / max) |")
    print("|---:|---:|---|---|---:|---:|---:|---|---|---|")
    for N in horizons:
        for seed in seeds:
            record = os.path.join(args.out, f"disturbed-N{N}-seed{seed}.jsonl")
            record_loop(args, N, seed, record)
            results = {}
            for solver, warm in configs:
                if solver == "dense-active-set" and N > args.dense_max_N:
                    continue
                name = f"N{N}-seed{seed}-{solver}" + (f"-{warm}" if warm else "")
                r = replay(args.cli, record, os.path.join(args.out, name), solver, warm, args.pin, args.plots)
                results[(solver, warm)] = r
                paths = r.get("auto_paths")
                path_text = (f"{paths['unconstrained']} / {paths['riccati_active_set']} / {paths['handed_over']}"
                             if paths else "")
                ch = sorted(r["changes"])
                change_text = (f"{statistics.median(ch):g} / {ch[min(len(ch) - 1, int(0.99 * len(ch)))]} / {ch[-1]}"
                               if ch else "")
                status_text = ", ".join(f"{k} {v}" for k, v in sorted(r["statuses"].items()))
                print(f"| {N} | {seed} | {solver} | {warm or 'default'} | {r['median_us']:.1f} | {r['p99_us']:.1f} |"
                      f" {r['max_us']:.1f} | {status_text} | {path_text} | {change_text} |", flush=True)
                summary["rows"].append({"N": N, "seed": seed, "solver": solver, "warm_start": warm, **r})
            auto, ipm = results.get(("auto", None)), results.get(("sparse-ipm", "cold"))
            if auto and ipm:
                ok = auto["p99_us"] <= ipm["median_us"] / 4 and auto["max_us"] <= ipm["median_us"] / 2
                met, missed = met + ok, missed + (not ok)
                summary["rows"][-1].setdefault("target", {})
                print(f"| {N} | {seed} | target | | auto p99 / ipm median = {auto['p99_us'] / ipm['median_us']:.3f}"
                      f" (<= 0.25) | auto max / ipm median = {auto['max_us'] / ipm['median_us']:.3f} (<= 0.5) |"
                      f" {'met' if ok else 'missed'} | | | |", flush=True)
    print(f"\ntargets met: {met}, missed: {missed}")
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
