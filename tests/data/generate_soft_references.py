#!/usr/bin/python3
"""Independent references for the soft constraints of the lbmpc tests (docs/problem.md).

Run with Debian's interpreter (python3-cvxopt, python3-numpy):
    /usr/bin/python3 tests/data/generate_soft_references.py
It rewrites the soft_*.json files beside itself; the output is deterministic.

Each case is a QP-LBMPC problem some of whose state and terminal rows are soft: row r reads
F_r x <= f_r + sigma_r with sigma_r >= 0, and the cost gets l1_r sigma_r + 1/2 l2_r sigma_r^2.
The reference solves it with the slacks as explicit variables, a QP in (c, theta, sigma) built here
from the definition (generate_references.condense, which shares nothing with the C++ code), by
cvxopt, then checks the KKT conditions of that QP and the simulated trajectories. The cases:
- hard-infeasible problems (the small infeasible ones of generate_references, the quadrotor at a
  speed it cannot stop from, steps recorded where the disturbed loop at N = 5 became infeasible),
  softened: the answer violates the soft rows as little as the weights allow; one whose conflict is
  in the input rows alone stays infeasible;
- random problems with some rows soft and L1 weights below their multipliers in the hard problem,
  so that the soft answer differs from the hard one (slacks active, multipliers at their bound),
  with L1 only, L2 only and both;
- "exact" cases: feasible problems softened with L1 weights above every multiplier of the hard
  problem (recorded beside the case): the soft answer is then the hard one, which is the
  reference.
"""
import json
import os

import numpy as np
from cvxopt import matrix, solvers

import generate_references as gr

HERE = os.path.dirname(os.path.abspath(__file__))
OPTIONS = {"show_progress": False, "maxiters": 300, "abstol": 1e-13, "reltol": 1e-13}
rng = np.random.default_rng(20261223)
worst = dict.fromkeys(("violation", "objective", "stationarity", "complementarity", "negative_dual"), 0.0)


# ----------------------------------------------------------------------------- soft rows
def soft_rows(prob):
    """The soft rows in problem order: (row index into condense's G, l1, l2); stage i's Fx rows
    come after its Fu rows, the terminal rows last (the order of condense and of the C++ code)."""
    out, row = [], 0
    N = prob["N"]
    for i in range(N):
        Fx, fx, Fu, fu = gr.stage(prob, i)
        row += len(fu)
        st = prob["stages"][i if len(prob["stages"]) > 1 else 0]
        soft = st.get("soft_x")
        if soft:
            out += [(row + r, l1, l2) for r, l1, l2 in zip(soft["rows"], soft["l1"], soft["l2"])]
        row += len(fx)
    soft = prob["terminal"].get("soft")
    if soft:
        out += [(row + r, l1, l2) for r, l1, l2 in zip(soft["rows"], soft["l1"], soft["l2"])]
    return out


def soften(prob, stage_rows, terminal_rows, l1, l2):
    """A copy of prob with the given rows soft (stage_rows: indices into every stage's Fx, or
    "all"; terminal_rows likewise, "all" meaning every row on the state); l1, l2 scalars or
    callables row -> weight."""
    prob = dict(prob)
    weight = lambda w, r: float(w(r)) if callable(w) else float(w)
    stages = []
    for st in prob["stages"]:
        st = dict(st)
        rows = list(range(len(st["fx"]))) if stage_rows == "all" else list(stage_rows)
        if rows:
            st["soft_x"] = {"rows": rows, "l1": [weight(l1, r) for r in rows], "l2": [weight(l2, r) for r in rows]}
        stages.append(st)
    prob["stages"] = stages
    T = dict(prob["terminal"])
    on_state = [r for r in range(len(T["f_xTheta"])) if np.abs(T["F_xTheta"][r]).max() > 0]
    rows = on_state if terminal_rows == "all" else [r for r in terminal_rows if r in on_state]
    if rows:
        T["soft"] = {"rows": rows, "l1": [weight(l1, r) for r in rows], "l2": [weight(l2, r) for r in rows]}
    prob["terminal"] = T
    return prob


# -------------------------------------------------------------------------- the soft QP
def hard_multipliers(prob, step):
    """The hard problem's multipliers (of its original rows), or None when it is infeasible."""
    P, q, const, G, h = gr.condense(prob, step)
    sv, V = np.linalg.svd(G)[1:]
    Gr = G @ V[:int((sv > 1e-12 * sv[0]).sum())].T
    lp = solvers.lp(matrix(np.zeros(Gr.shape[1])), matrix(Gr), matrix(h))
    if lp["status"] == "primal infeasible":
        return None
    z, lam, active, G2, h2 = gr.cvx_qp(P, q, G, h)
    z, lam, _ = gr.polish(P, q, G2, h2, z, lam, active)
    return lam


