#!/usr/bin/python3
"""Independent reference solutions of the QP-LBMPC problem for the lbmpc tests.

Run with Debian's interpreter (python3-cvxopt, python3-numpy):
    /usr/bin/python3 tests/data/generate_references.py
It rewrites the ref_*.json files and quad_bin_check.json beside itself; the output is deterministic.

The QP is built here straight from its definition (shared/reference/lbmpc-qp.md) by condensing
the decision vector z = (c_0..c_{N-1}, theta), and solved with cvxopt's interior-point QP. Nothing
is shared with the C++ code, so agreement between the two is evidence that both are right. Every
solution is re-checked by plain forward simulation of the two models, and its objective is
re-evaluated from the definition.
"""
import json
import os

import numpy as np
from cvxopt import matrix, solvers

HERE = os.path.dirname(os.path.abspath(__file__))
ACTIVE_TOL = 1e-7    # the slack threshold that defines "active" in the expected counts
AMBIGUOUS = (1e-9, 1e-5)  # slacks in this band would make the active counts fragile
OPTIONS = {"show_progress": False, "maxiters": 200, "abstol": 1e-12, "reltol": 1e-12}
solvers.options.update(show_progress=False)
# cvxopt's dual residual often stalls near 1e-11 (theta has no curvature), so feastol is
# relaxed step by step only when the tighter one does not converge; polish() then refines.
FEASTOLS = (1e-12, 1e-11, 1e-10, 1e-9)
rng = np.random.default_rng(20261214)
worst = dict.fromkeys(("feastol", "violation", "objective", "stationarity",
                       "complementarity", "negative_dual"), 0.0)


# ----------------------------------------------------------------------------------- the QP
def stage(prob, i):
    st = prob["stages"][i if len(prob["stages"]) > 1 else 0]
    return st["Fx"], st["fx"], st["Fu"], st["fu"]


def references(prob, step):
    n, m, N = prob["n"], prob["m"], prob["N"]
    At, Bt, tt = prob["A"] + step["L"], prob["B"] + step["M"], prob["s"] + step["t"]
    xstar = np.broadcast_to(step["xstar"], (N, n))
    if step.get("ustar") is not None:
        return xstar, np.broadcast_to(step["ustar"], (N, m))
    ustar = np.array([np.linalg.pinv(Bt) @ (x - At @ x - tt) for x in xstar])
    return xstar, ustar


def condense(prob, step):
    """Affine maps z -> (u_i, xb_i, xt_i); returns P, q, const, G, h of 0.5 z'Pz + q'z + const."""
    n, m, N = prob["n"], prob["m"], prob["N"]
    A, B, s, K = prob["A"], prob["B"], prob["s"], prob["K"]
    At, Bt, tt = A + step["L"], B + step["M"], s + step["t"]
    nz = (N + 1) * m
    sel = lambda k: np.eye(nz)[k * m:(k + 1) * m]  # picks c_k (k < N) or theta (k = N)
    Exb, exb = [np.zeros((n, nz))], [step["x_hat"].copy()]
    Ext, ext = [np.zeros((n, nz))], [step["x_hat"].copy()]
    Eu, eu = [], []
    for i in range(N):
        Eu.append(K @ Exb[i] + sel(i)); eu.append(K @ exb[i])
        Exb.append(A @ Exb[i] + B @ Eu[i]); exb.append(A @ exb[i] + B @ eu[i] + s)
        Ext.append(At @ Ext[i] + Bt @ Eu[i]); ext.append(At @ ext[i] + Bt @ eu[i] + tt)
    xstar, ustar = references(prob, step)
    terms = [(Eu[i], eu[i] - ustar[i], prob["R"]) for i in range(N)]
    terms += [(Ext[i], ext[i] - xstar[i - 1], prob["Qt"]) for i in range(1, N)]
    terms += [(Ext[N], ext[N] - xstar[N - 1], prob["Qtf"])]
    P = sum(2 * E.T @ W @ E for E, d, W in terms)
    q = sum(2 * E.T @ W @ d for E, d, W in terms)
    const = sum(d @ W @ d for E, d, W in terms)
    G, h = [], []
    for i in range(N):
        Fx, fx, Fu, fu = stage(prob, i)
        G += [Fu @ Eu[i], Fx @ Exb[i + 1]]; h += [fu - Fu @ eu[i], fx - Fx @ exb[i + 1]]
    T, j = prob["terminal"], prob["terminal"]["j"]
    G.append(T["F_xTheta"] @ Exb[j] + T["F_theta"] @ sel(N))
    h.append(T["f_xTheta"] - T["F_xTheta"] @ exb[j])
    return P, q, const, np.vstack(G), np.concatenate(h)


