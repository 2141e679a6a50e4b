"""Flight tasks that fail on purpose, for test_campaign.py: imported by name on the workers (the
local cluster's processes inherit the test's sys.path). Each attempt appends a line to
$LBMPC_TEST_ATTEMPTS/<seed>, so the test can count how often a flight was tried."""
import os

from lbmpc.campaign.runner import run_flight


def _attempt(flight):
    path = os.path.join(os.environ["LBMPC_TEST_ATTEMPTS"], str(flight["seed"]))
    with open(path, "a") as f:
        f.write("attempt\n")
    with open(path) as f:
        return len(f.readlines())


def raise_on_seed_2(flight):
    """Seed 2 raises on every attempt."""
    _attempt(flight)
    if flight["seed"] == 2:
        raise RuntimeError("seed 2 always fails")
    return run_flight(flight)


def raise_on_first_attempt(flight):
    """Every flight raises the first time only."""
    if _attempt(flight) == 1:
        raise RuntimeError("first attempt fails")
    return run_flight(flight)


def kill_worker_on_seed_3(flight):
    """Seed 3 kills its worker process on every attempt, as a crash in native code would."""
    _attempt(flight)
    if flight["seed"] == 3:
        os._exit(17)
    return run_flight(flight)
