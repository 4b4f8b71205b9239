#!/usr/bin/python3
"""Seed 000's closed loop and ROA' search written as a SciPy user would (peer of roasweep).

Same model data and law as models/pm_levitation.{h,cpp}:
  * order-5 least-squares fit of 1/B^2(w) in the scaled variable s = (w - c)/h, c and h the
    centre and half-width of the sampled range (data/magnet_axial_field.csv);
  * F_m/m = k C p'/p^2, C = chi/(1+chi/3)/(2 rho mu0) (eq. 1); d solves F_m(d)/m = g;
  * cross-term LQR for (6) with the cost (8) (scipy.linalg.solve_continuous_are);
  * the feedback-linearising law (10) with the CORRECTED last term
    +(1/wn^2)(a''/a')(v_x - v_y)^2 (the seed prints a minus sign; see models/pm_levitation.h);
  * stop events: captured (w < 10 mm), escaped (w > 150 mm), servo travel |y| > 1 m;
    converged = inside the same Lyapunov ellipsoid of the feedback-linearised coordinates.
Integrator: scipy.integrate.solve_ivp, RK45 (its default), rtol 1e-6, atol 1e-9.

Usage: /usr/bin/python3 pm_scipy.py --agree=MM,... --work=MM,... [--data DIR]
Prints one JSON object with the same keys as `roasweep_equal_work engine`.
"""
import argparse
import json
import math
import os
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp
from scipy.linalg import solve_continuous_are, solve_continuous_lyapunov
from scipy.optimize import brentq

HERE = os.path.dirname(os.path.abspath(__file__))

# Parameters (SI), models/pm_levitation.h defaults, vacuum, S = 81.62 mm/s.
RHO, CHI, MU0, G, KSCALE = 7800.0, 1e3, 4e-7 * math.pi, 9.806, 1.0
WN, ZETA, ALPHA, S_RATE = 39.8, 0.7, 67.0, 81.62e-3
RADIUS, ETA = 0.5e-3, 0.0
W_CAPTURE, W_ESCAPE, Y_TRAVEL = 10e-3, 150e-3, 1.0
BETA = 1e-6