def simulate(prob, step, c, theta):
    """Forward simulation straight from the definition (independent of condense)."""
    A, B, s, K = prob["A"], prob["B"], prob["s"], prob["K"]
    xb, xt, u = [step["x_hat"]], [step["x_hat"]], []
    for i in range(prob["N"]):
        u.append(K @ xb[i] + c[i])
        xb.append(A @ xb[i] + B @ u[i] + s)
        xt.append((A + step["L"]) @ xt[i] + (B + step["M"]) @ u[i] + prob["s"] + step["t"])
    xstar, ustar = references(prob, step)
    N = prob["N"]
    obj = sum((u[i] - ustar[i]) @ prob["R"] @ (u[i] - ustar[i]) for i in range(N))
    obj += sum((xt[i] - xstar[i - 1]) @ prob["Qt"] @ (xt[i] - xstar[i - 1]) for i in range(1, N))
    obj += (xt[N] - xstar[N - 1]) @ prob["Qtf"] @ (xt[N] - xstar[N - 1])
    slack_stage = []
    for i in range(N):
        Fx, fx, Fu, fu = stage(prob, i)
        slack_stage += [fu - Fu @ u[i], fx - Fx @ xb[i + 1]]
    T = prob["terminal"]
    slack_term = T["f_xTheta"] - T["F_xTheta"] @ xb[T["j"]] - T["F_theta"] @ theta
    return (np.array(u), np.array(xb), np.array(xt), obj, np.concatenate(slack_stage),
            slack_term)


def cvx_qp(P, q, G, h):
    """cvxopt on a rescaled copy; returns z, the multipliers of the original rows and G, h."""
    # Unit rows and a unit-size Hessian: the tolerances then mean the same for every instance
    # (the quadrotor's thrust is ~14 N while angles are ~0.1 rad). Rows that no longer depend
    # on z (e.g. position rows one step ahead) are kept as constant rows.
    norms = np.linalg.norm(G, axis=1)
    zero = norms < 1e-12 * max(norms.max(), 1.0)
    G, norms = G.copy(), np.where(zero, 1.0, norms)
    G[zero] = 0.0
    sig = max(np.abs(P).max(), 1.0)
    for tol in FEASTOLS:
        sol = solvers.qp(matrix(P / sig), matrix(q / sig), matrix(G / norms[:, None]),
                         matrix(h / norms), options=dict(OPTIONS, feastol=tol))
        if sol["status"] != "unknown":
            break
    assert sol["status"] == "optimal", "QP: " + sol["status"]
    worst["feastol"] = max(worst["feastol"], tol)
    z, lam = np.array(sol["x"]).ravel(), np.array(sol["z"]).ravel()
    active = lam > np.array(sol["s"]).ravel()  # strict complementarity tells them apart
    return z, sig * lam / norms, active, G, h


