function run_tests(source_dir, cli)
  % The MATLAB/Octave interface's tests (ctest 'octave', docs/matlab.md): the C++ reference cases
  % through the MEX file against the CLI (1e-9) and cvxopt (1e-6), closed loops flown in Octave
  % against the C++ scenarios, design, the .bin reader, bad input and handles, the example.
  %   octave --no-gui --eval "addpath('build/matlab'); addpath('tests/matlab'); run_tests('.', 'build/lbmpc')"
  tests = {@test_reference_cases_agree_with_the_cli_and_cvxopt, @test_file_and_struct_problems_are_the_same, ...
           @test_hover_loop_flown_in_octave_matches_the_cpp_scenario, ...
           @test_steps_loop_with_a_varying_oracle_matches_the_cpp_scenario, ...
           @test_design_from_a_struct_matches_the_cli, @test_bin_file_is_the_built_in_quadrotor, ...
           @test_bad_input_raises_lbmpc_badInput_naming_the_field, @test_handles_are_freed_and_checked, ...
           @test_example_flies_the_hover_loop_and_plots_z, @test_soft_rows_agree_with_cvxopt_and_name_bad_weights, ...
           @test_simulate_a_system_file_as_the_cli_does, @test_simulate_names_bad_systems_and_options};
  failed = {};
  for i = 1:numel(tests)
    name = func2str(tests{i});
    try
      tests{i}(source_dir, cli);
      fprintf('PASS %s\n', name);
    catch err
      fprintf('FAIL %s: %s\n', name, err.message);
      for s = err.stack'
        fprintf('     at %s line %d\n', s.name, s.line);
      end
      failed{end + 1} = name; %#ok<AGROW>
    end
  end
  if ~isempty(failed)
    error('run_tests:failed', '%d of %d tests failed: %s', numel(failed), numel(tests), strjoin(failed, ', '));
  end
  fprintf('all %d tests passed\n', numel(tests));
end

% ---------------------------------------------------------------------------------------------

