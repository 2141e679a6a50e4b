"""Malformed input to every `lbmpc` subcommand: each case must exit with code 1, print nothing on
stdout and exactly one line on stderr that names the offending option or field. Known violations
are strict xfails (they start failing once fixed, so the marker gets removed).
Run by ctest with LBMPC_CLI (the binary) and LBMPC_TEST_DATA set, as test_cli.py."""
import copy
import json
import os
import struct
import subprocess

import pytest

CLI = os.environ.get("LBMPC_CLI", "lbmpc")
DATA = os.environ.get("LBMPC_TEST_DATA", os.path.join(os.path.dirname(__file__), "..", "data"))
BIN = os.path.join(DATA, "..", "..", "data", "quad_N5.bin")
QUAD_DIMS = {"n": "10", "m": "3", "N": "5", "lx": "20", "lu": "6", "lt": "36"}  # of quad_N5.bin
QUAD = [a for k, v in QUAD_DIMS.items() for a in (f"--{k}", v)]


def quad(**changed):
    """The convert dimension options of quad_N5.bin with some changed (CLI11 refuses repeats)."""
    return [a for k, v in {**QUAD_DIMS, **changed}.items() for a in (f"--{k}", v)]
# Keeps the cases that get as far as running a closed loop short.
QUICK = ["--steps", "3"]


def run(*args):
    return subprocess.run([CLI, *args], capture_output=True, text=True, timeout=120)


def one_line_error(proc, *names):
    """Exit code 1, one line on stderr containing every entry of `names` (a set entry: any of)."""
    assert proc.returncode == 1, (proc.returncode, proc.stderr[-2000:])
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr[-2000:]
    for name in names:
        alternatives = name if isinstance(name, (set, frozenset)) else (name,)
        assert any(a in lines[0] for a in alternatives), (alternatives, lines[0])
    assert proc.stdout == ""


def xfail(reason):
    return pytest.mark.xfail(reason=reason, strict=True)




@pytest.fixture
def files(tmp_path):
    """A small problem (n=2, m=1, N=5) and its step, plus a step of another size."""
    case = json.load(open(os.path.join(DATA, "ref_random_19.json")))
    other = json.load(open(os.path.join(DATA, "ref_random_14.json")))
    paths = {}
    for name, obj in [("P", case["problem"]), ("S", case["step"]), ("S14", other["step"])]:
        paths[name] = tmp_path / f"{name}.json"
        paths[name].write_text(json.dumps(obj))
    paths["DIR"] = tmp_path
    paths["FILE"] = paths["P"]  # an existing file where a directory is expected
    paths["OUT"] = tmp_path / "out"
    return {k: str(v) for k, v in paths.items()}, case


def expand(args, paths):
    return [a.format(**paths) for a in args]