def polish(P, q, G, h, z, lam, active):
    """One Newton step on the KKT system of the active set identified by cvxopt.

    It removes the last ~1e-10 of interior-point error; the minimum-norm step leaves directions
    that the active set does not fix (a non-unique theta) where cvxopt put them. Kept only if the
    result is still feasible with nonnegative multipliers, i.e. again a KKT point."""
    rows = np.linalg.norm(G, axis=1)
    rows[rows == 0] = 1.0
    sig = max(np.abs(P).max(), 1.0)
    Ga = G[active] / rows[active, None]  # same scaling as in cvx_qp, for an accurate solve
    KKT = np.block([[P / sig, Ga.T], [Ga, np.zeros((len(Ga), len(Ga)))]])
    rhs = np.concatenate([-(P @ z + q) / sig, (h - G @ z)[active] / rows[active]])
    step = np.linalg.lstsq(KKT, rhs, rcond=1e-14)[0]
    z2, mu = z + step[:len(z)], np.zeros(len(h))
    mu[active] = sig * step[len(z):] / rows[active]
    if ((G @ z2 - h) / rows).max(initial=-1) < 1e-12 and (mu * rows).min() > -1e-12 * sig:
        return z2, mu, True
    return z, lam, False


def quad_oracle():
    """The quadrotor's constant learned oracle L, M, t of the reference cases (small couplings, the
    thrust offset), as in quadrotor.md."""
    L, M, t = np.zeros((10, 10)), np.zeros((10, 3)), np.zeros(10)
    L[3, 2] = L[3, 3] = L[7, 6] = L[7, 7] = 0.01
    M[3, 0] = M[7, 1] = 0.001
    M[9, 2] = 1e-5
    t[[1, 3, 5, 7]] = 1e-3
    t[8], t[9] = 1e-5, 80 * M[9, 2]
    return L, M, t


def kkt_residuals(viol, obj, obj_qp, P, q, G, h, z, lam):
    """The relative residuals a reference solution must pass: the rows' violation `viol` (from the
    simulated trajectories), the objective from its definition `obj` against the QP's `obj_qp`, and
    the KKT conditions of the QP min 1/2 z'Pz + q'z s.t. G z <= h with multipliers lam."""
    return {"violation": viol, "objective": abs(obj - obj_qp) / max(1.0, abs(obj)),
            "stationarity": np.abs(P @ z + q + G.T @ lam).max() / max(1.0, np.abs(q).max()),
            "complementarity": np.abs(lam * (h - G @ z)).max() / max(1.0, abs(obj)),
            "negative_dual": max(0.0, -lam.min()) / max(1.0, np.abs(lam).max())}


def solve(prob, step):
    """Solves and verifies one instance; returns the "expected" object and diagnostics."""
    N, m = prob["N"], prob["m"]
    P, q, const, G, h = condense(prob, step)
    # cvxopt's QP cannot detect infeasibility (only its LP can), so first a zero-objective LP
    # on the same constraints: 'primal infeasible' there comes with a Farkas certificate.
    # The LP needs full column rank, so it works in the row space of G (some c_i may appear in
    # no constraint at all); feasibility is unchanged by that.
    sv, V = np.linalg.svd(G)[1:]
    Gr = G @ V[:int((sv > 1e-12 * sv[0]).sum())].T
    lp = solvers.lp(matrix(np.zeros(Gr.shape[1])), matrix(Gr), matrix(h))
    if lp["status"] == "primal infeasible":
        return {"status": "primal_infeasible"}, None
    assert lp["status"] == "optimal", "feasibility LP: " + lp["status"]
    z, lam, active, G, h = cvx_qp(P, q, G, h)
    z, lam, polished = polish(P, q, G, h, z, lam, active)
    c, theta = z[:N * m].reshape(N, m), z[N * m:]
    u, xb, xt, obj, sl_st, sl_t = simulate(prob, step, c, theta)
    slack = np.concatenate([sl_st, sl_t])
    # Independent checks: feasibility of the simulated trajectories, the objective from the
    # definition against the condensed one, and the KKT conditions of the condensed QP.
    viol = max(0.0, -slack.min())
    obj_qp = 0.5 * z @ P @ z + q @ z + const
    res = kkt_residuals(viol, obj, obj_qp, P, q, G, h, z, lam)
    assert viol < 1e-8 and res["objective"] < 1e-9 and res["stationarity"] < 1e-8, res
    for k, v in res.items():
        worst[k] = max(worst[k], v)
    return {"status": "solved", "u0": u[0].tolist(), "c": c.tolist(), "theta": theta.tolist(),
            "objective": float(obj), "xt": xt[1:].tolist(), "xb": xb[1:].tolist(),
            "active_constraints": int((slack < ACTIVE_TOL).sum()),
            "terminal_active": int((sl_t < ACTIVE_TOL).sum())}, {
            "slack": slack, "theta_unique": theta_unique(prob, xb, theta), "polished": polished}


