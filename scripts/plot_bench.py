#!/usr/bin/python3
"""Plots the output of `lbmpc bench`: solve time against horizon, and per-solve time histograms.

Usage: /usr/bin/python3 scripts/plot_bench.py DIR [--deadline-us 25000]

Reads DIR/results.json (per solver and N summaries) and DIR/solves.csv (one row per solve) and writes
  DIR/time_vs_N.png             median solve time vs N (log-log), bars up to p99, fitted slopes
  DIR/solve_time_histogram.png  one row per N of per-solver step histograms of the solve times
Prints one line per solver with at least two horizons, `slope SOLVER SLOPE`, where SLOPE is the
least-squares slope of log(median_us) against log(N) (1 = linear in N). The deadline defaults to
results.json's `deadline_us`, else 25000 us. A missing or malformed input is reported on one line
of stderr (`plot_bench: PATH: what is wrong`) with exit status 1.
"""
import argparse
import csv
import json
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless: no display on CI or the benchmark machine
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import MaxNLocator, NullFormatter, ScalarFormatter  # noqa: E402

DEFAULT_DEADLINE_US = 25000.0
HISTOGRAM_BINS = 40


class InputError(Exception):
    """A problem with one input file; str() is the whole `PATH: what is wrong` message."""


def positive_number(value, what):
    # bool is an int in Python; a true/false where a time belongs is a writer bug, not 1 us.
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or value <= 0:
        raise ValueError(f"{what} must be a positive number, got {value!r}")
    return float(value)


def load_results(path):
    """Returns (header dict, list of summary rows with solver, N, median_us, p99_us)."""
    try:
        with open(path) as f:
            data = json.load(f)
    except OSError as e:
        raise InputError(f"{path}: {e.strerror}")
    except ValueError as e:  # bad JSON, or bytes that are not UTF-8
        raise InputError(f"{path}: invalid JSON: {e}")
    if not isinstance(data, dict) or not isinstance(data.get("results"), list):
        raise InputError(f"{path}: expected an object with a 'results' list")
    if not data["results"]:
        raise InputError(f"{path}: 'results' is empty")
    rows = []
    for i, entry in enumerate(data["results"]):
        try:
            if not isinstance(entry, dict):
                raise ValueError("is not an object")
            missing = [k for k in ("solver", "N", "median_us", "p99_us") if k not in entry]
            if missing:
                raise ValueError(f"missing {', '.join(missing)}")
            rows.append({"solver": str(entry["solver"]),
                         "N": int(positive_number(entry["N"], "N")),
                         "median_us": positive_number(entry["median_us"], "median_us"),
                         "p99_us": positive_number(entry["p99_us"], "p99_us")})
        except ValueError as e:
            raise InputError(f"{path}: results[{i}]: {e}")
    if data.get("deadline_us") is not None:
        try:
            positive_number(data["deadline_us"], "deadline_us")
        except ValueError as e:
            raise InputError(f"{path}: {e}")
    return data, rows


def load_solves(path):
    """Returns {N: {solver: [solve_us, ...]}} from the per-solve CSV."""
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            missing = [c for c in ("solver", "N", "solve_us") if c not in (reader.fieldnames or [])]
            if missing:
                raise InputError(f"{path}: header lacks column(s) {', '.join(missing)}")
            times = {}
            for row in reader:
                try:
                    n, us = int(row["N"]), float(row["solve_us"])
                except (TypeError, ValueError):
                    raise InputError(f"{path}: line {reader.line_num}: bad N or solve_us")
                # A log axis cannot show a zero time; a sub-resolution solve is clamped, not dropped,
                # so the counts stay honest.
                times.setdefault(n, {}).setdefault(row["solver"], []).append(max(us, 1e-3))
    except OSError as e:
        raise InputError(f"{path}: {e.strerror}")
    except (csv.Error, UnicodeDecodeError) as e:
        raise InputError(f"{path}: unreadable CSV: {e}")
    if not times:
        raise InputError(f"{path}: no solve rows")
    return times


def fit_slopes(rows):
    """Least-squares slope of log(median) vs log(N) per solver with >= 2 distinct horizons."""
    slopes = {}
    for solver in dict.fromkeys(r["solver"] for r in rows):
        points = sorted((r["N"], r["median_us"]) for r in rows if r["solver"] == solver)
        if len({n for n, _ in points}) >= 2:
            log_n, log_t = np.log([p[0] for p in points]), np.log([p[1] for p in points])
            slopes[solver] = float(np.polyfit(log_n, log_t, 1)[0])
    return slopes


def deadline_label(deadline_us):
    return f"{deadline_us / 1000:g} ms deadline"