function test_reference_cases_agree_with_the_cli_and_cvxopt(src, cli)
  data = fullfile(src, 'tests', 'data');
  files = [dir(fullfile(data, 'ref_random_0*.json')); dir(fullfile(data, 'ref_quad_*_N5.json')); ...
           dir(fullfile(data, 'ref_quad_*_N30.json'))];
  assert(numel(files) >= 16, 'too few reference cases found in %s', data);
  % auto hands constrained steps to the interior point here, so both processes take the same path
  kinds = {{'sparse-ipm'}, {'dense-active-set'}, {'auto', 'auto_constrained', 'sparse-ipm'}};
  cli_flags = {'--solver sparse-ipm', '--solver dense-active-set', '--solver auto --auto-constrained sparse-ipm'};
  tmp = tempname();
  mkdir(tmp);
  cleanup = onCleanup(@() rmdir(tmp, 's'));
  for f = files'
    text = fileread(fullfile(data, f.name));
    c = jsondecode(text);
    problem_file = fullfile(tmp, 'problem.json');
    step_file = fullfile(tmp, 'step.json');
    write_text(problem_file, json_member(text, 'problem'));
    write_text(step_file, json_member(text, 'step'));
    step = step_struct(c.step, c.problem);
    for k = 1:numel(kinds)
      s = lbmpc.Solver(c.problem, 'solver', kinds{k}{:});
      r = s.solve(step);
      where = sprintf('%s, %s', f.name, kinds{k}{1});
      assert(r.solved, '%s: %s', where, r.status);
      [status, out] = system(sprintf('"%s" solve "%s" "%s" %s', cli, problem_file, step_file, cli_flags{k}));
      assert(status == 0, '%s: the CLI failed: %s', where, out);
      ref = jsondecode(out);
      assert_close(r.u0, ref.u0, 1e-9, [where ': u0 vs the CLI']);
      assert_close(r.c, ref.c', 1e-9, [where ': c vs the CLI']);
      assert_close(r.objective, ref.objective, 1e-9, [where ': objective vs the CLI']);
      assert_close(r.xt, ref.xt', 1e-9, [where ': xt vs the CLI']);
      assert(norm(r.u0 - c.expected.u0) <= 1e-6 * max(1, norm(c.expected.u0)), '%s: u0 vs cvxopt', where);
      assert(isequal(size(r.c), [c.problem.m, c.problem.N]) && isequal(size(r.xb), [c.problem.n, c.problem.N]), ...
             '%s: shapes', where);
    end
  end
end

function test_file_and_struct_problems_are_the_same(src, ~)
  path = fullfile(src, 'tests', 'data', 'ref_random_03.json');
  c = jsondecode(fileread(path));
  tmp = [tempname() '.json'];
  cleanup = onCleanup(@() delete(tmp));
  write_text(tmp, json_member(fileread(path), 'problem'));
  from_file = lbmpc.read_problem(tmp);
  step = step_struct(c.step, c.problem);
  a = lbmpc.Solver(c.problem, 'solver', 'sparse-ipm');
  b = lbmpc.Solver(tmp, 'solver', 'sparse-ipm');
  ra = a.solve(step);
  rb = b.solve(step);
  assert(isequal(ra.u0, rb.u0) && isequal(ra.c, rb.c), 'struct and file give different solutions');
  % the struct read back from the file, written and read again, is the same problem
  again = [tempname() '.json'];
  cleanup2 = onCleanup(@() delete(again));
  lbmpc.write_problem(from_file, again);
  assert(isequal(lbmpc.read_problem(again), from_file), 'write_problem/read_problem changed the problem');
  assert(isequal(b.problem(), from_file), 'Solver.problem() is not the problem it was given');
  % update then solve() is solve(step)
  a.update(step);
  assert(isequal(a.solve().u0, ra.u0), 'update + solve() differs from solve(step)');
end

function test_hover_loop_flown_in_octave_matches_the_cpp_scenario(~, ~)
  for kind = {'auto', 'sparse-ipm'}
    steps = 120;
    ref = lbmpc.scenario('hover', 'N', 30, 'steps', steps, 'solver', kind{1});
    p = lbmpc.quadrotor(30);
    s = lbmpc.Solver(p, 'solver', kind{1});
    step = lbmpc.quadrotor_step(30);
    step.xstar = lbmpc.hover_state(-1);
    x = lbmpc.hover_state(-2);
    for k = 1:steps
      assert_close(x, ref.x(k, :)', 1e-9, sprintf('%s: x before step %d', kind{1}, k));
      step.x_hat = x;
      r = s.solve(step);
      assert(r.solved, 'step %d: %s', k, r.status);
      assert_close(r.u0, ref.u0(k, :)', 1e-9, sprintf('%s: u0 of step %d', kind{1}, k));
      x = p.A * x + p.B * r.u0 + p.s;
    end
    assert(abs(x(9) - ref.final_z) <= 1e-9 && abs(ref.final_z + 1) < 0.05, 'final z %g vs %g', x(9), ref.final_z);
    assert(ref.failures == 0 && ref.input_violations == 0, 'the C++ loop failed');
    if strcmp(kind{1}, 'auto')
      assert(numel(ref.paths) == steps && ref.unconstrained_steps + ref.riccati_active_set_steps + ...
             ref.handed_over_steps == steps, 'auto path counts');
    end
  end
end

function test_steps_loop_with_a_varying_oracle_matches_the_cpp_scenario(~, ~)
  % roll saturates here: the active-set paths are exercised
  steps = 200;
  N = 10;
  ref = lbmpc.scenario('steps', 'N', N, 'steps', steps, 'oracle', 'varying', 'solver', 'dense-active-set');
  p = lbmpc.quadrotor(N);
  s = lbmpc.Solver(p, 'solver', 'dense-active-set');
  hold = lbmpc.hover_state(-1);
  left = hold;
  left(5) = -1;
  x = hold;
  saturated = 0;
  Fu = p.stages(1).Fu;
  fu = p.stages(1).fu;
  for k = 0:steps - 1
    step = lbmpc.quadrotor_step(N, 1 + 0.2 * sin(2 * pi * k / 100));
    if mod(floor(k / 80), 2) == 0
      step.xstar = left;
    else
      step.xstar = hold;
    end
    step.x_hat = x;
    r = s.solve(step);
    assert(r.solved, 'step %d: %s', k, r.status);
    assert_close(r.u0, ref.u0(k + 1, :)', 1e-9, sprintf('u0 of step %d', k));
    saturated = saturated + any(abs(Fu * r.u0 - fu) < 1e-7);
    x = p.A * x + p.B * r.u0 + p.s;
  end
  assert(saturated > 0, 'no step had an active input row');
  assert(ref.failures == 0 && ref.fallbacks == 0, 'the C++ loop failed or fell back');
end

function test_design_from_a_struct_matches_the_cli(src, cli)
  path = fullfile(src, 'examples', 'systems', 'double_integrator.design.json');
  spec = jsondecode(fileread(path));  % m = 1: B is 2x1, R a scalar, C a row
  [p, report] = lbmpc.design(spec);
  [q, ~] = lbmpc.design(path);
  assert(isequal(p, q), 'design from a struct and from the file differ');
  assert(report.invariant == true, 'the design is not invariant');
  assert(p.N == spec.horizon && p.terminal.j == 1, 'horizon or terminal stage');
  out = [tempname() '.json'];
  cleanup = onCleanup(@() delete(out));
  [status, text] = system(sprintf('"%s" design "%s" -o "%s" 2>&1', cli, path, out));
  assert(status == 0, 'the CLI failed: %s', text);
  r = lbmpc.read_problem(out);
  assert_close(p.K, r.K, 1e-12, 'K');
  assert_close(p.Qtf, r.Qtf, 1e-12, 'Qtf');
  assert_close(p.terminal.F_xTheta, r.terminal.F_xTheta, 1e-12, 'F_xTheta');
  assert_close(p.terminal.f_xTheta, r.terminal.f_xTheta, 1e-12, 'f_xTheta');
  % a struct written by hand: matrices as matrices, Inf for no bound
  hand = struct('model', struct('A', [1 0.1; 0 1], 'B', [0.005; 0.1]), ...
                'weights', struct('Q', [1 1], 'R', 1), ...
                'constraints', struct('state', struct('lower', [-5; -Inf], 'upper', [5; Inf]), ...
                                      'input', struct('lower', -1, 'upper', 1), ...
                                      'disturbance', struct('lower', [-0.002; -0.02], 'upper', [0.002; 0.02])), ...
                'horizon', 15);
  [h, hr] = lbmpc.design(hand, 12);
  assert(h.N == 12 && isfield(hr, 'invariant'), 'hand-written spec');
  s = lbmpc.Solver(h);
  step = lbmpc.zero_step(h);
  step.x_hat = [1; 0];
  r = s.solve(step);
  assert(r.solved && abs(r.u0) <= 1 + 1e-9, 'solve on the designed problem');
end

function test_bin_file_is_the_built_in_quadrotor(src, ~)
  dims = struct('n', 10, 'm', 3, 'N', 5, 'lx', 20, 'lu', 6, 'lt', 36, 'j', 1);
  p = lbmpc.read_problem(fullfile(src, 'data', 'quad_N5.bin'), dims);
  assert(isequal(p, lbmpc.quadrotor(5)), 'quad_N5.bin read through the MEX is not lbmpc.quadrotor(5)');
  s = lbmpc.Solver(fullfile(src, 'data', 'quad_N5.bin'), 'dims', dims, 'solver', 'sparse-ipm');
  assert(isequal(s.problem(), p), 'lbmpc.Solver(bin, ''dims'', dims) did not read the .bin');
  expect_bad_input(@() lbmpc.Solver(fullfile(src, 'data', 'quad_N5.bin')), 'does not store its dimensions');
  dims.lx = 19;
  expect_bad_input(@() lbmpc.read_problem(fullfile(src, 'data', 'quad_N5.bin'), dims), 'bytes');
end

function test_bad_input_raises_lbmpc_badInput_naming_the_field(~, ~)
  p = lbmpc.quadrotor(5);
  step = lbmpc.quadrotor_step(5);
  step.x_hat = lbmpc.hover_state(-2);
  step.xstar = lbmpc.hover_state(-1);

  q = rmfield(p, 'Qtf');
  expect_bad_input(@() lbmpc.Solver(q), 'problem: missing field ''Qtf''');
  q = p; q.B = zeros(9, 3);
  expect_bad_input(@() lbmpc.Solver(q), 'problem\.B: expected 10xany, got 9x3');
  q = p; q.Qt(2, 3) = NaN;
  expect_bad_input(@() lbmpc.Solver(q), 'problem\.Qt\(2,3\): not a finite number \(NaN\)');
  q = p; q.A(1, 1) = Inf;
  expect_bad_input(@() lbmpc.Solver(q), 'problem\.A\(1,1\): not a finite number \(Inf\)');
  q = p; q.R(1, 1) = -1;
  expect_bad_input(@() lbmpc.Solver(q), 'problem\.R');
  q = p; q.Qt(1, 2) = 1;
  expect_bad_input(@() lbmpc.Solver(q), 'problem\.Qt');
  q = p; q.stages(3).Fx = zeros(20, 9);
  expect_bad_input(@() lbmpc.Solver(q), 'problem\.stages\(3\)\.Fx: expected 20x10, got 20x9');
  q = p; q.stages(2).fx = q.stages(2).fx(1:5);
  expect_bad_input(@() lbmpc.Solver(q), 'problem\.stages\(2\)\.fx: expected 20 entries, got 5');
  q = p; q.Qtff = q.Qtf;
  expect_bad_input(@() lbmpc.Solver(q), 'unknown field ''Qtff''');
  q = p; q.A = sparse(q.A);
  expect_bad_input(@() lbmpc.Solver(q), 'problem\.A: expected a full matrix');
  q = p; q.A = single(q.A);
  expect_bad_input(@() lbmpc.Solver(q), 'problem\.A: expected a double matrix, got single');
  q = p; q.A = q.A + 1i;
  expect_bad_input(@() lbmpc.Solver(q), 'problem\.A: expected a real matrix');
  q = p; q.terminal.j = 7;
  expect_bad_input(@() lbmpc.Solver(q), 'problem\.terminal\.j: expected an integer in 1\.\.5');
  expect_bad_input(@() lbmpc.Solver(42), 'problem: expected a struct');
  expect_bad_input(@() lbmpc.Solver('/no/such/file.json'), 'no/such/file\.json');
  expect_bad_input(@() lbmpc.Solver(p, 'solverr', 'auto'), 'unknown option ''solverr''');
  expect_bad_input(@() lbmpc.Solver(p, 'solver', 'fast'), 'unknown solver ''fast''');
  expect_bad_input(@() lbmpc.Solver(p, 'max_iterations', 0), 'options\.max_iterations');
  expect_bad_input(@() lbmpc.Solver(p, 'eps', NaN), 'options\.eps');
  expect_bad_input(@() lbmpc.Solver(p, 'solver'), 'name-value pairs');

  s = lbmpc.Solver(p);
  expect_bad_input(@() s.solve(), 'no step yet');
  bad = step; bad.x_hat = zeros(4, 1);
  expect_bad_input(@() s.solve(bad), 'step\.x_hat: expected 10x1, got 4x1');
  bad = step; bad.x_hat(4) = NaN;
  expect_bad_input(@() s.solve(bad), 'step\.x_hat\(4\): not a finite number \(NaN\)');
  bad = step; bad.L = zeros(10, 9);
  expect_bad_input(@() s.update(bad), 'step\.L: expected 10x10, got 10x9');
  bad = step; bad.xstar = zeros(10, 4);
  expect_bad_input(@() s.update(bad), 'step\.xstar: expected 10x5, got 10x4');
  bad = rmfield(step, 'x_hat');
  expect_bad_input(@() s.update(bad), 'step: missing field ''x_hat''');
  bad = step; bad.xhat = 1;
  expect_bad_input(@() s.update(bad), 'step: unknown field ''xhat''');
  % after all that, the solver still solves (the failed updates left it as it was)
  r = s.solve(step);
  assert(r.solved, 'the solver does not solve after rejected input: %s', r.status);

  spec = struct('model', struct('A', [1 0.1; 0 1], 'B', [0.005; 0.1]));
  expect_bad_input(@() lbmpc.design(spec), 'spec: missing key "weights"');
  spec.weights = struct('Q', [1 1], 'R', 1);
  spec.constraints = struct('state', struct('lower', [-5; -2], 'upper', [5; 2]), ...
                            'input', struct('lower', -1, 'upper', 1), ...
                            'disturbance', struct('lower', [-0.002; NaN], 'upper', [0.002; 0.02]));
  expect_bad_input(@() lbmpc.design(spec), 'spec\.constraints\.disturbance\.lower\(2\): not a finite number \(NaN\)');
  spec.constraints.disturbance.lower = [-0.002; -0.02; 0];
  expect_bad_input(@() lbmpc.design(spec), 'spec\.constraints\.disturbance\.lower: expected 2 entries, got 3');
  % Inf only as a missing bound: -Inf lower, Inf upper
  spec.constraints.disturbance.lower = [-0.002; -0.02];
  bad = spec; bad.constraints.input.lower = Inf;
  expect_bad_input(@() lbmpc.design(bad), 'spec\.constraints\.input\.lower: not a finite number \(Inf; only');
  bad = spec; bad.constraints.state.upper = [-Inf; 2];
  expect_bad_input(@() lbmpc.design(bad), 'spec\.constraints\.state\.upper\(1\): not a finite number \(-Inf');
  % misspelt fields, rows for columns, prefixes
  bad = spec; bad.horizn = 7;
  expect_bad_input(@() lbmpc.design(bad), 'spec: unknown field ''horizn''');
  bad = spec; bad.weights.RR = 100;
  expect_bad_input(@() lbmpc.design(bad), 'spec\.weights: unknown field ''RR''');
  bad = spec; bad.model.B = [0.005 0.1];
  expect_bad_input(@() lbmpc.design(bad), 'spec\.model\.B');
  expect_bad_input(@() lbmpc.design(struct()), '^(lbmpc_mex: )?spec: missing key "model"');
  bad = spec; bad.terminal = struct('set', 'best');
  expect_bad_input(@() lbmpc.design(bad), 'spec\.terminal\.set');
  expect_bad_input(@() lbmpc.scenario('hoover'), 'unknown scenario ''hoover''');
  expect_bad_input(@() lbmpc.scenario('hover', 'stepz', 10), 'scenario: unknown option ''stepz''.*hold_steps.*max_iterations');
  expect_bad_input(@() lbmpc.scenario('disturbed', 'disturbance_fraction', 2), 'scenario\.disturbance_fraction');
  expect_bad_input(@() lbmpc.scenario('hover', 'steps', 1e7), 'scenario\.steps: expected an integer in 1\.\.1000000');
  expect_bad_input(@() lbmpc.scenario('hover', 'steps', -1), 'scenario\.steps');
  expect_bad_input(@() lbmpc_mex('frobnicate'), 'unknown command ''frobnicate''');
  expect_bad_input(@() lbmpc_mex(), 'first argument is a command');
  expect_bad_input(@() lbmpc_mex('quadrotor', 5, 'x'), 'quadrotor: the variant is ''soft'' or none');
  expect_bad_input(@() lbmpc_mex('quadrotor', 5, 'soft', 1), 'quadrotor: expected 1 to 2 argument');
  expect_bad_input(@() lbmpc_mex('build_info', 1), 'build_info: expected 0 argument');
  q = p; q.format = 'garbage';
  expect_bad_input(@() lbmpc.Solver(q), 'problem\.format');
  bad = step; bad.ustar = '';
  expect_bad_input(@() s.update(bad), 'step\.ustar: expected a double matrix');
end

function test_handles_are_freed_and_checked(~, ~)
  before = lbmpc_mex('live_handles');
  p = lbmpc.quadrotor(5);
  a = lbmpc.Solver(p);
  b = lbmpc.Solver(p, 'solver', 'dense-active-set');
  assert(lbmpc_mex('live_handles') == before + 2, 'two solvers, two handles');
  assert(strcmp(a.kind, 'auto') && strcmp(b.kind, 'dense-active-set') && a.dims.N == 5, 'kind and dims');
  clear a b
  assert(lbmpc_mex('live_handles') == before, 'clear did not free the solvers');
  h = lbmpc_mex('new', p);
  expect_bad_input(@() lbmpc_mex('solve', true), 'handle: expected the double scalar');
  expect_bad_input(@() lbmpc_mex('solve', int32(h)), 'handle: expected the double scalar');
  lbmpc_mex('delete', h);
  expect_bad_input(@() lbmpc_mex('solve', h), 'not a live solver handle');
  lbmpc_mex('delete', h);  % deleting twice is harmless
  expect_bad_input(@() two_outputs_of_quadrotor(), 'quadrotor: returns at most 1');
  expect_bad_input(@() lbmpc_mex('solve', []), 'the solver was deleted');
  if exist('OCTAVE_VERSION', 'builtin')  % MATLAB itself rejects a call on a deleted object
    c = lbmpc.Solver(p);
    delete(c);
    expect_bad_input(@() c.solve(lbmpc.quadrotor_step(5)), 'the solver was deleted');
  end
  e = lbmpc.Solver();  % what MATLAB's object arrays build: an empty solver
  expect_bad_input(@() e.solve(lbmpc.quadrotor_step(5)), 'the solver was deleted');
  % `clear functions` with a live solver: it still solves, and clear frees it
  d = lbmpc.Solver(p);
  step = lbmpc.quadrotor_step(5);
  step.x_hat = lbmpc.hover_state(-2);
  step.xstar = lbmpc.hover_state(-1);
  clear functions
  assert(d.solve(step).solved, 'the solver does not solve after clear functions');
  clear d
  assert(lbmpc_mex('live_handles') == before, 'clear after clear functions did not free the solver');
end

function test_example_flies_the_hover_loop_and_plots_z(src, ~)
  here = pwd();
  tmp = tempname();
  mkdir(tmp);
  cleanup = onCleanup(@() cd_and_remove(here, tmp));
  % `run` makes the script's folder the current one while it runs: a copy in tmp plots into tmp
  copyfile(fullfile(src, 'examples', 'example05_hover_loop.m'), tmp);
  cd(tmp);
  run(fullfile(tmp, 'example05_hover_loop.m'));
  assert(abs(z(end) + 1) < 0.05 && all(solve_us > 0), 'the example did not settle');
  info = dir(fullfile(tmp, 'hover_z.png'));
  assert(numel(info) == 1 && info.bytes > 1000, 'the example wrote no plot');
end

% ---------------------------------------------------------------------------------------------

function test_soft_rows_agree_with_cvxopt_and_name_bad_weights(src, ~)
  % soft rows (docs/problem.md) read from a file (0-based there, 1-based here), solved by every
  % solver with the reference's slacks
  path = fullfile(src, 'tests', 'data', 'soft_quad_too_fast_N5.json');
  text = fileread(path);
  c = jsondecode(text);
  tmp = [tempname() '.json'];
  cleanup = onCleanup(@() delete(tmp));
  write_text(tmp, json_member(text, 'problem'));
  p = lbmpc.read_problem(tmp);
  assert(isequal(p.stages(1).soft_x.rows(:)', 1:20), 'soft_x.rows are not 1-based');
  assert(numel(p.terminal.soft.rows) == 30, 'terminal.soft.rows');
  step = step_struct(c.step, c.problem);
  for kind = {'auto', 'sparse-ipm', 'dense-active-set'}
    s = lbmpc.Solver(p, 'solver', kind{1});
    r = s.solve(step);
    assert(r.solved && r.softened, '%s: %s, softened %d', kind{1}, r.status, r.softened);
    assert_close(r.slack, c.expected.slack, 1e-6, [kind{1} ': slack vs cvxopt']);
    assert_close(r.max_slack, max(c.expected.slack), 1e-6, [kind{1} ': max_slack']);
    assert(norm(r.u0 - c.expected.u0) <= 1e-6 * norm(c.expected.u0), '%s: u0 vs cvxopt', kind{1});
    assert(numel(r.multipliers) == 5 * 26 + 36, '%s: multipliers', kind{1});
  end
  % the built-in soft variant, and its struct written and read back
  q = lbmpc.quadrotor(5, 'soft');
  assert(numel(q.stages(3).soft_x.rows) == 20 && all(q.stages(3).soft_x.l1 == 1e4), 'quadrotor(5, ''soft'')');
  again = [tempname() '.json'];
  cleanup2 = onCleanup(@() delete(again));
  lbmpc.write_problem(q, again);
  assert(isequal(lbmpc.read_problem(again), q), 'write/read changed the soft problem');
  r = lbmpc.scenario('disturbed', 'N', 5, 'steps', 1500, 'seed', 1, 'soft', true);
  assert(r.fallbacks == 0 && r.failures == 0 && r.softened_steps > 0, 'soft disturbed loop');
  hard = lbmpc.scenario('disturbed', 'N', 5, 'steps', 1500, 'seed', 1);
  assert(hard.fallbacks > 100, 'the hard loop should fall back');
  % bad weights, 1-based in the message
  bad = q;
  bad.stages(2).soft_x.l1(4) = -1;
  expect_bad_input(@() lbmpc.Solver(bad), 'problem.stages\(2\).soft_x.l1\(4\)');
  bad = q;
  bad.stages(1).soft_x.rows(1) = 0;
  expect_bad_input(@() lbmpc.Solver(bad), 'problem.stages\(1\).soft_x.rows\(1\)');
  bad = q;
  bad.terminal.soft = struct('rows', 15, 'l1', 1);
  expect_bad_input(@() lbmpc.Solver(bad), 'theta alone');
end

function test_simulate_a_system_file_as_the_cli_does(src, cli)
  % The quadrotor's file flies the built-in steps experiment: the CLI's figures exactly.
  tmp = tempname();
  mkdir(tmp);
  cleanup = onCleanup(@() rmdir(tmp, 's'));
  file = fullfile(src, 'examples', 'systems', 'quadrotor_steps.system.json');
  r = lbmpc.simulate(file, 'steps', 400);
  [status, out] = system(sprintf('"%s" simulate --scenario steps --steps 400 --out "%s/q" --no-plot --json', cli, tmp));
  assert(status == 0, 'lbmpc simulate failed: %s', out);
  q = jsondecode(out);
  assert(r.tracking_cost == q.flights.tracking_cost, 'tracking cost %.17g vs the CLI''s %.17g', r.tracking_cost, q.flights.tracking_cost);
  assert(r.failures == 0 && r.steps == 400 && isequal(size(r.x_true), [400 10]) && isequal(size(r.u), [400 3]));
  assert(strcmp(r.state_names{9}, 'z') && strcmp(r.status{1}, 'solved'));
  % the building through a struct of its contents (jsondecode: plant.schedule's "end" is xEnd), against
  % `simulate --system`'s log
  building = fullfile(src, 'examples', 'systems', 'building.system.json');
  s = jsondecode(fileread(building));
  s.design = fullfile(src, 'examples', 'systems', s.design);
  b = lbmpc.simulate(s, 'oracle', 'none', 'seed', 2);
  [status, out] = system(sprintf('"%s" simulate --system "%s" --oracle none --seed 2 --out "%s/b" --no-plot --json', cli, building, tmp));
  assert(status == 0, 'lbmpc simulate --system failed: %s', out);
  c = jsondecode(out);
  assert(b.tracking_cost == c.flights.tracking_cost && b.state_violations == c.flights.state_violations, ...
         'the building in Octave differs from the CLI');
  logged = csvread(fullfile(tmp, 'b', 'log_auto.csv'), 1, 0);  % step, time, x_<6 states>, ...
  assert_close(b.x_true, logged(:, 3:8), 1e-9, 'x_true against log_auto.csv');
  assert(all(b.parameters(:) == 0), 'oracle none learned something');
  % learning on the same plant lowers the tracking cost
  l = lbmpc.simulate(s, 'seed', 2);
  assert(l.tracking_cost < 0.5 * b.tracking_cost, 'learning did not halve the tracking cost');
end

function test_simulate_names_bad_systems_and_options(src, ~)
  file = fullfile(src, 'examples', 'systems', 'double_integrator.system.json');
  s = jsondecode(fileread(file));
  s.design = fullfile(src, 'examples', 'systems', s.design);
  expect_bad_input(@() lbmpc.simulate(file, 'stepz', 3), 'simulate: unknown option ''stepz''.*mismatch_scale.*max_iterations');
  expect_bad_input(@() lbmpc.simulate(file, 'oracle', 'lms'), 'simulate\.oracle: expected');
  expect_bad_input(@() lbmpc.simulate(file, 'mismatch_scale', -1), 'simulate\.mismatch_scale: must be >= 0');
  expect_bad_input(@() lbmpc.simulate(fullfile(src, 'no_such.system.json')), 'no_such\.system\.json: cannot open');
  bad = s;
  bad.plant.noize = 1;
  expect_bad_input(@() lbmpc.simulate(bad), 'simulate: plant\.noize: unknown key');
  bad = s;
  if iscell(bad.learning.parameters)  % jsondecode: a cell when the entries' fields differ (t has no col)
    bad.learning.parameters{1}.prior = 0.5;
  else
    bad.learning.parameters(1).prior = 0.5;
  end
  expect_bad_input(@() lbmpc.simulate(bad), 'learning\.parameters\[0\]\.prior: 0\.5 is outside the bounds');
  bad = s;
  bad.initial_state = [0; 0; 0];
  expect_bad_input(@() lbmpc.simulate(bad), 'initial_state: expected 2 entries');
  expect_bad_input(@() lbmpc.simulate(42), 'system: expected the path of a system file or a struct');
end

function [x, y] = two_outputs_of_quadrotor()
  [x, y] = lbmpc_mex('quadrotor', 5);
end

function cd_and_remove(back, tmp)
  cd(back);
  rmdir(tmp, 's');
end

function expect_bad_input(f, pattern)
  try
    f();
  catch err
    assert(strcmp(err.identifier, 'lbmpc:badInput'), 'expected lbmpc:badInput, got %s: %s', err.identifier, err.message);
    assert(~isempty(regexp(err.message, pattern, 'once')), 'message "%s" does not match "%s"', err.message, pattern);
    return;
  end
  error('run_tests:noError', 'no error for a call that should fail with "%s"', pattern);
end

function assert_close(a, b, tol, what)
  assert(isequal(size(a), size(b)), '%s: size %s vs %s', what, mat2str(size(a)), mat2str(size(b)));
  err = max(abs(a(:) - b(:)));
  scale = 1 + max(abs(b(:)));
  assert(isempty(err) || err <= tol * scale, '%s: differs by %g (tolerance %g)', what, err, tol * scale);
end

% The step of a jsondecode'd case as the interface takes it: xstar and ustar n x N (the file lists
% N vectors, which jsondecode makes the rows of a matrix) or one column for every stage.
function step = step_struct(s, problem)
  step = struct('x_hat', s.x_hat, 'L', s.L, 'M', s.M, 't', s.t, 'xstar', columns(s.xstar, problem.n));
  if isfield(s, 'ustar')
    step.ustar = columns(s.ustar, problem.m);
  end
end

function x = columns(v, size_of_one)
  if isvector(v) && numel(v) == size_of_one
    x = v(:);
  else
    x = v';
  end
end

% The text of the object member `key` of a JSON object's top level, as written in the file.
function member = json_member(text, key)
  start = strfind(text, ['"' key '":']);
  assert(~isempty(start), 'no member %s', key);
  i = start(1) + numel(key) + 3;
  while text(i) ~= '{'
    i = i + 1;
  end
  depth = 0;
  for j = i:numel(text)
    if text(j) == '{'
      depth = depth + 1;
    elseif text(j) == '}'
      depth = depth - 1;
      if depth == 0
        member = text(i:j);
        return;
      end
    end
  end
  error('run_tests:json', 'unbalanced member %s', key);
end

function write_text(path, text)
  f = fopen(path, 'w');
  fwrite(f, text);
  fclose(f);
end