def theta_unique(prob, xb, theta):
    """theta has no cost: it is unique only if the terminal rows pin it for the optimal xb_j."""
    T = prob["terminal"]
    # Relaxed by 1e-7 so that a unique theta is a thin but solid polytope for the LP.
    rhs = T["f_xTheta"] - T["F_xTheta"] @ xb[T["j"]] + 1e-7
    width = 0.0
    for k in range(prob["m"]):
        e = np.zeros(prob["m"]); e[k] = 1.0
        lo = solvers.lp(matrix(e), matrix(T["F_theta"]), matrix(rhs))
        hi = solvers.lp(matrix(-e), matrix(T["F_theta"]), matrix(rhs))
        if lo["status"] != "optimal" or hi["status"] != "optimal":
            return False  # unbounded (or numerically flat) in this direction
        width = max(width, np.array(hi["x"])[k, 0] - np.array(lo["x"])[k, 0])
    return width < 1e-4


# ---------------------------------------------------------------------------------- output
def tolist(a):
    return np.asarray(a, dtype=float).tolist()


def write_case(name, prob, step, expected):
    p = {"format": "lbmpc-problem", "version": 1, "n": prob["n"], "m": prob["m"], "N": prob["N"]}
    p.update({k: tolist(prob[k]) for k in ("A", "B", "s", "K", "Qt", "Qtf", "R")})
    p["stages"] = [{k: tolist(st[k]) for k in ("Fx", "fx", "Fu", "fu")} for st in prob["stages"]]
    T = prob["terminal"]
    p["terminal"] = {k: tolist(T[k]) for k in ("F_xTheta", "F_theta", "f_xTheta")}
    p["terminal"]["j"] = int(T["j"])
    st = {k: tolist(step[k]) for k in ("x_hat", "L", "M", "t", "xstar")}
    if step.get("ustar") is not None:
        st["ustar"] = tolist(step["ustar"])
    with open(os.path.join(HERE, f"ref_{name}.json"), "w") as f:
        json.dump({"problem": p, "step": st, "expected": expected}, f, separators=(",", ":"))
        f.write("\n")


def report(name, prob, expected, info=None):
    if expected["status"] != "solved":
        print(f"{name:24s} N={prob['N']:3d}  {expected['status']}")
        return
    s = np.sort(info["slack"])
    band = s[(s > AMBIGUOUS[0]) & (s < AMBIGUOUS[1])]
    print(f"{name:24s} N={prob['N']:3d} n={prob['n']:2d} m={prob['m']} j={prob['terminal']['j']:2d}"
          f"  active={expected['active_constraints']:3d} terminal={expected['terminal_active']:2d}"
          f"  theta_unique={info['theta_unique']!s:5s} polished={info['polished']!s:5s}"
          f" obj={expected['objective']:.6g}"
          + (f"  WARNING slack in ambiguous band: {band}" if band.size else ""))


# ---------------------------------------------------------------------------- random cases
def sig8(a):
    """8 significant digits: the JSON text then is exactly the data that was solved."""
    return np.array([float(f"{v:.8g}") for v in np.ravel(a)]).reshape(np.shape(a))


def dlqr(A, B, Q, R, iters=5000):
    P = Q.copy()
    for _ in range(iters):
        K = -np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
        P = Q + A.T @ P @ (A + B @ K)
    return K, P


def spd(n):
    X = rng.normal(size=(n, n))
    return sig8(X @ X.T / n + 0.5 * np.eye(n))


def rows(k, box, extra):
    """k box rows (a random subset of +-e_i) plus `extra` general rows."""
    F = np.vstack([np.eye(box), -np.eye(box)])[rng.permutation(2 * box)[:k]]
    return np.vstack([F, rng.normal(size=(extra, box))]) if extra else F


