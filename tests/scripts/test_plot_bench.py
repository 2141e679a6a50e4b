"""scripts/plot_bench.py on synthetic `lbmpc bench` output: both PNGs written, slopes of log(median)
vs log(N) recovered, and one-line errors (exit 1) on malformed or missing inputs.
Run as: /usr/bin/python3 -m pytest -q -p no:cacheprovider tests/scripts"""
import json
import re
import subprocess
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "plot_bench.py"
PYTHON = "/usr/bin/python3"  # Debian's, which has numpy and matplotlib
HORIZONS = [5, 10, 30]
# Solver "a" scales exactly linearly in N, "b" exactly cubically.
MEDIAN_US = {"a": lambda n: 10.0 * n, "b": lambda n: 0.05 * n ** 3}
STEPS = 101  # odd, so the middle solve is the median
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def solve_times(median_us):
    # Log-uniform spread from 0.8x to 1.25x the median; the middle one (k = 50) is exactly 1x.
    return [median_us * 0.8 * 1.5625 ** (k / (STEPS - 1)) for k in range(STEPS)]


def write_bench_dir(directory):
    results, lines = [], ["solver,N,step,iterations,solve_us,status,u0_0,u0_1,u0_2"]
    for solver, median in MEDIAN_US.items():
        for n in HORIZONS:
            times = solve_times(median(n))
            results.append({"solver": solver, "N": n, "steps": STEPS, "median_us": median(n),
                            "mean_us": sum(times) / STEPS, "p99_us": sorted(times)[99],
                            "max_us": max(times), "mean_iterations": 6.0, "max_iterations": 6,
                            "failures": 0, "max_u0_difference": 0.0})
            lines += [f"{solver},{n},{step},6,{t:.3f},solved,0.1,-0.2,9.81"
                      for step, t in enumerate(times)]
    (directory / "results.json").write_text(json.dumps({
        "scenario": "steps", "oracle": "constant", "steps": STEPS, "deadline_us": 25000,
        "build": {"compiler": "GNU 12.2.0", "flags": "-O3", "build_type": "Release"},
        "machine": {"cpu": "test cpu", "logical_cores": 2, "os": "Linux"},
        "max_u0_difference": 0.0, "results": results,
        "skipped": [{"solver": "b", "N": 240, "reason": "median above 50000 us at N = 120"}]}))
    (directory / "solves.csv").write_text("\n".join(lines) + "\n")


def run_script(directory, *args):
    return subprocess.run([PYTHON, str(SCRIPT), str(directory), *args],
                          capture_output=True, text=True, timeout=120)


def test_writes_both_plots_and_prints_slopes(tmp_path):
    write_bench_dir(tmp_path)
    proc = run_script(tmp_path)
    assert proc.returncode == 0, proc.stderr
    for name in ("time_vs_N.png", "solve_time_histogram.png"):
        png = (tmp_path / name).read_bytes()
        assert png.startswith(PNG_SIGNATURE), name
        assert len(png) > 10_000, f"{name} is only {len(png)} bytes"
    slopes = dict(re.findall(r"^slope (\S+) (\S+)$", proc.stdout, re.MULTILINE))
    assert set(slopes) == {"a", "b"}, proc.stdout
    assert float(slopes["a"]) == pytest.approx(1.0, abs=0.01)
    assert float(slopes["b"]) == pytest.approx(3.0, abs=0.01)


@pytest.mark.parametrize("content", [
    "{not json",
    json.dumps({"scenario": "steps"}),  # no results list
    json.dumps({"results": [{"solver": "a", "N": 5, "median_us": "fast", "p99_us": 1.0}]}),
])
def test_malformed_results_json_is_a_one_line_error(tmp_path, content):
    write_bench_dir(tmp_path)
    (tmp_path / "results.json").write_text(content)
    proc = run_script(tmp_path)
    assert proc.returncode == 1
    assert proc.stderr.startswith("plot_bench:"), proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert "results.json" in proc.stderr
    assert not (tmp_path / "time_vs_N.png").exists()


def test_missing_solves_csv_is_an_error(tmp_path):
    write_bench_dir(tmp_path)
    (tmp_path / "solves.csv").unlink()
    proc = run_script(tmp_path)
    assert proc.returncode == 1
    assert proc.stderr.startswith("plot_bench:"), proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert "solves.csv" in proc.stderr
