"""The Python module as users import it: the same answers as the CLI on the same files, ValueError
for bad data, the GIL released during solves, closed loops. Run by ctest with PYTHONPATH set to the
in-tree package, LBMPC_CLI to the binary and LBMPC_TEST_DATA to tests/data."""
import glob
import json
import os
import subprocess
import threading
import time

import numpy as np
import pytest

import lbmpc

CLI = os.environ.get("LBMPC_CLI", "lbmpc")
DATA = os.environ.get("LBMPC_TEST_DATA", os.path.join(os.path.dirname(__file__), "..", "data"))
SOLVERS = [lbmpc.SparseIpmSolver, lbmpc.DenseActiveSetSolver]
CLI_NAMES = {lbmpc.SparseIpmSolver: "sparse-ipm", lbmpc.DenseActiveSetSolver: "dense-active-set"}


def split_case(path, tmp_path):
    case = json.load(open(path))
    problem, step = tmp_path / "problem.json", tmp_path / "step.json"
    problem.write_text(json.dumps(case["problem"]))
    step.write_text(json.dumps(case["step"]))
    return str(problem), str(step), case["expected"]


def hover_step(problem, z=-2.0):
    step = lbmpc.StepData(problem.dims)
    lbmpc.quadrotor.set_constant_oracle(step)
    step.x_hat = lbmpc.quadrotor.hover_state(z)
    step.set_constant_reference(lbmpc.quadrotor.hover_state(-1.0))
    return step


@pytest.mark.parametrize("solver_class", SOLVERS)
@pytest.mark.parametrize("path", sorted(glob.glob(os.path.join(DATA, "ref_quad_*_N5.json")) +
                                        glob.glob(os.path.join(DATA, "ref_random_0[0-4].json"))))
def test_python_and_cli_give_the_same_solution(path, solver_class, tmp_path):
    problem_file, step_file, expected = split_case(path, tmp_path)
    problem = lbmpc.read_problem_file(problem_file)
    step = lbmpc.read_step_file(step_file, problem.dims)
    solver = solver_class(problem)
    solver.update(step)
    assert solver.solve() == lbmpc.SolveStatus.Solved
    sol = solver.solution
    cli = json.loads(subprocess.run([CLI, "solve", problem_file, step_file, "--solver", CLI_NAMES[solver_class]],
                                    capture_output=True, text=True, check=True).stdout)
    assert np.abs(sol.u0 - np.array(cli["u0"])).max() <= 1e-12 * (1 + np.abs(sol.u0).max())
    assert np.abs(sol.c.T - np.array(cli["c"])).max() <= 1e-12 * (1 + np.abs(sol.c).max())
    assert abs(sol.objective - cli["objective"]) <= 1e-12 * (1 + abs(sol.objective))
    # and the reference (cvxopt)
    assert np.linalg.norm(sol.u0 - expected["u0"]) <= 1e-6 * max(1, np.linalg.norm(expected["u0"]))
    assert sol.u.shape == (problem.dims.m, problem.dims.N) and sol.xt.shape == (problem.dims.n, problem.dims.N)


def test_bad_shapes_and_values_raise_value_error_naming_the_field():
    p = lbmpc.quadrotor.problem(5)
    with pytest.raises(ValueError, match=r"^A: expected 10 x 10, got 3 x 3"):
        p.A = np.zeros((3, 3))
    with pytest.raises(ValueError, match=r"Fx: expected 20 x 10"):
        p.stages[2].Fx = np.zeros((20, 9))
    step = lbmpc.StepData(p.dims)
    with pytest.raises(ValueError, match=r"x_hat"):
        step.x_hat = np.zeros(4)
    solver = lbmpc.SparseIpmSolver(p)
    step.x_hat[3] = np.nan  # a view: writes through
    with pytest.raises(ValueError, match=r"step\.x_hat\[3\]"):
        solver.update(step)
    bad = lbmpc.quadrotor.problem(5)
    bad.R[0, 0] = -1.0
    for cls in SOLVERS:
        with pytest.raises(ValueError, match=r"\bR\b"):
            cls(bad)
    bad = lbmpc.quadrotor.problem(5)
    bad.stages[1].fx[0] = np.inf
    with pytest.raises(ValueError, match=r"stages\[1\]\.fx"):
        lbmpc.make_solver(bad)
    settings = lbmpc.IpmSettings()
    settings.eps_dual = -1
    with pytest.raises(ValueError, match="eps_dual"):
        lbmpc.SparseIpmSolver(p, settings)
    with pytest.raises(RuntimeError, match="setup"):
        lbmpc.SparseIpmSolver().update(lbmpc.StepData(p.dims))
    with pytest.raises(ValueError, match="format"):
        lbmpc.problem_from_json('{"not": "a problem"}')