def plot_time_vs_n(data, rows, slopes, deadline_us, colors, out_path):
    fig, ax = plt.subplots(figsize=(8, 5.5))
    for solver in dict.fromkeys(r["solver"] for r in rows):
        points = sorted((r["N"], r["median_us"], r["p99_us"]) for r in rows if r["solver"] == solver)
        ns, medians, p99s = (np.array(col) for col in zip(*points))
        label = solver + (f" (slope {slopes[solver]:.2f})" if solver in slopes else "")
        ax.plot(ns, medians, "o-", color=colors[solver], label=label)
        # Only the upper tail matters against a deadline, so the band runs from median up to p99.
        upper = np.maximum(p99s, medians)
        if len(ns) >= 2:
            ax.fill_between(ns, medians, upper, color=colors[solver], alpha=0.15, linewidth=0)
        else:  # a band over one point is invisible
            ax.errorbar(ns, medians, yerr=[np.zeros_like(medians), upper - medians],
                        fmt="none", ecolor=colors[solver], alpha=0.5, capsize=4)
    ax.axhline(deadline_us, color="red", linestyle="--", label=deadline_label(deadline_us))
    ax.set_xscale("log")
    ax.set_yscale("log")
    # Default log ticks only mark decades; the benchmark's horizons are the interesting x values.
    all_n = sorted({r["N"] for r in rows})
    ax.set_xticks(all_n)
    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("horizon N")
    ax.set_ylabel("solve time per step (us)")
    title = f"scenario {data.get('scenario', '?')}, oracle {data.get('oracle', '?')}: " \
            f"median solve time, band to p99"
    machine = data.get("machine")
    cpu = machine.get("cpu") if isinstance(machine, dict) else None
    ax.set_title(title + (f"\n{cpu}" if cpu else ""), fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=9)
    fig.tight_layout()
    fig.savefig(out_path, dpi=120)
    plt.close(fig)


def plot_histograms(data, times, deadline_us, colors, out_path):
    ns = sorted(times)
    # constrained layout (unlike tight_layout) leaves room for the suptitle and outside legends.
    fig, axes = plt.subplots(len(ns), 1, figsize=(10, 1.2 + 2.4 * len(ns)), squeeze=False,
                             constrained_layout=True)
    for ax, n in zip(axes[:, 0], ns):
        per_solver = times[n]
        everything = np.concatenate([np.asarray(v) for v in per_solver.values()])
        low, high = everything.min(), everything.max()
        if high <= low * 1.01:  # all solves equally fast: widen so the bins have some extent
            low, high = low / 1.1, high * 1.1
        bins = np.geomspace(low, high, HISTOGRAM_BINS + 1)
        for solver, values in per_solver.items():
            ax.hist(values, bins=bins, histtype="step", linewidth=1.5, color=colors[solver],
                    label=solver)
        ax.axvline(deadline_us, color="red", linewidth=1.5, label="deadline")
        ax.set_xscale("log")
        ax.set_title(f"N = {n}", fontsize=10)
        ax.set_ylabel("solves")
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))  # counts, not 12.5 solves
        ax.grid(True, which="both", alpha=0.3)
        # Outside the axes: step outlines fill the whole plot, so no corner is reliably empty.
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    axes[-1, 0].set_xlabel("solve time (us)")
    fig.suptitle(f"per-solve times, scenario {data.get('scenario', '?')}, "
                 f"oracle {data.get('oracle', '?')}, {deadline_label(deadline_us)}", fontsize=11)
    fig.savefig(out_path, dpi=120)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description="Plots the output of `lbmpc bench`.")
    parser.add_argument("dir", help="directory holding results.json and solves.csv")
    parser.add_argument("--deadline-us", type=float, default=None,
                        help="deadline in us (default: results.json's deadline_us, else 25000)")
    args = parser.parse_args()
    if args.deadline_us is not None and not args.deadline_us > 0:
        parser.error("--deadline-us must be positive")  # a log axis cannot place it otherwise
    directory = Path(args.dir)
    try:
        data, rows = load_results(directory / "results.json")
        times = load_solves(directory / "solves.csv")
    except InputError as e:
        print(f"plot_bench: {e}", file=sys.stderr)
        return 1
    deadline_us = next(d for d in (args.deadline_us, data.get("deadline_us"), DEFAULT_DEADLINE_US)
                       if d is not None)

    # One color per solver shared by both figures, in order of first appearance.
    solvers = list(dict.fromkeys([r["solver"] for r in rows]
                                 + [s for n in sorted(times) for s in times[n]]))
    palette = plt.get_cmap("tab10").colors
    colors = {s: palette[i % len(palette)] for i, s in enumerate(solvers)}

    slopes = fit_slopes(rows)
    try:
        plot_time_vs_n(data, rows, slopes, deadline_us, colors, directory / "time_vs_N.png")
        plot_histograms(data, times, deadline_us, colors, directory / "solve_time_histogram.png")
    except OSError as e:  # e.g. a read-only DIR
        print(f"plot_bench: {e.filename or directory}: {e.strerror}", file=sys.stderr)
        return 1
    for solver, slope in slopes.items():
        print(f"slope {solver} {slope:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
