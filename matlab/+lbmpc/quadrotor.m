function problem = quadrotor(N, variant)
  % lbmpc.quadrotor  The paper's quadrotor problem (quad_N5.bin, built in) with horizon N.
  %
  %   p = lbmpc.quadrotor(30)
  %   p = lbmpc.quadrotor(5, 'soft')   % its soft variant: state and terminal rows soft
  %
  % n = 10 states (x, vx, pitch, pitch_rate, y, vy, roll, roll_rate, z, vz; north-east-down, so
  % z = -2 is 2 m up), m = 3 inputs (pitch_cmd, roll_cmd, thrust), dT = 25 ms. The soft variant
  % (docs/problem.md, "Soft constraints") softens every state row and every terminal row on the
  % state with the L1 weight 1e4: where the hard problem has no solution it answers with slack
  % (result.slack, result.softened).
  if nargin < 2
    problem = lbmpc_mex('quadrotor', N);
  else
    problem = lbmpc_mex('quadrotor', N, variant);
  end
end
