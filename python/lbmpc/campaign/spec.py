"""A campaign's spec: its JSON, its checks and the flights it expands to (docs/campaigns.md).

Every defect is a SpecError with one line naming the field (``grid.thrust_efficiency[2]: must be
> 0, got -1``), raised before any flight runs."""
import hashlib
import itertools
import json
import os
import re

from .. import _lbmpc

FORMAT = "lbmpc-campaign"
TOP_KEYS = ("format", "version", "name", "base", "grid", "flights", "group_by", "baseline")
MAX_FLIGHTS = 1_000_000


class SpecError(ValueError):
    """A spec (or a command-line option of the campaign) that cannot run; the message names the field."""


def flight_keys():
    """Every key a flight may have; each is also an axis of a grid."""
    return list(_lbmpc.flight_keys())


def flight_id(flight):
    """A flight's name in the results directory: a hash of its settings, not of its place in the
    grid, so a resumed or reordered campaign finds it again."""
    text = json.dumps(flight, sort_keys=True, separators=(",", ":"))
    return hashlib.sha1(text.encode()).hexdigest()[:16]


def _check_flight(flight, field):
    try:
        _lbmpc.check_flight_json(json.dumps(flight))
    except ValueError as e:
        message = str(e)
        # "flight.key: ..." -> "<field>: ..." when the field says where the key came from.
        match = re.match(r"flight\.([A-Za-z_]+)(: .*)", message)
        if match and field.get(match.group(1)):
            raise SpecError(field[match.group(1)] + match.group(2)) from None
        raise SpecError(f"{field.get('', 'flight')}: {message}") from None


def _flight_object(value, where):
    if not isinstance(value, dict):
        raise SpecError(f"{where}: expected an object of flight keys, got {type(value).__name__}")
    known = flight_keys()
    for key in value:
        if key not in known:
            raise SpecError(f"{where}.{key}: unknown key (known: {', '.join(known)})")
    return dict(value)


def _resolve_system(flight, base_dir):
    """A system file given by a relative path is relative to the spec's directory (as the paths in a
    system file are to its own): the flights hold it absolute, so any worker finds it."""
    system = flight.get("system")
    if isinstance(system, str) and base_dir is not None and not os.path.isabs(system):
        flight = {**flight, "system": os.path.normpath(os.path.join(os.path.abspath(base_dir), system))}
    return flight


def _axis_values(axis, values):
    where = f"grid.{axis}"
    if isinstance(values, dict):
        # {"from": a, "to": b}: the integers a..b (seeds).
        if set(values) != {"from", "to"}:
            raise SpecError(f"{where}: expected a list of values or {{\"from\": a, \"to\": b}}")
        lo, hi = values["from"], values["to"]
        if not all(isinstance(v, int) and not isinstance(v, bool) for v in (lo, hi)):
            raise SpecError(f"{where}: from and to must be integers")
        if hi < lo:
            raise SpecError(f"{where}: empty range {lo}..{hi}: the grid has no flights")
        return list(range(lo, hi + 1))
    if not isinstance(values, list):
        raise SpecError(f"{where}: expected a list of values, got {type(values).__name__}")
    if not values:
        raise SpecError(f"{where}: empty list: the grid has no flights")
    for i, v in enumerate(values):
        if isinstance(v, (list, dict)) or v is None:
            raise SpecError(f"{where}[{i}]: expected a number, string or boolean, got {json.dumps(v)}")
    seen = set()
    for i, v in enumerate(values):
        marker = json.dumps(v)
        if marker in seen:
            raise SpecError(f"{where}[{i}]: {marker} appears twice")
        seen.add(marker)
    return list(values)