def cvx_qp(P, q, G, h):
    """generate_references.cvx_qp with looser tolerances tried last: the soft QP of the
    quadrotor (slacks of cost l1 only, thrust in newtons beside angles in radians) does not always
    reach 1e-12; the active-set polish afterwards makes the answer exact again."""
    norms = np.linalg.norm(G, axis=1)
    zero = norms < 1e-12 * max(norms.max(), 1.0)
    G, norms = G.copy(), np.where(zero, 1.0, norms)
    G[zero] = 0.0
    sig = max(np.abs(P).max(), np.abs(q).max(), 1.0)
    for tol in (1e-12, 1e-11, 1e-10, 1e-9, 1e-8, 1e-7):
        for rel in (1e-12, 1e-10, 1e-8):
            opts = dict(OPTIONS, feastol=tol, abstol=rel, reltol=rel)
            sol = solvers.qp(matrix(P / sig), matrix(q / sig), matrix(G / norms[:, None]), matrix(h / norms),
                             options=opts)
            if sol["status"] == "optimal":
                break
        if sol["status"] == "optimal":
            break
    # 'unknown' (stalled short of the tolerances) is kept when the active-set polish after it
    # passes the KKT checks of solve_soft
    assert sol["status"] in ("optimal", "unknown") and sol["x"] is not None, "QP: " + sol["status"]
    x, lam = np.array(sol["x"]).ravel(), np.array(sol["z"]).ravel()
    active = lam > np.array(sol["s"]).ravel()
    return x, sig * lam / norms, active, G, h


def solve_soft(prob, step):
    """The soft QP with explicit slacks: returns the expected object of the case."""
    N, m = prob["N"], prob["m"]
    P, q, const, G, h = gr.condense(prob, step)
    soft = soft_rows(prob)
    nz, ns = P.shape[0], len(soft)
    l1 = np.array([s[1] for s in soft])
    l2 = np.array([s[2] for s in soft])
    E = np.zeros((len(h), ns))
    for k, (row, _, _) in enumerate(soft):
        E[row, k] = 1.0
    Pe = np.block([[P, np.zeros((nz, ns))], [np.zeros((ns, nz)), np.diag(l2)]])
    qe = np.concatenate([q, l1])
    Ge = np.block([[G, -E], [np.zeros((ns, nz)), -np.eye(ns)]])
    he = np.concatenate([h, np.zeros(ns)])
    # feasibility first (cvxopt's QP does not detect infeasibility): an LP in the row space
    sv, V = np.linalg.svd(Ge)[1:]
    Gr = Ge @ V[:int((sv > 1e-12 * sv[0]).sum())].T
    lp = solvers.lp(matrix(np.zeros(Gr.shape[1])), matrix(Gr), matrix(he))
    if lp["status"] == "primal infeasible":
        return {"status": "primal_infeasible"}
    assert lp["status"] == "optimal", "feasibility LP: " + lp["status"]
    x, lam, active, Gs, hs = cvx_qp(Pe, qe, Ge, he)
    x, lam, polished = gr.polish(Pe, qe, Gs, hs, x, lam, active)
    z, sigma = x[:nz], x[nz:]
    c, theta = z[:N * m].reshape(N, m), z[N * m:]
    u, xb, xt, cost, sl_st, sl_t = gr.simulate(prob, step, c, theta)
    slack_rows = np.concatenate([sl_st, sl_t])  # f - F x of every row
    slack = np.array([max(0.0, -slack_rows[row]) for row, _, _ in soft])
    penalty = float(l1 @ slack + 0.5 * slack @ (l2 * slack))
    obj = cost + penalty
    hard = np.ones(len(h), bool)
    hard[[s[0] for s in soft]] = False
    viol = max(0.0, -slack_rows[hard].min(initial=1.0))
    obj_qp = 0.5 * x @ Pe @ x + qe @ x + const
    res = gr.kkt_residuals(viol, obj, obj_qp, Pe, qe, Ge, he, x, lam)
    assert viol < 1e-8 and res["objective"] < 1e-9 and res["stationarity"] < 1e-8, res
    # the slack variables must equal the rows' violations (else the penalty would not be exact)
    assert np.abs(slack - np.maximum(sigma, 0)).max() < 1e-7 * max(1.0, np.abs(slack).max()), (slack, sigma)
    for k, v in res.items():
        worst[k] = max(worst[k], v)
    return {"status": "solved", "u0": u[0].tolist(), "c": c.tolist(), "theta": theta.tolist(),
            "objective": float(obj), "penalty": penalty, "xt": xt[1:].tolist(), "xb": xb[1:].tolist(),
            "slack": slack.tolist(), "max_slack": float(slack.max(initial=0.0)),
            "polished": bool(polished)}


