"""lbmpc campaign (docs/campaigns.md): the same table on a real Dask cluster of two workers as on
one local worker, a worker killed mid-campaign, an interrupted campaign resumed, bad specs refused
before any flight, and the flight keys against `lbmpc simulate`'s flags.

Environment (ctest sets it): LBMPC_CLI, the lbmpc binary; PYTHONPATH, the build's package."""
import json
import os
import signal
import re
import subprocess
import sys
import threading
import time

import pandas as pd
import pytest

import lbmpc
from lbmpc import campaign

CLI = os.environ["LBMPC_CLI"]
PYTHON = sys.executable

# 24 short flights (about 0.1 s each): two oracles x three seeds x two thrust efficiencies x two
# disturbance levels, the steps flight cut after the hover and one step.
SMALL = {
    "name": "small",
    "base": {"scenario": "steps", "steps": 280, "N": 5, "solver": "auto"},
    "grid": {"oracle": ["none", "rls"], "seed": {"from": 1, "to": 3}, "thrust_efficiency": [0.85, 0.88],
             "disturbance": [1, 3]},
}
# Longer flights for the kill and interrupt tests, so that work is in flight when it happens.
LONG = {
    "name": "long",
    "base": {"scenario": "random", "steps": 1000, "N": 30, "solver": "sparse-ipm", "oracle": "rls"},
    "grid": {"seed": {"from": 1, "to": 16}},
}


def write_spec(path, spec):
    path.write_text(json.dumps(spec))
    return str(path)


def run_cli(*args, timeout=600):
    return subprocess.run([CLI, "campaign", *args], capture_output=True, text=True, timeout=timeout)


def flight_figures(out):
    """The table without the columns that depend on the machine and the moment."""
    frame = pd.read_csv(os.path.join(out, "table.csv"), keep_default_na=False)
    return frame.drop(columns=[c for c in campaign.table.TIMING_COLUMNS if c in frame])


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """SMALL on one local worker, through the command line as users run it."""
    root = tmp_path_factory.mktemp("reference")
    out = str(root / "out")
    result = run_cli(write_spec(root / "small.json", SMALL), "--out", out, "--workers", "1")
    assert result.returncode == 0, result.stderr
    assert "24 flights" in result.stdout
    return out


def start_cluster(root, workers, env):
    """A dask-scheduler and `workers` dask-worker processes on 127.0.0.1; returns (address, procs)."""
    scheduler_file = str(root / "scheduler.json")
    procs = [subprocess.Popen([PYTHON, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0",
                               "--no-dashboard", "--scheduler-file", scheduler_file],
                              env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)]
    deadline = time.monotonic() + 60
    while not os.path.exists(scheduler_file):
        assert time.monotonic() < deadline, "dask-scheduler did not start"
        time.sleep(0.1)
    time.sleep(0.2)
    with open(scheduler_file) as f:
        address = json.load(f)["address"]
    for i in range(workers):
        procs.append(subprocess.Popen([PYTHON, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1",
                                       "--nworkers", "1", "--no-dashboard", "--name", f"w{i}"],
                                      env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                      start_new_session=True))
    from distributed import Client

    with Client(address, timeout="30s") as client:
        client.wait_for_workers(workers, timeout=60)
    return address, procs


def stop(procs):
    for p in procs:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
        p.wait()


@pytest.fixture
def worker_env():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.path.dirname(os.path.dirname(lbmpc.__file__))
    return env


def test_two_workers_on_a_real_scheduler_give_the_one_worker_table(tmp_path, reference, worker_env):
    address, procs = start_cluster(tmp_path, 2, worker_env)
    try:
        out = str(tmp_path / "out")
        result = run_cli(write_spec(tmp_path / "small.json", SMALL), "--out", out, "--scheduler", address)
        assert result.returncode == 0, result.stderr
    finally:
        stop(procs)
    table = pd.read_csv(os.path.join(out, "table.csv"), keep_default_na=False)
    assert table["worker"].nunique() == 2  # both workers flew
    assert list(table["index"]) == list(range(24))
    pd.testing.assert_frame_equal(flight_figures(out), flight_figures(reference), check_exact=True)
    # The flights are real: learning changes the outcome, and no flight failed.
    assert (table["error"] == "").all()
    assert table.groupby("oracle")["steady_state_altitude_error_m"].median().nunique() == 2
    # table.json holds the same rows, the spec and the build.
    with open(os.path.join(out, "table.json")) as f:
        doc = json.load(f)
    assert doc["spec"] == SMALL and doc["build"]["version"] == lbmpc.__version__
    assert [r["id"] for r in doc["rows"]] == list(table["id"])


