"""Runs a campaign's flights on Dask and streams each result into the output directory.

Layout of DIR (docs/campaigns.md): campaign.json (the spec, the flights and the build), flights/
(one JSON file per finished flight, written atomically, named by the flight's id), then the
table, the summary and the plots (table.py, plots.py). A flight whose file exists is done: a
resumed campaign submits only the others."""
import asyncio
import json
import os
import socket
import sys
import time

from .spec import SpecError

# A flight is tried twice: a Dask task that raises is run once more (Dask's `retries`), and a
# flight whose worker dies is rescheduled once (the local scheduler's `allowed-failures`; an
# external scheduler uses its own, 3 unless configured). A flight that still fails is recorded
# with its error.
RETRIES = 1
ALLOWED_WORKER_DEATHS = 1


def run_flight(flight):
    """One flight, on a worker: its figures, wall time and where it ran."""
    import lbmpc

    start = time.perf_counter()
    figures = lbmpc.fly(flight)
    return {"figures": figures, "wall_s": time.perf_counter() - start,
            "worker": f"{socket.gethostname()}:{os.getpid()}"}


def _write_atomically(path, data):
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(data, f)
    os.replace(tmp, path)  # atomic: a killed client leaves the old file or the new, never half of one


def read_done(out, campaign):
    """{index: record} of the flights whose result file is in `out`; unreadable files (a write cut
    by a crash cannot leave one, but a user can) count as missing."""
    done = {}
    folder = os.path.join(out, "flights")
    for index, fid in enumerate(campaign.ids):
        path = os.path.join(folder, fid + ".json")
        try:
            with open(path, encoding="utf-8") as f:
                record = json.load(f)
        except (OSError, ValueError):
            continue
        if record.get("id") == fid:
            done[index] = record
    return done


def check_directory(out, campaign, resume):
    """Raises SpecError unless `out` is new, empty, or (resume) holds this campaign."""
    manifest_path = os.path.join(out, "campaign.json")
    if os.path.exists(out) and not os.path.isdir(out):
        raise SpecError(f"--out: {out} is not a directory")
    if os.path.exists(manifest_path):
        if not resume:
            raise SpecError(f"--out: {out} already holds a campaign; --resume finishes it, or choose another directory")
        try:
            with open(manifest_path, encoding="utf-8") as f:
                previous = json.load(f)
        except (OSError, ValueError) as e:
            raise SpecError(f"--out: cannot read {manifest_path} ({e})") from None
        if [f["id"] for f in previous.get("flights", [])] != campaign.ids:
            raise SpecError(f"--resume: {out} holds a different campaign (its flights differ from this spec's)")
    elif os.path.isdir(out) and os.listdir(out) and not resume:
        raise SpecError(f"--out: {out} exists and is not empty; choose another directory")


def write_manifest(out, campaign, build):
    """Creates `out`/flights and `out`/campaign.json (the spec, every flight and its id, the build)."""
    manifest_path = os.path.join(out, "campaign.json")
    manifest = {"format": "lbmpc-campaign-results", "version": 1, "spec": campaign.spec,
                "flights": [{"index": i, "id": fid, "flight": f}
                            for i, (fid, f) in enumerate(zip(campaign.ids, campaign.flights))],
                "build": build}
    try:
        os.makedirs(os.path.join(out, "flights"), exist_ok=True)
    except OSError as e:
        raise SpecError(f"--out: cannot create {out} ({e.strerror})") from None
    if not os.path.exists(manifest_path):
        _write_atomically(manifest_path, manifest)


def connect(scheduler, workers, scheduler_file=None):
    """A Dask client: on the scheduler at `scheduler` (tcp://HOST:PORT) or named by
    `scheduler_file` (dask-scheduler --scheduler-file), else on a LocalCluster of `workers`
    single-threaded worker processes (default: one per core)."""
    import logging

    from distributed import Client, LocalCluster

    logging.getLogger("distributed").setLevel(logging.ERROR)
    if scheduler_file:
        try:
            with open(scheduler_file, encoding="utf-8") as f:
                scheduler = json.load(f)["address"]
        except (OSError, ValueError, KeyError, TypeError) as e:
            raise SpecError(f"--scheduler-file {scheduler_file}: no scheduler address in it ({type(e).__name__})") from None
    if scheduler:
        try:
            return Client(scheduler, timeout="5s"), None
        except (OSError, TimeoutError, ValueError) as e:
            raise SpecError(f"--scheduler {scheduler}: unreachable ({type(e).__name__}: {e})".splitlines()[0]) from None
    import dask

    n = workers or os.cpu_count() or 1
    # A dying worker counts against every flight assigned to it, so each worker gets only the flight
    # it runs (worker-saturation 1): a flight that crashes its worker never takes an innocent one along.
    with dask.config.set({"distributed.scheduler.allowed-failures": ALLOWED_WORKER_DEATHS,
                          "distributed.scheduler.worker-saturation": 1.0}):
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                               silence_logs=logging.ERROR)
    return Client(cluster), cluster