def test_views_write_through_and_stages_are_references():
    p = lbmpc.quadrotor.problem(5)
    p.A[0, 1] = 0.5
    p.stages[3].fu[0] = 0.1
    p.terminal.f_xTheta[0] = 7.0
    assert p.A[0, 1] == 0.5 and p.stages[3].fu[0] == 0.1 and p.terminal.f_xTheta[0] == 7.0
    assert len(p.stages) == 5 and p.dims.N == 5 and p.dims.total_inequalities() == 5 * 26 + 36


def test_solve_releases_the_gil():
    # A long dense solve (N = 200, cold, oracle changed so everything is recomputed) in a thread;
    # the main thread must keep running Python while it is in progress.
    p = lbmpc.quadrotor.problem(200)
    settings = lbmpc.ActiveSetSettings()
    settings.warm_start = lbmpc.ActiveSetWarmStart.Cold
    solver = lbmpc.DenseActiveSetSolver(p, settings)
    solver.update(hover_step(p))
    window = {}

    def work():
        window["start"] = time.perf_counter()
        solver.solve()
        window["end"] = time.perf_counter()

    worker = threading.Thread(target=work)
    ticks = []
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
    worker.join()
    assert solver.info.status == lbmpc.SolveStatus.Solved
    during = [t for t in ticks if window["start"] < t < window["end"]]
    assert window["end"] - window["start"] > 0.005  # long enough to tell
    assert len(during) > 100, (len(during), window["end"] - window["start"])


