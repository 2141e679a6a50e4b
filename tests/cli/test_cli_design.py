"""`lbmpc design` as a user runs it: the quadrotor example reproduces quad_N5.bin (K, Qtf to 1e-8
relative; the terminal set row for row, rows of unit norm, 36 of them), the designed problem solves
like the original, and bad specs exit 1 with one line naming the field. Run by ctest with
LBMPC_CLI, LBMPC_TEST_DATA and LBMPC_SOURCE_DIR set."""
import json
import os
import subprocess

import numpy as np
import pytest

CLI = os.environ.get("LBMPC_CLI", "lbmpc")
DATA = os.environ.get("LBMPC_TEST_DATA", os.path.join(os.path.dirname(__file__), "..", "data"))
SOURCE = os.environ.get("LBMPC_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
EXAMPLE = os.path.join(SOURCE, "examples", "quadrotor.design.json")
BIN = os.path.join(SOURCE, "data", "quad_N5.bin")


SANITIZED = os.environ.get("LBMPC_SANITIZED") == "1"


def run(*args, check=True):
    # 600 s: a hang guard, not a speed test.
    proc = subprocess.run([CLI, *args], capture_output=True, text=True, timeout=600)
    if check and proc.returncode != 0:
        raise AssertionError(f"{args} exited {proc.returncode}: {proc.stderr}")
    return proc


def rel(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return np.linalg.norm(a - b) / np.linalg.norm(b)


def terminal_rows(problem):
    t = problem["terminal"]
    return np.hstack([np.array(t["F_xTheta"]), np.array(t["F_theta"]), np.array(t["f_xTheta"])[:, None]])


@pytest.fixture(scope="module")
def designed_and_original(tmp_path_factory):
    d = tmp_path_factory.mktemp("design")
    run("design", EXAMPLE, "-o", str(d / "q.json"), "--N", "5")
    run("convert", "--bin", BIN, "--n", "10", "--m", "3", "--N", "5", "--lx", "20", "--lu", "6", "--lt", "36",
        "-o", str(d / "orig.json"))
    return json.load(open(d / "q.json")), json.load(open(d / "orig.json")), d


def test_design_reproduces_quad_n5_bin(designed_and_original):
    q, orig, _ = designed_and_original
    assert q["N"] == 5
    assert rel(q["K"], orig["K"]) < 1e-8
    assert rel(q["Qtf"], orig["Qtf"]) < 1e-8
    for key in ["A", "B", "s", "Qt", "R"]:
        assert rel(q[key], orig[key]) < 1e-14, key
    a, b = terminal_rows(q), terminal_rows(orig)
    assert a.shape == b.shape == (36, 14)
    # Both have unit-norm rows [F_xTheta F_theta]: the same set of halfspaces is the same set.
    # Each row of one must be a row of the other, one to one.
    for x, y in [(a, b), (b, a)]:
        matched = set()
        for row in x:
            dist = np.abs(y - row).max(axis=1)
            k = int(np.argmin(dist))
            assert dist[k] < 1e-7, (row, y[k])
            matched.add(k)
        assert len(matched) == 36


def test_designed_problem_solves_like_the_original(designed_and_original, tmp_path):
    q, _, d = designed_and_original
    case = json.load(open(os.path.join(DATA, "ref_quad_hover_N5.json")))
    step = tmp_path / "step.json"
    step.write_text(json.dumps(case["step"]))
    out = json.loads(run("solve", str(d / "q.json"), str(step)).stdout)
    assert out["status"] == "solved"
    assert rel(out["u0"], case["expected"]["u0"]) < 1e-6


@pytest.mark.parametrize("scenario", ["hover", "steps"])
def test_designed_problem_flies_the_same_closed_loop(designed_and_original, scenario):
    _, _, d = designed_and_original
    flown = json.loads(run("scenario", scenario, "--problem", str(d / "q.json"), "--steps", "400", "--json").stdout)
    shipped = json.loads(run("scenario", scenario, "--N", "5", "--steps", "400", "--json").stdout)
    assert flown["N"] == shipped["N"] == 5
    assert flown["failures"] == shipped["failures"] == 0
    assert abs(flown["final_z"] - shipped["final_z"]) < 1e-6
    # --N re-sizes the designed problem's horizon, as it does the built-in one's.
    longer = json.loads(run("scenario", scenario, "--problem", str(d / "q.json"), "--N", "10", "--steps", "50",
                            "--json").stdout)
    assert longer["N"] == 10


def test_horizon_option_and_summary(tmp_path):
    out = tmp_path / "q10.json"
    proc = run("design", EXAMPLE, "-o", str(out), "--N", "10")
    p = json.load(open(out))
    assert p["N"] == 10 and len(p["stages"]) == 10
    assert "36 rows" in proc.stderr
    # without -o the problem goes to stdout, the summary to stderr (or nowhere with --quiet)
    proc = run("design", EXAMPLE, "--quiet")
    assert json.loads(proc.stdout)["N"] == 5
    # the paper's one-step set has no guarantee: --quiet keeps that one warning line
    assert proc.stderr.startswith("warning: the terminal set gives no guarantee") and proc.stderr.count("\n") == 1


def test_report_says_whether_the_set_is_invariant(tmp_path):
    # The paper's one-step set: written (asked for by name), with "invariant: no" and a warning.
    out, rep = tmp_path / "q.json", tmp_path / "q.report.json"
    proc = run("design", EXAMPLE, "-o", str(out), "--report", str(rep))
    assert "invariant: no" in proc.stderr and "warning:" in proc.stderr
    report = json.load(open(rep))
    assert report["invariant"] is False and report["worst_violation"] > 1e-3
    assert report["worst_condition"] != "none" and report["worst_row"]
    assert json.load(open(out))["metadata"]["invariant"] is False
    # A maximal design of a small system: "invariant: yes", no warning, the same in the file.
    system = os.path.join(SOURCE, "examples", "systems", "double_integrator.design.json")
    proc = run("design", system, "-o", str(out), "--report", str(rep))
    assert "invariant: yes" in proc.stderr and "warning" not in proc.stderr
    report = json.load(open(rep))
    assert report["invariant"] is True and report["terminal_set"] == "maximal"
    assert report["maximal_status"] == "converged" and report["terminal_rows"] > 0
    meta = json.load(open(out))["metadata"]
    assert meta["invariant"] is True and meta["terminal_rows"] == report["terminal_rows"]
    assert len(meta["terminal_law"]["K_t"]) == 1
    proc = run("design", system, "--quiet")
    assert proc.stderr == ""
    # the problem file with its metadata reads back and solves
    N = json.load(open(out))["N"]
    step = tmp_path / "step.json"
    step.write_text(json.dumps({"x_hat": [-1.0, 0.5], "L": [[0, 0], [0, 0]], "M": [[0], [0]], "t": [0, 0],
                                "xstar": [[0.0, 0.0]] * N}))
    sol = json.loads(run("solve", str(out), str(step), "--solver", "auto").stdout)
    assert sol["status"] == "solved"


def edited(tmp_path, edit):
    spec = json.load(open(EXAMPLE))
    edit(spec)
    path = tmp_path / "spec.json"
    path.write_text(json.dumps(spec))
    return str(path)


def set_key(path, value):
    def edit(spec):
        obj = spec
        for k in path[:-1]:
            obj = obj[k]
        if value is None:
            del obj[path[-1]]
        else:
            obj[path[-1]] = value
    return edit


BAD = [
    (set_key(["model", "A"], None), 'model: missing key "A"'),
    (set_key(["model", "s"], [0, 1]), "model.s: expected 10 entries"),
    (set_key(["weights", "Q"], [20, 1, 0.01, -0.01, 20, 1, 0.01, 0.01, 20, 1]), "weights.Q: not positive definite"),
    (set_key(["weights", "R_scale"], -8), "weights.R_scale"),
    (set_key(["constraints", "disturbance"], None), 'constraints: missing key "disturbance"'),
    (set_key(["terminal", "set"], "fancy"), "terminal.set"),
    (set_key(["terminal", "stage"], 7), "terminal.stage"),
]


@pytest.mark.parametrize("edit,message", BAD)
def test_bad_spec_is_one_line_naming_the_field(tmp_path, edit, message):
    proc = run("design", edited(tmp_path, edit), "-o", str(tmp_path / "q.json"), check=False)
    assert proc.returncode == 1, proc.stderr
    assert message in proc.stderr
    assert proc.stderr.count("\n") == 1
    assert not (tmp_path / "q.json").exists()


def test_unstabilisable_and_invalid_json(tmp_path):
    def no_thrust(spec):
        for row in spec["model"]["B"]:
            row[2] = 0
    proc = run("design", edited(tmp_path, no_thrust), check=False)
    assert proc.returncode == 1 and "not stabilisable" in proc.stderr
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    proc = run("design", str(bad), check=False)
    assert proc.returncode == 1 and str(bad) in proc.stderr and proc.stderr.count("\n") == 1
    proc = run("design", str(tmp_path / "missing.json"), check=False)
    assert proc.returncode == 1 and "missing.json" in proc.stderr


# Under the sanitizers the bisection on the largest disturbance scaling takes 100-130 s (4 s in
# Release), for the LP and polytope code the other maximal designs here and the C++ MaximalSet
# tests run there too; scripts/sanitize.sh leaves out its C++ twin for the same reason.
@pytest.mark.skipif(SANITIZED, reason="the Release suite runs it; 25x slower under ASan")
def test_maximal_set_that_is_empty_is_reported(tmp_path):
    # With the paper's W there is no disturbance-invariant set inside X (see docs/design.md).
    spec = edited(tmp_path, lambda s: s["terminal"].update({"set": "maximal", "include_s": True}))
    proc = run("design", spec, check=False)
    assert proc.returncode == 1
    assert "terminal.set" in proc.stderr and "empty" in proc.stderr
    assert "largest scaling of constraints.disturbance" in proc.stderr and proc.stderr.count("\n") == 1