# ---------------------------------------------------------------------------------- output
def write_case(name, prob, step, expected, note):
    p = {"format": "lbmpc-problem", "version": 1, "n": prob["n"], "m": prob["m"], "N": prob["N"]}
    p.update({k: gr.tolist(prob[k]) for k in ("A", "B", "s", "K", "Qt", "Qtf", "R")})
    p["stages"] = []
    for st in prob["stages"]:
        out = {k: gr.tolist(st[k]) for k in ("Fx", "fx", "Fu", "fu")}
        if st.get("soft_x"):
            out["soft_x"] = st["soft_x"]
        p["stages"].append(out)
    T = prob["terminal"]
    p["terminal"] = {k: gr.tolist(T[k]) for k in ("F_xTheta", "F_theta", "f_xTheta")}
    p["terminal"]["j"] = int(T["j"])
    if T.get("soft"):
        p["terminal"]["soft"] = T["soft"]
    st = {k: gr.tolist(step[k]) for k in ("x_hat", "L", "M", "t", "xstar")}
    if step.get("ustar") is not None:
        st["ustar"] = gr.tolist(step["ustar"])
    expected = dict(expected, note=note)
    with open(os.path.join(HERE, f"soft_{name}.json"), "w") as f:
        json.dump({"problem": p, "step": st, "expected": expected}, f, separators=(",", ":"))
        f.write("\n")
    if expected["status"] == "solved":
        active = sum(s > 1e-7 for s in expected["slack"])
        print(f"soft_{name:28s} N={prob['N']:3d} soft={len(soft_rows(prob)):3d} slacks>1e-7={active:3d}"
              f" max_slack={expected['max_slack']:.3g} obj={expected['objective']:.6g}")
    else:
        print(f"soft_{name:28s} N={prob['N']:3d} {expected['status']}")


def load_case(path):
    d = json.load(open(path))
    prob = d["problem"]
    arr = lambda v: np.array(v, dtype=float)
    prob = {k: (arr(v) if k in ("A", "B", "s", "K", "Qt", "Qtf", "R") else v) for k, v in prob.items()}
    prob["stages"] = [{k: arr(st[k]).reshape(-1, prob["n"] if k == "Fx" else prob["m"]) if k in ("Fx", "Fu")
                       else arr(st[k]) for k in ("Fx", "fx", "Fu", "fu")} for st in prob["stages"]]
    T = prob["terminal"]
    prob["terminal"] = {"F_xTheta": arr(T["F_xTheta"]).reshape(-1, prob["n"]),
                        "F_theta": arr(T["F_theta"]).reshape(-1, prob["m"]),
                        "f_xTheta": arr(T["f_xTheta"]), "j": T["j"]}
    step = {k: arr(v) for k, v in d["step"].items()}
    return prob, step


def quad_problem(N):
    d = gr.read_bin(next(p for p in (os.path.join(HERE, "..", "..", "..", "shared", "reference", "quad_N5.bin"),
                                      os.path.join(HERE, "..", "..", "data", "quad_N5.bin")) if os.path.exists(p)))
    return {"n": 10, "m": 3, "N": N, "A": d["A"], "B": d["B"], "s": d["s"], "K": d["K"], "Qt": d["Qt"],
            "Qtf": d["Qtf"], "R": d["R"], "stages": [{k: d[k][0] for k in ("Fx", "fx", "Fu", "fu")}],
            "terminal": {"F_xTheta": d["F_xTheta"], "F_theta": d["F_theta"], "f_xTheta": d["f_xTheta"], "j": 1}}


