"""The campaign's table (a row per flight), its summary grouped by axes, and their files."""
import json
import math
import os

import pandas as pd

# Columns that depend on the machine and the moment, not on the flight: left out when two runs of
# a spec are compared (the rest are equal bit for bit, docs/campaigns.md).
TIMING_COLUMNS = ["solve_us_median", "solve_us_mean", "solve_us_p99", "solve_us_max", "deadline_misses",
                  "wall_s", "worker"]

# The flight's figures (lbmpc.fly) copied into the table under their own names.
# A system flight (docs/systems.md) has the generic ones and its own (settled tracking cost, the
# learned entries' final error); the quadrotor's have the altitude and thrust figures.
FIGURES = ["failures", "fallbacks", "softened_steps", "max_slack", "input_violations", "state_violations",
           "max_state_violation", "prediction_violations", "tracking_cost", "settled_tracking_cost",
           "final_parameter_error", "disturbed_steps", "steady_state_altitude_error_m", "max_altitude_deviation_m",
           "segments_reached", "true_hover_thrust_N", "learned_hover_thrust_N"]
# The columns after the axes, in the table's order (a failed flight has only the last three).
FIGURE_COLUMNS = (["steps"] + FIGURES + ["segment_end_error_max_m", "segment_end_error_mean_m", "auto_unconstrained",
                                         "auto_riccati_active_set", "auto_handed_over", "solve_us_median",
                                         "solve_us_mean", "solve_us_p99", "solve_us_max", "deadline_misses"])
# Compared with the baseline flight (same axes but the baseline's): the ratio flight / baseline.
COMPARED = ["tracking_cost", "settled_tracking_cost", "steady_state_altitude_error_m", "max_altitude_deviation_m"]
# Summary: per group, percentiles across flights (seeds) of these; counts of flights with any of the events.
SUMMARY_FIGURES = ["tracking_cost", "settled_tracking_cost", "final_parameter_error", "max_state_violation",
                   "max_slack", "steady_state_altitude_error_m",
                   "max_altitude_deviation_m",
                   "segment_end_error_max_m", "solve_us_median", "solve_us_p99", "solve_us_max"]
EVENTS = ["failures", "fallbacks", "softened_steps", "state_violations", "prediction_violations", "deadline_misses"]


def row(campaign, record):
    """The table's row of one flight record."""
    r = {"index": record["index"], "id": record["id"]}
    for axis in campaign.axes:
        r[axis] = record["flight"].get(axis)
    figures = record.get("figures")
    # What every flight has, axis or not: the solver, the oracle and the horizon it flew.
    for key in ("solver", "oracle", "N"):
        if key not in r:
            r[key] = figures[key] if figures else record["flight"].get(key)
    if figures:
        r.setdefault("steps", figures["steps"])  # an axis keeps the spec's value (0: the default)
        for name in FIGURES:
            if name in figures:
                r[name] = figures[name]
        ends = figures.get("segment_end_error_m") or []
        r["segment_end_error_max_m"] = max(ends) if ends else math.nan
        r["segment_end_error_mean_m"] = sum(ends) / len(ends) if ends else math.nan
        paths = figures.get("auto_paths")
        for name in ("unconstrained", "riccati_active_set", "handed_over"):
            r[f"auto_{name}"] = paths[name] if paths else math.nan
        for stat in ("median", "mean", "p99", "max"):
            r[f"solve_us_{stat}"] = figures["solve_us"][stat]
        r["deadline_misses"] = figures["deadline_misses"]
    r["wall_s"] = record.get("wall_s")
    r["worker"] = record.get("worker")
    r["error"] = record.get("error") or ""
    return r


