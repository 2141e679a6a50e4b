classdef Solver < handle
  % lbmpc.Solver  A QP-LBMPC solver (docs/matlab.md).
  %
  %   s = lbmpc.Solver(problem)                    problem: struct, or path of a JSON problem file
  %   s = lbmpc.Solver('quad_N5.bin', 'dims', d)   the original .bin; d: struct n, m, N, lx, lu, lt, j
  %   s = lbmpc.Solver(problem, 'solver', 'auto', 'max_iterations', 50, ...)
  %   s = lbmpc.Solver(problem, opts)              the same options as a struct
  %
  % Options (the CLI's solver flags): solver ('auto' (default), 'sparse-ipm', 'dense-active-set'),
  % precision ('double', 'float'), warm_start ('cold', 'shifted', 'previous'), max_iterations, eps,
  % time_limit_us (0: none), auto_constrained ('calibrate', 'sparse-ipm', 'dense-active-set'),
  % unconstrained_first (true), hot_start (true), batch_start (true).
  %
  % Every control step:
  %   s.update(step); r = s.solve();   or   r = s.solve(step);
  % step: struct with x_hat (n x 1), optional L (n x n), M (n x m), t (n x 1) of the oracle,
  % xstar (n x 1 for every stage, or n x N), optional ustar (m x 1 or m x N).
  % r: status ('solved', 'max_iterations', 'primal_infeasible', 'time_limit', 'numerical_failure'),
  % solved, u0, c (m x N), u, theta, xt, xb (n x N), objective, iterations, solve_time_us,
  % primal_residual, dual_residual, path (auto: which path answered), slack (every soft row's, in
  % problem order; empty without soft rows), max_slack, softened (true when the answer violates a
  % soft row), multipliers (of every row). A problem's soft rows (docs/problem.md) are
  % stages(k).soft_x and terminal.soft: struct('rows', 1-based indices or 'all', 'l1', 'l2').
  % All solver memory is allocated here, in the constructor; update and solve allocate none.
  % Bad input raises the error 'lbmpc:badInput' naming the field.

  properties (SetAccess = private)
    kind   % the solver: 'auto', 'sparse-ipm' or 'dense-active-set'
    dims   % struct n, m, N, lx, lu, lt, j
  end
  % Not Access = private: Octave 7 loses a private property of a live object after
  % `clear functions`, and with it the id, which then leaks. Transient: a saved and loaded (or
  % parfor-copied) object holds no stale id; its methods then say it was deleted.
  properties (SetAccess = private, Hidden = true, Transient = true)
    id = []   % of the solver in lbmpc_mex's table
  end

  methods
    function obj = Solver(problem, varargin)
      if nargin == 0  % MATLAB builds object arrays this way: an empty, deleted-like solver
        return;
      end
      % text is char or (MATLAB) a string scalar; the MEX file reads both
      if (ischar(problem) || isstring(problem)) && endsWith(lower(char(problem)), '.bin')
        % the original format does not store its dimensions: they come as the option 'dims'
        k = find(strcmp(varargin(1:2:end), 'dims'), 1);
        if isempty(k) || 2 * k > numel(varargin)
          error('lbmpc:badInput', ['problem: a .bin file does not store its dimensions: ' ...
                'lbmpc.Solver(path, ''dims'', struct(''n'', 10, ''m'', 3, ''N'', 5, ''lx'', 20, ''lu'', 6, ''lt'', 36, ''j'', 1))']);
        end
        problem = lbmpc.read_problem(char(problem), varargin{2 * k});
        varargin(2 * k - 1:2 * k) = [];
      end
      obj.id = lbmpc_mex('new', problem, varargin{:});
      info = lbmpc_mex('info', obj.id);
      obj.kind = info.solver;
      obj.dims = info.dims;
    end

    function delete(obj)
      if ~isempty(obj.id)
        lbmpc_mex('delete', obj.id);
        obj.id = [];
      end
    end

    function update(obj, step)
      % update(step): validates and copies the step's data (no allocation).
      lbmpc_mex('update', obj.id, step);
    end

    function r = solve(obj, step)
      % r = solve() solves the last update's QP; r = solve(step) updates first.
      if nargin > 1
        r = lbmpc_mex('solve', obj.id, step);
      else
        r = lbmpc_mex('solve', obj.id);
      end
    end

    function reset_warm_start(obj)
      % reset_warm_start(): the next solve starts cold.
      lbmpc_mex('reset', obj.id);
    end

    function p = problem(obj)
      % p = problem(): the problem this solver was set up with, as a struct.
      p = lbmpc_mex('problem', obj.id);
    end

    function step = zero_step(obj)
      % step = zero_step(): a step of the right sizes, all zero (no learning, zero references).
      step = lbmpc_mex('zero_step', lbmpc_mex('problem', obj.id));
    end
  end
end
