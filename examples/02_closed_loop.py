"""Example 02: a closed loop with a safe controller and a learned model that changes every step
(Python twin of 02_closed_loop.cpp).

The "steps" manoeuvre of the paper on the quadrotor (N = 30): hovering at 1 m altitude, the
reference moves 1 m left (y = x[4] = -1) for steps 0..79, then back to y = 0 until step 199.
Every step the learner's model (the oracle L, M, t) changes: the constant oracle times
1 + 0.2 sin(2 pi k / 100). A SafeController solves the QP and, should a solve fail, falls back to
the last solved plan, so there is always a safe input to apply. The plant is the nominal model
x+ = A x + B u + s.

Prints y after step 79 and at the end, and how many steps used the fallback. Exits 1 if any solve
failed or if y after step 79 (80 inputs to the left) is not within 0.1 of -1.

    PYTHONPATH=build/python /usr/bin/python3 examples/02_closed_loop.py
"""
import math
import sys

import lbmpc

STEPS = 200       # closed-loop steps (25 ms each: 5 s)
LEFT_STEPS = 80   # steps 0..79 go left

problem = lbmpc.quadrotor.problem(30)

# The controller owns its solver; any SolverKind works (SparseIpm is the default).
controller = lbmpc.SafeController(problem, lbmpc.SolverOptions(lbmpc.SolverKind.SparseIpm))

# Size the step data once; below, every step overwrites it in place.
step = lbmpc.StepData(problem.dims)
hold = lbmpc.quadrotor.hover_state(-1.0)  # hover at 1 m
left = hold.copy()
left[4] = -1.0  # y = -1: 1 m left in north-east-down axes

x = hold.copy()  # the plant's state, starting at the hover point
failures = fallbacks = 0
y_after_79 = 0.0
for k in range(STEPS):
    # What the learner and the estimator would provide this step.
    lbmpc.quadrotor.set_constant_oracle(step, 1.0 + 0.2 * math.sin(2.0 * math.pi * k / 100.0))
    step.x_hat = x
    step.set_constant_reference(left if k < LEFT_STEPS else hold)

    # Solve and choose a safe input.
    controller.update(step)
    source = controller.compute()
    if controller.solver.info.status != lbmpc.SolveStatus.Solved:
        failures += 1
    if source != lbmpc.ControlSource.Solver:
        fallbacks += 1

    # Apply it to the plant (here: the nominal model).
    x = problem.A @ x + problem.B @ controller.input + problem.s
    if k == LEFT_STEPS - 1:
        y_after_79 = x[4]

print(f"y after step 79 = {y_after_79:.6f}")
print(f"final y         = {x[4]:.6f}")
print(f"failed solves   = {failures}")
print(f"fallbacks       = {fallbacks}")
if failures > 0:
    sys.exit(f"FAILED: {failures} solves did not solve")
if abs(y_after_79 + 1.0) > 0.1:
    sys.exit("FAILED: y after step 79 is not within 0.1 of -1")
