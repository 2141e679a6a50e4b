"""`--record` on scenario, soak and simulate, and `bench --replay`: the recorded steps solved again by
every solver, with the reports of a scenario bench. Run by ctest with LBMPC_CLI (the binary) and
LBMPC_SOURCE_DIR set, as test_cli.py."""
import csv
import json
import os
import subprocess

import pytest

CLI = os.environ.get("LBMPC_CLI", "lbmpc")
SOURCE = os.environ.get("LBMPC_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
STEP_KEYS = {"k", "x_hat", "L", "M", "t", "xstar"}


def run(*args, check=True):
    proc = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, timeout=120)
    if check and proc.returncode != 0:
        raise AssertionError(f"{args} exited {proc.returncode}: {proc.stderr}")
    return proc


def one_line_error(proc, *names):
    """Exit 1, nothing on stdout, one line on stderr naming every entry of `names`; no crash."""
    assert proc.returncode == 1, (proc.returncode, proc.stderr[-2000:])
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr[-2000:]
    for name in names:
        assert name in lines[0], (name, lines[0])
    assert "internal error" not in lines[0] and "Traceback" not in proc.stderr
    assert proc.stdout == ""


def records(path):
    return [json.loads(line) for line in open(path) if line.strip()]


def replay(record, out, *extra):
    return run("bench", "--replay", record, "--out", out, "--quiet", *extra)


def solves(out):
    with open(out / "solves.csv") as f:
        return list(csv.DictReader(f))


def u0_by_step(rows):
    """{solver: {step: (u0_0, u0_1, u0_2)}} of solves.csv."""
    table = {}
    for row in rows:
        table.setdefault(row["solver"], {})[int(row["step"])] = tuple(float(row[f"u0_{i}"]) for i in range(3))
    return table


def test_a_recorded_disturbed_loop_replays_through_every_solver(tmp_path):
    record, out = tmp_path / "disturbed.jsonl", tmp_path / "replay"
    flown = json.loads(run("scenario", "disturbed", "--solver", "sparse-ipm", "--N", 5, "--steps", 60, "--hold", 20,
                           "--record", record, "--json").stdout)
    lines = records(record)
    assert len(lines) == 60
    assert [r["k"] for r in lines] == list(range(60))
    assert STEP_KEYS <= set(lines[0]) and "ustar" not in lines[0]
    assert len(lines[0]["x_hat"]) == 10 and len(lines[0]["xstar"]) == 5 and len(lines[0]["L"]) == 10
    # the varying oracle and the noise: no two steps alike
    assert lines[1]["L"] != lines[0]["L"] and lines[1]["x_hat"] != lines[0]["x_hat"]

    proc = replay(record, out, "--solvers", "all", "--no-plot")
    assert "replay of" in proc.stdout and "60 steps, N = 5" in proc.stdout
    assert "largest |u0 - u0 of sparse-ipm| over all steps" in proc.stdout
    assert proc.stdout.count("slowest: step k =") == 3
    results = json.load(open(out / "results.json"))
    assert results["scenario"] == "replay" and results["replay"] == "disturbed.jsonl"
    assert results["steps"] == 60
    assert [r["solver"] for r in results["results"]] == ["sparse-ipm", "dense-active-set", "auto"]
    for r in results["results"]:
        assert (r["N"], r["steps"], r["failures"], r["fallbacks"], r["input_violations"]) == (5, 60, 0, 0, 0), r
        assert r["max_u0_difference"] < 1e-6, r
    assert results["max_u0_difference"] < 1e-6
    # the solver that flew the loop takes exactly the iterations it took in flight
    driver = results["results"][0]
    assert (driver["mean_iterations"], driver["max_iterations"]) == (flown["mean_iterations"], flown["max_iterations"])
    assert driver["max_u0_difference"] == 0

    rows = solves(out)
    assert len(rows) == 3 * 60
    assert all(row["status"] == "solved" for row in rows)
    u0 = u0_by_step(rows)
    assert sorted(u0["auto"]) == list(range(60))
    for solver in ("dense-active-set", "auto"):
        for k, u in u0["sparse-ipm"].items():
            assert max(abs(a - b) for a, b in zip(u, u0[solver][k])) < 1e-6, (solver, k)
    assert "Replay of `disturbed.jsonl`: 60 recorded steps" in open(out / "table.md").read()

    # auto with the rows of a jump joining one change at a time: the same answers, more changes
    one_by_one = tmp_path / "one_by_one"
    replay(record, one_by_one, "--solvers", "auto", "--no-batch-start", "--no-plot")
    slow = json.load(open(one_by_one / "results.json"))["results"][0]
    fast = results["results"][2]
    assert slow["failures"] == 0 and slow["max_iterations"] > fast["max_iterations"], (slow, fast)
    u0_slow = u0_by_step(solves(one_by_one))["auto"]
    for k, u in u0["auto"].items():
        assert max(abs(a - b) for a, b in zip(u, u0_slow[k])) < 1e-9, k


def test_a_recorded_soak_replays_on_the_horizon_given(tmp_path):
    record, out = tmp_path / "soak.jsonl", tmp_path / "replay"
    run("soak", "--N", 5, "--steps", 50, "--hold", 10, "--record", record, "--quiet")
    assert [r["k"] for r in records(record)] == list(range(50))
    replay(record, out, "--N", 5, "--solvers", "sparse-ipm,dense-active-set", "--no-plot")
    results = json.load(open(out / "results.json"))
    assert [(r["solver"], r["N"], r["steps"], r["failures"]) for r in results["results"]] == \
        [("sparse-ipm", 5, 50, 0), ("dense-active-set", 5, 50, 0)]
    assert results["max_u0_difference"] < 1e-6


