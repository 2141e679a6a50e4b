#!/usr/bin/python3
"""Writes examples/systems/quadrotor_{hover,steps}.system.json: the built-in quadrotor's `lbmpc
simulate --scenario hover|steps` flights as system files (docs/systems.md). They fly the same
problem, plant, learning structure, references and initial state as the built-in scenarios, so
`simulate --system` gives bitwise the same logs (tests/sim/test_system.cpp checks it).

Usage: PYTHONPATH=build/python /usr/bin/python3 scripts/make_quadrotor_systems.py [OUT_DIR]
"""
import json
import os
import sys

import lbmpc

PERIOD = 0.025
STATES = ["x", "vx", "pitch", "pitch_rate", "y", "vy", "roll", "roll_rate", "z", "vz"]
INPUTS = ["pitch_cmd", "roll_cmd", "thrust"]


def learning_parameters():
    """quadrotor::learning_structure(), entry by entry (the same arithmetic, so the same doubles)."""
    nominal = lbmpc.quadrotor.problem(5)
    A, B = nominal.A, nominal.B
    out = []

    def entry(matrix, row, col, lower, upper, name):
        p = {"matrix": matrix, "row": row}
        if col is not None:
            p["col"] = col
        p.update({"lower": lower, "upper": upper, "prior": 0.0, "name": name})
        out.append(p)

    def relative(matrix, row, col, fraction):
        bound = fraction * abs(float(A[row, col] if matrix == "L" else B[row, col]))
        entry(matrix, row, col, -bound, bound, f"{matrix}_{row}_{col}")

    def offset(row, bound):
        entry("t", row, None, -bound, bound, f"t_{row}")

    offset(1, PERIOD * 1.0)
    relative("L", 3, 2, 0.05)
    relative("L", 3, 3, 0.05)
    relative("M", 3, 0, 0.05)
    offset(3, PERIOD * 1.0)
    offset(5, PERIOD * 1.0)
    relative("L", 7, 6, 0.05)
    relative("L", 7, 7, 0.05)
    relative("M", 7, 1, 0.05)
    offset(7, PERIOD * 1.0)
    offset(8, 0.5 * PERIOD * PERIOD * 1.0)
    b92 = abs(float(B[9, 2]))
    entry("M", 9, 2, -0.15 * b92, 0.015 * b92, "M_9_2")
    offset(9, PERIOD * 1.0)
    return out


def hover(z):
    x = [0.0] * 10
    x[8] = z
    return x


def system(scenario):
    hold = hover(-1.0)
    left = list(hold)
    left[4] = -1.0
    if scenario == "hover":
        references = {"kind": "constant", "target": hold}
        x0, steps = hover(-2.0), 1000
        note = "lbmpc simulate --scenario hover: from 2 m to 1 m near the floor (ground effect), RLS learning"
    else:
        targets = [{"start": 0, "target": hold}]
        for cycle in range(10):
            targets.append({"start": 200 + 160 * cycle, "target": left})
            targets.append({"start": 280 + 160 * cycle, "target": hold})
        references = {"kind": "schedule", "targets": targets}
        x0, steps = hold, 1800
        note = "lbmpc simulate --scenario steps: 5 s of hover at 1 m, then 1 m left and back ten times, RLS learning"
    return {
        "format": "lbmpc-system", "version": 1, "name": f"quadrotor-{scenario}", "note": note,
        "names": {"states": STATES, "inputs": INPUTS},
        "problem": "quadrotor", "N": 5, "period": PERIOD,
        "plant": {"kind": "quadrotor", "thrust_efficiency": 0.88, "mass": 1.3, "ground_effect_radius": 0.2,
                  "drag": 0.1, "disturbance": 1, "measurement_noise": 1},
        "learning": {"oracle": "rls", "parameters": learning_parameters(),
                     "rls": {"forgetting_factor": 0.99, "prior_weight": 0.001}},
        "references": references, "initial_state": x0, "steps": steps, "seed": 1,
    }


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "examples", "systems")
    for scenario in ("hover", "steps"):
        path = os.path.join(out, f"quadrotor_{scenario}.system.json")
        with open(path, "w", encoding="utf-8") as f:
            json.dump(system(scenario), f, indent=1)
            f.write("\n")
        print("wrote", path)


if __name__ == "__main__":
    main()