def cut_bounds(F, pts_f, pts_u, cut_prob):
    """Bounds F p <= f with the feasible points strictly inside; with probability cut_prob a row
    also cuts off the unconstrained optimum, so that it becomes active at the solution."""
    vf, vu = (np.max(np.atleast_2d(pts) @ F.T, axis=0) for pts in (pts_f, pts_u))
    f = np.maximum(vf, vu) + rng.uniform(0.1, 0.6, len(vf))
    cut = (vu > vf + 1e-3) & (rng.random(len(vf)) < cut_prob)
    f[cut] = (vf + rng.uniform(0.2, 0.7, len(vf)) * (vu - vf))[cut]
    return sig8(f)


def random_case(k):
    n, m, N = int(rng.integers(2, 7)), int(rng.integers(1, 4)), int(rng.integers(1, 13))
    N = {0: 12, 1: 6, 2: 1}.get(k, N)
    j = N if k % 6 == 0 else 1 if k % 6 == 1 else int(rng.integers(1, N + 1))
    while True:  # a random, stabilisable (A, B)
        A = rng.normal(size=(n, n))
        A = sig8(A * rng.uniform(0.9, 1.1) / np.abs(np.linalg.eigvals(A)).max())
        B = sig8(rng.normal(size=(n, m)))
        K = sig8(dlqr(A, B, np.eye(n), np.eye(m))[0])
        if np.abs(np.linalg.eigvals(A + B @ K)).max() < 0.95:
            break
    prob = {"n": n, "m": m, "N": N, "A": A, "B": B, "s": sig8(0.1 * rng.normal(size=n)), "K": K,
            "Qt": spd(n), "Qtf": spd(n), "R": spd(m)}
    step = {"x_hat": sig8(rng.normal(size=n)),
            "L": sig8(rng.uniform(0.05, 0.1) * np.abs(A).mean() * rng.normal(size=(n, n))),
            "M": sig8(rng.uniform(0.05, 0.1) * np.abs(B).mean() * rng.normal(size=(n, m))),
            "t": sig8(0.01 * rng.normal(size=n)),
            "xstar": sig8(rng.normal(size=n) if k % 4 in (1, 2) else rng.normal(size=(N, n))),
            "ustar": sig8(rng.normal(size=(N, m))) if k % 3 == 0 else None}
    # A known feasible point (c_f, theta_f) and the unconstrained optimum (theta is free there).
    c_f, th_f = 0.3 * rng.normal(size=(N, m)), rng.normal(size=m)
    prob["stages"] = [{"Fx": np.zeros((0, n)), "fx": np.zeros(0), "Fu": np.zeros((0, m)),
                       "fu": np.zeros(0)}]
    prob["terminal"] = {"F_xTheta": np.zeros((0, n)), "F_theta": np.zeros((0, m)),
                        "f_xTheta": np.zeros(0), "j": j}
    P, q, _, _, _ = condense(prob, step)
    c_u = np.linalg.solve(P[:N * m, :N * m], -q[:N * m]).reshape(N, m)
    u_f, xb_f = simulate(prob, step, c_f, th_f)[:2]
    u_u, xb_u = simulate(prob, step, c_u, th_f)[:2]
    cut = rng.uniform(0.3, 0.7)
    if k % 2:  # one shared stage block
        Fx = sig8(rows(2 * n, n, int(rng.integers(0, 3))))
        Fu = sig8(rows(2 * m, m, int(rng.integers(0, 2))))
        prob["stages"] = [{"Fx": Fx, "fx": cut_bounds(Fx, xb_f[1:], xb_u[1:], cut),
                           "Fu": Fu, "fu": cut_bounds(Fu, u_f, u_u, cut)}]
    else:  # N distinct blocks, some of them empty
        prob["stages"] = []
        for i in range(N):
            Fx = sig8(rows(int(rng.choice([0, n, 2 * n])), n, int(rng.integers(0, 3))))
            Fu = sig8(rows(int(rng.choice([0, m, 2 * m])), m, int(rng.integers(0, 2))))
            prob["stages"].append({"Fx": Fx, "fx": cut_bounds(Fx, xb_f[i + 1], xb_u[i + 1], cut),
                                   "Fu": Fu, "fu": cut_bounds(Fu, u_f[i], u_u[i], cut)})
    # Terminal polytope in (x, theta) around (xb_f[j], theta_f): a theta box (so F_theta has full
    # column rank) and general rows. Unless told to stay loose, scale its margins to a fraction
    # of the smallest scaling that still contains the unconstrained xb_j: it then cuts.
    F = np.vstack([np.hstack([np.zeros((2 * m, n)), np.vstack([np.eye(m), -np.eye(m)])]),
                   sig8(rng.normal(size=(int(rng.integers(2, 6)), n + m)))])
    p_f = np.concatenate([xb_f[j], th_f])
    margin = rng.uniform(0.2, 1.0, len(F))
    if k % 4 != 3:
        # min alpha  s.t.  F_x xb_u[j] + F_th theta <= F p_f + alpha margin   over (theta, alpha)
        lp = solvers.lp(matrix(np.r_[np.zeros(m), 1.0]),
                        matrix(np.hstack([F[:, n:], -margin[:, None]])),
                        matrix(F @ p_f - F[:, :n] @ xb_u[j]))
        alpha = np.array(lp["x"])[-1, 0]
        if alpha > 1e-2:
            margin *= rng.uniform(0.3, 0.7) * alpha
        else:  # xb_u[j] lies inside at any scale: add a row half-way between it and xb_f[j]
            d = xb_u[j] - xb_f[j]
            F, margin = np.vstack([F, sig8(np.r_[d, np.zeros(m)])]), np.r_[margin, 0.5 * d @ d]
    prob["terminal"] = {"F_xTheta": F[:, :n], "F_theta": F[:, n:],
                        "f_xTheta": sig8(F @ p_f + margin), "j": j}
    return prob, step


