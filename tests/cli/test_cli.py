"""The `lbmpc` command line, as a user runs it: solve against the cvxopt references, errors on bad
input, convert, scenario. Run by ctest with LBMPC_CLI (the binary) and LBMPC_TEST_DATA set."""
import glob
import json
import os
import re
import subprocess

import numpy as np
import pytest

CLI = os.environ.get("LBMPC_CLI", "lbmpc")
DATA = os.environ.get("LBMPC_TEST_DATA", os.path.join(os.path.dirname(__file__), "..", "data"))
SOLUTION_KEYS = ["status", "iterations", "u0", "c", "theta", "objective", "solve_time_us", "xt", "xb"]


def run(*args, check=True):
    proc = subprocess.run([CLI, *args], capture_output=True, text=True, timeout=120)
    if check and proc.returncode != 0:
        raise AssertionError(f"{args} exited {proc.returncode}: {proc.stderr}")
    return proc


def split_case(path, tmp_path):
    case = json.load(open(path))
    problem, step = tmp_path / "problem.json", tmp_path / "step.json"
    problem.write_text(json.dumps(case["problem"]))
    step.write_text(json.dumps(case["step"]))
    return str(problem), str(step), case["expected"]


def rel(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return np.linalg.norm(a - b) / max(1.0, np.linalg.norm(b))


SOLVERS = ["sparse-ipm", "dense-active-set", "auto"]


@pytest.mark.parametrize("path", sorted(glob.glob(os.path.join(DATA, "ref_quad_*_N*.json"))))
def test_solve_in_float_matches_reference(path, tmp_path):
    """--precision float: the float solver with its float tolerances, u0 to 1e-4 of CVXOPT's."""
    problem, step, expected = split_case(path, tmp_path)
    out = json.loads(run("solve", problem, step, "--solver", "sparse-ipm", "--precision", "float").stdout)
    assert out["status"] == "solved"
    assert rel(out["u0"], expected["u0"]) < 1e-4
    exact = json.loads(run("solve", problem, step, "--solver", "sparse-ipm").stdout)
    assert exact["u0"] != out["u0"]  # it really solved in float


def test_precision_must_be_double_or_float(tmp_path):
    problem, step, _ = split_case(os.path.join(DATA, "ref_quad_left_N5.json"), tmp_path)
    proc = run("solve", problem, step, "--precision", "half", check=False)
    assert proc.returncode == 1
    assert "--precision" in proc.stderr


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("path", sorted(glob.glob(os.path.join(DATA, "ref_random_*.json")) +
                                        glob.glob(os.path.join(DATA, "ref_quad_*.json"))))
def test_solve_matches_reference(path, solver, tmp_path):
    problem, step, expected = split_case(path, tmp_path)
    out = json.loads(run("solve", problem, step, "--solver", solver).stdout)
    for key in SOLUTION_KEYS:
        assert key in out, key
    assert out["status"] == "solved"
    N = json.load(open(problem))["N"]
    assert len(out["c"]) == N and len(out["xt"]) == N and len(out["xb"]) == N
    assert rel(out["u0"], expected["u0"]) < 1e-6
    assert rel(out["c"], expected["c"]) < 1e-6
    assert abs(out["objective"] - expected["objective"]) <= 1e-6 * max(1.0, abs(expected["objective"]))


@pytest.mark.parametrize("behind", ["sparse-ipm", "dense-active-set"])
def test_auto_flags_choose_the_constrained_solver(behind, tmp_path):
    problem, step, expected = split_case(os.path.join(DATA, "ref_quad_left_N5.json"), tmp_path)
    for extra in ([], ["--no-unconstrained-first"]):
        out = json.loads(run("solve", problem, step, "--solver", "auto", "--auto-constrained", behind, *extra).stdout)
        assert out["status"] == "solved" and rel(out["u0"], expected["u0"]) < 1e-6
        assert out["iterations"] > 0  # roll saturates in this case: never the unconstrained pass
    proc = run("solve", problem, step, "--solver", "auto", "--auto-constrained", "qpoases", check=False)
    assert proc.returncode == 1 and "--auto-constrained" in proc.stderr


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("path", sorted(glob.glob(os.path.join(DATA, "ref_infeasible_*.json"))))
def test_infeasible_is_a_status_not_an_error(path, solver, tmp_path):
    problem, step, _ = split_case(path, tmp_path)
    proc = run("solve", problem, step, "--solver", solver)
    assert json.loads(proc.stdout)["status"] == "primal_infeasible"


def one_line_error(proc, *fragments):
    assert proc.returncode == 1, proc
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    for f in fragments:
        assert f in lines[0], lines[0]
    assert proc.stdout == ""


def test_bad_inputs_give_one_line_naming_the_field(tmp_path):
    problem, step, _ = split_case(os.path.join(DATA, "ref_quad_hover_N5.json"), tmp_path)
    p = json.load(open(problem))
    s = json.load(open(step))

    bad = tmp_path / "bad.json"
    bad.write_text("{\"format\": \"lbmpc-problem\", ")
    one_line_error(run("solve", str(bad), step, check=False), "bad.json", "invalid JSON")

    q = dict(p)
    del q["Qtf"]
    bad.write_text(json.dumps(q))
    one_line_error(run("solve", str(bad), step, check=False), "Qtf")

    q = dict(p)
    q["R"] = [[1, 2, 0], [0, 1, 0], [0, 0, 1]]
    bad.write_text(json.dumps(q))
    one_line_error(run("solve", str(bad), step, check=False), "R", "symmetric")

    t = dict(s)
    t["x_hat"] = t["x_hat"][:-1]
    bad.write_text(json.dumps(t))
    one_line_error(run("solve", problem, str(bad), check=False), "x_hat")

    one_line_error(run("solve", problem, str(tmp_path / "missing.json"), check=False), "missing.json")


def test_convert_reproduces_the_original_data(tmp_path):
    out = tmp_path / "q.json"
    run("convert", "--bin", os.path.join(DATA, "..", "..", "data", "quad_N5.bin"), "--n", "10", "--m", "3",
        "--N", "5", "--lx", "20", "--lu", "6", "--lt", "36", "--j", "1", "-o", str(out))
    conv = json.load(open(out))
    check = json.load(open(os.path.join(DATA, "quad_bin_check.json")))
    for key in ["A", "B", "s", "K", "Qt", "Qtf", "R"]:
        assert np.array_equal(np.asarray(conv[key]), np.asarray(check[key])), key
    assert np.array_equal(np.asarray(conv["terminal"]["F_xTheta"]), np.asarray(check["F_xTheta"]))
    assert len(conv["stages"]) == 5
    assert np.array_equal(np.asarray(conv["stages"][4]["Fx"]), np.asarray(check["Fx0"]))
    # a wrong dimension is caught by the file size
    proc = run("convert", "--bin", os.path.join(DATA, "..", "..", "data", "quad_N5.bin"), "--n", "10", "--m", "3",
               "--N", "6", "--lx", "20", "--lu", "6", "--lt", "36", check=False)
    one_line_error(proc, "16868")


def test_scenario_json_keys_and_values():
    out = json.loads(run("scenario", "steps", "--N", "5", "--steps", "200", "--json").stdout)
    for key in ["N", "steps", "median_us", "mean_us", "p99_us", "max_us", "mean_iterations", "failures", "final_z"]:
        assert key in out, key
    assert out["N"] == 5 and out["steps"] == 200 and out["failures"] == 0
    assert 0 < out["median_us"] <= out["p99_us"] <= out["max_us"]
    assert -1.1 < out["final_z"] < -0.9


def test_scenario_text_and_bad_options():
    text = run("scenario", "hover", "--N", "5", "--steps", "50", "--oracle", "varying").stdout
    assert "median" in text and "failures 0" in text
    assert run("scenario", "loop", check=False).returncode == 1
    assert run("scenario", "hover", "--N", "0", check=False).returncode == 1


def test_auto_is_the_default_and_says_which_path_solved(tmp_path):
    """What a newcomer meets: every command that solves flies auto unless told otherwise, its text
    report counts auto's paths, and every --solver help names all three solvers."""
    text = run("scenario", "hover", "--N", "5", "--steps", "50").stdout
    assert "solver auto" in text
    m = re.search(r"auto paths: unconstrained (\d+), Riccati active set (\d+), handed over (\d+) \(of 50 steps\)", text)
    assert m and sum(int(g) for g in m.groups()) == 50, text
    soak = run("soak", "--N", "5", "--steps", "30", "--quiet").stdout
    assert "solver auto" in soak and "auto paths:" in soak
    out = json.loads(run("scenario", "disturbed", "--N", "5", "--steps", "40", "--json").stdout)
    assert out["solver"] == "auto" and sum(out["auto_paths"].values()) == 40
    assert out["auto_paths"]["riccati_active_set"] > 0  # the disturbed loop has active rows
    problem, step, expected = split_case(os.path.join(DATA, "ref_quad_far_N5.json"), tmp_path)
    solved = json.loads(run("solve", problem, step).stdout)
    assert solved["status"] == "solved" and rel(solved["u0"], expected["u0"]) < 1e-6
    for command in ("solve", "scenario", "soak", "simulate"):
        help_text = run(command, "--help").stdout
        line = help_text[help_text.index("--solver "):].splitlines()[0]
        assert all(name in line for name in SOLVERS) and "default auto" in line, (command, line)


def test_bench_writes_every_output_and_the_solvers_agree(tmp_path):
    out = tmp_path / "bench"
    proc = run("bench", "--solvers", "all", "--horizons", "5,30", "--steps", "200", "--out", str(out))
    assert "N =   30" in proc.stderr  # the progress bar
    results = json.load(open(out / "results.json"))
    for key in ["scenario", "oracle", "steps", "deadline_us", "build", "machine", "max_u0_difference", "results"]:
        assert key in results, key
    assert results["build"]["flags"] and results["machine"]["logical_cores"] >= 1
    rows = {(r["solver"], r["N"]): r for r in results["results"]}
    assert set(rows) == {(s, N) for s in SOLVERS for N in (5, 30)}
    for r in rows.values():
        assert r["failures"] == 0
        assert r["max_u0_difference"] < 1e-6
        assert 0 < r["median_us"] <= r["p99_us"] <= r["max_us"]
    for N in (5, 30):  # auto's path counts add up to the steps, and the steps scenario saturates
        paths = rows[("auto", N)]["auto_paths"]
        assert sum(paths.values()) == 200
        assert paths["unconstrained"] > 0 and paths["riccati_active_set"] > 0
        assert r["max_iterations"] >= r["mean_iterations"]
    assert results["max_u0_difference"] < 1e-6
    # one CSV row per solve, and the u0 columns agree across solvers step by step
    lines = open(out / "solves.csv").read().strip().splitlines()
    assert lines[0] == "solver,N,step,iterations,solve_us,status,u0_0,u0_1,u0_2,path"
    assert len(lines) == 1 + len(SOLVERS) * 2 * 200
    u0 = {}
    for line in lines[1:]:
        f = line.split(",")
        assert f[5] == "solved"
        # auto says which of its paths answered the step; the other solvers leave the column empty
        if f[0] == "auto":
            assert f[9] in ("unconstrained", "riccati-active-set", "sparse-ipm", "dense-active-set")
        else:
            assert f[9] == ""
        u0[(f[0], int(f[1]), int(f[2]))] = np.array(f[6:9], float)
    for N in (5, 30):
        for k in range(200):
            for other in SOLVERS[1:]:
                assert np.abs(u0[("sparse-ipm", N, k)] - u0[(other, N, k)]).max() < 1e-6
    table = open(out / "table.md").read()
    assert "| N | sparse-ipm | dense-active-set | auto |" in table
    assert "| 30 |" in table
    for png in ["time_vs_N.png", "solve_time_histogram.png"]:
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", png
    assert "slope sparse-ipm" in proc.stdout


def test_bench_skips_solvers_above_the_limit(tmp_path):
    proc = run("bench", "--solvers", "dense-active-set,sparse-ipm", "--horizons", "5,10", "--steps", "5",
               "--skip-above-us", "0.001", "--no-plot", "--quiet", "--out", str(tmp_path))
    results = json.load(open(tmp_path / "results.json"))
    assert {r["N"] for r in results["results"]} == {5}
    assert {(s["solver"], s["N"]) for s in results["skipped"]} == {("dense-active-set", 10), ("sparse-ipm", 10)}
    assert "not run at N = 10" in open(tmp_path / "table.md").read()
    assert not (tmp_path / "time_vs_N.png").exists()
    assert proc.stderr == ""


def test_bench_bad_options_give_one_line(tmp_path):
    one_line_error(run("bench", "--solvers", "qpoases", "--out", str(tmp_path), check=False), "--solvers", "qpoases")
    one_line_error(run("bench", "--horizons", "5,x", "--out", str(tmp_path), check=False), "--horizons", "x")
    one_line_error(run("bench", "--horizons", "0", "--out", str(tmp_path), check=False), "--horizons")
    one_line_error(run("bench", "--steps", "10", check=False), "--out")


def test_tune_reports_and_chooses(tmp_path):
    problem, step, _ = split_case(os.path.join(DATA, "ref_quad_left_N5.json"), tmp_path)
    out = json.loads(run("tune", problem, "--step", step, "--steps", "50", "--disturbance", "0.01",
                         "--deadline-us", "1e6", "--json").stdout)
    assert {r["solver"] for r in out["results"]} == set(SOLVERS)
    for r in out["results"]:
        assert r["failures"] == 0 and r["meets_deadline"] and r["max_u0_difference"] < 1e-6
    fastest = min(out["results"], key=lambda r: r["median_us"])
    assert out["fastest_median"] == fastest["solver"]
    assert out["fastest_p99_within_deadline"] in SOLVERS
    # an impossible deadline: nobody meets it, and the text report says so
    text = run("tune", problem, "--step", step, "--steps", "20", "--deadline-us", "0.001").stdout
    assert "none meets" in text and "fastest at the median:" in text
    one_line_error(run("tune", problem, "--solvers", "nope", check=False), "--solvers", "nope")
    one_line_error(run("tune", str(tmp_path / "missing.json"), check=False), "missing.json")


@pytest.mark.parametrize("solver", SOLVERS)
def test_scenario_runs_every_solver(solver):
    out = json.loads(run("scenario", "steps", "--N", "10", "--steps", "100", "--solver", solver, "--json").stdout)
    assert out["solver"] == solver and out["failures"] == 0


@pytest.mark.parametrize("solver", SOLVERS)
def test_soak_runs_clean(solver):
    out = json.loads(run("soak", "--N", "10", "--steps", "1500", "--solver", solver, "--quiet", "--json").stdout)
    assert out["steps"] == 1500 and out["solver"] == solver
    assert out["failures"] == 0 and out["fallbacks"] == 0 and out["input_violations"] == 0
    assert out["statuses"] == {"solved": 1500}
    assert out["median_us"] <= out["p99_us"] <= out["max_us"]


def test_soak_with_an_impossible_time_limit_falls_back_safely():
    # the interior point, whose first iteration already overruns; auto's Riccati path can beat it
    out = json.loads(run("soak", "--solver", "sparse-ipm", "--N", "10", "--steps", "200", "--time-limit-us", "0.001",
                         "--fallback", "nominal-feedback", "--quiet", "--json").stdout)
    assert out["failures"] == 200 and out["fallbacks"] == 200
    assert out["input_violations"] == 0
    assert out["statuses"] == {"time_limit": 200}
    text = run("soak", "--N", "5", "--steps", "20", "--quiet").stdout
    assert "input-constraint violations 0" in text


def test_soak_bad_options():
    one_line_error(run("soak", "--disturbance", "2", check=False), "--disturbance")
    one_line_error(run("soak", "--fallback", "pray", check=False), "--fallback")
    one_line_error(run("soak", "--solver", "nope", check=False), "--solver", "nope")
    one_line_error(run("soak", "--time-limit-us", "-1", check=False), "--time-limit-us")


def test_perf_targets_script_reports_every_scenario(tmp_path):
    """scripts/perf_targets.py (issue #7's targets beside a bench run): one table per scenario, a
    row per horizon, the target of N = 5, and the count line. Timing itself is not asserted."""
    script = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "perf_targets.py")
    proc = subprocess.run(["/usr/bin/python3", script, CLI, "--out", str(tmp_path), "--steps", "30",
                           "--horizons", "5,7"], capture_output=True, text=True, check=True)
    tables = proc.stdout.split("### ")[1:]
    assert [t.splitlines()[0].split(" (")[0] for t in tables] == [
        "hover, constant oracle", "hover, varying oracle", "steps, constant oracle"]
    for table in tables:
        rows = [line for line in table.splitlines() if line.startswith("| 5 |") or line.startswith("| 7 |")]
        assert len(rows) == 2
        assert rows[0].split("|")[5].strip() != "-" and rows[1].split("|")[5].strip() == "-"  # no target at N = 7
        assert rows[0].split("|")[7].strip() == "0"  # failures
    assert re.search(r"targets met: \d+, missed: \d+", proc.stdout)


