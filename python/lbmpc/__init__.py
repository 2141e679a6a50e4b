"""lbmpc: learning-based model predictive control (QP-LBMPC) in Python.

The C++ toolkit's names, as in the C++ headers (docs/api.md, docs/python.md):

- data: Dimensions, Problem (stages, terminal), StepData, Solution, SolveInfo, SolveStatus
- solvers: SparseIpmSolver (IpmSettings), DenseActiveSetSolver (ActiveSetSettings), the common
  QpSolver interface, SolverKind, SolverOptions, make_solver
- safety: SafeController, SafeControllerSettings, FallbackPolicy, ControlSource
- files: problem_from_json, problem_to_json, step_from_json, step_to_json, read_problem_file,
  read_step_file, save_problem_file, save_step_file, read_bin_problem, solution_to_json, and the
  step records of `--record`: step_record_to_json, read_step_records, recorded_horizon
- design: design (a spec's JSON text -> (problem, report dict), what `lbmpc design` does)
- tools: quadrotor (problem, set_constant_oracle, hover_state), run_scenario, run_scenario_with,
  run_closed_loop, run_soak and their settings, replay_steps (recorded steps through every
  solver), Condenser, build_info
- systems (docs/systems.md): System (a system file or dict: design, true plant, learning,
  references), simulate (its closed loop with the library's or your own Python oracle and plant),
  ParameterStructure, LearnedParameter, RlsOracle, EkfOracle, ConstantOracle, Plant
- flights and campaigns: fly (one simulated flight, a dict of flight keys -> its figures),
  check_flight, and the module lbmpc.campaign (many flights on Dask, docs/campaigns.md)

Matrices are NumPy arrays. A field of Problem or StepData is a view of the C++ storage
(``p.A[0, 1] = 2`` writes through); assigning a whole array checks its shape and raises
ValueError naming the field. Bad data (NaN, non-SPD weights) raises ValueError at solver setup or
update. solve() releases the GIL.
"""
from ._lbmpc import *  # noqa: F401,F403
from ._lbmpc import __version__, quadrotor  # noqa: F401
from .system import System, simulate  # noqa: F401


def fly(flight):
    """Flies one simulated flight and returns its figures (what `lbmpc simulate` reports).

    `flight` is a dict of the flight keys of docs/campaigns.md, e.g. ``{"scenario": "steps",
    "oracle": "rls", "seed": 3, "thrust_efficiency": 0.85}``, or a system flight ``{"system":
    "building.system.json", "seed": 3, "mismatch_scale": 1.5}``; ValueError names a bad key."""
    import json
    from ._lbmpc import fly_json
    return json.loads(fly_json(json.dumps(flight)))


def check_flight(flight):
    """Raises ValueError naming the key if `flight` (a dict of flight keys) is not a valid flight."""
    import json
    from ._lbmpc import check_flight_json
    check_flight_json(json.dumps(flight))
