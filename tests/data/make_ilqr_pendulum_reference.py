#!/usr/bin/python3
"""Optimal costs of the pendulum swing-up of tests/test_ilqr_ilqr_float.cpp, from scipy.

The problem: the pendulum of Example 3.3.1 (m = l = 1, g = 9.81; theta from upright,
theta'' = g sin(theta) + u), discretized by the classical RK4 step over dt = 0.05 s with u held,
from x_0 = (2.8, 0) over N = 60 steps, minimizing ctrl's 1/2-weighted cost
    J = sum_{t<N} 1/2 (x_t' Q x_t + R u_t^2) + 1/2 x_N' Qf x_N,
Q = diag(1, 0.1), R = 0.05, Qf = 100 I; once without bounds and once with |u_t| <= 4.

Here it is solved by single shooting: J as a function of the inputs alone, its exact gradient by
the adjoint recursion through the RK4 step's Jacobians, minimized by scipy's L-BFGS-B from
u = 0 (the start of Ilqr::solve). This is a method independent of iLQR and DDP (no Riccati
recursion, no line search on a feedback policy). The script prints the largest entry of the
projected gradient and stops when it exceeds 1e-4, or when the bound is never active. (When this
file was made, ctrl's double DDP reached these costs to 2e-13 relative and its iLQR to 8e-11.)

Writes tests/data/ilqr_pendulum_reference.txt: '#' lines are comments; then one line per
problem, with 17 significant digits:
    bounded(0 or 1) J

Run: /usr/bin/python3 tests/data/make_ilqr_pendulum_reference.py
"""
import os

import numpy as np
import scipy.optimize

N, DT = 60, 0.05
Q, R, QF = np.diag([1.0, 0.1]), 0.05, 100.0 * np.eye(2)
X0 = np.array([2.8, 0.0])
G = 9.81
U_BOUND = 4.0


def f(x, u):
    return np.array([x[1], G * np.sin(x[0]) + u])


def f_x(x):
    return np.array([[0.0, 1.0], [G * np.cos(x[0]), 0.0]])


F_U = np.array([0.0, 1.0])


def step(x, u):
    """The RK4 step and its Jacobians with respect to x and u, by the chain rule."""
    k1 = f(x, u)
    k1_x, k1_u = f_x(x), F_U
    y2 = x + DT / 2 * k1
    k2 = f(y2, u)
    k2_x = f_x(y2) @ (np.eye(2) + DT / 2 * k1_x)
    k2_u = f_x(y2) @ (DT / 2 * k1_u) + F_U
    y3 = x + DT / 2 * k2
    k3 = f(y3, u)
    k3_x = f_x(y3) @ (np.eye(2) + DT / 2 * k2_x)
    k3_u = f_x(y3) @ (DT / 2 * k2_u) + F_U
    y4 = x + DT * k3
    k4 = f(y4, u)
    k4_x = f_x(y4) @ (np.eye(2) + DT * k3_x)
    k4_u = f_x(y4) @ (DT * k3_u) + F_U
    return (x + DT / 6 * (k1 + 2 * k2 + 2 * k3 + k4),
            np.eye(2) + DT / 6 * (k1_x + 2 * k2_x + 2 * k3_x + k4_x),
            DT / 6 * (k1_u + 2 * k2_u + 2 * k3_u + k4_u))


def cost_and_gradient(u):
    xs, jacobians, cost = [X0], [], 0.0
    for t in range(N):
        cost += 0.5 * (xs[t] @ Q @ xs[t] + R * u[t] ** 2)
        x_next, a, b = step(xs[t], u[t])
        xs.append(x_next)
        jacobians.append((a, b))
    cost += 0.5 * xs[N] @ QF @ xs[N]
    adjoint, gradient = QF @ xs[N], np.zeros(N)  # adjoint = dJ/dx_{t+1}
    for t in reversed(range(N)):
        a, b = jacobians[t]
        gradient[t] = R * u[t] + b @ adjoint
        adjoint = Q @ xs[t] + a.T @ adjoint
    return cost, gradient


def main():
    lines = ["# Optimal costs of the pendulum swing-up (scipy L-BFGS-B, single shooting); made by",
             "# make_ilqr_pendulum_reference.py, whose docstring gives the format.",
             "# bounded J"]
    for bounded in (False, True):
        bounds = [(-U_BOUND, U_BOUND)] * N if bounded else None
        result = scipy.optimize.minimize(
            cost_and_gradient, np.zeros(N), jac=True, method="L-BFGS-B", bounds=bounds,
            options=dict(maxiter=20000, maxfun=50000, ftol=1e-16, gtol=1e-12, maxcor=50))
        cost, gradient = cost_and_gradient(result.x)
        # The projected gradient: zero where an input sits at a bound and J would decrease
        # only by leaving the box.
        projected = gradient.copy()
        if bounded:
            projected[(result.x >= U_BOUND) & (gradient < 0)] = 0
            projected[(result.x <= -U_BOUND) & (gradient > 0)] = 0
        active = int(np.sum(np.abs(result.x) >= U_BOUND)) if bounded else 0
        print(f"bounded {bounded}: J = {cost:.17g}, projected gradient "
              f"{np.abs(projected).max():.3g}, {result.nit} iterations, {active} inputs at "
              f"the bound, {result.message}")
        assert np.abs(projected).max() <= 1e-4, "not converged"
        assert not bounded or active > 0, "the bound must be active"
        lines.append(f"{int(bounded)} {cost:.17g}")
    out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "ilqr_pendulum_reference.txt")
    with open(out, "w") as f_out:
        f_out.write("\n".join(lines) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
