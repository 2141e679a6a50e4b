#!/usr/bin/python3
"""Checks that two lbmpc binaries give bitwise the same answers on hard problems (issue 35: soft
rows must leave every existing problem, file and result unchanged).

    /usr/bin/python3 scripts/check_hard_unchanged.py OLD_LBMPC NEW_LBMPC [--out DIR]

OLD_LBMPC is a build of the commit before the change (e.g. `git worktree add /tmp/old <commit>`,
then `cmake -S /tmp/old -B /tmp/old/build -DCMAKE_BUILD_TYPE=Release && cmake --build
/tmp/old/build --target lbmpc_cli`), NEW_LBMPC the current one, both with the same compiler flags.
It flies the closed loops of `lbmpc scenario` with every solver (the recorded step data of a closed
loop depend on every input applied before them, so equal records mean equal answers, bit for bit:
the records hold the shortest decimal that reads back to the same double), the learning flights of
`lbmpc simulate` (their CSV logs without the solve times), and `lbmpc solve` on every reference problem of tests/data (its
JSON without the solve time; keys the old binary does not write are left out). Prints one line per comparison and exits 1 on any difference.
"""
import argparse
import filecmp
import glob
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "..", "tests", "data")

LOOPS = [
    ("hover", ["--N", "30"]), ("hover", ["--N", "5", "--oracle", "varying"]),
    ("steps", ["--N", "5"]), ("steps", ["--N", "30", "--oracle", "varying"]),
    ("disturbed", ["--N", "5", "--steps", "1000", "--seed", "1"]),
    ("disturbed", ["--N", "5", "--steps", "1000", "--seed", "2"]),
    ("disturbed", ["--N", "30", "--steps", "600", "--seed", "3"]),
]
# the interior point's warm start named (its default became shifted in issue 38): the old binary may
# predate that. auto's interior point starts warm after a hand-over since then, so an OLD binary
# from before issue 38's fifth round can differ from a NEW one where auto hands two steps in a row
# to its interior point
SOLVERS = [["--solver", "auto"], ["--solver", "sparse-ipm", "--warm-start", "cold"], ["--solver", "dense-active-set"],
           ["--solver", "sparse-ipm", "--warm-start", "shifted"], ["--solver", "sparse-ipm", "--precision", "float"],
           ["--solver", "dense-active-set", "--warm-start", "shifted"], ["--solver", "auto", "--no-batch-start"]]
FLIGHTS = [["--scenario", "steps", "--oracle", "rls"], ["--scenario", "steps", "--oracle", "ekf", "--disturbance", "10",
            "--thrust-efficiency", "0.82", "--seed", "3"], ["--scenario", "hover", "--oracle", "constant"]]


def csv_without_times(path):
    """The rows of a simulate log without its solve_us column (wall-clock times always differ)."""
    rows = [line.rstrip("\n").split(",") for line in open(path)]
    drop = rows[0].index("solve_us") if rows and "solve_us" in rows[0] else None
    return [[v for i, v in enumerate(r) if i != drop] for r in rows]


def run(binary, args, **kw):
    return subprocess.run([binary] + args, check=True, capture_output=True, text=True, **kw)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--out", default=None, help="keep the outputs here (default: a temporary directory)")
    a = ap.parse_args()
    out = a.out or tempfile.mkdtemp(prefix="hard_unchanged_")
    os.makedirs(out, exist_ok=True)
    differences = comparisons = 0

    def report(name, same):
        nonlocal differences, comparisons
        comparisons += 1
        differences += not same
        print(f"{'same' if same else 'DIFFERENT':9s} {name}")

    for scenario, args in LOOPS:
        for solver in SOLVERS:
            tag = "_".join([scenario] + args + solver).replace("--", "").replace(" ", "")
            files = []
            for which, binary in (("old", a.old), ("new", a.new)):
                path = os.path.join(out, f"{tag}_{which}.jsonl")
                run(binary, ["scenario", scenario] + args + solver + ["--record", path])
                files.append(path)
            report(f"scenario {scenario} {' '.join(args + solver)}", filecmp.cmp(*files, shallow=False))
    for flight in FLIGHTS:
        for solver in (["--solver", "auto"], ["--solver", "sparse-ipm", "--warm-start", "cold"]):
            tag = "_".join(flight + solver).replace("--", "")
            logs = []
            for which, binary in (("old", a.old), ("new", a.new)):
                d = os.path.join(out, f"sim_{tag}_{which}")
                run(binary, ["simulate"] + flight + solver + ["--out", d, "--no-plot"])
                logs.append(d)
            csvs = sorted(os.path.basename(p) for p in glob.glob(os.path.join(logs[0], "*.csv")))
            same = bool(csvs) and all(csv_without_times(os.path.join(logs[0], c)) ==
                                      csv_without_times(os.path.join(logs[1], c)) for c in csvs)
            report(f"simulate {' '.join(flight + solver)} ({len(csvs)} CSV logs)", same)
    for path in sorted(glob.glob(os.path.join(DATA, "ref_*.json"))):
        case = json.load(open(path))
        prob, step = os.path.join(out, "problem.json"), os.path.join(out, "step.json")
        json.dump(case["problem"], open(prob, "w"))
        json.dump(case["step"], open(step, "w"))
        for solver in ("auto", "sparse-ipm", "dense-active-set"):
            answers = []
            for binary in (a.old, a.new):
                r = subprocess.run([binary, "solve", prob, step, "--solver", solver], capture_output=True, text=True)
                doc = json.loads(r.stdout) if r.stdout.strip() else {"exit": r.returncode, "stderr": r.stderr}
                doc.pop("solve_time_us", None)
                answers.append(doc)
            # the keys the old output has (a newer one may add keys, e.g. "multipliers")
            same = all(answers[1].get(key) == value for key, value in answers[0].items())
            report(f"solve {os.path.basename(path)} --solver {solver}", same)
    print(f"{comparisons} comparisons, {differences} different; outputs in {out}")
    return 1 if differences else 0


if __name__ == "__main__":
    sys.exit(main())
