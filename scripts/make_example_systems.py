#!/usr/bin/env python3
"""Writes the design specs of examples/systems/ (docs/design.md, "Systems with a guarantee").

Deterministic (no randomness): rerun after changing a parameter here. Continuous-time models are
discretised with a zero-order hold by the matrix exponential of [[Ac, Bc], [0, 0]] dt (scaling and
squaring of its Taylor series; numpy only).

  /usr/bin/python3 scripts/make_example_systems.py            # writes examples/systems/*.design.json
  /usr/bin/python3 scripts/make_example_systems.py --problems build/lbmpc   # and *.problem.json
"""
import json
import pathlib
import subprocess
import sys

import numpy as np

OUT = pathlib.Path(__file__).resolve().parent.parent / "examples" / "systems"


def expm(M):
    norm = np.linalg.norm(M, 1)
    squarings = max(0, int(np.ceil(np.log2(norm))) + 1) if norm > 0.5 else 0
    X = M / (2.0 ** squarings)
    E, term = np.eye(M.shape[0]), np.eye(M.shape[0])
    for k in range(1, 30):
        term = term @ X / k
        E = E + term
    for _ in range(squarings):
        E = E @ E
    return E


def zoh(Ac, Bc, dt):
    n, m = Bc.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:] = Ac, Bc
    E = expm(M * dt)
    return E[:n, :n], E[:n, n:]


def rows(M):
    return [[float(v) for v in r] for r in np.atleast_2d(M)]


def spec(A, B, Q, R, xlo, xhi, ulo, uhi, w, horizon, s=None, C=None, note="", stage=1):
    out = {"format": "lbmpc-design", "version": 1, "note": note,
           "model": {"A": rows(A), "B": rows(B)},
           "weights": {"Q": [float(v) for v in Q], "R": [float(v) for v in R]},
           "constraints": {"state": {"lower": list(map(float, xlo)), "upper": list(map(float, xhi))},
                           "input": {"lower": list(map(float, ulo)), "upper": list(map(float, uhi))},
                           "disturbance": {"lower": [-float(v) for v in w], "upper": [float(v) for v in w]}},
           "horizon": horizon, "terminal": {"stage": stage, "set": "maximal"}}
    if s is not None:
        out["model"]["s"] = [float(v) for v in s]
    if C is not None:
        out["model"]["C"] = rows(C)
    return out


def double_integrator():
    A = np.array([[1, 0.1], [0, 1]])
    B = np.array([[0.005], [0.1]])
    return spec(A, B, [1, 1], [1], [-5, -2], [5, 2], [-1], [1], [0.002, 0.02], 20, C=[[1, 0]],
                note="position and velocity, dt 0.1 s, |u| <= 1; tracks the position")


def mass_chain():
    # 4 unit masses in a line, unit springs between neighbours and to a wall at each end, dt 0.1 s.
    # Force 0 pushes mass 0, force 1 acts between masses 1 and 2, force 2 pushes mass 3.
    k, masses = 1.0, 4
    Ks = np.zeros((masses, masses))
    for i in range(masses):
        Ks[i, i] = -2 * k
        if i > 0:
            Ks[i, i - 1] = k
        if i < masses - 1:
            Ks[i, i + 1] = k
    F = np.zeros((masses, 3))
    F[0, 0], F[1, 1], F[2, 1], F[3, 2] = 1, 1, -1, 1
    Ac = np.block([[np.zeros((masses, masses)), np.eye(masses)], [Ks, np.zeros((masses, masses))]])
    Bc = np.vstack([np.zeros((masses, 3)), F])
    A, B = zoh(Ac, Bc, 0.1)
    # The terminal set at the end of the horizon (stage N): with it at stage 1 the QP is feasible
    # only one step away from the set, and the masses at +-2 m are not.
    return spec(A, B, [1] * 8, [1] * 3, [-4] * 4 + [-2] * 4, [4] * 4 + [2] * 4, [-1] * 3, [1] * 3, [0.002] * 8, 20,
                note="issue 17's chain: positions 0-3 (m), velocities 4-7 (m/s), forces 0-2 (N), dt 0.1 s; "
                     "terminal set at stage N", stage=20)