@pytest.mark.parametrize("solver", SOLVERS)
def test_solve_soft_rows_reports_the_slacks(solver, tmp_path):
    """A hard-infeasible QP softened (tests/data/soft_*.json): solved, with every soft row's slack
    as cvxopt's, the largest, `softened` and the multipliers."""
    problem, step, expected = split_case(os.path.join(DATA, "soft_quad_recorded_N5_k1827.json"), tmp_path)
    out = json.loads(run("solve", problem, step, "--solver", solver).stdout)
    assert out["status"] == "solved" and out["softened"] is True
    assert np.max(np.abs(np.array(out["slack"]) - expected["slack"])) < 1e-6
    assert abs(out["max_slack"] - max(expected["slack"])) < 1e-6
    assert rel(out["u0"], expected["u0"]) < 1e-6
    assert len(out["multipliers"]) == 5 * 26 + 36 and min(out["multipliers"]) >= 0
    # the same step on the hard problem has no solution
    hard = json.load(open(problem))
    for st in hard["stages"]:
        st.pop("soft_x", None)
    hard["terminal"].pop("soft", None)
    (tmp_path / "hard.json").write_text(json.dumps(hard))
    out = json.loads(run("solve", str(tmp_path / "hard.json"), step, "--solver", solver).stdout)
    assert out["status"] == "primal_infeasible" and "slack" not in out


