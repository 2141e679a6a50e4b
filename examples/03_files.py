"""Example 03: problems and steps as JSON files (Python twin of 03_files.cpp).

Writes the quadrotor problem (N = 5) and one step (hover at 2 m, reference 1 m, constant oracle)
to problem.json and step.json in a temporary directory, reads them back, solves with the sparse
solver and prints u0. These are the files `lbmpc solve problem.json step.json` takes
(docs/file-formats.md describes them). Exits 1 if the solve fails or if the files changed the
answer. If the environment variable LBMPC_CLI names the `lbmpc` command (e.g. build/lbmpc), it
also runs `lbmpc solve` on the same files and checks it prints the same u0 (to 1e-9).

    PYTHONPATH=build/python LBMPC_CLI=build/lbmpc /usr/bin/python3 examples/03_files.py [DIR]

With DIR, the files are written there and kept (e.g. to try `lbmpc solve` on them).
"""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

import lbmpc


def solve(problem, step):
    """Solves the QP with the sparse solver; returns u0, or exits if it did not solve."""
    solver = lbmpc.SparseIpmSolver(problem)
    solver.update(step)
    if solver.solve() != lbmpc.SolveStatus.Solved:
        sys.exit(f"FAILED: the solve ended with {solver.info.status}")
    return solver.solution.u0


# The data, built in memory as in example 01.
problem = lbmpc.quadrotor.problem(5)
step = lbmpc.StepData(problem.dims)
lbmpc.quadrotor.set_constant_oracle(step)
step.x_hat = lbmpc.quadrotor.hover_state(-2.0)
step.set_constant_reference(lbmpc.quadrotor.hover_state(-1.0))

with tempfile.TemporaryDirectory(prefix="lbmpc_example_03_") as tmp:
    directory = sys.argv[1] if len(sys.argv) > 1 else tmp  # DIR: keep the files there
    os.makedirs(directory, exist_ok=True)
    problem_path = os.path.join(directory, "problem.json")
    step_path = os.path.join(directory, "step.json")

    # 1. Write both files (into the temporary directory, removed at the end, or into DIR).
    lbmpc.save_problem_file(problem, problem_path)
    lbmpc.save_step_file(step, step_path)
    print(f"wrote {problem_path} and step.json")

    # 2. Read them back. The step reader needs the dimensions, which come from the problem.
    #    Both readers validate and raise ValueError naming the file and field on bad input.
    read_problem = lbmpc.read_problem_file(problem_path)
    read_step = lbmpc.read_step_file(step_path, read_problem.dims)

    # 3. Solve the QP from the files, and the one in memory for comparison.
    u0 = solve(read_problem, read_step)
    print(f"u0 = [{u0[0]:.12f}, {u0[1]:.12f}, {u0[2]:.12f}]")
    difference = np.max(np.abs(u0 - solve(problem, step)))
    print(f"max |u0 (files) - u0 (memory)| = {difference:.3e}")
    if difference > 1e-12:
        sys.exit("FAILED: the files changed the answer")

    # 4. The command line on the same files: `lbmpc solve` prints the solution as JSON.
    cli = os.environ.get("LBMPC_CLI")
    if cli:
        run = subprocess.run([cli, "solve", problem_path, step_path], capture_output=True, text=True)
        if run.returncode != 0:
            sys.exit(f"FAILED: {cli} solve exited {run.returncode}: {run.stderr.strip()}")
        answer = json.loads(run.stdout)
        cli_difference = np.max(np.abs(np.array(answer["u0"]) - u0))
        print(f"lbmpc solve: status {answer['status']}, max |u0 (CLI) - u0| = {cli_difference:.3e}")
        if answer["status"] != "solved" or cli_difference > 1e-9:
            sys.exit("FAILED: the CLI gives a different answer")
    else:
        print("(set LBMPC_CLI to the lbmpc command to compare with `lbmpc solve`)")