def random_cases(count):
    for k in range(count):
        for attempt in range(30):  # regenerate until the active sets are interesting and robust
            prob, step = random_case(k)
            try:
                exp, info = solve(prob, step)
            except AssertionError as err:  # not solved to 'optimal' or failed a check: drop it
                print(f"random_{k:02d}: attempt {attempt} dropped ({err})")
                continue
            s = info["slack"]
            robust = not ((s > AMBIGUOUS[0]) & (s < AMBIGUOUS[1])).any()
            want_terminal = k % 4 != 3
            if robust and exp["active_constraints"] - exp["terminal_active"] >= 2 and (
                    not want_terminal or (exp["terminal_active"] >= 1 and info["theta_unique"])):
                break
        else:
            print(f"random_{k:02d}: no attempt met the activity targets, keeping the last one")
        write_case(f"random_{k:02d}", prob, step, exp)
        report(f"random_{k:02d}", prob, exp, info)


# ------------------------------------------------------------------------- infeasible cases
def small_problem(n, m, N, A, B, Fx, fx, Fu, fu, F_xT, F_th, f_T, j):
    K = sig8(dlqr(A, B, np.eye(n), np.eye(m))[0])
    st = [{"Fx": Fx[i], "fx": fx[i], "Fu": Fu[i], "fu": fu[i]} for i in range(len(Fx))]
    return {"n": n, "m": m, "N": N, "A": A, "B": B, "s": np.zeros(n), "K": K, "Qt": np.eye(n),
            "Qtf": 2 * np.eye(n), "R": np.eye(m), "stages": st,
            "terminal": {"F_xTheta": F_xT, "F_theta": F_th, "f_xTheta": f_T, "j": j}}