def test_scenario_soft_never_falls_back():
    """The disturbed loop at N = 5 (seed 1: 767 of 2000 steps infeasible hard): --soft flies every step."""
    hard = json.loads(run("scenario", "disturbed", "--N", "5", "--steps", "1500", "--json").stdout)
    soft = json.loads(run("scenario", "disturbed", "--N", "5", "--steps", "1500", "--soft", "--json").stdout)
    assert hard["fallbacks"] > 100 and hard["softened_steps"] == 0
    assert soft["fallbacks"] == 0 and soft["failures"] == 0 and soft["softened_steps"] > 0 and soft["max_slack"] > 0
    assert soft["state_violations"] < hard["state_violations"]
    text = run("scenario", "disturbed", "--N", "5", "--steps", "1500", "--soft").stdout
    assert re.search(r"fallbacks 0, softened \d+ \(largest slack", text), text
    soak = run("soak", "--N", "5", "--steps", "300", "--soft", "--quiet").stdout
    assert "fallbacks 0" in soak and "softened" in soak


def test_design_soft_rows(tmp_path):
    """"soft" in a design spec: the problem file carries the soft rows, the summary their weight."""
    source = os.environ.get("LBMPC_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
    spec = json.load(open(os.path.join(source, "examples", "systems", "double_integrator.design.json")))
    spec["soft"] = {"l1": 250, "l2": 1}
    (tmp_path / "spec.json").write_text(json.dumps(spec))
    proc = run("design", str(tmp_path / "spec.json"), "-o", str(tmp_path / "p.json"))
    assert "soft:" in proc.stderr and "l1 = 250" in proc.stderr
    problem = json.load(open(tmp_path / "p.json"))
    assert problem["stages"][0]["soft_x"]["l1"][0] == 250 and problem["stages"][0]["soft_x"]["l2"][0] == 1
    assert problem["terminal"]["soft"]["rows"]
    spec["soft"] = {"l1": -1}
    (tmp_path / "bad.json").write_text(json.dumps(spec))
    proc = run("design", str(tmp_path / "bad.json"), "-o", str(tmp_path / "q.json"), check=False)
    assert proc.returncode == 1 and "soft.l1" in proc.stderr