def test_a_worker_killed_mid_campaign_loses_no_flight(tmp_path, worker_env):
    address, procs = start_cluster(tmp_path, 2, worker_env)
    killed = threading.Event()

    def kill_first_worker(record):
        if not killed.is_set():
            killed.set()
            os.killpg(procs[1].pid, signal.SIGKILL)

    try:
        result = campaign.run(LONG, tmp_path / "out", scheduler_file=str(tmp_path / "scheduler.json"), plot=False,
                              on_result=kill_first_worker)
    finally:
        stop(procs)
    assert killed.is_set()
    table = result.table
    assert len(table) == 16 and table["id"].is_unique and sorted(table["seed"]) == list(range(1, 17))
    assert (table["error"] == "").all(), table["error"].tolist()
    assert table["worker"].nunique() >= 1
    assert len(os.listdir(tmp_path / "out" / "flights")) == 16


def test_an_interrupted_campaign_resumes_to_the_same_table(tmp_path):
    spec = write_spec(tmp_path / "long.json", LONG)
    whole = str(tmp_path / "whole")
    assert run_cli(spec, "--out", whole, "--workers", "2", "--no-plot", "--quiet").returncode == 0

    out = str(tmp_path / "cut")
    proc = subprocess.Popen([CLI, "campaign", spec, "--out", out, "--workers", "1", "--no-plot", "--quiet"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    flights = os.path.join(out, "flights")
    deadline = time.monotonic() + 300
    while not (os.path.isdir(flights) and len([f for f in os.listdir(flights) if f.endswith(".json")]) >= 3):
        assert proc.poll() is None and time.monotonic() < deadline, proc.stderr.read() if proc.poll() is not None else ""
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "--resume" in err
    done = len([f for f in os.listdir(flights) if f.endswith(".json")])
    assert 3 <= done < 16
    assert not os.path.exists(os.path.join(out, "table.csv"))

    # Without --resume the directory is refused; with it, only the missing flights run.
    refused = run_cli(spec, "--out", out, "--workers", "1")
    assert refused.returncode == 1 and "--resume" in refused.stderr
    resumed = run_cli(spec, "--out", out, "--workers", "2", "--resume", "--no-plot")
    assert resumed.returncode == 0, resumed.stderr
    assert f"({16 - done} run now)" in resumed.stdout
    pd.testing.assert_frame_equal(flight_figures(out), flight_figures(whole), check_exact=True)


def test_summary_groups_and_plots(tmp_path, reference):
    result = run_cli(write_spec(tmp_path / "small.json", SMALL), "--out", reference, "--resume",
                     "--group-by", "oracle,disturbance", "--baseline", "oracle=none")
    assert result.returncode == 0, result.stderr
    assert "(0 run now)" in result.stdout
    summary = pd.read_csv(os.path.join(reference, "summary.csv"))
    assert len(summary) == 4 and (summary["flights"] == 6).all()
    table = pd.read_csv(os.path.join(reference, "table.csv"), keep_default_na=False)
    rls = table[(table["oracle"] == "rls") & (table["disturbance"] == 3)]["tracking_cost"]
    row = summary[(summary["oracle"] == "rls") & (summary["disturbance"] == 3)].iloc[0]
    assert row["tracking_cost_median"] == pytest.approx(rls.median(), rel=1e-12)
    # The baseline ratio: each flight against the flight without learning, same seed, efficiency, disturbance.
    flight = table[(table["oracle"] == "rls") & (table["seed"] == 2) & (table["thrust_efficiency"] == 0.85)
                   & (table["disturbance"] == 1)].iloc[0]
    base = table[(table["oracle"] == "none") & (table["seed"] == 2) & (table["thrust_efficiency"] == 0.85)
                 & (table["disturbance"] == 1)].iloc[0]
    assert flight["tracking_cost_vs_baseline"] == pytest.approx(flight["tracking_cost"] / base["tracking_cost"], rel=1e-12)
    assert (table[table["oracle"] == "none"]["tracking_cost_vs_baseline"] == 1).all()
    assert row["flights_better_than_baseline"] == int((table[(table["oracle"] == "rls") & (table["disturbance"] == 3)]
                                                        ["tracking_cost_vs_baseline"] < 1).sum())
    assert "tracking_cost_vs_baseline_median" in result.stdout
    for name in ("campaign_distributions.png", "campaign_disturbance.png", "campaign_solve_time.png"):
        assert os.path.getsize(os.path.join(reference, name)) > 10000


BAD_SPECS = [
    ({**SMALL, "grid": {**SMALL["grid"], "mas": [1.0]}}, "grid.mas: unknown axis"),
    ({**SMALL, "grid": {"seed": []}}, "grid.seed: empty list"),
    ({**SMALL, "grid": {"seed": {"from": 3, "to": 1}}}, "grid.seed: empty range"),
    ({**SMALL, "grid": {"thrust_efficiency": [0.9, -1]}}, "grid.thrust_efficiency[1]: must be > 0"),
    ({**SMALL, "grid": {"solver": ["auto", "qpoases"]}}, "grid.solver[1]: expected sparse-ipm"),
    ({**SMALL, "grid": {"seed": [1, 1]}}, "grid.seed[1]: 1 appears twice"),
    ({**SMALL, "grid": {"N": [5, 2.5]}}, "grid.N[1]: expected an integer"),
    ({**SMALL, "base": {"scenario": "compare"}}, "base.scenario: expected hover, steps or random"),
    ({**SMALL, "base": {"precision": "half"}}, "base.precision"),
    ({**SMALL, "flights": [{"oracle": "ekf"}]}, "flights[0].oracle: also a grid axis"),
    ({"flights": [{"seed": 1}, {"sead": 2}]}, "flights[1].sead: unknown key"),
    ({"flights": []}, "flights: empty list"),
    ({"name": "x"}, "grid: no axes and no flights"),
    ({**SMALL, "grids": {}}, "spec.grids: unknown key"),
    ({**SMALL, "group_by": ["mass"]}, "group_by: 'mass' is not an axis"),
    ({**SMALL, "baseline": {"oracle": "ekf"}}, 'baseline: no flight has oracle = "ekf"'),
    ({**SMALL, "baseline": {"mass": 1.3}}, "baseline: 'mass' is not an axis"),
]


@pytest.mark.parametrize("spec,message", BAD_SPECS, ids=[m for _, m in BAD_SPECS])
def test_bad_specs_fail_at_once_naming_the_field(tmp_path, spec, message):
    out = tmp_path / "out"
    result = run_cli(write_spec(tmp_path / "bad.json", spec), "--out", str(out), timeout=60)
    assert result.returncode == 1
    assert message in result.stderr and result.stderr.count("\n") == 1, result.stderr
    assert not out.exists()  # nothing ran, nothing was written


def test_bad_files_options_and_addresses_fail_naming_them(tmp_path):
    spec = write_spec(tmp_path / "small.json", SMALL)
    (tmp_path / "broken.json").write_text('{"grid": {"seed": [1, 2]')
    cases = [
        ([str(tmp_path / "broken.json"), "--out", str(tmp_path / "o1")], "broken.json: invalid JSON"),
        ([str(tmp_path / "missing.json"), "--out", str(tmp_path / "o2")], "missing.json: cannot read"),
        ([spec, "--out", str(tmp_path / "o3"), "--group-by", "mass"], "--group-by: 'mass' is not an axis"),
        ([spec, "--out", str(tmp_path / "o4"), "--workers", "0"], "--workers: must be a positive integer"),
        ([spec, "--out", str(tmp_path / "o5"), "--scheduler", "tcp://127.0.0.1:9"], "--scheduler tcp://127.0.0.1:9: unreachable"),
        ([spec, "--out", str(tmp_path / "o6"), "--scheduler-file", str(tmp_path / "none.json")],
         "none.json: no scheduler address"),
        ([spec, "--out", str(tmp_path / "o7"), "--scheduler", "tcp://127.0.0.1:9", "--workers", "2"],
         "--workers: only for the local cluster"),
        ([spec, "--out", str(tmp_path / "o8"), "--bogus"], "unrecognized arguments: --bogus"),
        ([spec, "--out", str(tmp_path / "o10"), "--baseline", "oracle"], "--baseline: expected AXIS=VALUE"),
    ]
    for args, message in cases:
        result = run_cli(*args, timeout=60)
        assert result.returncode == 1 and message in result.stderr and result.stderr.count("\n") == 1, (args, result.stderr)
        assert not os.path.exists(args[2])
    # A different spec in a directory that holds a campaign.
    out = str(tmp_path / "o9")
    assert run_cli(write_spec(tmp_path / "one.json", {"flights": [{"steps": 220}]}), "--out", out).returncode == 0
    other = run_cli(write_spec(tmp_path / "two.json", {"flights": [{"steps": 230}]}), "--out", out, "--resume")
    assert other.returncode == 1 and "holds a different campaign" in other.stderr


def test_flight_keys_are_lbmpc_simulate_flags(tmp_path):
    """lbmpc.fly against the CLI's own flags: the same figures, bit for bit."""
    flight = {"scenario": "steps", "steps": 300, "seed": 4, "thrust_efficiency": 0.86, "mass": 1.35,
              "drag": 0.2, "oracle": "ekf", "solver": "dense-active-set", "N": 8, "ground_effect_radius": 0.25,
              "disturbance": 2.5, "measurement_noise": 0.5}
    figures = lbmpc.fly(flight)
    out = tmp_path / "sim"
    cli = subprocess.run([CLI, "simulate", "--scenario", "steps", "--steps", "300", "--seed", "4",
                          "--thrust-efficiency", "0.86", "--mass", "1.35", "--drag", "0.2", "--oracle", "ekf",
                          "--solver", "dense-active-set", "--N", "8", "--ground-effect-radius", "0.25",
                          "--disturbance", "2.5", "--measurement-noise", "0.5", "--out", str(out), "--no-plot",
                          "--json"], capture_output=True, text=True)
    assert cli.returncode == 0, cli.stderr

    def untimed(figures):
        return {k: v for k, v in figures.items() if k not in ("solve_us", "deadline_misses", "csv")}

    simulated = untimed(json.loads(cli.stdout)["flights"][0])
    assert untimed(figures) == simulated
    assert simulated["solver"] == "dense-active-set" and simulated["oracle"] == "ekf" and simulated["N"] == 8
    # Each plant key takes effect: changing it changes the flight.
    for key, value in (("mass", 1.3), ("ground_effect_radius", 0), ("disturbance", 1), ("measurement_noise", 1)):
        assert untimed(lbmpc.fly({**flight, key: value})) != simulated, key
    # No noise at all is the same flight as zero disturbance and zero measurement noise.

    # auto's Riccati switches are flight keys too: the same loop, within rounding
    batched, one_by_one = (lbmpc.fly({"scenario": "steps", "steps": 250, "batch_start": b, "solver": "auto"})
                           for b in (True, False))
    assert one_by_one["failures"] == 0 and batched["failures"] == 0
    assert abs(batched["tracking_cost"] - one_by_one["tracking_cost"]) <= 1e-6 * (1 + abs(batched["tracking_cost"]))

    quiet = untimed(lbmpc.fly({"steps": 250, "noise": False}))
    assert untimed(lbmpc.fly({"steps": 250, "disturbance": 0, "measurement_noise": 0})) == quiet
    assert untimed(lbmpc.fly({"steps": 250, "disturbance": 0})) != quiet
    # The random scenario's targets follow reference_seed.
    a, b = (lbmpc.fly({"scenario": "random", "steps": 400, "reference_seed": s}) for s in (1, 2))
    assert a["segment_end_error_m"] != b["segment_end_error_m"]
    with pytest.raises(ValueError, match=r"flight\.mass: must be > 0"):
        lbmpc.fly({"mass": 0})


def test_the_example_campaign_is_a_valid_spec():
    path = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "campaigns", "learning.json")
    example = campaign.load(path)
    assert len(example.flights) == 3 * 3 * 3 * 100
    assert example.axes == ["oracle", "disturbance", "thrust_efficiency", "seed"]
    assert example.group_by == ["oracle", "thrust_efficiency"]
    assert len(set(example.ids)) == len(example.ids)


def test_a_failing_flight_is_tried_twice_then_recorded_with_its_error(tmp_path, monkeypatch):
    import flaky_tasks

    spec = {"base": {"steps": 220}, "grid": {"seed": [1, 2, 3, 4]}}

    def attempts(name):
        folder = tmp_path / name
        return {int(f): len(open(folder / f).readlines()) for f in os.listdir(folder)}

    def errors(result):
        return dict(zip(result.table["seed"], result.table["error"]))

    for name in ("raise", "once", "die"):
        (tmp_path / name).mkdir()

    monkeypatch.setenv("LBMPC_TEST_ATTEMPTS", str(tmp_path / "raise"))
    result = campaign.run(spec, tmp_path / "out-raise", workers=2, plot=False, task=flaky_tasks.raise_on_seed_2)
    assert errors(result) == {1: "", 2: "RuntimeError: seed 2 always fails", 3: "", 4: ""}
    assert attempts("raise") == {1: 1, 2: 2, 3: 1, 4: 1}
    assert pd.isna(result.table.loc[result.table["seed"] == 2, "tracking_cost"]).all()
    assert result.summary["errors"].sum() == 1
    # The failed flight is a result: --resume does not fly it again.
    again = campaign.run(spec, tmp_path / "out-raise", resume=True, plot=False, task=flaky_tasks.raise_on_seed_2)
    assert again.flights_run == 0 and attempts("raise")[2] == 2

    monkeypatch.setenv("LBMPC_TEST_ATTEMPTS", str(tmp_path / "once"))
    result = campaign.run(spec, tmp_path / "out-once", workers=2, plot=False, task=flaky_tasks.raise_on_first_attempt)
    assert set(errors(result).values()) == {""} and attempts("once") == {1: 2, 2: 2, 3: 2, 4: 2}

    monkeypatch.setenv("LBMPC_TEST_ATTEMPTS", str(tmp_path / "die"))
    result = campaign.run(spec, tmp_path / "out-die", workers=2, plot=False, task=flaky_tasks.kill_worker_on_seed_3)
    assert errors(result)[3].startswith("KilledWorker") and [errors(result)[s] for s in (1, 2, 4)] == ["", "", ""]
    assert attempts("die")[3] == 2


SYSTEMS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "examples", "systems")