def table(campaign, records, baseline=None):
    """A DataFrame with a row per flight (records: {index: record}), in the campaign's order.
    baseline {axis: value}: adds <figure>_vs_baseline, the ratio of each COMPARED figure to the
    flight that differs from this one only on that axis, where it has the baseline's value."""
    rows = [row(campaign, records[i]) for i in sorted(records)]
    frame = pd.DataFrame(rows)
    # The same column order whichever flight comes first (a failed one has no figures).
    leading = ["index", "id"] + list(dict.fromkeys(campaign.axes + ["solver", "oracle", "N"]))
    order = leading + [c for c in FIGURE_COLUMNS if c in frame and c not in leading] + ["wall_s", "worker", "error"]
    frame = frame[order + [c for c in frame if c not in order]]
    if baseline:
        (axis, value), = baseline.items()
        others = [a for a in campaign.axes if a != axis]
        key = frame[others].astype(str).agg("|".join, axis=1) if others else pd.Series("", index=frame.index)
        base_rows = frame[frame[axis].astype(str) == str(value)]
        for figure in COMPARED:
            if figure not in frame:
                continue
            reference = dict(zip(key[base_rows.index], base_rows[figure]))
            frame[f"{figure}_vs_baseline"] = [v / reference[k] if k in reference and reference[k] else math.nan
                                             for k, v in zip(key, frame[figure])]
    return frame


def summary(frame, group_by):
    """Per group: the number of flights, of flights that ended in an error, of flights with each
    event, and the 5th, 50th and 95th percentiles across the group's flights of SUMMARY_FIGURES."""
    groups = frame.groupby(_grouper(group_by), sort=False, dropna=False) if group_by else [((), frame)]
    out = []
    for key, group in groups:
        key = key if isinstance(key, tuple) else (key,)
        s = dict(zip(group_by, key))
        s["flights"] = len(group)
        failed = group["error"] != ""
        s["errors"] = int(failed.sum())
        ok = group[~failed]
        for event in EVENTS:
            if event in ok:
                s[f"flights_with_{event}"] = int((ok[event] > 0).sum())
        if "tracking_cost_vs_baseline" in ok:
            s["flights_better_than_baseline"] = int((ok["tracking_cost_vs_baseline"] < 1).sum())
        for figure in SUMMARY_FIGURES + [f"{c}_vs_baseline" for c in COMPARED]:
            if figure in ok:
                values = ok[figure].dropna()
                for q, name in ((0.05, "p5"), (0.5, "median"), (0.95, "p95")):
                    s[f"{figure}_{name}"] = float(values.quantile(q)) if len(values) else math.nan
        out.append(s)
    return pd.DataFrame(out)


def write(out, campaign, frame, summary_frame, build):
    """table.csv, table.json (spec, build, rows) and summary.csv in `out`."""
    frame.to_csv(os.path.join(out, "table.csv"), index=False)
    rows = json.loads(frame.to_json(orient="records", double_precision=15))
    with open(os.path.join(out, "table.json"), "w", encoding="utf-8") as f:
        json.dump({"format": "lbmpc-campaign-table", "version": 1, "spec": campaign.spec, "build": build,
                   "axes": campaign.axes, "timing_columns": TIMING_COLUMNS, "rows": rows}, f, indent=1)
        f.write("\n")
    summary_frame.to_csv(os.path.join(out, "summary.csv"), index=False)


def text(summary_frame, group_by):
    """The summary as a few readable columns for the terminal (a system file by its name)."""
    if "system" in summary_frame:
        summary_frame = summary_frame.assign(system=[os.path.basename(str(s)).removesuffix(".system.json")
                                                     for s in summary_frame["system"]])
    columns = list(group_by) + ["flights", "errors"] + [c for c in (
        "flights_with_failures", "flights_with_fallbacks", "flights_with_softened_steps",
        "flights_with_state_violations", "max_state_violation_p95", "flights_with_deadline_misses",
        "tracking_cost_median", "tracking_cost_p95",
        "flights_better_than_baseline", "tracking_cost_vs_baseline_median", "tracking_cost_vs_baseline_p95",
        "settled_tracking_cost_vs_baseline_median", "final_parameter_error_median",
        "steady_state_altitude_error_m_median", "solve_us_p99_median", "solve_us_max_p95") if c in summary_frame]
    return summary_frame[columns].to_string(index=False, float_format=lambda v: f"{v:.4g}")


def _grouper(group_by):
    # One axis by name, not as a list: pandas then yields plain keys (a list of one is deprecated).
    return group_by[0] if len(group_by) == 1 else list(group_by)