class Campaign:
    """A checked spec and its flights, in the table's order.

    Attributes: spec (the JSON object), name, base (flight keys every flight starts from), axes
    (the keys that vary between flights, grid order first), group_by (the default grouping of the
    summary), flights (list of dicts of flight keys), ids (flight_id of each)."""

    def __init__(self, spec, base_dir=None):
        if not isinstance(spec, dict):
            raise SpecError(f"spec: expected a JSON object, got {type(spec).__name__}")
        for key in spec:
            if key not in TOP_KEYS:
                raise SpecError(f"spec.{key}: unknown key (known: {', '.join(TOP_KEYS)})")
        if "format" in spec and spec["format"] != FORMAT:
            raise SpecError(f"format: expected \"{FORMAT}\", got {json.dumps(spec['format'])}")
        if "version" in spec and spec["version"] != 1:
            raise SpecError("version: only version 1 is known")
        self.spec = spec
        self.name = spec.get("name", "campaign")
        if not isinstance(self.name, str):
            raise SpecError("name: expected a string")
        self.base = _resolve_system(_flight_object(spec.get("base", {}), "base"), base_dir)
        _check_flight(self.base, {"": "base", **{k: f"base.{k}" for k in self.base}})

        grid = spec.get("grid", {})
        if not isinstance(grid, dict):
            raise SpecError(f"grid: expected an object of axis: [values], got {type(grid).__name__}")
        known = flight_keys()
        grid_values = {}
        for axis, values in grid.items():
            if axis not in known:
                raise SpecError(f"grid.{axis}: unknown axis (known: {', '.join(known)})")
            grid_values[axis] = _axis_values(axis, values)
            if axis == "system":
                grid_values[axis] = [_resolve_system({"system": v}, base_dir)["system"] for v in grid_values[axis]]
            for i, v in enumerate(grid_values[axis]):
                _check_flight({**self.base, axis: v}, {axis: f"grid.{axis}[{i}]", "": f"grid.{axis}[{i}]"})

        entries = [{}]
        if "flights" in spec:
            listed = spec["flights"]
            if not isinstance(listed, list):
                raise SpecError(f"flights: expected a list of flight objects, got {type(listed).__name__}")
            if not listed:
                raise SpecError("flights: empty list: the campaign has no flights")
            entries = []
            for i, entry in enumerate(listed):
                entry = _resolve_system(_flight_object(entry, f"flights[{i}]"), base_dir)
                overlap = sorted(set(entry) & set(grid_values))
                if overlap:
                    raise SpecError(f"flights[{i}].{overlap[0]}: also a grid axis; give it in one place")
                _check_flight({**self.base, **entry}, {"": f"flights[{i}]", **{k: f"flights[{i}].{k}" for k in entry}})
                entries.append(entry)
        elif not grid_values:
            raise SpecError("grid: no axes and no flights list: the campaign has no flights")

        count = len(entries)
        for values in grid_values.values():
            count *= len(values)
        if count > MAX_FLIGHTS:
            raise SpecError(f"grid: {count} flights, more than {MAX_FLIGHTS}; split the campaign")

        self.flights = []
        axes = list(grid_values)
        for entry in entries:
            for combo in itertools.product(*grid_values.values()):
                self.flights.append({**self.base, **entry, **dict(zip(axes, combo))})
        listed_keys = []
        for entry in entries:
            listed_keys += [k for k in entry if k not in listed_keys and k not in axes]
        self.axes = axes + listed_keys
        # Each value was checked with the base alone; a combination can still clash.
        for i, flight in enumerate(self.flights):
            where = f"flight {i} (" + ", ".join(f"{a}={json.dumps(flight.get(a))}" for a in self.axes) + ")"
            _check_flight(flight, {"": where})
        self.ids = [flight_id(f) for f in self.flights]
        first = {}
        for i, fid in enumerate(self.ids):
            if fid in first:
                raise SpecError(f"flights: flight {i} is the same flight as flight {first[fid]}; each flight once")
            first[fid] = i

        group_by = spec.get("group_by", [a for a in self.axes if a not in ("seed", "reference_seed")])
        self.group_by = check_group_by(group_by, self.axes, "group_by")
        self.baseline = check_baseline(spec.get("baseline"), self, "baseline")


def check_group_by(group_by, axes, where):
    """The summary's grouping: a list of axes (of this campaign's varying keys)."""
    if isinstance(group_by, str):
        group_by = [g for g in group_by.split(",") if g]
    if not isinstance(group_by, list) or not all(isinstance(g, str) for g in group_by):
        raise SpecError(f"{where}: expected a list of axis names")
    for g in group_by:
        if g not in axes:
            raise SpecError(f"{where}: '{g}' is not an axis of this campaign (axes: {', '.join(axes) or 'none'})")
    return group_by


def check_baseline(baseline, campaign, where):
    """The baseline of the comparison columns: {axis: value} (or "axis=value"), e.g. oracle=none:
    every flight is compared with the flight that has the baseline's value on that axis and the
    same value on every other axis. None: no comparison."""
    if baseline is None:
        return None
    if isinstance(baseline, str):
        axis, sep, text = baseline.partition("=")
        if not sep:
            raise SpecError(f"{where}: expected AXIS=VALUE, e.g. oracle=none, got '{baseline}'")
        values = {json.dumps(f.get(axis)): f.get(axis) for f in campaign.flights}
        matches = [v for v in values.values() if str(v) == text or json.dumps(v) == text]
        baseline = {axis: matches[0] if matches else text}
    if not isinstance(baseline, dict) or len(baseline) != 1:
        raise SpecError(f"{where}: expected one axis and its value, e.g. {{\"oracle\": \"none\"}}")
    (axis, value), = baseline.items()
    if axis not in campaign.axes:
        raise SpecError(f"{where}: '{axis}' is not an axis of this campaign (axes: {', '.join(campaign.axes) or 'none'})")
    if not any(f.get(axis) == value for f in campaign.flights):
        raise SpecError(f"{where}: no flight has {axis} = {json.dumps(value)}")
    return {axis: value}


def load(path):
    """Reads and checks a spec file; SpecError names the file or the field."""
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        raise SpecError(f"{path}: cannot read ({e.strerror})") from None
    try:
        spec = json.loads(text)
    except json.JSONDecodeError as e:
        raise SpecError(f"{path}: invalid JSON at line {e.lineno} column {e.colno}: {e.msg}") from None
    return Campaign(spec, base_dir=os.path.dirname(path) or ".")
