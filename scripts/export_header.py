#!/usr/bin/env python3
"""Writes a QP-LBMPC problem (and optionally a step and an expected solution) as a C++ header of
constant arrays with lbmpc::embedded views over them, for boards without a heap or a file system:

    python3 scripts/export_header.py problem.json -o quad.hpp --namespace quad [--step step.json]
        [--scalar float]

The input is a problem file of docs/file-formats.md (`lbmpc convert` or `lbmpc design` write one),
or a reference case of tests/data ({"problem", "step", "expected"}). The header defines, in the
namespace: n, m, N, j, lt; max_lx, max_lu (the largest stage row counts) and soft_rows (the soft
rows in all), the fixed-size solvers' template arguments; the arrays (column-major, as the views expect); `stages` and `problem`
(ProblemView<scalar>); with a step, `step` (StepView<scalar>); with an expected solution, `u0`,
`objective` and `status` (and `max_slack` of a soft case). Soft rows (docs/problem.md: a stage's
"soft_x", the terminal set's "soft") become int arrays of row indices and weight arrays in the
views' SoftView. Identical stages are written once. Uses only the Python standard library.

`lbmpc export` (src/io/embedded_header.cpp) writes the same bytes for a problem file (and also
takes design specs and system files); this script stays for builds without the host tool (cross
builds, tests/embedded, firmware/) and for the step and reference cases.
tests/cli/test_cli_export.py proves the two identical: change both or neither.
"""
import argparse
import json
import math
import sys


def fail(message):
    print(f"export_header: {message}", file=sys.stderr)
    sys.exit(1)


def matrix(value, rows, cols, field):
    """Row-major nested list -> column-major flat list, with shape and finiteness checks."""
    if rows == 0:
        return []
    if not isinstance(value, list) or len(value) != rows:
        fail(f"{field}: expected {rows} rows")
    for r, row in enumerate(value):
        if not isinstance(row, list) or len(row) != cols:
            fail(f"{field}: row {r} has {len(row) if isinstance(row, list) else 'no'} entries, expected {cols}")
    flat = [float(value[r][c]) for c in range(cols) for r in range(rows)]
    if not all(math.isfinite(x) for x in flat):
        fail(f"{field}: not a finite number")
    return flat


def vector(value, size, field):
    if not isinstance(value, list) or len(value) != size:
        fail(f"{field}: expected {size} entries")
    flat = [float(x) for x in value]
    if not all(math.isfinite(x) for x in flat):
        fail(f"{field}: not a finite number")
    return flat


def literal(x, scalar):
    text = repr(float(x))
    if scalar == "float":
        if "e" not in text and "." not in text and "inf" not in text:
            text += ".0"
        text += "f"
    return text


def soft_rows(value, count, field, on_state=None):
    """The soft rows of a block (the reader's forms: "rows" a list or "all", "l1"/"l2" a number
    or a list; an absent weight is 0) as (rows, l1, l2) lists; ([], [], []) when absent.
    on_state: per row, whether it acts on the state ("all" of the terminal set skips the others)."""
    if value is None:
        return [], [], []
    if not isinstance(value, dict) or "rows" not in value:
        fail(f"{field}: expected an object with \"rows\"")
    rows = value["rows"]
    if rows == "all":
        rows = [r for r in range(count) if on_state is None or on_state[r]]
    if not isinstance(rows, list) or not all(isinstance(r, int) and 0 <= r < count for r in rows):
        fail(f"{field}.rows: expected row indices in 0..{count - 1} or \"all\"")
    if "l1" not in value and "l2" not in value:
        fail(f"{field}: missing \"l1\" or \"l2\"")

    def weights(key):
        w = value.get(key, 0.0)
        return [float(w)] * len(rows) if isinstance(w, (int, float)) else vector(w, len(rows), f"{field}.{key}")
    return list(rows), weights("l1"), weights("l2")


