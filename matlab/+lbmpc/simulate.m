function result = simulate(system, varargin)
  % lbmpc.simulate  The closed loop of a system file (docs/systems.md, `lbmpc simulate --system`).
  %
  %   r = lbmpc.simulate('examples/systems/building.system.json')
  %   r = lbmpc.simulate(file, 'oracle', 'none', 'seed', 3, 'steps', 200, 'solver', 'sparse-ipm')
  %   r = lbmpc.simulate(s)          s: the file's contents as a struct (jsondecode of the file:
  %                                  rows and columns 0-based, as in the file; the schedule's
  %                                  "end" may be xEnd, as jsondecode names it; a design or
  %                                  problem path in it is relative to the current folder)
  %
  % The file gives the design (or problem), the true plant, the learning structure, the references
  % and the initial state; the options override it: oracle ('none', 'constant', 'rls', 'ekf'),
  % steps, seed, N, soft, learning, mismatch_scale, noise_scale, measurement_noise_scale,
  % schedule_scale, and every option of lbmpc.Solver.
  % r: the figures of `lbmpc simulate --system` (failures, fallbacks, state_violations,
  % tracking_cost, settled_tracking_cost, solve_us statistics, parameter_names, true_parameters,
  % final_parameter_error, ...), state_names and input_names, and per step, one row each:
  % x_true, x_hat, reference (steps x n), u (steps x m), parameters (steps x learned entries), time,
  % solve_us_per_step, iterations, status and source (cells); x_final.
  result = lbmpc_mex('simulate', system, varargin{:});
end
