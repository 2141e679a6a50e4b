#!/usr/bin/env python3
"""Runs `lbmpc scenario` for every horizon of the paper and prints a Markdown table of solve times.

Usage: scripts/benchmark-table.py BUILD/lbmpc [--scenario hover|steps] [--oracle constant|varying]
                                  [--warm-start cold|shifted|previous] [--steps 1000] [--pin CPU]
Each row is one closed loop of --steps solves; times are medians/p99 of those solves (us).
"""
import argparse
import json
import subprocess

# Original LBmpcIPM on the hover scenario (g++ 12 -O3 -march=native, this machine kind; issue #2).
ORIGINAL_US = {5: 158, 10: 323, 15: 507, 30: 1050, 60: 2111, 120: 4474, 240: 10179}

parser = argparse.ArgumentParser()
parser.add_argument("cli")
parser.add_argument("--scenario", default="hover")
parser.add_argument("--oracle", default="constant")
parser.add_argument("--warm-start", default="cold")
parser.add_argument("--steps", type=int, default=1000)
parser.add_argument("--pin", default=None, help="taskset CPU list, e.g. 1")
parser.add_argument("--horizons", default="5,10,15,30,60,120,240")
args = parser.parse_args()

rows = []
for N in [int(x) for x in args.horizons.split(",")]:
    # the interior point's tables (its warm starts and builds): name it, the CLI's default is auto
    cmd = [args.cli, "scenario", args.scenario, "--solver", "sparse-ipm", "--N", str(N), "--steps", str(args.steps),
           "--oracle", args.oracle, "--warm-start", args.warm_start, "--json"]
    if args.pin is not None:
        cmd = ["taskset", "-c", args.pin] + cmd
    rows.append(json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout))

print(f"scenario `{args.scenario}`, oracle `{args.oracle}`, warm start `{args.warm_start}`, "
      f"{args.steps} steps per N\n")
print("| N | median us | mean us | p99 us | max us | mean iterations | failures | median / original |")
print("|---|---|---|---|---|---|---|---|")
for r in rows:
    orig = ORIGINAL_US.get(r["N"])
    ratio = f"{r['median_us'] / orig:.2f}" if orig and args.scenario == "hover" else "-"
    print(f"| {r['N']} | {r['median_us']:.1f} | {r['mean_us']:.1f} | {r['p99_us']:.1f} | {r['max_us']:.1f} | "
          f"{r['mean_iterations']:.2f} | {r['failures']} | {ratio} |")
if len(rows) >= 2:
    first = next((r for r in rows if r["N"] == 30), None)
    last = next((r for r in rows if r["N"] == 240), None)
    if first and last:
        print(f"\nN = 240 / N = 30 median ratio: {last['median_us'] / first['median_us']:.2f} (linear: 8)")
