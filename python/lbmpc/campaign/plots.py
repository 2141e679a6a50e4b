"""The campaign's plots (matplotlib, headless): distributions per group, error against
disturbance, solve-time percentiles against N with the deadline."""
import os


def _label(key, group_by):
    return ", ".join(f"{g}={v}" for g, v in zip(group_by, key if isinstance(key, tuple) else (key,))) or "all"


def _groups(frame, group_by):
    if not group_by:
        return [("all", frame)]
    return [(_label(k, group_by), g) for k, g in frame.groupby(_grouper(group_by), sort=False, dropna=False)]


def _finish(plt, fig, ax, path):
    """Log y, grid, legend; writes and closes the figure; returns the path."""
    ax.set_yscale("log")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot(out, frame, group_by, deadline_us=25000.0):
    """Writes campaign_distributions.png, and campaign_disturbance.png when the disturbance
    varies, and campaign_solve_time.png; returns the paths written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = frame[frame["error"] == ""] if "error" in frame else frame
    written = []
    if ok.empty:
        return written

    # Distributions per group: tracking cost and the altitude figures, one box per group.
    groups = _groups(ok, group_by)
    figures = [("tracking_cost", "tracking cost (mean x'Qx)"),
               ("steady_state_altitude_error_m", "steady-state altitude error (m)"),
               ("max_altitude_deviation_m", "largest altitude deviation (m)")]
    figures = [(c, t) for c, t in figures if c in ok and ok[c].notna().any()]
    fig, axes = plt.subplots(len(figures), 1, figsize=(max(6, 0.9 * len(groups) + 3), 3.2 * len(figures)), squeeze=False)
    for ax, (column, title) in zip(axes[:, 0], figures):
        ax.boxplot([g[column].dropna().to_numpy() for _, g in groups], labels=[n for n, _ in groups], showfliers=True)
        ax.set_ylabel(title)
        ax.tick_params(axis="x", labelrotation=30, labelsize=8)
        ax.grid(True, axis="y", alpha=0.3)
    axes[0, 0].set_title(f"{len(ok)} flights, per {', '.join(group_by) or 'campaign'}")
    fig.tight_layout()
    path = os.path.join(out, "campaign_distributions.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    written.append(path)

    # Error against disturbance: median and 5-95 % band across seeds, a line per other group.
    if "disturbance" in ok and ok["disturbance"].nunique() > 1:
        others = [g for g in group_by if g != "disturbance"]
        fig, ax = plt.subplots(figsize=(7, 4.5))
        for name, g in _groups(ok, others):
            by = g.groupby("disturbance")["tracking_cost"]
            level = by.median().index.to_numpy()
            ax.plot(level, by.median().to_numpy(), marker="o", label=name)
            ax.fill_between(level, by.quantile(0.05).to_numpy(), by.quantile(0.95).to_numpy(), alpha=0.15)
        ax.set_xlabel("disturbance (multiple of the default process noise)")
        ax.set_ylabel("tracking cost: median, 5-95 %")
        written.append(_finish(plt, fig, ax, os.path.join(out, "campaign_disturbance.png")))

    # Solve time against N: across flights, the median of each flight's median, p99 and max.
    if "solve_us_p99" in ok:
        fig, ax = plt.subplots(figsize=(7, 4.5))
        for name, g in _groups(ok, ["solver"]):
            by = g.groupby("N")
            horizons = by.size().index.to_numpy()
            for stat, style in (("solve_us_median", "-o"), ("solve_us_p99", "--s"), ("solve_us_max", ":^")):
                ax.plot(horizons, by[stat].median().to_numpy(), style, label=f"{name} {stat[9:]}")
        ax.axhline(deadline_us, color="red", lw=1, label=f"deadline {deadline_us:g} us")
        ax.set_xlabel("horizon N")
        horizons = ok["N"].dropna()
        if len(horizons) and horizons.max() >= 4 * horizons.min():
            ax.set_xscale("log")
        ax.set_ylabel("solve time (us), median across flights")
        written.append(_finish(plt, fig, ax, os.path.join(out, "campaign_solve_time.png")))
    return written


def _grouper(group_by):
    # One axis by name, not as a list: pandas then yields plain keys (a list of one is deprecated).
    return group_by[0] if len(group_by) == 1 else list(group_by)