def test_a_system_campaign_flies_the_files_with_their_axes(tmp_path):
    # The spec in another directory: its relative system paths are relative to the spec's own.
    spec_dir = tmp_path / "specs"
    spec_dir.mkdir()
    relative = os.path.relpath(os.path.join(SYSTEMS, "double_integrator.system.json"), spec_dir)
    spec = {"name": "systems", "base": {"system": relative, "steps": 300, "solver": "auto"},
            "grid": {"oracle": ["none", "rls"], "mismatch_scale": [0, 1], "seed": {"from": 1, "to": 2}},
            "group_by": ["oracle", "mismatch_scale"], "baseline": {"oracle": "none"}}
    out = str(tmp_path / "out")
    result = run_cli(write_spec(spec_dir / "systems.json", spec), "--out", out, "--workers", "1", "--no-plot")
    assert result.returncode == 0, result.stderr
    frame = pd.read_csv(os.path.join(out, "table.csv"))
    assert len(frame) == 8 and (frame["failures"] == 0).all() and (frame["state_violations"] == 0).all()
    # each row is the file's flight with its axes, as lbmpc.fly flies it
    for _, r in frame.iterrows():
        direct = lbmpc.fly({"system": os.path.join(SYSTEMS, "double_integrator.system.json"), "steps": 300,
                            "solver": "auto", "oracle": r["oracle"], "mismatch_scale": float(r["mismatch_scale"]),
                            "seed": int(r["seed"])})
        assert r["tracking_cost"] == pytest.approx(direct["tracking_cost"], rel=1e-12)
        assert r["final_parameter_error"] == pytest.approx(direct["final_parameter_error"], rel=1e-12)
    learned = frame[(frame["oracle"] == "rls") & (frame["mismatch_scale"] == 1)]
    assert (learned["settled_tracking_cost_vs_baseline"] < 0.5).all()  # learning removes the steady-state error
    assert "settled_tracking_cost_vs_baseline_median" in pd.read_csv(os.path.join(out, "summary.csv"))


