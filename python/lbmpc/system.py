"""Systems: any linear system's whole LBMPC loop from one file or dict (docs/systems.md).

``System`` reads a system file (or a dict in the same format) and designs its problem once;
``simulate`` flies its closed loop with the library's oracle and plant, or with your own Python
objects:

- an oracle has ``observe(x, u, x_next)``, called once per step with the last transition, and
  returns ``(L, M, t)`` (NumPy arrays, n x n, n x m, n; None for a zero one) or None after setting
  the attributes ``L``, ``M``, ``t``. Only the entries of the system's learning structure
  (``learning.parameters``) may be nonzero, and each is clamped into its bounds by the library, so
  the design's guarantee holds whatever the learner does;
- a plant has ``step(u)`` and ``measure()`` (returning the n measured states), and optionally
  ``reset(x0)`` and ``state()`` (the true state, for the logs and the violation counts; without it
  the measurement is used).

The loop runs in C++ without the GIL; each callback takes it for its call. An exception raised in
a callback stops the loop and is raised by ``simulate`` with its traceback; nothing is written.
"""
import json
import os

from . import _lbmpc

_OVERRIDES = ("N", "steps", "seed", "soft", "learning", "mismatch_scale", "noise_scale", "measurement_noise_scale",
              "schedule_scale")


class System:
    """A system: its file's contents (``spec``, a SystemSpec) and its designed problem.

    ``System("building.system.json")``, ``System(dict_in_the_file_format, base_dir=...)`` (paths in
    a dict are relative to base_dir, default the working directory). Raises ValueError naming the
    field. Attributes of the file are read and set through ``spec`` or directly: ``name``, ``n``,
    ``m``, ``N``, ``steps``, ``seed``, ``oracle``, ``learning``, ``soft``, ``mismatch_scale``,
    ``noise_scale``, ``measurement_noise_scale``, ``period``, ``x0``, ``structure``."""

    def __init__(self, source, base_dir=None):
        if isinstance(source, System):
            self.spec = source.spec.copy()
        elif isinstance(source, _lbmpc.SystemSpec):
            self.spec = source.copy()
        elif isinstance(source, dict):
            self.spec = _lbmpc.system_from_json(json.dumps(source), base_dir or ".")
        elif isinstance(source, (str, os.PathLike)):
            self.spec = _lbmpc.read_system_file(os.fspath(source))
        else:
            raise TypeError(f"System: expected a file path, a dict or a System, got {type(source).__name__}")
        self._designed = {}

    def __getattr__(self, name):
        if name in ("spec", "_designed"):
            raise AttributeError(name)
        return getattr(self.spec, name)

    def __setattr__(self, name, value):
        if name in ("spec", "_designed"):
            object.__setattr__(self, name, value)
        else:
            setattr(self.spec, name, value)

    def __repr__(self):
        return f"System({self.spec.name or self.spec.source!r}, n = {self.spec.n}, m = {self.spec.m})"

    @property
    def state_names(self):
        return list(self.spec.state_names) or [f"x{i}" for i in range(self.spec.n)]

    @property
    def input_names(self):
        return list(self.spec.input_names) or [f"u{i}" for i in range(self.spec.m)]

    def _design(self):
        key = (self.spec.N, self.spec.soft)
        if key not in self._designed:
            self._designed[key] = _lbmpc.system_problem(self.spec)
        return self._designed[key]

    def problem(self):
        """The problem it flies (designed once per N and soft setting)."""
        return self._design()[0]

    def design_report(self):
        """The design's report (a dict; its 'invariant' is the guarantee), or None without a design."""
        return self._design()[1]

    def reference(self, k):
        """The reference of step k."""
        return _lbmpc.system_reference(self.spec, k)

    def make_oracle(self, kind=None):
        """The library's oracle of the file (or of `kind`: none, constant, rls, ekf) on the problem's model."""
        spec = self.spec
        if kind is not None:
            spec = spec.copy()
            spec.oracle = kind
        return _lbmpc.make_system_oracle(spec, self.problem())

    def make_plant(self, seed=None):
        """The file's simulated plant (a C++ Plant: reset, step, measure, state)."""
        spec = self.spec
        if seed is not None:
            spec = spec.copy()
            spec.seed = seed
        return _lbmpc.make_system_plant(spec, self.problem())


def simulate(system, oracle=None, plant=None, solver="auto", **overrides):
    """Flies the closed loop of `system` (a System, a file path or a dict) and returns its logs.

    - oracle: None (the file's learning.oracle), a name ("none", "constant", "rls", "ekf"), one of
      the library's oracles (lbmpc.RlsOracle, ...), or your object with observe(x, u, x_next);
    - plant: None (the file's plant), a C++ Plant, or your object with step(u) and measure();
    - solver: "auto", "sparse-ipm", "dense-active-set" or a SolverOptions;
    - overrides of the file: N, steps, seed, soft, learning, mismatch_scale, noise_scale,
      measurement_noise_scale, schedule_scale.

    Returns a dict: x_true, x_hat, reference (steps x n), u (steps x m), parameters (steps x
    learned entries), time, solve_us, iterations (per step), status and source (lists of names),
    parameter_names, x_final, and figures (the dict of `lbmpc simulate --system`'s summary:
    failures, violations, tracking costs, solve-time statistics, learned entries' truth)."""
    base = system if isinstance(system, System) else System(system)
    unknown = set(overrides) - set(_OVERRIDES)
    if unknown:
        raise TypeError(f"simulate: unknown override {sorted(unknown)[0]!r} (known: {', '.join(_OVERRIDES)})")
    run = System(base) if overrides or isinstance(oracle, str) else base
    if run is not base:
        run._designed = base._designed if not ({"N", "soft"} & set(overrides)) else {}
    for key, value in overrides.items():
        setattr(run.spec, key, value)
    if isinstance(oracle, str):
        run.spec.oracle = oracle
        oracle = None
    run.spec.validate()
    return _lbmpc.simulate_system(run.spec, run.problem(), oracle, plant, solver)
