#!/usr/bin/python3
"""Reference optimum of a small constrained trajectory problem for
tests/test_ilqr_constrained_ilqr_unicycle.cpp, from scipy.optimize (SLSQP, cross-checked by
trust-constr).

Problem (the same numbers are written into the test): the extended unicycle of Example 3.1.2,
state (px, py, v, theta), input (a, omega), discretized by forward Euler,
    x_{t+1} = x_t + dt (v cos theta, v sin theta, a, omega),  dt = 0.5,  N = 20,
from x_0 = (0, 0, 0, 0.6) toward the goal g = (5, 5, 0, pi/2), minimizing the 1/2-weighted cost
    J = sum_{t<N} 1/2 u_t' R u_t + 1/2 (x_N - g)' Qf (x_N - g),  R = I, Qf = diag(100, 100, 10, 10),
subject to |a| <= 0.5, |omega| <= 0.3 and two circular obstacles as stage state constraints,
    r_k^2 - (px_t - cx_k)^2 - (py_t - cy_k)^2 <= 0,  t = 0..N-1,
centres (1.5, 1.0) and (3.5, 4.2), radius 0.8.

The NLP is posed uncondensed (states and inputs are both variables, the dynamics are equality
constraints), an independent formulation of the single-shooting problem the iLQR solves, with
exact gradients and Jacobians. It is nonconvex: SLSQP is started from rest (the states at x_0,
zero inputs) and from 20 perturbed starts; the cheapest feasible solution is kept, and
trust-constr restarted from it must agree to 1e-8 in cost.

Writes tests/data/unicycle_obstacles_reference.txt:
    line 1: J*, max constraint violation (dynamics, obstacles, bounds), number of optimal
            solutions found among the starts (within 1e-9 relative of J*)
    N lines: u_t (a, omega)
    N+1 lines: x_t (px, py, v, theta)

Run: /usr/bin/python3 tests/data/make_unicycle_obstacles_reference.py
"""
import os
import warnings

import numpy as np
from scipy.optimize import Bounds, NonlinearConstraint, minimize

N, DT = 20, 0.5
NX, NU = 4, 2
X0 = np.array([0.0, 0.0, 0.0, 0.6])
GOAL = np.array([5.0, 5.0, 0.0, np.pi / 2])
R = np.eye(NU)
QF = np.diag([100.0, 100.0, 10.0, 10.0])
OBSTACLES = [(1.5, 1.0, 0.8), (3.5, 4.2, 0.8)]
U_MAX = np.array([0.5, 0.3])
NW = N * NX + N * NU  # w = (x_1..x_N, u_0..u_{N-1})


def split(w):
    xs = np.vstack([X0, w[: N * NX].reshape(N, NX)])
    us = w[N * NX :].reshape(N, NU)
    return xs, us


def xi(t):  # columns of x_t in w, t = 1..N
    return slice((t - 1) * NX, t * NX)


def ui(t):  # columns of u_t in w, t = 0..N-1
    return slice(N * NX + t * NU, N * NX + (t + 1) * NU)


def step(x, u):
    return x + DT * np.array([x[2] * np.cos(x[3]), x[2] * np.sin(x[3]), u[0], u[1]])


def step_jacobians(x, u):
    a = np.eye(NX)
    a[0, 2] = DT * np.cos(x[3])
    a[0, 3] = -DT * x[2] * np.sin(x[3])
    a[1, 2] = DT * np.sin(x[3])
    a[1, 3] = DT * x[2] * np.cos(x[3])
    b = np.zeros((NX, NU))
    b[2, 0] = b[3, 1] = DT
    return a, b


def cost(w):
    xs, us = split(w)
    d = xs[N] - GOAL
    return 0.5 * sum(u @ R @ u for u in us) + 0.5 * d @ QF @ d


def cost_gradient(w):
    xs, us = split(w)
    g = np.zeros(NW)
    for t in range(N):
        g[ui(t)] = R @ us[t]
    g[xi(N)] = QF @ (xs[N] - GOAL)
    return g


def cost_hessian(_w):
    h = np.zeros((NW, NW))
    for t in range(N):
        h[ui(t), ui(t)] = R
    h[xi(N), xi(N)] = QF
    return h


def dynamics(w):  # x_{t+1} - f(x_t, u_t) = 0
    xs, us = split(w)
    return np.concatenate([xs[t + 1] - step(xs[t], us[t]) for t in range(N)])


