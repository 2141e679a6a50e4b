"""Campaigns: many simulated closed-loop flights on a Dask cluster, one table (docs/campaigns.md).

    from lbmpc import campaign
    result = campaign.run("examples/campaigns/learning.json", "out/learning")
    result.table      # pandas DataFrame, a row per flight
    result.summary    # grouped by the spec's group_by (or `group_by=`), percentiles across seeds

The command line is ``lbmpc campaign SPEC.json --out DIR`` (or ``python3 -m lbmpc.campaign``).
Each flight is one Dask task, on a LocalCluster (one worker process per core) or on the scheduler
given as ``scheduler="tcp://HOST:PORT"``. Results stream into DIR/flights as they finish;
``resume=True`` runs only the flights not there yet. The same spec gives the same table on one
worker or many, except the timing columns (table.TIMING_COLUMNS)."""
import os
from dataclasses import dataclass, field
from typing import List, Optional

from .. import _lbmpc
from . import plots as _plots
from . import runner, table
from .spec import Campaign, SpecError, check_baseline, check_group_by, flight_id, flight_keys, load

__all__ = ["Campaign", "CampaignResult", "SpecError", "flight_id", "flight_keys", "load", "run", "build_info"]


def build_info():
    """The build that flew the flights (compiler, flags, type, version)."""
    return dict(_lbmpc.build_info())


@dataclass
class CampaignResult:
    """What run() returns: the campaign, its table and summary, the files written."""
    campaign: Campaign
    table: "object"
    summary: "object"
    group_by: List[str]
    flights_run: int
    plots: List[str] = field(default_factory=list)


def run(spec, out, scheduler: Optional[str] = None, workers: Optional[int] = None, resume: bool = False,
        group_by=None, plot: bool = True, progress: bool = False, on_result=None,
        scheduler_file: Optional[str] = None, baseline=None, task=None) -> CampaignResult:
    """Runs the campaign `spec` (a path, a dict or a Campaign) into directory `out`.

    scheduler: a Dask scheduler's address (tcp://HOST:PORT), or scheduler_file: the file
    `dask-scheduler --scheduler-file` wrote; else a LocalCluster of `workers` processes (default
    one per core). on_result(record): called as each flight's result is written. resume: `out` may hold this campaign's earlier results;
    only the missing flights run. group_by: axes of the summary (default: the spec's group_by, or
    every axis but the seeds). baseline: {axis: value} or "axis=value" (default: the spec's): the
    table gets the ratio of each flight's figures to the baseline flight with the same other axes
    (e.g. oracle=none: how much learning cuts the error, seed by seed). task(flight): what a
    worker runs for one flight, default runner.run_flight (lbmpc.fly, timed); a replacement must
    be importable on the workers and return the same dict. Raises SpecError, naming the field, before any flight runs."""
    if isinstance(spec, Campaign):
        campaign = spec
    elif isinstance(spec, dict):
        campaign = Campaign(spec)
    else:
        campaign = load(os.fspath(spec))
    groups = campaign.group_by if group_by is None else check_group_by(group_by, campaign.axes, "--group-by")
    base = campaign.baseline if baseline is None else check_baseline(baseline, campaign, "--baseline")
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise SpecError(f"--workers: must be a positive integer, got {workers!r}")
    if (scheduler or scheduler_file) and workers is not None:
        raise SpecError("--workers: only for the local cluster; a scheduler's workers are started with dask-worker")
    if scheduler and scheduler_file:
        raise SpecError("--scheduler-file: give --scheduler or --scheduler-file, not both")
    build = build_info()
    out = os.fspath(out)
    runner.check_directory(out, campaign, resume)
    ran = runner.run_missing(campaign, out, build, scheduler=scheduler, workers=workers, progress=progress,
                             on_result=on_result, scheduler_file=scheduler_file, task=task)
    return finish(campaign, out, groups, plot, build, ran, base)


def finish(campaign, out, groups, plot, build, ran=0, baseline=None):
    """The table, summary and plots of the results in `out` (every flight must be there)."""
    records = runner.read_done(out, campaign)
    missing = len(campaign.flights) - len(records)
    if missing:
        raise RuntimeError(f"{missing} flights have no result in {out}; run again with resume")
    frame = table.table(campaign, records, baseline)
    summary = table.summary(frame, groups)
    table.write(out, campaign, frame, summary, build)
    written = []
    if plot:
        deadline = float(campaign.base.get("deadline_us", 25000))
        written = _plots.plot(out, frame, groups, deadline)
    return CampaignResult(campaign, frame, summary, groups, ran, written)
