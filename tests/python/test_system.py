"""Systems in Python (docs/systems.md): lbmpc.System and lbmpc.simulate with the library's and the
user's own oracle and plant. A Python oracle and plant that compute what the C++ ones compute give
the same logs bit for bit; the library clamps whatever a Python learner returns into the file's
bounds; a callback that raises stops the loop with its traceback."""
import os
import threading
import time
import traceback

import numpy as np
import pytest

import lbmpc

SYSTEMS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "examples", "systems")
LOG_KEYS = ("x_true", "x_hat", "reference", "u", "parameters", "iterations")


def system(name):
    return lbmpc.System(os.path.join(SYSTEMS, name + ".system.json"))


def assert_same_logs(a, b):
    for key in LOG_KEYS:
        assert np.array_equal(a[key], b[key]), key
    assert a["status"] == b["status"] and a["source"] == b["source"]


class WrappedOracle:
    """A Python oracle that learns with one of the library's oracles and returns its (L, M, t)."""

    def __init__(self, inner):
        self.inner = inner

    def observe(self, x, u, x_next):
        self.inner.observe(x, u, x_next)
        return self.inner.matrices()


class WrappedPlant:
    """A Python plant that advances one of the library's plants."""

    def __init__(self, inner):
        self.inner = inner

    def reset(self, x0):
        self.inner.reset(x0)

    def step(self, u):
        self.inner.step(u)

    def measure(self):
        return self.inner.measure()

    def state(self):
        return self.inner.state()


class NumpyPlant:
    """The true double integrator in NumPy: the nominal model with the file's mismatch, no noise."""

    def __init__(self, problem):
        self.A = problem.A.copy()
        self.B = problem.B * 0.85
        self.s = problem.s + np.array([0.0, -0.004])
        self.x = None

    def reset(self, x0):
        self.x = np.array(x0, dtype=float)

    def step(self, u):
        self.x = self.A @ self.x + self.B @ u + self.s

    def measure(self):
        return self.x.copy()


def test_a_system_reads_from_a_file_or_a_dict_and_designs_its_problem():
    di = system("double_integrator")
    assert (di.n, di.m, di.name) == (2, 1, "double-integrator")
    assert di.state_names == ["position", "velocity"] and di.input_names == ["force"]
    assert di.problem().dims.N == 20 and di.design_report()["invariant"] is True
    import json
    with open(os.path.join(SYSTEMS, "double_integrator.system.json")) as f:
        as_dict = json.load(f)
    from_dict = lbmpc.System(as_dict, base_dir=SYSTEMS)
    assert np.array_equal(from_dict.problem().terminal.F_xTheta, di.problem().terminal.F_xTheta)
    assert np.allclose(di.reference(0), [di.reference(0)[0], 0.0])


@pytest.mark.parametrize("edit, field", [
    (lambda d: d["plant"].update(noize=1), "plant.noize: unknown key"),
    (lambda d: d["learning"]["parameters"][0].update(row=5), "learning.parameters[0].row: 5 is outside the model's 2 states"),
    (lambda d: d["learning"]["parameters"][0].update(prior=0.5), "learning.parameters[0].prior: 0.5 is outside the bounds"),
    (lambda d: d.update(initial_state=[0, 0, 0]), "initial_state: expected 2 entries"),
    (lambda d: d["plant"].update(A=[[1.0]]), "plant.A: expected 2 rows, got 1"),
])
def test_a_bad_system_dict_is_a_value_error_naming_the_field(edit, field):
    import json
    with open(os.path.join(SYSTEMS, "double_integrator.system.json")) as f:
        d = json.load(f)
    edit(d)
    with pytest.raises(ValueError, match=field.replace("[", r"\[").replace("]", r"\]").replace(".", r"\.")):
        lbmpc.System(d, base_dir=SYSTEMS)


def test_python_oracle_and_plant_give_the_logs_of_the_same_loop_in_cpp():
    for name in ("building", "double_integrator"):
        sys_ = system(name)
        reference = lbmpc.simulate(sys_, steps=150)
        mine = lbmpc.simulate(sys_, steps=150, oracle=WrappedOracle(sys_.make_oracle()),
                              plant=WrappedPlant(sys_.make_plant()))
        assert_same_logs(reference, mine)
        assert mine["figures"]["oracle"] == "python" and reference["figures"]["oracle"] == "rls"
        # the library's own oracle and plant objects passed in: the same again
        direct = lbmpc.simulate(sys_, steps=150, oracle=sys_.make_oracle(), plant=sys_.make_plant())
        assert_same_logs(reference, direct)


