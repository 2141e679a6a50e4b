"""Example 01: one QP, two solvers (Python twin of 01_single_solve.cpp).

Builds the paper's quadrotor with a horizon of N = 30, starts it hovering at 2 m altitude
(z = -2 in north-east-down axes) with a reference of 1 m (z = -1) and the constant learned model
(oracle), then solves the same QP with the sparse interior-point solver and with the dense
active-set solver. Prints status, iterations and the input to apply, u0, of each, and exits 1 if
the two u0 differ by more than 1e-6.

Run with Debian's interpreter and the built package on the path:
    PYTHONPATH=build/python /usr/bin/python3 examples/01_single_solve.py
"""
import sys

import numpy as np

import lbmpc


def print_result(name, solver):
    """Prints "name: status, iterations, u0 = [...]" for a solver that has just solved."""
    u0 = solver.solution.u0
    print(f"{name:<18} status {str(solver.info.status):<8} iterations {solver.info.iterations:3d}  "
          f"u0 = [{u0[0]: .9f}, {u0[1]: .9f}, {u0[2]: .9f}]")


# 1. The constant problem data: model, weights, constraints, terminal set.
problem = lbmpc.quadrotor.problem(30)

# 2. The data of this control step: state estimate, learned model (oracle), reference.
step = lbmpc.StepData(problem.dims)
lbmpc.quadrotor.set_constant_oracle(step)
step.x_hat = lbmpc.quadrotor.hover_state(-2.0)                  # hovering at 2 m
step.set_constant_reference(lbmpc.quadrotor.hover_state(-1.0))  # go to 1 m

# 3. The sparse interior-point solver: the constructor sets it up (validates, allocates).
sparse = lbmpc.SparseIpmSolver(problem)
sparse.update(step)
sparse_status = sparse.solve()
print_result("sparse-ipm", sparse)

# 4. The dense active-set solver, same calls.
dense = lbmpc.DenseActiveSetSolver(problem)
dense.update(step)
dense_status = dense.solve()
print_result("dense-active-set", dense)

# 5. Both solve the same QP, so they must give the same input.
if sparse_status != lbmpc.SolveStatus.Solved or dense_status != lbmpc.SolveStatus.Solved:
    sys.exit("FAILED: a solver did not solve")
difference = np.max(np.abs(sparse.solution.u0 - dense.solution.u0))
print(f"max |u0 difference| = {difference:.3e}")
if difference > 1e-6:
    sys.exit("FAILED: the solvers disagree by more than 1e-6")
