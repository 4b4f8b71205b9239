% Seed 000's closed loop and ROA' search written as a GNU Octave user would (peer of
% roasweep; the seed used MATLAB's ode45). Same model data and law as
% models/pm_levitation.{h,cpp} and bench/peers/pm_scipy.py:
%   order-5 least-squares fit of 1/B^2(w) in s = (w - c)/h (data/magnet_axial_field.csv);
%   F_m/m = k C p'/p^2 (eq. 1); d solves F_m(d)/m = g; cross-term LQR for (6) with the
%   cost (8) (CARE by the stable invariant subspace of the Hamiltonian, as core Octave has
%   no care/lqr without the control package); the feedback-linearising law (10) with the
%   CORRECTED last term +(1/wn^2)(a''/a')(v_x - v_y)^2; stop events captured (w < 10 mm),
%   escaped (w > 150 mm), |y| > 1 m; converged = inside the same Lyapunov ellipsoid.
% Integrator: ode45 (Dormand-Prince), RelTol 1e-6, AbsTol 1e-9.
%
% Usage: octave-cli --no-gui -q pm_octave.m AGREE_LIST WORK_LIST [DATA_DIR]
%   (lists comma-separated, mm). Prints one JSON object like `roasweep_equal_work engine`.
1;

function M = build_model(data_dir)
  M.rho = 7800; M.chi = 1e3; M.mu0 = 4e-7 * pi; M.g = 9.806; M.k = 1;
  M.wn = 39.8; M.zeta = 0.7; M.alpha = 67.0; M.S = 81.62e-3;
  M.r = 0.5e-3; M.eta = 0; M.wcap = 10e-3; M.wesc = 150e-3; M.ytr = 1.0; M.beta = 1e-6;
  T = dlmread(fullfile(data_dir, 'magnet_axial_field.csv'), ',', 1, 0);
  w = T(:, 1) * 1e-3; b = T(:, 2);
  M.c = 0.5 * (w(1) + w(end)); M.h = 0.5 * (w(end) - w(1));
  s = (w - M.c) / M.h;
  V = [ones(size(s)), s, s.^2, s.^3, s.^4, s.^5];
  coef = V \ (1 ./ b.^2);                  % least squares (QR)
  p0 = flipud(coef).';                     % polyval order (descending)
  p1 = polyder(p0); p2 = polyder(p1); p3 = polyder(p2);
  M.P = {p0, p1, p2, p3};
  M.kc = M.k * M.chi / (1 + M.chi / 3) / (2 * M.rho * M.mu0);
  grid = linspace(w(1), w(end), 401);
  ex = arrayfun(@(x) accel0(M, x) - M.g, grid);
  i = find(ex(1:end-1) .* ex(2:end) <= 0, 1);
  M.d = fzero(@(x) accel0(M, x) - M.g, [grid(i), grid(i + 1)], optimset('TolX', 1e-12));
  [~, f1] = accel(M, M.d);
  M.a1 = -f1;
  M.sigma = 4.5 * M.eta / (M.rho * M.r^2);
  M.sat = M.alpha * M.S;
  wn = M.wn;
  A = [0 1 0 0; M.a1 -M.sigma -M.a1 0; 0 0 0 1; 0 0 -wn^2 -2*M.zeta*wn];
  B = [0; 0; 0; wn^2];
  cv = [0; 0; -wn^2; -(2*M.zeta*wn - M.alpha)];
  Q = zeros(4); Q(1, 1) = 1; Q = Q + M.beta * (cv * cv.');
  R = M.beta * wn^4; N = M.beta * wn^2 * cv;
  % CARE with cross term: A'X + XA - (XB + N) R^-1 (B'X + N') + Q = 0.
  Ar = A - B * (R \ N.'); Qr = Q - N * (R \ N.');
  H = [Ar, -B * (R \ B.'); -Qr, -Ar.'];
  [V, D] = eig(H);                         % (Octave 7's ordschur does not reorder here)
  st = real(diag(D)) < 0;
  X = real(V(5:8, st) / V(1:4, st));
  X = 0.5 * (X + X.');
  M.K = (R \ (B.' * X + N.')).';
  Acl = A - B * M.K.';
  % Lyapunov (A-BK)'P + P(A-BK) = -I by the Kronecker form.
  L = kron(eye(4), Acl.') + kron(Acl.', eye(4));
  M.Pl = reshape(L \ (-reshape(eye(4), [], 1)), 4, 4);
  M.Pl = 0.5 * (M.Pl + M.Pl.');
  Pinv = inv(M.Pl);
  ell = cv - wn^2 * M.K;
  lim = 50e-6;
  M.level = min([(0.5 * M.sat)^2 / (ell.' * Pinv * ell), lim^2 / Pinv(1, 1), lim^2 / Pinv(3, 3)]);
end

function f0 = accel0(M, w)
  [f0, ~, ~] = accel(M, w);
end

function [f0, f1, f2] = accel(M, w)
  s = (w - M.c) / M.h;
  q0 = polyval(M.P{1}, s); q1 = polyval(M.P{2}, s) / M.h;
  q2 = polyval(M.P{3}, s) / M.h^2; q3 = polyval(M.P{4}, s) / M.h^3;
  iq = 1 / q0;
  f0 = M.kc * q1 * iq^2;
  f1 = M.kc * (q2 * iq^2 - 2 * q1^2 * iq^3);
  f2 = M.kc * (q3 * iq^2 - 6 * q1 * q2 * iq^3 + 6 * q1^3 * iq^4);
end

function dx = rhs(~, st, M)
  x = st(1); vx = st(2); y = st(3); vy = st(4);
  [f0, f1, f2] = accel(M, x - y + M.d);
  A0 = M.g - f0; A1 = -f1; A2 = -f2;
  q = vx - vy; wn2 = M.wn^2;
  yt = x - A0 / M.a1;
  vyt = vx - A1 * q / M.a1;
  ut = -(M.K(1) * x + M.K(2) * vx + M.K(3) * yt + M.K(4) * vyt);
  r = M.a1 / A1;
  u = r * ut + y - r * yt - (r - 1) * (A0 - (M.sigma - 2 * M.zeta * M.wn) * vx) / wn2 ...
      + (A2 / A1) * q^2 / wn2;               % (10), corrected sign of the last term
  xi = -(2 * M.zeta * M.wn - M.alpha) * vy - wn2 * y + wn2 * u;
  xi = min(max(xi, -M.sat), M.sat);
  dx = [vx; -M.sigma * vx + A0; vy; -M.alpha * vy + xi];
end

function v = lyap_value(st, M)
  x = st(1); vx = st(2); y = st(3); vy = st(4);
  [f0, f1] = accel(M, x - y + M.d);
  z = [x; vx; x - (M.g - f0) / M.a1; vx + f1 * (vx - vy) / M.a1];
  v = z.' * M.Pl * z - M.level;
end

function [value, isterminal, direction] = events(~, st, M, early)
  w = st(1) - st(3) + M.d;
  value = [w - M.wcap; w - M.wesc; st(3) - M.ytr; -st(3) - M.ytr];
  isterminal = [1; 1; 1; 1];
  direction = [-1; 1; 1; 1];
  if early
    value(5, 1) = lyap_value(st, M);
    isterminal(5, 1) = 1;
    direction(5, 1) = -1;
  end
end

function [out, te, nfev] = simulate(M, x0, horizon, early)
  names = {'captured', 'escaped', 'diverged', 'diverged', 'converged'};
  s0 = [x0; 0; 0; 0];
  nfev = 0;
  if early && lyap_value(s0, M) <= 0
    out = 'converged'; te = 0; return;
  end
  opts = odeset('RelTol', 1e-6, 'AbsTol', 1e-9, 'Events', @(t, s) events(t, s, M, early));
  sol = ode45(@(t, s) rhs(t, s, M), [0, horizon], s0, opts);
  % (Octave 7's ode45 reports no evaluation counts: nfev stays 0, printed as null.)
  if isfield(sol, 'ie') && ~isempty(sol.ie)
    out = names{sol.ie(1)}; te = sol.xe(1); return;
  end
  te = sol.x(end);
  if lyap_value(sol.y(:, end), M) <= 0
    out = 'converged';
  else
    out = 'undecided';
  end
end

function [lo, sims] = roa_side(M, direction)
  step = 2.5e-4; tol = 1e-5; xmax = 0.05;
  sims = 0; lo = 0; k = 1;
  while true
    x = min(k * step, xmax);
    sims = sims + 1;
    if strcmp(simulate(M, direction * x, 10, true), 'converged')
      lo = x;
      if x >= xmax, return; end
      k = k + 1;
    else
      hi = x; break;
    end
  end
  while hi - lo > tol
    mid = 0.5 * (lo + hi);
    sims = sims + 1;
    if strcmp(simulate(M, direction * mid, 10, true), 'converged')
      lo = mid;
    else
      hi = mid;
    end
  end
end

warning('off', 'all');  % ode45 warns on every terminal event
args = argv();
here = fileparts(mfilename('fullpath'));
if numel(args) >= 3, data_dir = args{3}; else, data_dir = fullfile(here, '..', '..', 'data'); end
agree = str2double(strsplit(args{1}, ','));
work = str2double(strsplit(args{2}, ','));
M = build_model(data_dir);
printf('{\n "tool": "GNU Octave %s ode45",\n "agree": [', version());
for i = 1:numel(agree)
  [out, te] = simulate(M, agree(i) * 1e-3, 10, true);
  if i > 1, printf(', '); end
  printf('{"x0_mm": %.6g, "outcome": "%s", "t_end_s": %.6g}', agree(i), out, te);
end
printf('],\n');
t0 = tic;
for i = 1:numel(work)
  simulate(M, work(i) * 1e-3, 5, false);
end
tw = toc(t0) / numel(work);
printf(' "work_per_trajectory_s": %.9g,\n "work_rhs_evals_per_trajectory": null,\n', tw);
t0 = tic;
[xl, nl] = roa_side(M, -1);
[xh, nh] = roa_side(M, +1);
tr = toc(t0);
printf(' "roa": {"x_L_mm": %.9g, "x_H_mm": %.9g, "simulations": %d, "wall_s": %.9g},\n', ...
       xl * 1e3, xh * 1e3, nl + nh, tr);
printf(' "d_mm": %.12g, "a1": %.12g, "gains": [%.12g, %.12g, %.12g, %.12g]\n}\n', ...
       M.d * 1e3, M.a1, M.K(1), M.K(2), M.K(3), M.K(4));
