"""`--system FILE` on every command as a user runs it (docs/systems.md): the quadrotor's system files
against the built-in loops, bit for bit where they fly the same thing; the outputs with the file's
names; bad files refused before anything is written. Run by ctest with LBMPC_CLI and
LBMPC_SOURCE_DIR."""
import csv
import json
import os
import subprocess

import pytest

CLI = os.environ.get("LBMPC_CLI", "lbmpc")
SYSTEMS = os.path.join(os.environ.get("LBMPC_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", "..")),
                       "examples", "systems")
QUAD_STEPS = os.path.join(SYSTEMS, "quadrotor_steps.system.json")
QUAD_HOVER = os.path.join(SYSTEMS, "quadrotor_hover.system.json")
BUILDING = os.path.join(SYSTEMS, "building.system.json")


def run(*args, check=True):
    proc = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, timeout=600)
    if check and proc.returncode != 0:
        raise AssertionError(f"{args} exited {proc.returncode}: {proc.stderr}")
    return proc


def same_text(a, b):
    # a bool, not `assert x == y` on the texts: pytest's diff of two records would take minutes
    return open(a).read() == open(b).read()


def rows_without_times(path, drop=("solve_us",)):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return [{k: v for k, v in r.items() if k not in drop} for r in rows]


def test_simulate_system_flies_the_built_in_experiments_bit_for_bit(tmp_path):
    for scenario, file in (("hover", QUAD_HOVER), ("steps", QUAD_STEPS)):
        for oracle in ("rls", "ekf"):
            run("simulate", "--system", file, "--oracle", oracle, "--out", tmp_path / f"sys_{scenario}_{oracle}", "--no-plot")
            run("simulate", "--scenario", scenario, "--oracle", oracle, "--out", tmp_path / f"q_{scenario}_{oracle}", "--no-plot")
            a = rows_without_times(tmp_path / f"sys_{scenario}_{oracle}" / "log_auto.csv")
            b = rows_without_times(tmp_path / f"q_{scenario}_{oracle}" / "log_auto.csv")
            assert len(a) > 0
            assert a == b, (scenario, oracle)


def test_scenario_soak_bench_and_tune_system_solve_the_built_in_loops_qps(tmp_path):
    # scenario --system: the file's references on the nominal model, oracle at its priors (zero)
    run("scenario", "--system", QUAD_HOVER, "--steps", 300, "--record", tmp_path / "scenario_sys.jsonl")
    run("simulate", "--scenario", "hover", "--nominal-plant", "--oracle", "none", "--steps", 300,
        "--record", tmp_path / "scenario_quad.jsonl", "--out", tmp_path / "nominal", "--no-plot")
    assert same_text(tmp_path / "scenario_sys.jsonl", tmp_path / "scenario_quad.jsonl")
    # soak --system: the file's whole loop, as long as asked
    run("soak", "--system", QUAD_STEPS, "--steps", 400, "--quiet", "--record", tmp_path / "soak_sys.jsonl")
    run("simulate", "--scenario", "steps", "--steps", 400, "--record", tmp_path / "steps.jsonl",
        "--out", tmp_path / "steps", "--no-plot")
    assert same_text(tmp_path / "soak_sys.jsonl", tmp_path / "steps.jsonl")
    # bench --system: every solver on the recorded loop, as bench --replay of the same steps
    run("bench", "--system", QUAD_STEPS, "--steps", 400, "--solvers", "auto,sparse-ipm", "--out", tmp_path / "bench_sys",
        "--no-plot", "--quiet")
    run("bench", "--replay", tmp_path / "steps.jsonl", "--solvers", "auto,sparse-ipm", "--out", tmp_path / "bench_replay",
        "--no-plot", "--quiet")
    drop = ("solve_us",)
    a = rows_without_times(tmp_path / "bench_sys" / "solves.csv", drop)
    b = rows_without_times(tmp_path / "bench_replay" / "solves.csv", drop)
    assert len(a) == 800
    assert a == b
    # tune --system: the same loop's figures
    tuned = json.loads(run("tune", "--system", QUAD_STEPS, "--steps", 400, "--solvers", "auto,sparse-ipm", "--json").stdout)
    replayed = json.load(open(tmp_path / "bench_replay" / "results.json"))
    assert [r["mean_iterations"] for r in tuned["results"]] == [r["mean_iterations"] for r in replayed["results"]]
    assert tuned["system"] == QUAD_STEPS and tuned["N"] == 5 and tuned["steps"] == 400


