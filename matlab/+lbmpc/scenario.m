function result = scenario(name, varargin)
  % lbmpc.scenario  One reference closed loop on the quadrotor (lbmpc-qp.md, `lbmpc scenario`).
  %
  %   r = lbmpc.scenario('hover')                      2 m -> 1 m
  %   r = lbmpc.scenario('steps', 'N', 30, 'steps', 800, 'oracle', 'varying')
  %   r = lbmpc.scenario('disturbed', 'seed', 3, 'hold_steps', 40, 'disturbance_fraction', 0.5)
  %
  % Options: N (30), steps (1000), oracle ('constant', 'varying'), seed, hold_steps,
  % disturbance_fraction, problem (struct or file, n = 10, m = 3), soft (true: the quadrotor's soft
  % variant, docs/problem.md), and every option of lbmpc.Solver.
  % r: solver, N, steps, median_us, mean_us, p99_us, max_us, mean_iterations, max_iterations,
  % failures, fallbacks, projections, input_violations, final_z, and per step (one row each):
  % x (steps x 10, the state before the step), u0, applied (steps x 3), solve_us, iterations,
  % status and paths (cells); auto's counts unconstrained_steps, riccati_active_set_steps,
  % handed_over_steps; softened_steps, max_slack, slack (per step), state_violations,
  % max_state_violation, tracking_cost.
  result = lbmpc_mex('scenario', name, varargin{:});
end