class Progress:
    """done/total, rate, ETA and failures on stderr: one line redrawn 5 times a second on a
    terminal; a new line every 10 % (or 30 s) in a log file."""

    def __init__(self, total, already, enabled):
        self.total, self.done, self.failed = total, already, 0
        self.start_done, self.start = already, time.monotonic()
        self.enabled = enabled and total > 0
        self.terminal = sys.stderr.isatty()
        self.last, self.last_tenth = 0.0, -1

    def update(self, failed=False, force=False):
        self.failed += failed
        if not self.enabled:
            return
        now = time.monotonic()
        finished = self.done >= self.total
        tenth = 10 * self.done // self.total
        if self.terminal:
            due = now - self.last >= 0.2
        else:
            due = tenth != self.last_tenth or now - self.last >= 30
        if not (due or force or finished):
            return
        self.last, self.last_tenth = now, tenth
        ran = self.done - self.start_done
        rate = ran / max(now - self.start, 1e-9)
        eta = (self.total - self.done) / rate if rate > 0 else float("inf")
        width = 30
        filled = int(width * self.done / self.total)
        eta_text = "--:--" if eta == float("inf") else f"{int(eta) // 60}:{int(eta) % 60:02d}"
        line = (f"[{'#' * filled}{'.' * (width - filled)}] {self.done}/{self.total} flights, {rate:.1f}/s, "
                f"ETA {eta_text}" + (f", {self.failed} failed" if self.failed else ""))
        sys.stderr.write(f"\r{line} " + ("\n" if finished else "") if self.terminal else line + "\n")
        sys.stderr.flush()


def run_missing(campaign, out, build, scheduler=None, workers=None, progress=True, on_result=None,
                scheduler_file=None, task=None):
    """Runs every flight without a result file in `out` (check_directory first), writing each
    result as it arrives. Returns the number of flights run. `on_result(record)` is called after
    each file is written. The cluster is reached before anything is written. `task(flight)` flies
    one flight on a worker (default run_flight); it must return run_flight's dict."""
    task = task or run_flight
    done = read_done(out, campaign) if os.path.isdir(os.path.join(out, "flights")) else {}
    todo = [i for i in range(len(campaign.flights)) if i not in done]
    bar = Progress(len(campaign.flights), len(done), progress)
    if not todo:
        write_manifest(out, campaign, build)
        bar.update(force=True)
        return 0
    client, cluster = connect(scheduler, workers, scheduler_file)
    try:
        write_manifest(out, campaign, build)
    except BaseException:
        client.close()
        if cluster is not None:
            cluster.close()
        raise
    folder = os.path.join(out, "flights")
    try:
        from distributed import as_completed

        futures = {}
        prefix = "lbmpc-flight" if task is run_flight else f"lbmpc-{getattr(task, '__name__', 'task')}"
        for i in todo:
            # The key is the flight's hash: two clients of one scheduler that submit the same flight
            # share its one run, whose result the flight's keys fix.
            future = client.submit(task, campaign.flights[i], key=f"{prefix}-{campaign.ids[i]}",
                                   retries=RETRIES, pure=False)
            futures[future] = i
        bar.update(force=True)
        for future in as_completed(list(futures)):
            i = futures.pop(future)
            record = {"index": i, "id": campaign.ids[i], "flight": campaign.flights[i]}
            # result() waits when the future is not done after all: a worker that died holding a
            # finished flight's result makes the scheduler fly it again.
            try:
                record.update(future.result())
                record["error"] = None
            except (Exception, asyncio.CancelledError) as error:  # the flight's, KilledWorker, cancelled
                text = f"{type(error).__name__}: {error}".splitlines()[0] if str(error) else type(error).__name__
                record.update({"figures": None, "wall_s": None, "worker": None, "error": text})
            _write_atomically(os.path.join(folder, campaign.ids[i] + ".json"), record)
            bar.done += 1
            bar.update(failed=record["error"] is not None)
            if on_result is not None:
                on_result(record)
            future.release()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return len(todo)