def test_a_closed_loop_in_python_matches_run_scenario():
    N, steps = 10, 120
    p = lbmpc.quadrotor.problem(N)
    controller = lbmpc.SafeController(p)
    step = lbmpc.StepData(p.dims)
    x = lbmpc.quadrotor.hover_state(-1.0)
    left, hold = lbmpc.quadrotor.hover_state(-1.0), lbmpc.quadrotor.hover_state(-1.0)
    left[4] = -1.0
    xs = []
    for k in range(steps):
        lbmpc.quadrotor.set_constant_oracle(step, 1.0 + 0.2 * np.sin(2 * np.pi * k / 100))
        step.set_constant_reference(left if (k // 80) % 2 == 0 else hold)
        step.x_hat = x
        controller.update(step)
        assert controller.compute() == lbmpc.ControlSource.Solver
        xs.append(x.copy())
        x = p.A @ x + p.B @ controller.input + p.s
    settings = lbmpc.ScenarioSettings()
    settings.scenario, settings.oracle, settings.N, settings.steps = lbmpc.Scenario.Steps, lbmpc.OracleMode.Varying, N, steps
    r = lbmpc.run_scenario(settings)
    assert r.failures == 0 and r.input_violations == 0
    assert r.x.shape == (steps, 10) and r.u0.shape == (steps, 3) and r.solve_us.shape == (steps,)
    assert np.abs(r.x - np.array(xs)).max() < 1e-9
    assert abs(xs[79][4] + 1.0) < 0.1  # 1 m left by step 79


def test_enums_print_their_cli_names():
    assert str(lbmpc.SolveStatus.Solved) == "solved" and lbmpc.SolveStatus.TimeLimit.name == "TimeLimit"
    assert str(lbmpc.SolverKind.DenseActiveSet) == "dense-active-set"


def test_solver_interface_scenarios_and_soak():
    for kind in [lbmpc.SolverKind.SparseIpm, lbmpc.SolverKind.DenseActiveSet]:
        solver = lbmpc.make_solver(lbmpc.quadrotor.problem(5), lbmpc.SolverOptions(kind))
        assert solver.kind == kind
    settings = lbmpc.ScenarioSettings()
    settings.N, settings.steps = 5, 50
    results = lbmpc.run_scenario_with(settings, [lbmpc.SolverOptions(lbmpc.SolverKind.SparseIpm),
                                                 lbmpc.SolverOptions(lbmpc.SolverKind.DenseActiveSet)])
    assert [r.solver for r in results] == [lbmpc.SolverKind.SparseIpm, lbmpc.SolverKind.DenseActiveSet]
    assert results[1].max_u0_difference < 1e-6
    soak = lbmpc.SoakSettings()
    soak.N, soak.steps = 10, 300
    r = lbmpc.run_soak(soak)
    assert r.failures == 0 and r.input_violations == 0 and len(r.status) == 300


def test_auto_solver_takes_the_cheap_path_near_hover_and_agrees_with_the_interior_point():
    p = lbmpc.quadrotor.problem(10)
    options = lbmpc.SolverOptions(lbmpc.SolverKind.Auto)
    options.automatic.constrained = lbmpc.AutoConstrained.SparseIpm
    solver = lbmpc.AutoSolver(p, options)
    ipm = lbmpc.SparseIpmSolver(p)
    step = hover_step(p, z=-1.02)
    for s in (solver, ipm):
        s.update(step)
        assert s.solve() == lbmpc.SolveStatus.Solved
    assert solver.last_path == lbmpc.AutoPath.Unconstrained
    assert solver.riccati_outcome == lbmpc.RiccatiOutcome.Solved
    assert np.max(np.abs(solver.solution.u - ipm.solution.u)) < 1e-6
    assert solver.unconstrained_factorizations == 1 and solver.constrained_solves == 0
    assert str(lbmpc.SolverKind.Auto) == "auto"
    assert lbmpc.make_solver(p, options).kind == lbmpc.SolverKind.Auto
    bad = lbmpc.AutoSettings()
    bad.row_tolerance = -1.0
    with pytest.raises(ValueError, match="row_tolerance"):
        bad.validate()
    bad = lbmpc.AutoSettings()
    assert bad.riccati_batch_rows == 8
    bad.riccati_batch_rows = -1
    with pytest.raises(ValueError, match="riccati_batch_rows"):
        bad.validate()
    # roll saturated: the active set on the Riccati factorisation
    left = lbmpc.quadrotor.hover_state(-1.0)
    left[4] = -1.0
    step.x_hat = lbmpc.quadrotor.hover_state(-1.0)
    step.set_constant_reference(left)
    for s in (solver, ipm):
        s.update(step)
        assert s.solve() == lbmpc.SolveStatus.Solved
    assert solver.last_path == lbmpc.AutoPath.RiccatiActiveSet and solver.info.iterations > 0
    assert np.max(np.abs(solver.solution.u - ipm.solution.u)) < 1e-6
    calibrated = lbmpc.AutoSolver(p)  # calibrates at the first update
    assert calibrated.calibration.sparse_ipm_us == 0
    calibrated.update(step)
    assert calibrated.calibration.sparse_ipm_us > 0 and calibrated.calibration.dense_available


def test_files_round_trip_and_condenser(tmp_path):
    p = lbmpc.quadrotor.problem(5)
    step = hover_step(p)
    lbmpc.save_problem_file(p, str(tmp_path / "p.json"))
    lbmpc.save_step_file(step, str(tmp_path / "s.json"))
    q = lbmpc.read_problem_file(str(tmp_path / "p.json"))
    s = lbmpc.read_step_file(str(tmp_path / "s.json"), q.dims)
    assert np.array_equal(q.A, p.A) and np.array_equal(s.L, step.L)
    c = lbmpc.Condenser(q)
    c.update(s)
    nw = 5 * 3 + 3
    assert c.H.shape == (nw, nw) and c.G.shape == (q.dims.total_inequalities(), nw)
    assert np.allclose(c.H, c.H.T) and c.hessian_changed
    with pytest.raises(ValueError, match="missing.json"):
        lbmpc.read_problem_file(str(tmp_path / "missing.json"))


def test_single_precision_solver_agrees_with_cvxopt():
    """Precision.Single with the float tolerances: u0 of the quadrotor references to 1e-4."""
    for path in sorted(glob.glob(os.path.join(DATA, "ref_quad_*_N5.json"))):
        case = json.load(open(path))
        problem = lbmpc.problem_from_json(json.dumps(case["problem"]))
        step = lbmpc.step_from_json(json.dumps(case["step"]), problem.dims)
        solver = lbmpc.SparseIpmSolver(problem, lbmpc.IpmSettings.single_precision(), lbmpc.Precision.Single)
        assert solver.precision == lbmpc.Precision.Single
        solver.update(step)
        assert solver.solve() == lbmpc.SolveStatus.Solved
        u0, expected = np.asarray(solver.solution.u0), np.asarray(case["expected"]["u0"])
        assert np.max(np.abs(u0 - expected) / np.maximum(1.0, np.abs(expected))) < 1e-4
        options = lbmpc.SolverOptions()
        options.ipm_precision = lbmpc.Precision.Single
        assert options.ipm_precision == lbmpc.Precision.Single


def test_record_a_disturbed_loop_and_replay_it_through_every_solver(tmp_path):
    """Scenario.Disturbed with its settings, recorded from Python through on_step_data and the JSONL
    records, replayed: the driving solver gives the flight's u0 exactly, the others agree."""
    settings = lbmpc.ScenarioSettings()
    settings.scenario, settings.N, settings.steps = lbmpc.Scenario.Disturbed, 5, 40
    settings.seed, settings.hold_steps, settings.disturbance_fraction = 3, 10, 0.25
    settings.solver = lbmpc.SolverOptions(lbmpc.SolverKind.SparseIpm)  # replayed bit for bit below
    path = tmp_path / "disturbed.jsonl"
    with open(path, "w") as f:
        settings.on_step_data = lambda k, step: f.write(lbmpc.step_record_to_json(step, k) + "\n")
        flown = lbmpc.run_scenario(settings)
    assert flown.failures == 0
    p = lbmpc.quadrotor.problem(5)
    assert lbmpc.recorded_horizon(str(path)) == 5
    steps = lbmpc.read_step_records(str(path), p.dims)
    assert len(steps) == 40 and isinstance(steps[0], lbmpc.StepData)
    assert np.array_equal(np.array([s.x_hat for s in steps]), flown.x)
    targets = {tuple(s.xstar[:, 0]) for s in steps}
    assert len(targets) == 4  # a new random target every 10 steps
    solvers = [lbmpc.SolverOptions(kind) for kind in (lbmpc.SolverKind.SparseIpm, lbmpc.SolverKind.DenseActiveSet)]
    replayed = lbmpc.replay_steps(p, steps, solvers)
    assert [r.solver for r in replayed] == [lbmpc.SolverKind.SparseIpm, lbmpc.SolverKind.DenseActiveSet]
    assert np.array_equal(replayed[0].u0, flown.u0)
    assert replayed[1].failures == 0 and replayed[1].max_u0_difference < 1e-6
    # another seed flies another loop
    settings.on_step_data, settings.seed = None, 4
    assert not np.array_equal(lbmpc.run_scenario(settings).x, flown.x)

    with open(path, "a") as f:
        f.write('{"x_hat": [1]}\n')
    with pytest.raises(ValueError, match="line 41: step"):
        lbmpc.read_step_records(str(path), p.dims)
    with pytest.raises(ValueError, match="steps: no recorded steps"):
        lbmpc.replay_steps(p, [], solvers)


def test_polishing_is_a_setting_and_reported_in_the_info():
    """IpmSettings.polish (default on) and SolveInfo.polished: on a step with a weakly active row
    (tests/data) the polished answer is the dense active set's to rounding; without it, it is not."""
    p = lbmpc.quadrotor.problem(120)
    with open(os.path.join(DATA, "disturbed_weakly_active_N120_k1388.json")) as f:
        step = lbmpc.step_from_json(f.read(), p.dims)
    assert lbmpc.IpmSettings().polish
    assert not lbmpc.IpmSettings.single_precision().polish
    exact = lbmpc.DenseActiveSetSolver(p)
    exact.update(step)
    assert exact.solve() == lbmpc.SolveStatus.Solved
    errors = {}
    for polish in (True, False):
        settings = lbmpc.IpmSettings()
        settings.polish = polish
        solver = lbmpc.SparseIpmSolver(p, settings)
        solver.update(step)
        assert solver.solve() == lbmpc.SolveStatus.Solved
        assert solver.info.polished == polish
        errors[polish] = np.max(np.abs(solver.solution.u0 - exact.solution.u0))
    assert errors[True] < 1e-9 < 1e-7 < errors[False]


def test_design_reports_the_guarantee():
    source = os.environ.get("LBMPC_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
    with open(os.path.join(source, "examples", "systems", "double_integrator.design.json")) as f:
        spec = f.read()
    problem, report = lbmpc.design(spec)
    assert report["invariant"] is True and report["terminal_set"] == "maximal"
    assert problem.dims.lt == report["terminal_rows"] and problem.dims.n == 2
    edited = json.loads(spec)
    edited["terminal"]["set"] = "one-step"
    _, report = lbmpc.design(json.dumps(edited))
    assert report["terminal_set"] == "one-step" and isinstance(report["invariant"], bool)
    edited["terminal"]["set"] = "maximal"
    edited["constraints"]["disturbance"]["upper"] = [6, 6]
    with pytest.raises(ValueError, match="constraints.disturbance"):
        lbmpc.design(json.dumps(edited))


def test_soft_rows_from_python():
    """Soft rows (docs/problem.md) built in Python, checked naming the field, solved by every solver
    with the slacks of a cvxopt reference; the soft quadrotor's loop never falls back."""
    case = json.load(open(os.path.join(DATA, "soft_quad_too_fast_N5.json")))
    path = os.path.join(DATA, "soft_quad_too_fast_N5.json")
    problem = lbmpc.problem_from_json(json.dumps(case["problem"]))
    assert problem.has_soft_rows() and problem.soft_row_count() == len(case["expected"]["slack"])
    step = lbmpc.step_from_json(json.dumps(case["step"]), problem.dims)
    for kind in (lbmpc.SolverKind.SparseIpm, lbmpc.SolverKind.DenseActiveSet, lbmpc.SolverKind.Auto):
        options = lbmpc.SolverOptions()
        options.kind = kind
        solver = lbmpc.make_solver(problem, options)
        solver.update(step)
        assert solver.solve() == lbmpc.SolveStatus.Solved, path
        assert solver.info.softened and solver.info.max_slack > 0.1
        assert np.max(np.abs(solver.solution.slack - case["expected"]["slack"])) < 1e-6
        assert np.max(np.abs(solver.solution.u0 - case["expected"]["u0"])) < 1e-6 * np.max(np.abs(case["expected"]["u0"]))
        assert solver.solution.multipliers.size == problem.dims.total_inequalities()
        assert np.max(solver.solution.multipliers) <= lbmpc.quadrotor.SOFT_L1 + 1e-6
    # built by hand: the quadrotor with its state rows of stage 2 soft
    p = lbmpc.quadrotor.problem(5)
    p.stages[2].soft_x = lbmpc.SoftRows(list(range(20)), l1=100.0)
    assert p.soft_row_count() == 20 and len(p.stages[2].soft_x) == 20
    p.validate()
    p.stages[2].soft_x = lbmpc.SoftRows([0, 1], np.array([1.0, -1.0]), np.zeros(2))
    with pytest.raises(ValueError, match=r"stages\[2\].soft_x.l1\[1\]"):
        p.validate()
    p.stages[2].soft_x = lbmpc.SoftRows([3], l1=0.0, l2=0.0)
    with pytest.raises(ValueError, match=r"stages\[2\].soft_x\[0\].*both weights 0"):
        p.validate()
    soft = lbmpc.quadrotor.soft_problem(5)
    assert soft.soft_row_count() == 130 and not soft.hardened().has_soft_rows()
    settings = lbmpc.ScenarioSettings()
    settings.scenario = lbmpc.Scenario.Disturbed
    settings.N, settings.steps, settings.seed, settings.soft = 5, 1500, 1, True
    r = lbmpc.run_scenario(settings)
    assert r.fallbacks == 0 and r.failures == 0 and r.softened_steps > 0 and r.max_slack > 0
    assert r.slack.shape == (1500,) and r.tracking_cost > 0
    assert lbmpc.ControlSource.Softened in r.source
    suggestion = lbmpc.suggest_soft_weight(lbmpc.quadrotor.problem(5), samples=2000)
    assert suggestion["l1"] == pytest.approx(10 * suggestion["p90_multiplier"])
    assert 0 < suggestion["binding_samples"] <= suggestion["feasible_samples"] <= 2000