def infeasible_cases():
    I2, box1 = np.vstack([np.eye(2), -np.eye(2)]), np.ones(4)
    A, B = np.array([[1.0, 0.1], [0.0, 1.0]]), np.array([[0.0], [0.1]])
    Fu_box = np.array([[1.0], [-1.0]])
    th_box = lambda n: (np.zeros((2, n)), np.array([[1.0], [-1.0]]), np.array([10.0, 10.0]))
    step = lambda N, x_hat: {"x_hat": np.array(x_hat), "L": 0.01 * np.eye(2),
                             "M": np.array([[0.0], [0.005]]), "t": np.array([0.001, 0.0]),
                             "xstar": np.zeros(2)}
    cases = {
        # position 5 cannot change in one step (B has no position entry): the box |x| <= 1 is out
        "state_box_one_step": (small_problem(2, 1, 1, A, B, [I2], [box1], [Fu_box], [np.ones(2)],
                                             *th_box(2), 1), step(1, [5.0, 0.0])),
        # u >= 1 and u <= -1 at stage 1 of 3
        "contradictory_fu": (small_problem(2, 1, 3, A, B, [I2] * 3, [10 * box1] * 3, [Fu_box] * 3,
                                           [np.ones(2), -np.ones(2), np.ones(2)], *th_box(2), 3),
                             step(3, [0.0, 0.0])),
        # terminal set wants x_0 >= 5 at stage 2, the state box there wants |x_0| <= 1
        "terminal_vs_state_box": (small_problem(2, 1, 3, A, B, [I2] * 3, [box1] * 3, [Fu_box] * 3,
                                                [np.ones(2)] * 3,
                                                np.array([[0.0, 0.0], [0.0, 0.0], [-1.0, 0.0]]),
                                                np.array([[1.0], [-1.0], [0.0]]),
                                                np.array([10.0, 10.0, -5.0]), 2),
                                  step(3, [0.0, 0.0])),
        # only the last stage has a state box; |u| <= 0.1 cannot bring position 10 there in 4 steps
        "input_cannot_reach": (small_problem(2, 1, 4, A, B, [np.zeros((0, 2))] * 3 + [I2],
                                             [np.zeros(0)] * 3 + [0.5 * box1], [Fu_box] * 4,
                                             [0.1 * np.ones(2)] * 4, *th_box(2), 4),
                               step(4, [10.0, 0.0])),
    }
    for k, (name, (prob, st)) in enumerate(cases.items()):
        exp = solve(prob, st)[0]
        assert exp["status"] == "primal_infeasible", (name, exp)
        write_case(f"infeasible_{k:02d}", prob, st, exp)
        report(f"infeasible_{k:02d} ({name})", prob, exp)


# ------------------------------------------------------------------------------- quadrotor
def read_bin(path, n=10, m=3, N=5, lx=20, lu=6, lt=36):
    raw = open(path, "rb").read()
    doubles = 5 + n * n + n * m + n + 2 * n * n + m * m + N * (lx * n + lx + lu * m + lu) \
        + lt * n + lt * m + lt + m * n
    assert len(raw) == 4 + 8 * doubles, (len(raw), 4 + 8 * doubles)
    d = {"n_iter": int(np.frombuffer(raw[:4], "<i4")[0])}
    vals, pos = np.frombuffer(raw[4:], "<f8"), 0

    def take(r, c=1):  # column-major in the file
        nonlocal pos
        a = vals[pos:pos + r * c].reshape((c, r)).T
        pos += r * c
        return a if c > 1 else a[:, 0]
    for k in ("reg", "reg_Y", "eps_primal", "eps_dual", "eps_mu"):
        d[k] = float(take(1)[0])
    d.update(A=take(n, n), B=take(n, m), s=take(n), Qt=take(n, n), Qtf=take(n, n), R=take(m, m))
    d["Fx"] = [take(lx, n) for _ in range(N)]
    d["fx"] = [take(lx) for _ in range(N)]
    d["Fu"] = [take(lu, m) for _ in range(N)]
    d["fu"] = [take(lu) for _ in range(N)]
    d.update(F_xTheta=take(lt, n), F_theta=take(lt, m), f_xTheta=take(lt), K=take(m, n))
    assert pos == len(vals)
    return d


