"""scripts/export_header.py: the header it writes holds the problem's numbers exactly (read back
from the C++ text, column-major, float literals with --scalar float), identical stages are written
once, and malformed inputs give exit 1 with one line naming the file or field.
Run as: /usr/bin/python3 -m pytest -q -p no:cacheprovider tests/scripts"""
import json
import re
import subprocess
from pathlib import Path

SOURCE = Path(__file__).resolve().parents[2]
SCRIPT = SOURCE / "scripts" / "export_header.py"
CASE = SOURCE / "tests" / "data" / "ref_quad_left_N5.json"


def export(tmp_path, *args, source=CASE):
    out = tmp_path / "out.hpp"
    proc = subprocess.run(["/usr/bin/python3", str(SCRIPT), str(source), "-o", str(out), "--namespace", "q", *args],
                          capture_output=True, text=True, timeout=60)
    return proc, (out.read_text() if out.exists() else "")


def array(text, name):
    match = re.search(rf"inline constexpr (?:double|float) {name}\[(\d+)\] = \{{([^}}]*)\}};", text)
    assert match, name
    values = [float(v.rstrip("f")) for v in match.group(2).split(", ")]
    assert len(values) == int(match.group(1))
    return values


def test_numbers_round_trip_column_major(tmp_path):
    proc, text = export(tmp_path)
    assert proc.returncode == 0, proc.stderr
    case = json.loads(CASE.read_text())
    A = case["problem"]["A"]
    assert array(text, "A") == [A[r][c] for c in range(10) for r in range(10)]
    F = case["problem"]["terminal"]["F_theta"]
    assert array(text, "F_theta") == [F[r][c] for c in range(3) for r in range(len(F))]
    assert array(text, "expected_u0") == case["expected"]["u0"]
    assert array(text, "step_x_hat") == case["step"]["x_hat"]
    # the five identical stages are written once
    assert "stage0_Fx" in text and "stage1_Fx" not in text
    assert text.count("stage0_Fx") == 1 + 5  # its definition and five StageView entries
    assert "inline constexpr lbmpc::embedded::ProblemView<double> problem" in text


def test_float_literals(tmp_path):
    proc, text = export(tmp_path, "--scalar", "float")
    assert proc.returncode == 0, proc.stderr
    assert "ProblemView<float>" in text and "inline constexpr float A[100]" in text
    body = re.search(r"float A\[100\] = \{([^}]*)\}", text).group(1)
    assert all(v.endswith("f") for v in body.split(", "))


def test_malformed_inputs_name_the_problem(tmp_path):
    case = json.loads(CASE.read_text())
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    proc, _ = export(tmp_path, source=bad)
    assert proc.returncode == 1 and "bad.json" in proc.stderr and len(proc.stderr.splitlines()) == 1

    case["problem"]["stages"][0]["Fx"][2] = case["problem"]["stages"][0]["Fx"][2][:9]
    bad.write_text(json.dumps(case))
    proc, _ = export(tmp_path, source=bad)
    assert proc.returncode == 1 and "problem.stages[0].Fx: row 2 has 9 entries, expected 10" in proc.stderr

    case = json.loads(CASE.read_text())
    case["problem"]["R"][1][1] = float("nan")
    bad.write_text(json.dumps(case))
    proc, _ = export(tmp_path, source=bad)
    assert proc.returncode == 1 and "problem.R: not a finite number" in proc.stderr

    case = json.loads(CASE.read_text())
    del case["problem"]["terminal"]
    bad.write_text(json.dumps(case))
    proc, _ = export(tmp_path, source=bad)
    assert proc.returncode == 1 and "terminal" in proc.stderr

    proc, _ = export(tmp_path, "--namespace", "9x")
    assert proc.returncode == 1 and "--namespace" in proc.stderr


SOFT_CASE = SOURCE / "tests" / "data" / "soft_quad_too_fast_N5.json"


def int_array(text, name):
    match = re.search(rf"inline constexpr int {name}\[(\d+)\] = \{{([^}}]*)\}};", text)
    assert match, name
    values = [int(v) for v in match.group(2).split(", ")]
    assert len(values) == int(match.group(1))
    return values


def test_soft_rows_become_soft_views(tmp_path):
    proc, text = export(tmp_path, source=SOFT_CASE)
    assert proc.returncode == 0, proc.stderr
    case = json.loads(SOFT_CASE.read_text())
    stage, terminal = case["problem"]["stages"][0]["soft_x"], case["problem"]["terminal"]["soft"]
    assert int_array(text, "stage0_soft_rows") == stage["rows"]
    assert array(text, "stage0_soft_l1") == stage["l1"] and array(text, "stage0_soft_l2") == stage["l2"]
    assert int_array(text, "terminal_soft_rows") == terminal["rows"]
    assert array(text, "terminal_soft_l1") == terminal["l1"]
    # every stage's view and the problem's end with their SoftView
    count = len(stage["rows"])
    assert f"soft_rows = {5 * count + len(terminal['rows'])};" in text  # MaxSoft of a solver for it
    assert text.count(f"stage0_fu, {{{count}, stage0_soft_rows, stage0_soft_l1, stage0_soft_l2}}}}") == 5
    assert f"f_xTheta, {{{len(terminal['rows'])}, terminal_soft_rows, terminal_soft_l1, terminal_soft_l2}}}};" in text
    assert re.search(r"expected_max_slack = ([0-9.e-]+);", text).group(1) == repr(case["expected"]["max_slack"])
    # a hard problem: empty views, written out (no missing initialisers)
    proc, text = export(tmp_path)
    assert proc.returncode == 0 and "_soft_rows" not in text and "stage0_fu, {}}" in text and "f_xTheta, {}};" in text
    assert "inline constexpr int max_lx = 20, max_lu = 6, soft_rows = 0;" in text


def test_soft_forms_and_errors(tmp_path):
    case = json.loads(CASE.read_text())
    case["problem"]["terminal"]["soft"] = {"rows": "all", "l1": 7}
    case["problem"]["stages"][0]["soft_x"] = {"rows": [1, 3], "l2": [2, 4]}
    source = tmp_path / "soft.json"
    source.write_text(json.dumps(case))
    proc, text = export(tmp_path, source=source)
    assert proc.returncode == 0, proc.stderr
    on_state = [r for r, row in enumerate(case["problem"]["terminal"]["F_xTheta"]) if any(row)]
    assert int_array(text, "terminal_soft_rows") == on_state  # "all": the rows on the state
    assert array(text, "terminal_soft_l1") == [7.0] * len(on_state)
    assert array(text, "stage0_soft_l1") == [0.0, 0.0] and array(text, "stage0_soft_l2") == [2.0, 4.0]

    case["problem"]["stages"][0]["soft_x"] = {"rows": [99], "l1": 1}
    source.write_text(json.dumps(case))
    proc, _ = export(tmp_path, source=source)
    assert proc.returncode == 1 and "problem.stages[0].soft_x.rows" in proc.stderr
    case["problem"]["stages"][0]["soft_x"] = {"rows": [1]}
    source.write_text(json.dumps(case))
    proc, _ = export(tmp_path, source=source)
    assert proc.returncode == 1 and "problem.stages[0].soft_x: missing" in proc.stderr