# ---- options: (arguments, what the error line must contain: a string or a tuple of them; a set
# means any one of its strings). {P}, {S}, ... are the paths of the `files` fixture. ----
OPTION_CASES = [
    # top level
    ([], "subcommand"),
    (["solve", "{P}", "{S}", "--bogus"], "--bogus"),
    pytest.param(["slove"], "slove"),
    # solve
    (["solve"], "PROBLEM"),
    (["solve", "{P}"], "STEP"),
    (["solve", "{P}", "{S}", "--solver", "qpoases"], ("--solver", "qpoases")),
    (["solve", "{P}", "{S}", "--max-iterations", "abc"], "--max-iterations"),
    (["solve", "{P}", "{S}", "--max-iterations", "0"], "--max-iterations"),
    (["solve", "{P}", "{S}", "--max-iterations", "-5"], "--max-iterations"),
    (["solve", "{P}", "{S}", "--max-iterations", "1.5"], "--max-iterations"),
    (["solve", "{P}", "{S}", "--max-iterations", "99999999999"], "--max-iterations"),
    (["solve", "{P}", "{S}", "--eps", "x"], "--eps"),
    (["solve", "{P}", "{S}", "--eps", "0"], "--eps"),
    (["solve", "{P}", "{S}", "--eps", "-1e-6"], "--eps"),
    (["solve", "{P}", "{S}", "--eps", "inf"], "--eps"),
    pytest.param(["solve", "{P}", "{S}", "--eps", "nan"], "--eps"),
    (["solve", "{DIR}/missing.json", "{S}"], "missing.json"),
    (["solve", "{P}", "{DIR}/missing.json"], "missing.json"),
    (["solve", "{DIR}", "{S}"], "{DIR}"),
    (["solve", "{P}", "{S14}"], ("S14.json", "step.x_hat")),  # step of another problem size
    # convert
    (["convert", *QUAD], "--bin"),
    (["convert", "--bin", BIN, "--m", "3", "--N", "5", "--lx", "20", "--lu", "6", "--lt", "36"], "--n"),
    (["convert", "--bin", BIN, "--n", "10", "--m", "3", "--N", "5", "--lx", "20", "--lu", "6"], "--lt"),
    (["convert", "--bin", BIN, *quad(n="x")], "--n"),
    (["convert", "--bin", BIN, *quad(n="0")], "n: must be >= 1"),
    (["convert", "--bin", BIN, *quad(n="-1")], "n: must be >= 1"),
    (["convert", "--bin", BIN, *quad(n="3000000000")], "--n"),
    (["convert", "--bin", BIN, *quad(n="100001")], ("limit", "n=100001")),
    (["convert", "--bin", BIN, *quad(m="0")], "m: must be >= 1"),
    (["convert", "--bin", BIN, *quad(N="0")], "N: must be >= 1"),
    (["convert", "--bin", BIN, *quad(N="99999", n="99999", m="99999")], ("size", "N=99999")),
    (["convert", "--bin", BIN, *quad(lx="-1")], "lx"),
    (["convert", "--bin", BIN, *quad(lu="-1")], "lu"),
    (["convert", "--bin", BIN, *quad(lt="-1")], "lt"),
    (["convert", "--bin", BIN, *quad(lt="2.5")], "--lt"),
    (["convert", "--bin", BIN, *QUAD, "--j", "0"], "j:"),
    (["convert", "--bin", BIN, *QUAD, "--j", "6"], "j:"),
    (["convert", "--bin", BIN, *QUAD, "--j", "x"], "--j"),
    (["convert", "--bin", BIN, *quad(N="6")], ("quad_N5.bin", "16868")),  # wrong dims: size check
    (["convert", "--bin", "{DIR}/missing.bin", *QUAD], "missing.bin"),
    (["convert", "--bin", "{DIR}", *QUAD], "{DIR}"),
    (["convert", "--bin", BIN, *QUAD, "-o", "{DIR}/no/such/dir/q.json"], "q.json"),
    # scenario
    (["scenario", "loop"], ("SCENARIO", "loop")),
    (["scenario", "hover", "extra"], "extra"),
    (["scenario", "hover", "--N", "0"], "--N"),
    (["scenario", "hover", "--N", "x"], "--N"),
    (["scenario", "hover", "--N", "1.5"], "--N"),
    (["scenario", "hover", "--N", "100001"], "--N"),
    (["scenario", "hover", "--steps", "0"], "--steps"),
    (["scenario", "hover", "--steps", "many"], "--steps"),
    (["scenario", "hover", "--oracle", "wobbly"], "--oracle"),
    (["scenario", "hover", "--solver", "qp"], "--solver"),
    (["scenario", "hover", "--warm-start", "hot"], "--warm-start"),
    (["scenario", "hover", "--max-iterations", "0"], "--max-iterations"),
    (["scenario", "hover", "--eps", "-1"], "--eps"),
    pytest.param(["scenario", "hover", *QUICK, "--eps", "nan"], "--eps"),
    (["scenario", "hover", "--time-limit-us", "-1"], "--time-limit-us"),
    (["scenario", "hover", "--time-limit-us", "soon"], "--time-limit-us"),
    (["scenario", "hover", "--time-limit-us", "inf"], "--time-limit-us"),
    (["scenario", "hover", *QUICK, "--time-limit-us", "nan"], {"--time-limit-us", "time_limit_us"}),
    (["scenario", "hover", "--json=maybe"], "--json"),
    # bench
    (["bench", "--steps", "10"], "--out"),
    (["bench", "--out", "{OUT}", "--scenario", "loop"], "--scenario"),
    (["bench", "--out", "{OUT}", "--oracle", "x"], "--oracle"),
    (["bench", "--out", "{OUT}", "--solvers", "qpoases"], ("--solvers", "qpoases")),
    (["bench", "--out", "{OUT}", "--solvers", ""], "--solvers"),
    (["bench", "--out", "{OUT}", "--solvers", "sparse-ipm,"], "--solvers"),
    (["bench", "--out", "{OUT}", "--horizons", ""], "--horizons"),
    (["bench", "--out", "{OUT}", "--horizons", "5,,10"], "--horizons"),
    (["bench", "--out", "{OUT}", "--horizons", "-5"], "--horizons"),
    (["bench", "--out", "{OUT}", "--horizons", "5.5"], "--horizons"),
    (["bench", "--out", "{OUT}", "--horizons", "99999999999"], "--horizons"),
    pytest.param(["bench", "--out", "{OUT}", "--horizons", "100001", "--solvers", "dense-active-set", "--steps", "1",
                  "--no-plot", "--quiet"], "--horizons"),
    (["bench", "--out", "{OUT}", "--steps", "0"], "--steps"),
    (["bench", "--out", "{OUT}", "--skip-above-us", "0"], "--skip-above-us"),
    (["bench", "--out", "{OUT}", "--skip-above-us", "x"], "--skip-above-us"),
    pytest.param(["bench", "--out", "{OUT}", "--horizons", "5", *QUICK, "--no-plot", "--quiet", "--skip-above-us",
                  "nan"], "--skip-above-us"),
    (["bench", "--out", "{OUT}", "--deadline-us", "-1"], "--deadline-us"),
    pytest.param(["bench", "--out", "{OUT}", "--horizons", "5", *QUICK, "--no-plot", "--quiet", "--deadline-us",
                  "nan"], "--deadline-us"),
    (["bench", "--out", "{FILE}", "--horizons", "5", *QUICK, "--no-plot", "--quiet"], "--out"),
    (["bench", "--out", "{OUT}", "--warm-start", "x"], "--warm-start"),
    (["bench", "--out", "{OUT}", "--max-iterations", "x"], "--max-iterations"),
    (["bench", "--out", "{OUT}", "--eps", "0"], "--eps"),
    (["bench", "--out", "{OUT}", "--time-limit-us", "-5"], "--time-limit-us"),
    # tune
    (["tune"], "PROBLEM"),
    (["tune", "{DIR}/missing.json"], "missing.json"),
    (["tune", "{P}", "--step", "{DIR}/missing.json"], "missing.json"),
    (["tune", "{P}", "--step", "{S14}"], ("S14.json", "step.x_hat")),
    (["tune", "{P}", "--steps", "0"], "--steps"),
    (["tune", "{P}", "--steps", "x"], "--steps"),
    (["tune", "{P}", "--deadline-us", "0"], "--deadline-us"),
    pytest.param(["tune", "{P}", *QUICK, "--deadline-us", "nan"], "--deadline-us"),
    (["tune", "{P}", "--disturbance", "-1"], "--disturbance"),
    (["tune", "{P}", "--disturbance", "inf"], "--disturbance"),
    (["tune", "{P}", *QUICK, "--disturbance", "nan"], "disturbance"),
    (["tune", "{P}", *QUICK, "--disturbance", "1e308"], "--disturbance"),
    (["tune", "{P}", "--seed", "-1"], "--seed"),
    (["tune", "{P}", "--seed", "x"], "--seed"),
    (["tune", "{P}", "--seed", "99999999999"], "--seed"),
    (["tune", "{P}", "--solvers", "x,y"], ("--solvers", "'x'")),
    (["tune", "{P}", "--warm-start", "x"], "--warm-start"),
    (["tune", "{P}", "--max-iterations", "1.5"], "--max-iterations"),
    (["tune", "{P}", "--eps", "abc"], "--eps"),
    pytest.param(["tune", "{P}", *QUICK, "--eps", "nan"], "--eps"),
    (["tune", "{P}", "--time-limit-us", "x"], "--time-limit-us"),
    (["tune", "{P}", "--json", "extra"], "extra"),
    # soak
    (["soak", "--N", "0"], "--N"),
    (["soak", "--N", "x"], "--N"),
    (["soak", "--steps", "0"], "--steps"),
    (["soak", "--solver", "x"], "--solver"),
    (["soak", "--fallback", "x"], "--fallback"),
    (["soak", "--disturbance", "1.5"], "--disturbance"),
    (["soak", "--disturbance", "x"], "--disturbance"),
    (["soak", *QUICK, "--quiet", "--disturbance", "nan"], "disturbance"),
    (["soak", "--hold", "0"], "--hold"),
    (["soak", "--seed", "-1"], "--seed"),
    (["soak", "--time-limit-us", "-1"], "--time-limit-us"),
    (["soak", *QUICK, "--quiet", "--time-limit-us", "nan"], {"--time-limit-us", "time_limit_us"}),
    (["soak", "--warm-start", "x"], "--warm-start"),
    (["soak", "--max-iterations", "0"], "--max-iterations"),
    pytest.param(["soak", *QUICK, "--quiet", "--eps", "nan"], "--eps"),
    (["soak", "extra"], "extra"),
]


