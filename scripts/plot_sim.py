#!/usr/bin/env python3
"""Plots of an `lbmpc simulate` output directory (docs/simulation.md).

Reads DIR/summary.json and the log_<solver>.csv files it lists, and writes into DIR:
  position.png     x, y, z of every flight with the reference, over time
  differences.png  position difference of each flight against the first (compare, >= 2 flights)
  solve_times.png  solve-time histogram per flight with the deadline (the paper's 25 ms)
  parameters.png   learned parameters over time with their bounds; M_9_2 against its true value
A `simulate --system` directory (summary.json "kind": "system", docs/systems.md) gets instead:
  states.png       every state with its reference and the state box X, over time
  inputs.png       every input with the input box U
  solve_times.png  as above
  parameters.png   learned parameters with their bounds and, for linear plants, their true values
Usage: python3 plot_sim.py DIR   (Debian's /usr/bin/python3 with python3-matplotlib)
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_log(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise ValueError(f"{path}: no rows")
    columns = {}
    for key in rows[0]:
        values = [r[key] for r in rows]
        try:
            columns[key] = [float(v) for v in values]
        except ValueError:
            columns[key] = values
    return columns


def plot_solve_times(out, logs, labels, deadline):
    fig, axes = plt.subplots(len(logs), 1, figsize=(9, 3 * len(logs)), squeeze=False)
    for axis, log, label in zip(axes[:, 0], logs, labels):
        times = [t / 1000.0 for t in log["solve_us"]]
        axis.hist(times, bins=60, color="tab:blue")
        axis.axvline(deadline / 1000.0, color="red", linestyle="--", label=f"deadline {deadline / 1000:g} ms")
        axis.set_yscale("log")
        axis.set_xlabel("solve time (ms)")
        axis.set_ylabel("solves")
        axis.set_title(label)
        axis.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "solve_times.png"), dpi=110)
    plt.close(fig)
    return "solve_times.png"


def plot_signals(out, file, title, logs, labels, prefix, names, box, reference=False):
    """One subplot per signal over time, the box's finite bounds dotted."""
    cols = min(3, len(names))
    rows = (len(names) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4 * cols, 2.4 * rows), squeeze=False, sharex=True)
    hours = logs[0]["time"][-1] > 7200  # a building's days read better in hours
    unit, scale = ("h", 1 / 3600.0) if hours else ("s", 1.0)
    for i, name in enumerate(names):
        axis = axes[i // cols][i % cols]
        for log, label in zip(logs, labels):
            axis.plot([t * scale for t in log["time"]], log[prefix + name], linewidth=1, label=label)
        if reference:
            axis.plot([t * scale for t in logs[0]["time"]], logs[0]["ref_" + name], "k--", linewidth=0.8, label="reference")
        for bound in (box["lower"][i], box["upper"][i]):
            if bound is not None:
                axis.axhline(bound, color="gray", linestyle=":", linewidth=0.8)
        axis.set_title(name, fontsize=9)
        axis.tick_params(labelsize=7)
        axis.grid(True, alpha=0.3)
    for j in range(len(names), rows * cols):
        axes[j // cols][j % cols].axis("off")
    axes[0][0].legend(fontsize=6)
    for axis in axes[-1]:
        axis.set_xlabel(f"time ({unit})", fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(os.path.join(out, file), dpi=110)
    plt.close(fig)
    return file


def plot_system(summary, out, logs, labels, deadline):
    flights = summary["flights"]
    name = summary.get("system") or summary.get("file", "system")
    written = [
        plot_signals(out, "states.png", f"{name}: states, references (dashed) and the box X (dotted), N = {summary['N']}",
                     logs, labels, "x_", summary["state_names"], summary["state_box"], reference=True),
        plot_signals(out, "inputs.png", f"{name}: inputs and the box U (dotted)", logs, labels, "u_",
                     summary["input_names"], summary["input_box"]),
        plot_solve_times(out, logs, labels, deadline),
    ]
    names = flights[0]["parameter_names"]
    if names:
        cols = min(4, len(names))
        rows = (len(names) + cols - 1) // cols
        fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.2 * rows), squeeze=False, sharex=True)
        truth = flights[0].get("true_parameters")
        for i, pname in enumerate(names):
            axis = axes[i // cols][i % cols]
            for log, label in zip(logs, labels):
                axis.plot(log["time"], log["p_" + pname], linewidth=1, label=label)
            axis.axhline(flights[0]["parameter_lower"][i], color="gray", linestyle=":", linewidth=0.8)
            axis.axhline(flights[0]["parameter_upper"][i], color="gray", linestyle=":", linewidth=0.8)
            if truth:
                axis.axhline(truth[i], color="red", linestyle="--", linewidth=0.8, label="true (mismatch)")
            axis.set_title(pname, fontsize=9)
            axis.tick_params(labelsize=7)
        for j in range(len(names), rows * cols):
            axes[j // cols][j % cols].axis("off")
        axes[0][0].legend(fontsize=6)
        fig.suptitle("learned parameters (dotted: bounds)")
        fig.tight_layout()
        fig.savefig(os.path.join(out, "parameters.png"), dpi=110)
        plt.close(fig)
        written.append("parameters.png")
    print("wrote " + ", ".join(os.path.join(out, w) for w in written))
    return 0


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 1
    out = argv[1]
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    flights = summary["flights"]
    logs = [read_log(os.path.join(out, fl["csv"])) for fl in flights]
    labels = [f'{fl["solver"]} ({fl["oracle"]})' for fl in flights]
    deadline = float(summary.get("deadline_us", 25000))
    if summary.get("kind") == "system":
        return plot_system(summary, out, logs, labels, deadline)
    written = []

    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    for axis, name in zip(axes, ["x", "y", "z"]):
        for log, label in zip(logs, labels):
            axis.plot(log["time"], log["x_" + name], label=label, linewidth=1)
        axis.plot(logs[0]["time"], logs[0]["ref_" + name], "k--", linewidth=0.8, label="reference")
        axis.set_ylabel(f"{name} (m)")
        axis.grid(True, alpha=0.3)
    axes[2].invert_yaxis()  # north-east-down: up is negative z
    axes[0].legend(fontsize=8, loc="upper right")
    axes[0].set_title(f'{summary["scenario"]}: position and reference (N = {summary["N"]})')
    axes[2].set_xlabel("time (s)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "position.png"), dpi=110)
    plt.close(fig)
    written.append("position.png")

    if len(logs) > 1:
        fig, axis = plt.subplots(figsize=(9, 4))
        base = logs[0]
        for log, label in zip(logs[1:], labels[1:]):
            diff = [((a - b) ** 2 + (c - d) ** 2 + (e - g) ** 2) ** 0.5
                    for a, b, c, d, e, g in zip(log["x_x"], base["x_x"], log["x_y"], base["x_y"], log["x_z"], base["x_z"])]
            axis.plot(log["time"], diff, label=f"{label} vs {labels[0]}")
        axis.set_xlabel("time (s)")
        axis.set_ylabel("position difference (m)")
        axis.set_title("trajectory difference between solvers")
        axis.grid(True, alpha=0.3)
        axis.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "differences.png"), dpi=110)
        plt.close(fig)
        written.append("differences.png")

    written.append(plot_solve_times(out, logs, labels, deadline))

    names = flights[0]["parameter_names"]
    if names:
        cols = 4
        rows = (len(names) + cols - 1) // cols
        fig, axes = plt.subplots(rows, cols, figsize=(12, 2.2 * rows), squeeze=False, sharex=True)
        for i, name in enumerate(names):
            axis = axes[i // cols][i % cols]
            for log, label in zip(logs, labels):
                axis.plot(log["time"], log["p_" + name], linewidth=1, label=label)
            axis.axhline(flights[0]["parameter_lower"][i], color="gray", linestyle=":", linewidth=0.8)
            axis.axhline(flights[0]["parameter_upper"][i], color="gray", linestyle=":", linewidth=0.8)
            if name == "M_9_2":
                axis.axhline(flights[0]["true_thrust_correction"], color="red", linestyle="--", linewidth=0.8,
                             label="true (thrust, at the reference)")
                axis.legend(fontsize=6)
            axis.set_title(name, fontsize=9)
            axis.tick_params(labelsize=7)
        slots = list(range(len(names), rows * cols))
        if "model_B_9_2" in summary and "M_9_2" in names and "t_9" in names and slots:
            # The hover thrust of the learned model, 0 = (B + M)(9,2) T + (s + t)(9), against the
            # true vehicle's: M_9_2 and t_9 are nearly collinear at hover, their combination is not.
            axis = axes[slots[0] // cols][slots[0] % cols]
            b, s9 = summary["model_B_9_2"], summary["model_s_9"]
            for log, label in zip(logs, labels):
                thrust = [-(s9 + t) / (b + m) for m, t in zip(log["p_M_9_2"], log["p_t_9"])]
                axis.plot(log["time"], thrust, linewidth=1, label=label)
            axis.axhline(flights[0]["true_hover_thrust_N"], color="red", linestyle="--", linewidth=0.8,
                         label="true (level hover at the reference)")
            axis.set_title("hover thrust of the learned model (N)", fontsize=9)
            axis.tick_params(labelsize=7)
            axis.legend(fontsize=6)
            slots = slots[1:]
        for j in slots:
            axes[j // cols][j % cols].axis("off")
        fig.suptitle("learned parameters (dotted: bounds)")
        fig.tight_layout()
        fig.savefig(os.path.join(out, "parameters.png"), dpi=110)
        plt.close(fig)
        written.append("parameters.png")

    print("wrote " + ", ".join(os.path.join(out, w) for w in written))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