def test_a_recorded_simulated_flight_replays_with_plots(tmp_path):
    record, out = tmp_path / "hover.jsonl", tmp_path / "replay"
    run("simulate", "--scenario", "hover", "--steps", 40, "--out", tmp_path / "sim", "--no-plot", "--record", record)
    lines = records(record)
    assert len(lines) == 40 and len(lines[0]["xstar"]) == 5  # simulate flies N = 5 by default
    # the learned oracle moves: RLS updates M, t as the flight goes
    assert lines[-1]["t"] != lines[1]["t"]
    proc = replay(record, out, "--solvers", "all")  # N: the recorded horizon
    results = json.load(open(out / "results.json"))
    assert {r["N"] for r in results["results"]} == {5}
    assert all(r["failures"] == 0 for r in results["results"])
    assert results["max_u0_difference"] < 1e-6
    if "plots not made" not in proc.stderr:  # matplotlib present: the bench's plots
        assert (out / "time_vs_N.png").stat().st_size > 0
        assert (out / "solve_time_histogram.png").stat().st_size > 0


def test_replay_on_a_problem_file(tmp_path):
    record, quad = tmp_path / "steps.jsonl", tmp_path / "quad.json"
    run("scenario", "steps", "--N", 5, "--steps", 20, "--record", record)
    run("convert", "--bin", os.path.join(SOURCE, "data", "quad_N5.bin"), "--n", 10, "--m", 3, "--N", 5, "--lx", 20,
        "--lu", 6, "--lt", 36, "--j", 1, "-o", quad)
    replay(record, tmp_path / "a", "--problem", quad, "--solvers", "sparse-ipm", "--no-plot")
    replay(record, tmp_path / "b", "--problem", quad, "--N", 5, "--solvers", "sparse-ipm", "--no-plot")
    a, b = (json.load(open(tmp_path / d / "results.json"))["results"][0] for d in "ab")
    assert (a["N"], a["steps"], a["failures"]) == (b["N"], b["steps"], b["failures"]) == (5, 20, 0)
    one_line_error(run("bench", "--replay", record, "--problem", quad, "--N", 7, "--out", tmp_path / "c",
                       check=False), "--N", "7", "N = 5", str(quad))


# ---- bad input: one line naming the file, line and field (or the option), exit 1 ----

@pytest.fixture
def recorded(tmp_path):
    record = tmp_path / "rec.jsonl"
    run("scenario", "disturbed", "--N", 5, "--steps", 4, "--record", record)
    return record, open(record).read().splitlines()


def test_a_malformed_line_is_named(recorded, tmp_path):
    record, lines = recorded
    out = tmp_path / "out"
    bad = tmp_path / "bad.jsonl"
    bad.write_text("\n".join(lines[:2] + ['{"k": 2, "x_hat": [1, 2'] + lines[3:]) + "\n")
    one_line_error(run("bench", "--replay", bad, "--out", out, check=False), str(bad), "line 3", "invalid JSON")
    missing = json.loads(lines[1])
    del missing["x_hat"]
    bad.write_text("\n".join([lines[0], json.dumps(missing)] + lines[2:]) + "\n")
    one_line_error(run("bench", "--replay", bad, "--out", out, check=False), str(bad), "line 2", '"x_hat"')
    short = json.loads(lines[2])
    short["L"][4] = short["L"][4][:9]
    bad.write_text("\n".join(lines[:2] + [json.dumps(short)] + lines[3:]) + "\n")
    one_line_error(run("bench", "--replay", bad, "--out", out, check=False), str(bad), "line 3", "step.L")
    bad.write_text("\n\n")
    one_line_error(run("bench", "--replay", bad, "--out", out, check=False), str(bad), "no step records")
    one_line_error(run("bench", "--replay", tmp_path / "none.jsonl", "--out", out, check=False),
                   str(tmp_path / "none.jsonl"))
    assert not out.exists()  # nothing written for bad input


def test_a_horizon_mismatch_names_both_n(recorded, tmp_path):
    record, _ = recorded
    one_line_error(run("bench", "--replay", record, "--N", 6, "--out", tmp_path / "out", check=False),
                   str(record), "line 1", "N = 5", "N = 6")


@pytest.mark.parametrize("command", [["scenario", "disturbed", "--steps", "3"], ["soak", "--steps", "3", "--quiet"],
                                     ["simulate", "--steps", "3", "--no-plot", "--out", "{tmp}/sim"]])
def test_an_unwritable_record_path_fails_before_the_loop(command, tmp_path):
    args = [a.format(tmp=tmp_path) for a in command]
    for target in (tmp_path / "no" / "such" / "dir" / "rec.jsonl", tmp_path):
        one_line_error(run(*args, "--record", target, check=False), "--record", str(target))


def test_problem_and_n_need_replay(tmp_path):
    one_line_error(run("bench", "--N", 5, "--out", tmp_path / "o", check=False), "--N", "--replay")
    one_line_error(run("bench", "--problem", tmp_path / "p.json", "--out", tmp_path / "o", check=False),
                   "--problem", "--replay")