class Writer:
    def __init__(self, scalar):
        self.scalar = scalar
        self.lines = []

    def array(self, name, values, kind=None):
        if not values:
            return "nullptr"
        kind = kind or self.scalar
        body = ", ".join(str(int(x)) if kind == "int" else literal(x, self.scalar) for x in values)
        self.lines.append(f"inline constexpr {kind} {name}[{len(values)}] = {{{body}}};")
        return name

    def soft(self, prefix, rows, l1, l2):
        """A SoftView initialiser ({} for none) over new arrays named prefix_rows, _l1, _l2."""
        if not rows:
            return "{}"
        return (f"{{{len(rows)}, {self.array(prefix + '_rows', rows, 'int')}, {self.array(prefix + '_l1', l1)}, "
                f"{self.array(prefix + '_l2', l2)}}}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("problem", help="problem JSON file, or a reference case with problem/step/expected")
    parser.add_argument("-o", "--output", required=True, help="header to write")
    parser.add_argument("--namespace", required=True, help="C++ namespace of the generated names")
    parser.add_argument("--step", help="step JSON file (default: the reference case's step, if any)")
    parser.add_argument("--scalar", choices=["double", "float"], default="double", help="array type")
    args = parser.parse_args()
    if not args.namespace.replace("_", "a").replace("::", "a").isalnum() or args.namespace[0].isdigit():
        fail(f"--namespace: not a C++ identifier: {args.namespace!r}")

    try:
        with open(args.problem) as f:
            data = json.load(f)
    except (OSError, ValueError) as e:
        fail(f"{args.problem}: {e}")
    case = data if "problem" in data else {"problem": data}
    p = case["problem"]
    step = case.get("step")
    if args.step:
        try:
            with open(args.step) as f:
                step = json.load(f)
        except (OSError, ValueError) as e:
            fail(f"{args.step}: {e}")
    try:
        n, m, N = int(p["n"]), int(p["m"]), int(p["N"])
        terminal = p["terminal"]
        j = int(terminal.get("j", 1))
        stages = p["stages"]
    except (KeyError, TypeError, ValueError) as e:
        fail(f"problem: missing or malformed field {e}")
    if len(stages) == 1:
        stages = stages * N
    if len(stages) != N:
        fail(f"problem.stages: expected {N} entries or 1, got {len(stages)}")

    w = Writer(args.scalar)
    fields = {}
    for name, rows, cols in [("A", n, n), ("B", n, m), ("K", m, n), ("Qt", n, n), ("Qtf", n, n), ("R", m, m)]:
        fields[name] = w.array(name, matrix(p[name], rows, cols, f"problem.{name}"))
    fields["s"] = w.array("s", vector(p["s"], n, "problem.s"))
    lt = len(terminal["f_xTheta"])
    fields["F_xTheta"] = w.array("F_xTheta", matrix(terminal["F_xTheta"], lt, n, "problem.terminal.F_xTheta"))
    fields["F_theta"] = w.array("F_theta", matrix(terminal["F_theta"], lt, m, "problem.terminal.F_theta"))
    fields["f_xTheta"] = w.array("f_xTheta", vector(terminal["f_xTheta"], lt, "problem.terminal.f_xTheta"))

    stage_entries, written, stage_keys = [], {}, []
    for i, st in enumerate(stages):
        lx, lu = len(st["fx"]), len(st["fu"])
        arrays = (tuple(matrix(st["Fx"], lx, n, f"problem.stages[{i}].Fx")), tuple(vector(st["fx"], lx, f"problem.stages[{i}].fx")),
                  tuple(matrix(st["Fu"], lu, m, f"problem.stages[{i}].Fu")), tuple(vector(st["fu"], lu, f"problem.stages[{i}].fu")))
        soft = tuple(tuple(a) for a in soft_rows(st.get("soft_x"), lx, f"problem.stages[{i}].soft_x"))
        key = arrays + soft
        if key not in written:
            k = len(written)
            names = [w.array(f"stage{k}_{name}", list(a)) for name, a in zip(["Fx", "fx", "Fu", "fu"], arrays)]
            written[key] = names + [w.soft(f"stage{k}_soft", *(list(a) for a in soft))]
        names = written[key]
        stage_keys.append((key, (lx, lu)))
        stage_entries.append(f"{{{lx}, {lu}, {names[0]}, {names[1]}, {names[2]}, {names[3]}, {names[4]}}}")
    F_xTheta_rows = terminal["F_xTheta"]
    terminal_soft_rows = soft_rows(terminal.get("soft"), lt, "problem.terminal.soft",
                                   [any(x != 0 for x in row) for row in F_xTheta_rows])
    terminal_soft = w.soft("terminal_soft", *terminal_soft_rows)
    soft_count = sum(len(key[4]) for key, _ in stage_keys) + len(terminal_soft_rows[0])

    S = args.scalar
    max_lx = max((size[0] for _, size in stage_keys), default=0)
    max_lu = max((size[1] for _, size in stage_keys), default=0)
    out = [f"// Generated by lbmpc export (or scripts/export_header.py) from {args.problem.split('/')[-1]}: do not edit.",
           "#pragma once", '#include "lbmpc/embedded/views.hpp"', "", f"namespace {args.namespace} {{", "",
           f"inline constexpr int n = {n}, m = {m}, N = {N}, j = {j}, lt = {lt};",
           f"inline constexpr int max_lx = {max_lx}, max_lu = {max_lu}, soft_rows = {soft_count};"]
    out += w.lines
    w.lines = []
    out.append(f"inline constexpr lbmpc::embedded::StageView<{S}> stages[N] = {{{', '.join(stage_entries)}}};")
    out.append(f"inline constexpr lbmpc::embedded::ProblemView<{S}> problem = {{n, m, N, j, lt, {fields['A']}, "
               f"{fields['B']}, {fields['s']}, {fields['K']}, {fields['Qt']}, {fields['Qtf']}, {fields['R']}, stages, "
               f"{fields['F_xTheta']}, {fields['F_theta']}, {fields['f_xTheta']}, {terminal_soft}}};")
    if step is not None:
        zeros = lambda rows, cols: [[0.0] * cols for _ in range(rows)]
        xs = step["xstar"]
        if xs and not isinstance(xs[0], list):
            xs = [xs] * N
        xstar = [float(x) for col in xs for x in vector(col, n, "step.xstar[i]")]
        if len(xs) != N:
            fail(f"step.xstar: expected 1 or {N} vectors")
        names = [w.array("step_x_hat", vector(step["x_hat"], n, "step.x_hat")),
                 w.array("step_L", matrix(step.get("L", zeros(n, n)), n, n, "step.L")),
                 w.array("step_M", matrix(step.get("M", zeros(n, m)), n, m, "step.M")),
                 w.array("step_t", vector(step.get("t", [0.0] * n), n, "step.t")),
                 w.array("step_xstar", xstar)]
        if "ustar" in step:
            us = step["ustar"]
            if us and not isinstance(us[0], list):
                us = [us] * N
            names.append(w.array("step_ustar", [float(x) for col in us for x in vector(col, m, "step.ustar[i]")]))
        else:
            names.append("nullptr")
        out += w.lines
        w.lines = []
        out.append(f"inline constexpr lbmpc::embedded::StepView<{S}> step = {{{', '.join(names)}}};")
    expected = case.get("expected")
    if expected is not None and args.step is None:
        w.array("expected_u0", vector(expected["u0"], m, "expected.u0"))
        out += w.lines
        out.append(f"inline constexpr double expected_objective = {repr(float(expected['objective']))};")
        out.append(f"inline constexpr bool expected_solved = {'true' if expected['status'] == 'solved' else 'false'};")
        if "max_slack" in expected:  # a soft case: the largest slack of its answer
            out.append(f"inline constexpr double expected_max_slack = {repr(float(expected['max_slack']))};")
    out += ["", f"}}  // namespace {args.namespace}", ""]
    try:
        with open(args.output, "w") as f:
            f.write("\n".join(out))
    except OSError as e:
        fail(f"{args.output}: {e}")


if __name__ == "__main__":
    main()
