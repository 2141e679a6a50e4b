"""`lbmpc simulate` and `lbmpc plot` as a user runs them (docs/simulation.md): the learning and
flight checks of the closed-loop issue, on the CLI's own output files. Run by ctest with LBMPC_CLI."""
import csv
import json
import os
import subprocess

import pytest

CLI = os.environ.get("LBMPC_CLI", "lbmpc")


def run(*args, check=True):
    proc = subprocess.run([CLI, *args], capture_output=True, text=True, timeout=300)
    if check and proc.returncode != 0:
        raise AssertionError(f"{args} exited {proc.returncode}: {proc.stderr}")
    return proc


def simulate(out, *args):
    run("simulate", "--out", str(out), *args)
    summary = json.load(open(out / "summary.json"))
    return summary, summary["flights"]


def test_hover_learning_halves_the_steady_state_altitude_error(tmp_path):
    _, [unlearned] = simulate(tmp_path / "none", "--scenario", "hover", "--oracle", "none", "--no-plot")
    _, [learned] = simulate(tmp_path / "rls", "--scenario", "hover", "--oracle", "rls", "--no-plot")
    assert unlearned["steady_state_altitude_error_m"] > 0.05
    assert learned["steady_state_altitude_error_m"] <= 0.5 * unlearned["steady_state_altitude_error_m"]
    assert learned["tracking_cost"] < unlearned["tracking_cost"]
    for flight in (unlearned, learned):
        assert flight["failures"] == 0 and flight["state_violations"] == 0 and flight["input_violations"] == 0


def test_steps_writes_the_log_and_the_plots_and_reaches_every_step(tmp_path):
    out = tmp_path / "steps"
    summary, [flight] = simulate(out, "--scenario", "steps")
    for png in ("position.png", "solve_times.png", "parameters.png"):
        assert (out / png).stat().st_size > 10000, png
    rows = list(csv.DictReader(open(out / flight["csv"])))
    assert len(rows) == flight["steps"] == 1800
    assert {"x_y", "ref_y", "u_roll_cmd", "solve_us", "status", "p_M_9_2"} <= set(rows[0])
    assert all(r["status"] == "solved" for r in rows)
    assert flight["failures"] == 0 and flight["state_violations"] == 0 and flight["prediction_violations"] == 0
    assert flight["segments_reached"] == 20
    assert max(flight["segment_min_error_m"]) <= 0.05
    # The log's own positions agree with the summary.
    starts = summary["segment_starts"][1:] + [len(rows)]
    for begin, end in zip(starts[:-1], starts[1:]):
        closest = min(abs(float(r["x_y"]) - float(r["ref_y"])) for r in rows[begin:end])
        assert closest <= 0.05


def test_compare_flies_each_solver_and_plots_their_difference(tmp_path):
    out = tmp_path / "compare"
    _, flights = simulate(out, "--scenario", "compare", "--steps", "300", "--solvers", "all")
    assert [f["solver"] for f in flights] == ["sparse-ipm", "dense-active-set", "auto"]
    assert (out / "differences.png").stat().st_size > 10000
    assert all(f["max_position_difference_m"] < 1e-3 for f in flights[1:])
    # lbmpc plot redraws them from the directory alone.
    (out / "differences.png").unlink()
    run("plot", str(out))
    assert (out / "differences.png").exists()


def test_the_same_seed_gives_the_same_log(tmp_path):
    # the interior point: auto's calibration picks its hand-over solver by timing, so a step handed
    # over may take the other solver in another run (answers equal to 1e-9, not bit for bit)
    for d, seed in (("a", "5"), ("b", "5"), ("c", "6")):
        simulate(tmp_path / d, "--solver", "sparse-ipm", "--steps", "100", "--seed", seed, "--no-plot")

    def positions(d):
        return [(r["x_x"], r["x_y"], r["x_z"]) for r in csv.DictReader(open(d / "log_sparse-ipm.csv"))]

    assert positions(tmp_path / "a") == positions(tmp_path / "b")
    assert positions(tmp_path / "a") != positions(tmp_path / "c")


@pytest.mark.parametrize("args,field", [
    (["--oracle", "magic"], "--oracle"),
    (["--scenario", "loop"], "--scenario"),
    (["--thrust-efficiency", "nan"], "--thrust-efficiency"),
    (["--N", "0"], "--N"),
    (["--solvers", "sparse-ipm,sparse-ipm", "--scenario", "compare"], "--solvers"),
    (["--rls-forgetting", "2"], "forgetting_factor"),
    (["--estimator", "magic"], "--estimator"),
    (["--mass", "0"], "--mass"),
    (["--disturbance", "-1"], "--disturbance"),
    (["--measurement-noise", "inf"], "--measurement-noise"),
    (["--ground-effect-radius", "-0.1"], "--ground-effect-radius"),
    (["--reference-seed", "x"], "--reference-seed"),
])
def test_bad_options_name_the_field(tmp_path, args, field):
    proc = run("simulate", "--out", str(tmp_path / "x"), "--no-plot", *args, check=False)
    assert proc.returncode == 1
    assert field in proc.stderr and proc.stderr.count("\n") == 1, proc.stderr


def test_plot_without_a_simulation_directory_is_bad_input(tmp_path):
    proc = run("plot", str(tmp_path), check=False)
    assert proc.returncode == 1 and "summary.json" in proc.stderr


def test_random_flies_to_targets_drawn_from_the_reference_seed(tmp_path):
    def targets(d):
        rows = list(csv.DictReader(open(d / "log_sparse-ipm.csv")))
        return [tuple(float(rows[k][f"ref_{a}"]) for a in "xyz") for k in (0, 200, 280, 360, 440)]

    summaries, flights = {}, {}
    for d, seed in (("a", "1"), ("b", "1"), ("c", "2")):
        summaries[d], [flights[d]] = simulate(tmp_path / d, "--scenario", "random", "--solver", "sparse-ipm",
                                              "--steps", "520", "--reference-seed", seed, "--no-plot")
    assert summaries["c"]["reference_seed"] == 2
    assert targets(tmp_path / "a") == targets(tmp_path / "b") != targets(tmp_path / "c")
    # The hover target, then four random ones (520 = 200 + 4 x 80); in each segment the vehicle
    # comes much closer to the new target (x, y, z together) than where the segment started.
    path = targets(tmp_path / "a")
    jumps = [sum((p - q) ** 2 for p, q in zip(a, b)) ** 0.5 for a, b in zip(path, path[1:])]
    flight = flights["a"]
    assert len(flight["segment_min_error_m"]) == 4 and flight["failures"] == 0
    for jump, closest in zip(jumps, flight["segment_min_error_m"]):
        assert jump > 0.3 and closest < 0.5 * jump, (jump, closest)