def test_a_numpy_plant_flies_the_loop_of_the_files_plant():
    di = system("double_integrator")
    cpp = lbmpc.simulate(di, steps=300, noise_scale=0, measurement_noise_scale=0)
    mine = lbmpc.simulate(di, steps=300, noise_scale=0, measurement_noise_scale=0, plant=NumpyPlant(di.problem()))
    assert np.allclose(mine["x_true"], cpp["x_true"], rtol=0, atol=1e-9)
    assert np.allclose(mine["parameters"], cpp["parameters"], rtol=0, atol=1e-9)
    assert mine["figures"]["failures"] == cpp["figures"]["failures"] == 0


def test_the_library_clamps_a_python_learner_into_the_bounds():
    di = system("double_integrator")
    lower = np.array([p.lower for p in di.structure.parameters])
    upper = np.array([p.upper for p in di.structure.parameters])

    class Wild:
        def __init__(self):
            self.k = 0

        def observe(self, x, u, x_next):
            self.k += 1
            M = np.array([[0.0], [(-1) ** self.k * 1e3]])  # far outside [-0.03, 0.01]
            self.t = np.array([0.0, -1e3 * self.k])         # set as attributes: returned None
            self.M = M

    log = lbmpc.simulate(di, steps=200, oracle=Wild())
    p = log["parameters"][1:]
    assert np.all(p >= lower) and np.all(p <= upper)
    assert set(np.unique(p[:, 0])) == {lower[0], upper[0]} and np.all(p[:, 1] == lower[1])
    f = log["figures"]
    assert f["failures"] == 0 and f["state_violations"] == 0 and f["input_violations"] == 0


def test_an_entry_outside_the_learning_structure_is_refused():
    di = system("double_integrator")

    class Outside:
        def observe(self, x, u, x_next):
            return np.array([[0.0, 0.1], [0.0, 0.0]]), None, None  # L(0, 1) is not learned

    with pytest.raises(ValueError, match=r"oracle L\[0, 1\]: nonzero, but not a learned entry"):
        lbmpc.simulate(di, steps=20, oracle=Outside())


def test_a_callback_that_raises_stops_the_loop_with_its_traceback():
    di = system("double_integrator")
    seen = []

    class Broken:
        def observe(self, x, u, x_next):
            seen.append(1)
            if len(seen) == 7:
                raise RuntimeError("the learner broke at step 8")
            return None

    with pytest.raises(RuntimeError, match="the learner broke at step 8") as caught:
        lbmpc.simulate(di, steps=100, oracle=Broken())
    assert len(seen) == 7  # stopped there
    frames = traceback.extract_tb(caught.value.__traceback__)
    assert frames[-1].name == "observe" and frames[-1].filename == __file__

    class BrokenPlant(NumpyPlant):
        def measure(self):
            return np.zeros(3)  # the wrong size

    with pytest.raises(ValueError, match=r"plant.measure\(\): expected 2 values, got 3"):
        lbmpc.simulate(di, steps=10, plant=BrokenPlant(di.problem()))


def test_the_loop_releases_the_gil_and_runs_in_threads():
    di = system("double_integrator")
    expected = lbmpc.simulate(di, steps=400, oracle=WrappedOracle(di.make_oracle()))
    window, results = {}, {}

    def fly(key, oracle):
        window.setdefault(key, [time.perf_counter()])
        results[key] = lbmpc.simulate(di, steps=400 if key != "long" else 20000, oracle=oracle)
        window[key].append(time.perf_counter())

    # two loops with Python oracles at once: each callback takes the GIL for its call
    threads = [threading.Thread(target=fly, args=(k, WrappedOracle(di.make_oracle()))) for k in ("a", "b")]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert_same_logs(results["a"], expected)
    assert_same_logs(results["b"], expected)
    # a loop of the library's oracle and plant holds no GIL: the main thread runs meanwhile
    worker = threading.Thread(target=fly, args=("long", None))
    ticks = []
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
    worker.join()
    start, end = window["long"]
    during = [t for t in ticks if start < t < end]
    assert end - start > 0.02  # long enough to tell
    assert len(during) > 100, (len(during), end - start)