def quadrotor():
    # the shared reference copy (../shared beside the repository), else the repository's copy
    candidates = (os.path.join(HERE, "..", "..", "..", "shared", "reference", "quad_N5.bin"),
                  "/work/shared/reference/quad_N5.bin",
                  os.path.join(HERE, "..", "..", "data", "quad_N5.bin"))
    ref = next(p for p in candidates if os.path.exists(p))
    d = read_bin(ref)
    A, B, K = d["A"], d["B"], d["K"]
    print(f"quad_N5.bin: n_iter={d['n_iter']} reg={d['reg']} reg_Y={d['reg_Y']} eps_primal="
          f"{d['eps_primal']} eps_dual={d['eps_dual']} eps_mu={d['eps_mu']}")
    print("  |eig(A+BK)| max =", np.abs(np.linalg.eigvals(A + B @ K)).max())
    same = all(np.array_equal(d[k][0], d[k][i]) for k in ("Fx", "fx", "Fu", "fu") for i in range(5))
    print("  stage blocks identical:", same)
    assert same  # longer horizons repeat stage 0
    print("  fx =", np.round(d["fx"][0], 4).tolist())
    print("  fu =", np.round(d["fu"][0], 4).tolist())
    print("  rank F_theta =", np.linalg.matrix_rank(d["F_theta"]), " s =", d["s"].tolist())
    chk = {k: tolist(d[k]) for k in ("A", "B", "s", "K", "Qt", "Qtf", "R")}
    chk.update({k + "0": tolist(d[k][0]) for k in ("Fx", "fx", "Fu", "fu")})
    chk.update({k: tolist(d[k]) for k in ("F_xTheta", "F_theta", "f_xTheta")})
    chk.update({k: d[k] for k in ("n_iter", "reg", "reg_Y", "eps_primal", "eps_dual", "eps_mu")})
    with open(os.path.join(HERE, "quad_bin_check.json"), "w") as f:
        json.dump(chk, f, separators=(",", ":"))
        f.write("\n")

    L, M, t = quad_oracle()
    hover = np.array([0, 0, 0, 0, 0, 0, 0, 0, -1.0, 0])
    scenarios = {
        "hover": (np.array([0, 0, 0, 0, 0, 0, 0, 0, -2.0, 0]), hover),
        "left": (hover, np.array([0, 0, 0, 0, -1.0, 0, 0, 0, -1.0, 0])),
        # vy = 3 m/s saturates the roll command for most of the horizon; climbing at 1.2 m/s
        # towards a target 10 cm below the ceiling (z >= -3) makes that state row bind.
        # The terminal set at j = 1 does not bind in any feasible scenario we tried: it only
        # decides feasibility (vy = 3.80 is feasible, 3.82 is not).
        "far": (np.array([0, 0, 0, 0, 0, 3.0, 0, 0, -2.9, -1.2]),
                np.array([0, 0, 0, 0, 0, 0, 0, 0, -2.9, 0])),
    }
    for N in (5, 30, 60):
        prob = {"n": 10, "m": 3, "N": N, "A": A, "B": B, "s": d["s"], "K": K, "Qt": d["Qt"],
                "Qtf": d["Qtf"], "R": d["R"],
                "stages": [{k: d[k][0] for k in ("Fx", "fx", "Fu", "fu")}],
                "terminal": {"F_xTheta": d["F_xTheta"], "F_theta": d["F_theta"],
                             "f_xTheta": d["f_xTheta"], "j": 1}}
        for name, (x_hat, xstar) in scenarios.items():
            step = {"x_hat": x_hat, "L": L, "M": M, "t": t, "xstar": xstar}
            exp, info = solve(prob, step)
            write_case(f"quad_{name}_N{N}", prob, step, exp)
            report(f"quad_{name}_N{N}", prob, exp, info)


if __name__ == "__main__":
    for old in os.listdir(HERE):
        if old.startswith("ref_") and old.endswith(".json"):
            os.remove(os.path.join(HERE, old))
    random_cases(24)
    infeasible_cases()
    quadrotor()
    print("largest feastol needed and worst residuals (relative):",
          {k: f"{v:.2e}" for k, v in worst.items()})
