#!/usr/bin/env python3
"""Writes a QP-LBMPC problem (and optionally a step and an expected solution) as a C++ header of
constant arrays with lbmpc::embedded views over them, for boards without a heap or a file system:

    python3 scripts/export_header.py problem.json -o quad.hpp --namespace quad [--step step.json]
        [--scalar float]

The input is a problem file of docs/file-formats.md (`lbmpc convert` or `lbmpc design` write one),
or a reference case of tests/data ({"problem", "step", "expected"}). The header defines, in the
namespace: n, m, N, j, lt; the arrays (column-major, as the views expect); `stages` and `problem`
(ProblemView<scalar>); with a step, `step` (StepView<scalar>); with an expected solution, `u0`,
`objective` and `status`. Identical stages are written once. Uses only the Python standard library.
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


class Writer:
    def __init__(self, scalar):
        self.scalar = scalar
        self.lines = []

    def array(self, name, values):
        if not values:
            return "nullptr"
        body = ", ".join(literal(x, self.scalar) for x in values)
        self.lines.append(f"inline constexpr {self.scalar} {name}[{len(values)}] = {{{body}}};")
        return name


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

    stage_entries, written = [], {}
    for i, st in enumerate(stages):
        lx, lu = len(st["fx"]), len(st["fu"])
        arrays = (tuple(matrix(st["Fx"], lx, n, f"problem.stages[{i}].Fx")), tuple(vector(st["fx"], lx, f"problem.stages[{i}].fx")),
                  tuple(matrix(st["Fu"], lu, m, f"problem.stages[{i}].Fu")), tuple(vector(st["fu"], lu, f"problem.stages[{i}].fu")))
        if arrays not in written:
            k = len(written)
            written[arrays] = [w.array(f"stage{k}_{name}", list(a)) for name, a in zip(["Fx", "fx", "Fu", "fu"], arrays)]
        names = written[arrays]
        stage_entries.append(f"{{{lx}, {lu}, {names[0]}, {names[1]}, {names[2]}, {names[3]}}}")

    S = args.scalar
    out = [f"// Generated by scripts/export_header.py from {args.problem.split('/')[-1]}: do not edit.",
           "#pragma once", '#include "lbmpc/embedded/views.hpp"', "", f"namespace {args.namespace} {{", "",
           f"inline constexpr int n = {n}, m = {m}, N = {N}, j = {j}, lt = {lt};"]
    out += w.lines
    w.lines = []
    out.append(f"inline constexpr lbmpc::embedded::StageView<{S}> stages[N] = {{{', '.join(stage_entries)}}};")
    out.append(f"inline constexpr lbmpc::embedded::ProblemView<{S}> problem = {{n, m, N, j, lt, {fields['A']}, "
               f"{fields['B']}, {fields['s']}, {fields['K']}, {fields['Qt']}, {fields['Qtf']}, {fields['R']}, stages, "
               f"{fields['F_xTheta']}, {fields['F_theta']}, {fields['f_xTheta']}}};")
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
    out += ["", f"}}  // namespace {args.namespace}", ""]
    try:
        with open(args.output, "w") as f:
            f.write("\n".join(out))
    except OSError as e:
        fail(f"{args.output}: {e}")


if __name__ == "__main__":
    main()