def building():
    # Three zones in a row (air temperatures 0-2) on a shared slab each (temperatures 3-5), heat to
    # the outside at 5 degC through the facades, dt 15 min. Units: degC, kW, hours.
    dt = 0.25
    Ca, Cs = 0.5, 4.0          # kWh/K of a zone's air and of its slab
    g_as, g_out, g_zz = 1.0, 0.15, 0.1  # kW/K: air-slab, facade, zone-zone
    t_out = 5.0
    zones = 3
    Ac = np.zeros((6, 6))
    b = np.zeros(6)
    for z in range(zones):
        a, sl = z, zones + z
        Ac[a, a] -= (g_as + g_out) / Ca
        Ac[a, sl] += g_as / Ca
        Ac[sl, sl] -= g_as / Cs
        Ac[sl, a] += g_as / Cs
        b[a] += g_out * t_out / Ca
        for nb in (z - 1, z + 1):
            if 0 <= nb < zones:
                Ac[a, a] -= g_zz / Ca
                Ac[a, nb] += g_zz / Ca
    Bc = np.zeros((6, 3))
    for z in range(zones):
        Bc[z, z] = 1.0 / Ca     # a heater of 1 kW in each zone's air
    n = 6
    M = np.zeros((n + 3 + 1, n + 3 + 1))
    M[:n, :n], M[:n, n:n + 3], M[:n, n + 3] = Ac, Bc, b
    E = expm(M * dt)
    A, B, s = E[:n, :n], E[:n, n:n + 3], E[:n, n + 3]
    C = np.zeros((3, 6))
    C[0, 0] = C[1, 1] = C[2, 2] = 1  # the zone temperatures are tracked
    return spec(A, B, [10, 10, 10, 0.1, 0.1, 0.1], [0.1] * 3, [19] * 3 + [10] * 3, [24] * 3 + [30] * 3,
                [0] * 3, [8] * 3, [0.05] * 3 + [0.01] * 3, 24, s=s, C=C,
                note="3 zones: air 0-2 and slab 3-5 temperatures (degC), heaters 0-2 (kW), 5 degC outside, dt 15 min; "
                     "comfort 19-24 degC; W: occupancy and sun, 0.05 K per step on the air")


def quadrotor_guaranteed():
    # The paper's quadrotor with W x 0.2: the largest round scaling of the paper's W for which a
    # disturbance-invariant terminal set exists (docs/design.md).
    base = json.loads((OUT.parent / "quadrotor.design.json").read_text())
    base.pop("note", None)
    base["note"] = "the quadrotor of quadrotor.md with W x 0.2 and the maximal set (the paper's W admits none)"
    d = base["constraints"]["disturbance"]
    d["lower"] = [0.2 * v for v in d["lower"]]
    d["upper"] = [0.2 * v for v in d["upper"]]
    base["weights"]["terminal_weight"] = "dare"
    base["terminal"] = {"stage": 1, "set": "maximal"}
    return base


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    for name, make in (("double_integrator", double_integrator), ("mass_chain", mass_chain),
                       ("building", building), ("quadrotor", quadrotor_guaranteed)):
        (OUT / f"{name}.design.json").write_text(json.dumps(make(), indent=1) + "\n")
        print("wrote", OUT / f"{name}.design.json")
        if len(sys.argv) == 3 and sys.argv[1] == "--problems":
            # the designed problem, with the design report under "metadata"
            subprocess.run([sys.argv[2], "design", str(OUT / f"{name}.design.json"), "-o",
                            str(OUT / f"{name}.problem.json"), "--quiet"], check=True)
            print("wrote", OUT / f"{name}.problem.json")


if __name__ == "__main__":
    main()