# ------------------------------------------------------------------------------- the cases
def infeasible_cases():
    """The small hard-infeasible problems of generate_references, softened."""
    for k in range(4):
        prob, step = load_case(os.path.join(HERE, f"ref_infeasible_{k:02d}.json"))
        for variant, (l1, l2) in {"l1": (5.0, 0.0), "l2": (0.0, 4.0), "both": (3.0, 0.5)}.items():
            soft = soften(prob, "all", "all", l1, l2)
            exp = solve_soft(soft, step)
            write_case(f"infeasible_{k:02d}_{variant}", soft, step, exp,
                       "hard-infeasible (ref_infeasible); status primal_infeasible when the conflict is in hard rows")


def quad_cases():
    """The quadrotor at a speed from which the state box cannot be kept (hard-infeasible), and
    the steps recorded where the disturbed loop at N = 5 became infeasible, softened."""
    L, M, t = gr.quad_oracle()
    for N in (5, 30):
        prob = soften(quad_problem(N), "all", "all", 50.0, 0.0)
        x_hat = np.array([0, 0, 0, 0, 0, 4.5, 0, 0, -2.9, -1.2])
        step = {"x_hat": x_hat, "L": L, "M": M, "t": t, "xstar": np.array([0, 0, 0, 0, 0, 0, 0, 0, -2.9, 0])}
        write_case(f"quad_too_fast_N{N}", prob, step, solve_soft(prob, step), "vy = 4.5 m/s below the ceiling")
    prob = soften(quad_problem(5), "all", "all", 50.0, 1.0)
    for name in ("disturbed_infeasible_N5_k1827", "disturbed_infeasible_step_N5"):
        d = json.load(open(os.path.join(HERE, name + ".json")))
        step = {k: np.array(v, dtype=float) for k, v in d.items()}
        write_case(f"quad_{name.replace('disturbed_infeasible_', 'recorded_')}", prob, step,
                   solve_soft(prob, step), f"recorded infeasible step ({name}.json)")


def random_soft_cases(count):
    """Random problems of generate_references with some rows soft, weights below their hard
    multipliers (so some slacks are active), and the exact cases (weights above all of them)."""
    written = 0
    k = 0
    while written < count:
        prob, step = gr.random_case(k % 24)
        k += 1
        lam = hard_multipliers(prob, step)
        if lam is None or np.abs(lam).max() < 1e-3:
            continue
        mode = written % 3
        l1 = lambda r: float(rng.uniform(0.2, 0.8)) * np.abs(lam).max() if mode != 1 else 0.0
        l2 = lambda r: float(rng.uniform(0.5, 5.0)) if mode != 0 else 0.0
        rows_x = sorted(rng.choice(8, size=int(rng.integers(1, 5)), replace=False).tolist())
        soft = soften(prob, [r for r in rows_x], "all", l1, l2)
        # keep only indices present in every stage
        for st in soft["stages"]:
            if st.get("soft_x"):
                keep = [i for i, r in enumerate(st["soft_x"]["rows"]) if r < len(st["fx"])]
                st["soft_x"] = {key: [st["soft_x"][key][i] for i in keep] for key in ("rows", "l1", "l2")}
                if not st["soft_x"]["rows"]:
                    del st["soft_x"]
        if not soft_rows(soft):
            continue
        exp = solve_soft(soft, step)
        if exp["status"] != "solved" or exp["max_slack"] < 1e-6:
            continue  # only cases where the soft answer gives something up
        write_case(f"random_{written:02d}", soft, step, exp, ["l1 only", "l2 only", "l1 and l2"][mode])
        written += 1
    for e in range(6):  # exact: l1 twice the largest multiplier
        while True:
            prob, step = gr.random_case(k % 24)
            k += 1
            lam = hard_multipliers(prob, step)
            if lam is not None and np.abs(lam).max() > 1e-3:
                break
        bound = float(np.abs(lam).max())
        soft = soften(prob, "all", "all", 2.0 * bound, 1.0 if e % 2 else 0.0)
        exp = solve_soft(soft, step)
        assert exp["status"] == "solved" and exp["max_slack"] < 1e-8, exp.get("max_slack")
        write_case(f"exact_{e:02d}", soft, step, dict(exp, hard_max_multiplier=bound),
                   "l1 = 2 x the largest hard multiplier: the soft answer is the hard one")


if __name__ == "__main__":
    for old in os.listdir(HERE):
        if old.startswith("soft_") and old.endswith(".json"):
            os.remove(os.path.join(HERE, old))
    infeasible_cases()
    quad_cases()
    random_soft_cases(12)
    print("worst residuals (relative):", {k: f"{v:.2e}" for k, v in worst.items()})