def test_overrides_and_unknown_overrides():
    di = system("double_integrator")
    log = lbmpc.simulate(di, oracle="none", steps=50, seed=4, mismatch_scale=0)
    assert log["x_true"].shape == (50, 2) and log["figures"]["oracle"] == "none"
    assert log["figures"]["true_parameters"] == [0.0, 0.0]
    assert di.steps == 1500 and di.oracle == "rls"  # the System itself is unchanged
    with pytest.raises(TypeError, match="unknown override 'stepz'"):
        lbmpc.simulate(di, stepz=3)


def random_system(seed, n=3, m=2):
    """A system no example has: a random unstable plant with box limits, designed by the library,
    a random mismatch of 3 % on A and B, noise uniform in W, random references."""
    rng = np.random.default_rng(seed)
    A = np.eye(n) + 0.1 * rng.normal(size=(n, n))
    B = 0.1 * rng.normal(size=(n, m))
    design = {
        "format": "lbmpc-design", "version": 1,
        "model": {"A": A.tolist(), "B": B.tolist()},
        "weights": {"Q": [1.0] * n, "R": [1.0] * m},
        "constraints": {"state": {"lower": [-5.0] * n, "upper": [5.0] * n},
                        "input": {"lower": [-2.0] * m, "upper": [2.0] * m},
                        "disturbance": {"lower": [-0.01] * n, "upper": [0.01] * n}},
        "horizon": 10, "terminal": {"stage": 1, "set": "maximal"},
    }
    mismatch = [{"matrix": "A", "row": int(i), "col": int(j), "scale": 1.03} for i in range(n) for j in range(n)]
    return {
        "format": "lbmpc-system", "version": 1, "name": f"random-{seed}",
        "design": design, "period": 0.05,
        "plant": {"mismatch": mismatch, "process_noise": {"kind": "uniform", "box": "W", "fraction": 0.3}},
        "learning": {"oracle": "rls", "parameters": [
            {"matrix": "L", "row": i, "col": i, "lower": -0.1, "upper": 0.1} for i in range(n)]},
        "references": {"kind": "random", "lower": [-1.0] * n, "upper": [1.0] * n, "every": 40, "seed": seed},
        "initial_state": [0.0] * n, "steps": 400,
    }


def test_a_system_no_example_has_flies_end_to_end(tmp_path):
    spec = random_system(7)
    sys_ = lbmpc.System(spec)
    report = sys_.design_report()
    assert report["invariant"] is True
    for solver in ("auto", "sparse-ipm", "dense-active-set"):
        log = lbmpc.simulate(sys_, solver=solver)
        f = log["figures"]
        assert f["failures"] == 0 and f["input_violations"] == 0 and f["prediction_violations"] == 0, (solver, f)
        assert log["x_true"].shape == (400, 3) and log["u"].shape == (400, 2)
    # no mismatch, noise inside W: the design's guarantee, on the true plant, over seeds
    for seed in range(1, 6):
        f = lbmpc.simulate(sys_, mismatch_scale=0, seed=seed)["figures"]
        assert (f["failures"], f["state_violations"], f["fallbacks"]) == (0, 0, 0), (seed, f)
    # the same system by a problem file: a design the user ran once
    problem_path = tmp_path / "random.problem.json"
    lbmpc.save_problem_file(sys_.problem(), str(problem_path))
    by_file = dict(spec, problem=str(problem_path))
    del by_file["design"]
    by_file["plant"] = {"mismatch": spec["plant"]["mismatch"],
                        "process_noise": {"kind": "uniform", "lower": [-0.003] * 3, "upper": [0.003] * 3}}
    designed = lbmpc.simulate(dict(spec, plant=by_file["plant"]))
    flown = lbmpc.simulate(by_file)
    assert_same_logs(designed, flown)


def test_the_quadrotor_files_fly_the_built_in_flights():
    for scenario in ("hover", "steps"):
        for oracle in ("rls", "none"):
            log = lbmpc.simulate(system("quadrotor_" + scenario), oracle=oracle, steps=400)
            built_in = lbmpc.fly({"scenario": scenario, "oracle": oracle, "steps": 400, "auto_constrained": "calibrate"})
            f = log["figures"]
            assert f["tracking_cost"] == built_in["tracking_cost"], (scenario, oracle)
            assert f["parameter_names"] == built_in["parameter_names"]
            assert (f["failures"], f["state_violations"]) == (built_in["failures"], built_in["state_violations"])