@pytest.mark.parametrize("spec, message", [
    ({"base": {"system": "no_such.system.json"}, "grid": {"seed": [1, 2]}}, "base.system: .*no_such.system.json: cannot open"),
    ({"base": {"system": os.path.join(SYSTEMS, "building.system.json"), "mass": 1.2}, "grid": {"seed": [1, 2]}},
     "base.mass: a key of the built-in quadrotor's flights"),
    ({"base": {"system": os.path.join(SYSTEMS, "building.system.json")}, "grid": {"mismatch_scale": [1, -1]}},
     r"grid.mismatch_scale\[1\]: must be >= 0"),
    ({"grid": {"schedule_scale": [1, 2]}}, "grid.schedule_scale\\[0\\]: a key of system flights"),
])
def test_bad_system_specs_fail_at_once_naming_the_field(tmp_path, spec, message):
    result = run_cli(write_spec(tmp_path / "spec.json", spec), "--out", str(tmp_path / "out"))
    assert result.returncode == 1
    assert re.search(message, result.stderr), result.stderr
    assert not os.path.exists(tmp_path / "out")


def test_the_example_system_campaigns_are_valid_specs():
    folder = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "campaigns")
    systems = campaign.load(os.path.join(folder, "systems_learning.json"))
    assert len(systems.flights) == 4 * 3 * 20
    assert all(os.path.isabs(f["system"]) and os.path.exists(f["system"]) for f in systems.flights)
    building = campaign.load(os.path.join(folder, "building_cold_snap.json"))
    assert len(building.flights) == 3 * 3 * 10