def test_simulate_system_writes_the_files_names_and_plots(tmp_path):
    out = tmp_path / "building"
    text = run("simulate", "--system", BUILDING, "--out", out).stdout
    assert "system building: solver auto, oracle rls, N = 24, 480 steps" in text
    header = open(out / "log_auto.csv").readline().strip().split(",")
    for column in ("x_air_0", "xhat_slab_2", "ref_air_1", "u_heat_2", "p_gain_air_0"):
        assert column in header
    summary = json.load(open(out / "summary.json"))
    assert summary["kind"] == "system" and summary["system"] == "building" and summary["N"] == 24
    assert summary["state_names"][0] == "air_0" and summary["input_box"]["upper"] == [8.0, 8.0, 8.0]
    assert summary["state_box"]["lower"][:3] == [19.0, 19.0, 19.0]
    [flight] = summary["flights"]
    assert flight["failures"] == 0 and flight["disturbed_steps"] > 0 and flight["learning"] is True
    for png in ("states.png", "inputs.png", "solve_times.png", "parameters.png"):
        assert (out / png).stat().st_size > 10000, png
    # learning off, and the overrides
    off = json.loads(run("simulate", "--system", BUILDING, "--oracle", "none", "--schedule-scale", 0, "--N", 12,
                         "--steps", 100, "--out", tmp_path / "off", "--json", "--no-plot").stdout)
    [f] = off["flights"]
    assert (f["oracle"], f["N"], f["steps"], f["disturbed_steps"], f["learning"]) == ("none", 12, 100, 0, False)


def test_bench_system_writes_the_bench_reports(tmp_path):
    out = tmp_path / "bench"
    text = run("bench", "--system", BUILDING, "--horizons", "12,24", "--steps", 100, "--out", out, "--quiet").stdout
    assert "auto" in text and "N = 24" in text
    results = json.load(open(out / "results.json"))
    assert {(r["solver"], r["N"]) for r in results["results"]} == {(s, N) for s in ("sparse-ipm", "dense-active-set", "auto")
                                                                    for N in (12, 24)}
    assert all(r["failures"] == 0 and r["max_u0_difference"] < 1e-6 for r in results["results"])
    assert "system building" in open(out / "table.md").read()
    assert (out / "time_vs_N.png").exists()


def write_bad(tmp_path, edit):
    with open(BUILDING) as f:
        system = json.load(f)
    system["design"] = os.path.join(SYSTEMS, system["design"])
    edit(system)
    path = tmp_path / "bad.system.json"
    path.write_text(json.dumps(system))
    return path


@pytest.mark.parametrize("edit, field", [
    (lambda s: s["plant"].update(process_noise={"kind": "uniform", "lower": [0] * 5, "upper": [0] * 5}),
     "plant.process_noise.lower: expected 6 entries, got 5"),
    (lambda s: s["learning"]["parameters"][0].update(matrix="L", col=6), "learning.parameters[0].col: 6 is outside the model's 6 states"),
    (lambda s: s["learning"]["parameters"][1].update(prior=2.0), "learning.parameters[1].prior: 2.0 is outside the bounds [-1.5, 1.5]"),
    (lambda s: s["plant"].update(A=[[1.0] * 5] * 5), "plant.A: expected 6 rows, got 5"),
    (lambda s: s.update(refrences={}), "refrences: unknown key"),
    (lambda s: s["plant"]["schedule"][0].update(ofset=[0] * 6), "plant.schedule[0].ofset: unknown key"),
])
@pytest.mark.parametrize("command", ["simulate", "bench", "soak", "scenario", "tune"])
def test_a_bad_system_file_is_refused_naming_the_field_and_nothing_is_written(tmp_path, edit, field, command):
    path = write_bad(tmp_path, edit)
    out = tmp_path / "out"
    args = [command, "--system", path]
    if command in ("simulate", "bench"):
        args += ["--out", out]
    proc = run(*args, check=False)
    assert proc.returncode == 1, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and f"{path}: {field}" in lines[0], proc.stderr
    assert not out.exists()


def test_options_of_the_built_in_quadrotor_are_refused_with_system(tmp_path):
    for args in (["simulate", "--thrust-efficiency", 0.8, "--out", tmp_path / "a"], ["scenario", "disturbed"],
                 ["bench", "--scenario", "hover", "--out", tmp_path / "b"], ["soak", "--hold", 10],
                 ["tune", "--disturbance", 0.1]):
        proc = run(args[0], "--system", BUILDING, *args[1:], check=False)
        assert proc.returncode == 1 and "an option of the built-in quadrotor's loops" in proc.stderr, (args, proc.stderr)
        assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()
    proc = run("simulate", "--scenario", "hover", "--mismatch-scale", 2, "--out", tmp_path / "c", check=False)
    assert proc.returncode == 1 and "--mismatch-scale requires --system" in proc.stderr, proc.stderr
    assert not (tmp_path / "c").exists()