@pytest.mark.parametrize("args,names", OPTION_CASES, ids=lambda v: " ".join(v) if isinstance(v, list) else None)
def test_bad_option(args, names, files):
    paths, _ = files
    entries = names if isinstance(names, tuple) else (names,)
    entries = [{a.format(**paths) for a in e} if isinstance(e, set) else e.format(**paths) for e in entries]
    one_line_error(run(*expand(args, paths)), *entries)


# ---- malformed files: (name, edit of the parsed object, or of the JSON text if wrapped in
# on_text, and what the error line must contain besides the file name) ----
def on_text(edit):
    edit.on_text = True
    return edit


def write_edited(path, obj, edit):
    if getattr(edit, "on_text", False):
        path.write_text(edit(json.dumps(obj)))
    else:
        obj = copy.deepcopy(obj)
        edit(obj)
        path.write_text(json.dumps(obj))


def _set(path, value):
    def edit(p):
        obj = p
        for key in path[:-1]:
            obj = obj[key]
        obj[path[-1]] = value
    return edit


PROBLEM_CASES = [
    ("truncated", on_text(lambda t: t[: len(t) // 2]), ("invalid JSON",)),
    ("empty", on_text(lambda t: ""), ("invalid JSON",)),
    ("not an object", on_text(lambda t: "[1, 2, 3]"), ("expected a JSON object",)),
    ("bare NaN literal", on_text(lambda t: t.replace('"s": [', '"s": [NaN, ', 1)), ("invalid JSON", "problem.s")),
    ("overflow", on_text(lambda t: t.replace('"s": [', '"s": [1e400, ', 1)), ("problem.s[0]", "finite")),
    ("format", _set(["format"], "lbmpc-step"), ("problem.format",)),
    ("version", _set(["version"], 2), ("problem.version",)),
    ("n string", _set(["n"], "2"), ("problem.n",)),
    ("n fraction", _set(["n"], 2.5), ("problem.n",)),
    ("n zero", _set(["n"], 0), ("problem.n",)),
    ("n huge", _set(["n"], 100001), ("problem.n",)),
    ("N huge", _set(["N"], 10 ** 12), ("problem.N",)),
    ("missing Qtf", lambda p: p.pop("Qtf"), ("Qtf",)),
    ("A string", _set(["A"], "eye"), ("problem.A",)),
    ("A NaN string", _set(["A", 0, 1], "NaN"), ("problem.A[0][1]",)),
    ("A null", _set(["A", 1, 0], None), ("problem.A[1][0]",)),
    ("A boolean", _set(["A", 1, 1], True), ("problem.A[1][1]",)),
    ("A extra row", lambda p: p["A"].append([0, 0]), ("problem.A",)),
    ("B short row", _set(["B", 1], []), ("problem.B",)),
    ("s length", lambda p: p["s"].append(0), ("problem.s",)),
    ("K shape", _set(["K"], [[1]]), ("problem.K",)),
    ("Qt not symmetric", _set(["Qt"], [[1, 0.5], [0, 1]]), ("Qt", "symmetric")),
    ("R not positive", _set(["R"], [[-1]]), ("problem.R", "positive definite")),
    ("stages count", lambda p: p.__setitem__("stages", p["stages"] * 2), ("problem.stages",)),
    ("stages object", _set(["stages"], {"Fx": []}), ("problem.stages",)),
    ("Fx columns", lambda p: p["stages"][0]["Fx"].__setitem__(0, [1, 2, 3]), ("problem.stages[0].Fx",)),
    ("fx length", lambda p: p["stages"][0]["fx"].append(1), ("problem.stages[0].fx",)),
    ("missing terminal", lambda p: p.pop("terminal"), ("terminal",)),
    ("j zero", _set(["terminal", "j"], 0), ("problem.terminal.j",)),
    ("j beyond N", _set(["terminal", "j"], 6), ("problem.terminal.j",)),
    ("F_theta rank", lambda p: p["terminal"].__setitem__("F_theta", [[0]] * len(p["terminal"]["F_theta"])),
     ("terminal.F_theta", "rank")),
    pytest.param("line break in a key", on_text(lambda t: t.replace('"s": [', '"s\\n": [1e400], "s": [', 1)),
                 ("problem.s",)),
    # soft rows (docs/problem.md)
    ("soft negative weight", _set(["stages", 0, "soft_x"], {"rows": [0], "l1": -1}), ("problem.stages[0].soft_x.l1[0]",)),
    ("soft both weights zero", _set(["stages", 0, "soft_x"], {"rows": [0], "l1": 0, "l2": 0}),
     ("problem.stages[0].soft_x[0]", "both weights 0")),
    ("soft no weight", _set(["stages", 0, "soft_x"], {"rows": [0]}), ("problem.stages[0].soft_x", "l1")),
    ("soft row out of range", _set(["stages", 0, "soft_x"], {"rows": [99], "l1": 1}),
     ("problem.stages[0].soft_x.rows[0]",)),
    ("soft rows not increasing", _set(["stages", 0, "soft_x"], {"rows": [1, 0], "l1": 1}),
     ("problem.stages[0].soft_x.rows[1]",)),
    ("soft weights count", _set(["stages", 0, "soft_x"], {"rows": [0, 1], "l1": [1, 2, 3]}),
     ("problem.stages[0].soft_x.l1",)),
    ("soft rows word", _set(["terminal", "soft"], {"rows": "most", "l1": 1}), ("problem.terminal.soft.rows",)),
]


def case_ids(cases):
    return [c.values[0] if hasattr(c, "values") else c[0] for c in cases]


@pytest.mark.parametrize("name,edit,names", PROBLEM_CASES, ids=case_ids(PROBLEM_CASES))
def test_malformed_problem_file(name, edit, names, files, tmp_path):
    paths, case = files
    bad = tmp_path / "bad_problem.json"
    write_edited(bad, case["problem"], edit)
    one_line_error(run("solve", str(bad), paths["S"]), "bad_problem.json", *names)
    one_line_error(run("tune", str(bad), *QUICK), "bad_problem.json", *names)


STEP_CASES = [
    ("truncated", on_text(lambda t: t[: len(t) // 3]), ("invalid JSON",)),
    ("x_hat string", _set(["x_hat"], "abc"), ("step.x_hat",)),
    ("x_hat short", lambda s: s["x_hat"].pop(), ("step.x_hat",)),
    ("missing xstar", lambda s: s.pop("xstar"), ("xstar",)),
    ("L NaN string", _set(["L", 0, 0], "NaN"), ("step.L[0][0]",)),
    ("M shape", _set(["M"], [[0, 0], [0, 0]]), ("step.M",)),
    ("t overflow", on_text(lambda t: t.replace('"t": [', '"t": [-1e999, ', 1)), ("step.t", "finite")),
    ("xstar stages", lambda s: s.__setitem__("xstar", [[0, 0]] * 3), ("step.xstar",)),
    ("ustar size", _set(["ustar"], [1, 2]), ("step.ustar",)),
    pytest.param("line break in a key", on_text(lambda t: t.replace('"t": [', '"t\\r": [1e400], "t": [', 1)),
                 ("step.t",)),
]


@pytest.mark.parametrize("name,edit,names", STEP_CASES, ids=case_ids(STEP_CASES))
def test_malformed_step_file(name, edit, names, files, tmp_path):
    paths, case = files
    bad = tmp_path / "bad_step.json"
    write_edited(bad, case["step"], edit)
    one_line_error(run("solve", paths["P"], str(bad)), "bad_step.json", *names)
    one_line_error(run("tune", paths["P"], "--step", str(bad), *QUICK), "bad_step.json", *names)


def test_malformed_bin_file(tmp_path):
    data = open(BIN, "rb").read()
    zeros = tmp_path / "zeros.bin"
    zeros.write_bytes(b"\0" * len(data))  # right size, Qt = 0
    one_line_error(run("convert", "--bin", str(zeros), *QUAD), "zeros.bin", "Qt")
    nan = tmp_path / "nan.bin"
    nan.write_bytes(data[:44] + struct.pack("<d", float("nan")) + data[52:])  # A[0][0], after the header
    one_line_error(run("convert", "--bin", str(nan), *QUAD), "nan.bin", "A[0][0]", "byte 44")
    short = tmp_path / "short.bin"
    short.write_bytes(data[:-8])
    one_line_error(run("convert", "--bin", str(short), *QUAD), "short.bin", "16860")