def dynamics_jacobian(w):
    xs, us = split(w)
    jac = np.zeros((N * NX, NW))
    for t in range(N):
        rows = slice(t * NX, (t + 1) * NX)
        a, b = step_jacobians(xs[t], us[t])
        jac[rows, xi(t + 1)] = np.eye(NX)
        if t > 0:
            jac[rows, xi(t)] = -a
        jac[rows, ui(t)] = -b
    return jac


def clearance(w):  # (px - cx)^2 + (py - cy)^2 - r^2 >= 0 at t = 1..N-1 (x_0 is fixed)
    xs, _ = split(w)
    return np.array(
        [
            (xs[t, 0] - cx) ** 2 + (xs[t, 1] - cy) ** 2 - r * r
            for t in range(1, N)
            for cx, cy, r in OBSTACLES
        ]
    )


def clearance_jacobian(w):
    xs, _ = split(w)
    jac = np.zeros((len(OBSTACLES) * (N - 1), NW))
    row = 0
    for t in range(1, N):
        for cx, cy, _r in OBSTACLES:
            jac[row, xi(t).start] = 2 * (xs[t, 0] - cx)
            jac[row, xi(t).start + 1] = 2 * (xs[t, 1] - cy)
            row += 1
    return jac


LOWER = np.concatenate([np.full(N * NX, -np.inf), np.tile(-U_MAX, N)])
UPPER = np.concatenate([np.full(N * NX, np.inf), np.tile(U_MAX, N)])


def violation(w):
    return max(
        np.abs(dynamics(w)).max(),
        max(0.0, -clearance(w).min()),
        max(0.0, (LOWER - w).max(), (w - UPPER).max()),
    )


def slsqp(w0):
    constraints = [
        {"type": "eq", "fun": dynamics, "jac": dynamics_jacobian},
        {"type": "ineq", "fun": clearance, "jac": clearance_jacobian},
    ]
    bounds = list(
        zip(np.where(np.isfinite(LOWER), LOWER, None), np.where(np.isfinite(UPPER), UPPER, None))
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return minimize(
            cost, w0, jac=cost_gradient, method="SLSQP", bounds=bounds, constraints=constraints,
            options={"maxiter": 2000, "ftol": 1e-15},
        )


def main():
    rest = np.concatenate([np.tile(X0, N), np.zeros(N * NU)])
    rng = np.random.default_rng(20261223)
    starts = [rest] + [rest + 0.3 * rng.standard_normal(NW) for _ in range(20)]
    results = [r for r in map(slsqp, starts) if r.success and violation(r.x) < 1e-9]
    best = min(results, key=lambda r: r.fun)
    same = sum(abs(r.fun - best.fun) <= 1e-9 * abs(best.fun) for r in results)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        check = minimize(
            cost, best.x, jac=cost_gradient, hess=cost_hessian, method="trust-constr",
            bounds=Bounds(LOWER, UPPER),
            constraints=[
                NonlinearConstraint(dynamics, 0.0, 0.0, jac=dynamics_jacobian),
                NonlinearConstraint(clearance, 0.0, np.inf, jac=clearance_jacobian),
            ],
            options={"maxiter": 5000, "gtol": 1e-12, "xtol": 1e-14},
        )
    if not abs(check.fun - best.fun) <= 1e-8 * abs(best.fun):
        raise SystemExit(f"trust-constr {check.fun!r} disagrees with SLSQP {best.fun!r}")

    xs, us = split(best.x)
    here = os.path.dirname(os.path.abspath(__file__))
    path = os.path.join(here, "unicycle_obstacles_reference.txt")
    with open(path, "w") as out:
        out.write(
            "# made by make_unicycle_obstacles_reference.py"
            " (scipy.optimize SLSQP, checked by trust-constr)\n"
        )
        out.write(
            f"# J* = {best.fun!r} (trust-constr {check.fun!r});"
            f" {same} of {len(starts)} starts reach it\n"
        )
        out.write(
            "# cost, max violation, starts reaching the optimum;"
            " then u_0..u_{N-1}; then x_0..x_N\n"
        )
        out.write(f"{best.fun!r} {violation(best.x)!r} {same}\n")
        for u in us:
            out.write(" ".join(repr(float(v)) for v in u) + "\n")
        for x in xs:
            out.write(" ".join(repr(float(v)) for v in x) + "\n")
    print(f"J* = {best.fun!r}, violation {violation(best.x):.2e}, {same} of {len(starts)} starts, "
          f"trust-constr {check.fun!r}")


if __name__ == "__main__":
    main()