class Model:
    def __init__(self, data_dir):
        tab = np.loadtxt(os.path.join(data_dir, "magnet_axial_field.csv"), delimiter=",",
                         skiprows=1)
        w, b = tab[:, 0] * 1e-3, tab[:, 1]
        self.c, self.h = 0.5 * (w[0] + w[-1]), 0.5 * (w[-1] - w[0])
        V = np.vander((w - self.c) / self.h, 6, increasing=True)
        coef = np.linalg.lstsq(V, 1.0 / b**2, rcond=None)[0]
        # p and its w-derivatives as polynomials in s (ascending coefficients).
        P = np.polynomial.Polynomial(coef)
        self.polys = [P.deriv(k) for k in range(4)]
        self.kc = KSCALE * CHI / (1 + CHI / 3) / (2 * RHO * MU0)
        grid = np.linspace(w[0], w[-1], 401)
        ex = [self.accel(x)[0] - G for x in grid]
        i = next(i for i in range(400) if ex[i] * ex[i + 1] <= 0)
        self.d = brentq(lambda x: self.accel(x)[0] - G, grid[i], grid[i + 1], xtol=1e-12)
        self.a1 = -self.accel(self.d)[1]
        self.sigma = 4.5 * ETA / (RHO * RADIUS**2)
        self.sat = ALPHA * S_RATE
        # LQR, cost (8) with the cross term.
        A = np.array([[0, 1, 0, 0], [self.a1, -self.sigma, -self.a1, 0], [0, 0, 0, 1],
                      [0, 0, -WN**2, -2 * ZETA * WN]])
        B = np.array([[0], [0], [0], [WN**2]])
        cv = np.array([[0], [0], [-WN**2], [-(2 * ZETA * WN - ALPHA)]])
        Q = np.zeros((4, 4))
        Q[0, 0] = 1
        Q += BETA * cv @ cv.T
        R = np.array([[BETA * WN**4]])
        N = BETA * WN**2 * cv
        X = solve_continuous_are(A, B, Q, R, s=N)
        self.K = np.linalg.solve(R, B.T @ X + N.T).ravel()
        # Certified neighbourhood: V = z'Pz <= level (models/pm_levitation.cpp).
        Acl = A - B @ self.K[None, :]
        self.P = solve_continuous_lyapunov(Acl.T, -np.eye(4))
        Pinv = np.linalg.inv(self.P)
        ell = cv.ravel() - WN**2 * self.K
        lim = 50e-6
        self.level = min((0.5 * self.sat)**2 / (ell @ Pinv @ ell), lim**2 / Pinv[0, 0],
                         lim**2 / Pinv[2, 2])

    def accel(self, w):
        """F_m/m at distance w and its first two w-derivatives."""
        s = (w - self.c) / self.h
        p0, p1, p2, p3 = (self.polys[k](s) / self.h**k for k in range(4))
        q = 1.0 / p0
        return (self.kc * p1 * q * q,
                self.kc * (p2 * q * q - 2 * p1 * p1 * q**3),
                self.kc * (p3 * q * q - 6 * p1 * p2 * q**3 + 6 * p1**3 * q**4))

    def xi(self, st):
        x, vx, y, vy = st
        f0, f1, f2 = self.accel(x - y + self.d)
        A0, A1, A2 = G - f0, -f1, -f2
        q = vx - vy
        yt = x - A0 / self.a1
        vyt = vx - A1 * q / self.a1
        k1, k2, k3, k4 = self.K
        ut = -(k1 * x + k2 * vx + k3 * yt + k4 * vyt)
        r = self.a1 / A1
        u = (r * ut + y - r * yt - (r - 1) * (A0 - (self.sigma - 2 * ZETA * WN) * vx) / WN**2
             + (A2 / A1) * q * q / WN**2)  # (10), corrected sign of the last term
        return -(2 * ZETA * WN - ALPHA) * vy - WN**2 * y + WN**2 * u

    def rhs(self, t, st):
        x, vx, y, vy = st
        xi = min(max(self.xi(st), -self.sat), self.sat)
        a = G - self.accel(x - y + self.d)[0]
        return [vx, -self.sigma * vx + a, vy, -ALPHA * vy + xi]

    def lyap(self, st):
        x, vx, y, vy = st
        f0, f1, _ = self.accel(x - y + self.d)
        z = np.array([x, vx, x - (G - f0) / self.a1, vx + f1 * (vx - vy) / self.a1])
        return z @ self.P @ z - self.level

    def simulate(self, x0, horizon=10.0, early_stop=True):
        def captured(t, s):
            return s[0] - s[2] + self.d - W_CAPTURE
        captured.terminal, captured.direction = True, -1

        def escaped(t, s):
            return s[0] - s[2] + self.d - W_ESCAPE
        escaped.terminal, escaped.direction = True, 1

        def travel_hi(t, s):
            return s[2] - Y_TRAVEL
        travel_hi.terminal, travel_hi.direction = True, 1

        def travel_lo(t, s):
            return -s[2] - Y_TRAVEL
        travel_lo.terminal, travel_lo.direction = True, 1

        def converged(t, s):
            return self.lyap(s)
        converged.terminal, converged.direction = True, -1

        s0 = [x0, 0.0, 0.0, 0.0]
        if early_stop and self.lyap(s0) <= 0:
            return "converged", 0.0, 0
        events = [captured, escaped, travel_hi, travel_lo]
        if early_stop:
            events.append(converged)
        sol = solve_ivp(self.rhs, (0.0, horizon), s0, method="RK45", rtol=1e-6, atol=1e-9,
                        events=events)
        names = ["captured", "escaped", "diverged", "diverged", "converged"]
        for k, te in enumerate(sol.t_events):
            if len(te):
                return names[k], float(te[0]), sol.nfev
        if not sol.success:
            return "solver_failure", float(sol.t[-1]), sol.nfev
        return ("converged" if self.lyap(sol.y[:, -1]) <= 0 else "undecided",
                float(sol.t[-1]), sol.nfev)


def roa_side(m, direction, step=2.5e-4, tol=1e-5, xmax=0.05):
    """Plain scan outward in steps of `step`, then bisection of the last step to `tol`."""
    sims = 0
    lo, hi = 0.0, None
    k = 1
    while True:
        x = min(k * step, xmax)
        sims += 1
        if m.simulate(direction * x)[0] == "converged":
            lo = x
            if x >= xmax:
                return lo, sims
            k += 1
        else:
            hi = x
            break
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        sims += 1
        if m.simulate(direction * mid)[0] == "converged":
            lo = mid
        else:
            hi = mid
    return lo, sims


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--agree", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--data", default=os.path.join(HERE, "..", "..", "data"))
    a = ap.parse_args()
    m = Model(a.data)
    agree = []
    for x in map(float, a.agree.split(",")):
        out, te, _ = m.simulate(x * 1e-3)
        agree.append({"x0_mm": x, "outcome": out, "t_end_s": te})
    work = [float(v) for v in a.work.split(",")]
    nfev = 0
    t0 = time.perf_counter()
    for x in work:
        nfev += m.simulate(x * 1e-3, horizon=5.0, early_stop=False)[2]
    tw = (time.perf_counter() - t0) / len(work)
    t0 = time.perf_counter()
    xl, nl = roa_side(m, -1)
    xh, nh = roa_side(m, +1)
    tr = time.perf_counter() - t0
    print(json.dumps({
        "tool": "SciPy %s solve_ivp RK45" % __import__("scipy").__version__,
        "agree": agree,
        "work_per_trajectory_s": tw,
        "work_rhs_evals_per_trajectory": nfev / len(work),
        "roa": {"x_L_mm": xl * 1e3, "x_H_mm": xh * 1e3, "simulations": nl + nh, "wall_s": tr},
        "d_mm": m.d * 1e3, "a1": m.a1, "gains": list(m.K),
    }, indent=1))


if __name__ == "__main__":
    sys.exit(main())
