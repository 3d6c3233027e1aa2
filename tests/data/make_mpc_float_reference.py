#!/usr/bin/python3
"""Closed-loop references for the float tests of DeltaUMpc, TimeVaryingMpc and LinearMpc
(tests/test_mpc_delta_u_mpc_float.cpp, tests/test_mpc_time_varying_mpc_float.cpp,
tests/test_mpc_linear_mpc_float.cpp), from cvxopt.

Each step's finite-horizon problem is posed here in its uncondensed form: the states x_1..x_N and
the inputs u_0..u_{N-1} are all decision variables and the dynamics are equality constraints, so
this is an independent formulation of what the controllers condense. The cost is ctrl's
1/2-weighted one. Each step's solution is exact: cvxopt's solution suggests the
active set, whose equality-constrained QP is solved directly and certified by the KKT conditions
(feasibility and stationarity to 1e-12 and 1e-10, nonnegative multipliers); the script stops when
no certificate holds, when the certified objective is above that of an optimal cvxopt solution,
or when a bound that the tests rely on is never active.

  0. DeltaUMpc: the damped mass of tests/test_mpc_delta_u_mpc.cpp, A = [[1, 0.1], [-0.05, 0.95]],
     B = [0.005, 0.1]', y = x1, N = 15, minimizing
         sum_{k=1}^{N} 1/2 Qy (y_k - r)^2 + sum_{k=0}^{N-1} 1/2 R (u_k - u_{k-1})^2
     (Qy = 10, R = 0.1, u_{-1} the input applied last) subject to |u_k| <= 2, |u_k - u_{k-1}| <= 0.2
     and the velocity x2_k <= 0.3 (k = 1..N), tracking r = 0.8 from rest with u_{-1} = 0 for 150
     closed-loop steps on the model itself. Also the condition number of the condensed Hessian
     H = 2(Qy G'G + R I), G the map from the increments to y_1..y_N, and the largest norm of a row
     of the map from the increments to the predicted velocities.
  1. TimeVaryingMpc: the drifting oscillator of tests/test_mpc_time_varying_plant.hpp (stage k:
     w = 1 + 0.1 k, b = 0.1 + 0.01 k, A_k = [[1, 0.1], [-0.1 w, 0.98]], B_k = [0.005, b]',
     c_k = [0.002, -0.01 sin(0.5 k)]') on a receding horizon, N = 8: step t holds the stages
     t..t+N-1 and minimizes
         sum_{k<N} 1/2 (x_k' Q x_k + R u_k^2) + 1/2 x_N' Qf x_N
     (Q = diag(1.5, 0.5), R = 0.02, Qf = 5 I) subject to x_{k+1} = A x_k + B u_k + c,
     |u_k| <= 0.5 and (-2, -0.3) <= x_k <= (2, 1) (k = 1..N), from x_0 = (0.5, 0) for 60 steps on
     the plant's stage t. Also, per step, the condition number of the condensed Hessian
     H = 2(Gamma' Qbar Gamma + R I) and the largest norm of a row of Gamma.

  2. LinearMpc: the double integrator of tests/test_mpc_linear_mpc_float.cpp,
     A = [[1, 0.1], [0, 1]], B = [0.005, 0.1]', N = 20, Q = I, R = 0.1, Qf = 10 I, |u| <= 1,
     |x1| <= 5, |x2| <= 1, from x_0 = (4, 0) for 60 steps (the regulator of case 1 with one
     stage throughout and c = 0).

Writes tests/data/mpc_float_reference.txt: '#' lines are comments; then one line per closed-loop
step, with 17 significant digits,
    case u_0 velocity kappa row_norm
where u_0 is the applied input of the step; velocity is the plan's largest x2_k (case 0), its
smallest (case 1) or its largest |x2_k| (case 2), over k = 1..N; kappa is the condition number
of the step's condensed Hessian, and row_norm the largest norm of a velocity row (case 0) or of
a row of Gamma (cases 1 and 2).

Run: /usr/bin/python3 tests/data/make_mpc_float_reference.py
"""
import os

import numpy as np
import scipy.optimize
from cvxopt import matrix, solvers

ACTIVE_TOL = 1e-7  # a bound counts as active when the plan is this close to it
# cvxopt's solution seeds the working set: tolerances of 1e-10 where it reaches them (it stops
# short on some steps), else its defaults.
TIGHT_OPTIONS = {"show_progress": False, "maxiters": 200, "abstol": 1e-10, "reltol": 1e-10,
                 "feastol": 1e-10}
CVXOPT_OPTIONS = {"show_progress": False, "maxiters": 200}


class Qp:
    """minimize 1/2 w'Pw + q'w subject to G w <= h and E w = e, w = (x_1..x_N, u_0..u_{N-1})."""

    def __init__(self, nx, nu, n):
        self.nx, self.nu, self.n = nx, nu, n
        nw = n * (nx + nu)
        self.p, self.q = np.zeros((nw, nw)), np.zeros(nw)
        self.g, self.h, self.e, self.b = [], [], [], []

    def x(self, k):  # x_k, k = 1..N
        return slice((k - 1) * self.nx, k * self.nx)

    def u(self, k):  # u_k, k = 0..N-1
        start = self.n * self.nx + k * self.nu
        return slice(start, start + self.nu)

    def row(self, pairs):
        r = np.zeros(self.q.size)
        for index, value in pairs:
            r[index] += value
        return r

    def at_most(self, pairs, bound):
        if np.isfinite(bound):
            self.g.append(self.row(pairs))
            self.h.append(bound)

    def dynamics(self, k, a, b, c, x0):
        """x_{k+1} = A x_k + B u_k + c (x_0 given)."""
        for i in range(self.nx):
            pairs = [(self.x(k + 1).start + i, 1.0)]
            pairs += [(self.u(k).start + j, -b[i, j]) for j in range(self.nu)]
            rhs = c[i]
            if k == 0:
                rhs += a[i] @ x0
            else:
                pairs += [(self.x(k).start + j, -a[i, j]) for j in range(self.nx)]
            self.e.append(self.row(pairs))
            self.b.append(rhs)

    def solve(self):
        """The exact minimizer, certified by its KKT conditions: feasible to 1e-12, its working
        rows met with equality, and stationary to 1e-10 with nonnegative multipliers. cvxopt's
        solution suggests the working set, its rows of clearly positive multiplier (thresholds
        1e-6, 1e-8, 1e-4 of the largest); each candidate set's equality-constrained QP is
        solved directly (its KKT system) and the first one certified wins."""
        g, h, e, b = np.array(self.g), np.array(self.h), np.array(self.e), np.array(self.b)
        for options in (TIGHT_OPTIONS, CVXOPT_OPTIONS):
            solvers.options.clear()
            solvers.options.update(options)
            sol = solvers.qp(matrix(self.p), matrix(self.q), matrix(g), matrix(h), matrix(e),
                             matrix(b))
            if sol["status"] == "optimal":
                break
        assert sol["status"] in ("optimal", "unknown"), sol["status"]
        w, z = np.array(sol["x"]).ravel(), np.array(sol["z"]).ravel()
        for threshold in (1e-6, 1e-8, 1e-4):
            working = z > threshold * max(1.0, z.max())
            ae = np.vstack([e, g[working]])
            kkt = np.block([[self.p, ae.T], [ae, np.zeros((ae.shape[0], ae.shape[0]))]])
            solution = np.linalg.lstsq(kkt, np.concatenate([-self.q, b, h[working]]),
                                       rcond=None)[0]
            x = solution[:w.size]
            # Multipliers nu (free) of the dynamics and lambda >= 0 of the working rows with
            # P x + q + E'nu + G_w'lambda = 0, by nonnegative least squares (nu = nu+ - nu-):
            # at a degenerate vertex the working rows outnumber what x needs and the
            # multipliers are not unique, so a least-squares solve may miss the nonnegative one.
            normals = np.hstack([e.T, -e.T, g[working].T])
            _, stationarity = scipy.optimize.nnls(normals, -(self.p @ x + self.q), maxiter=5000)
            if (np.max(g @ x - h) <= 1e-12 and np.max(np.abs(e @ x - b)) <= 1e-12 and
                    np.max(np.abs(g[working] @ x - h[working]), initial=0.0) <= 1e-12 and
                    stationarity <= 1e-10):
                break
        else:
            raise AssertionError("no working set from cvxopt's solution passes the certificate")
        if sol["status"] == "optimal":
            value = lambda v: 0.5 * v @ self.p @ v + self.q @ v
            assert value(x) <= value(w) + 1e-9 * (1 + abs(value(w))), "worse than cvxopt's"
        else:  # cvxopt stopped early; its iterate only suggested the working set
            print(f"  a step where cvxopt stopped with status {sol['status']}, certified anyway")
        return x


def condition(h):
    eig = np.linalg.eigvalsh(h)
    return eig[-1] / eig[0]


def delta_u_case():
    a = np.array([[1.0, 0.1], [-0.05, 0.95]])
    b = np.array([[0.005], [0.1]])
    n, qy, r_weight, ref, steps = 15, 10.0, 0.1, 0.8, 150
    u_bound, du_bound, v_max = 2.0, 0.2, 0.3
    # G and the velocity map V, column j the response to a unit increment at stage j.
    g, v = np.zeros((n, n)), np.zeros((n, n))
    for j in range(n):
        x, u = np.zeros(2), 0.0
        for k in range(n):
            u += 1.0 if k == j else 0.0
            x = a @ x + b[:, 0] * u
            g[k, j], v[k, j] = x[0], x[1]
    kappa = condition(2 * qy * g.T @ g + 2 * r_weight * np.eye(n))
    row_norm = np.max(np.linalg.norm(v, axis=1))
    x, u_prev, rows = np.zeros(2), 0.0, []
    increment_active = velocity_active = False
    for _ in range(steps):
        qp = Qp(2, 1, n)
        for k in range(1, n + 1):  # 1/2 Qy (x1_k - r)^2
            i = qp.x(k).start
            qp.p[i, i] += qy
            qp.q[i] -= qy * ref
            qp.at_most([(qp.x(k).start + 1, 1.0)], v_max)
        for k in range(n):
            uk = qp.u(k).start
            qp.dynamics(k, a, b, np.zeros(2), x)
            qp.at_most([(uk, 1.0)], u_bound)
            qp.at_most([(uk, -1.0)], u_bound)
            qp.p[uk, uk] += r_weight  # 1/2 R (u_k - u_{k-1})^2
            if k == 0:
                qp.q[uk] -= r_weight * u_prev
                qp.at_most([(uk, 1.0)], du_bound + u_prev)
                qp.at_most([(uk, -1.0)], du_bound - u_prev)
            else:
                ul = qp.u(k - 1).start
                qp.p[ul, ul] += r_weight
                qp.p[uk, ul] -= r_weight
                qp.p[ul, uk] -= r_weight
                qp.at_most([(uk, 1.0), (ul, -1.0)], du_bound)
                qp.at_most([(uk, -1.0), (ul, 1.0)], du_bound)
        w = qp.solve()
        u0 = w[qp.u(0)][0]
        velocity = np.max(w[1:2 * n:2])
        increment_active |= abs(u0 - u_prev) >= du_bound - ACTIVE_TOL
        velocity_active |= velocity >= v_max - ACTIVE_TOL
        rows.append((u0, velocity))
        x, u_prev = a @ x + b[:, 0] * u0, u0
    print(f"delta-u: kappa(H) = {kappa:.4g}, velocity row norm {row_norm:.4g}, "
          f"final y - r = {x[0] - ref:.3g}")
    assert increment_active and velocity_active, "the increment and the velocity bound must bind"
    return (kappa, row_norm), rows


def time_varying_stage(k):
    w, b = 1.0 + 0.1 * k, 0.1 + 0.01 * k
    return (np.array([[1.0, 0.1], [-0.1 * w, 0.98]]), np.array([[0.005], [b]]),
            np.array([0.002, -0.01 * np.sin(0.5 * k)]))


def regulator_loop(name, stage, n, steps, q, r_weight, qf, x_min, x_max, u_bound, x0):
    """The closed loop of the regulator whose step t holds the stages stage(t) .. stage(t+N-1);
    per step: u_0, the plan's x2_1..x2_N, kappa(H) and the largest norm of a row of Gamma."""
    x, rows = np.array(x0), []
    for t in range(steps):
        stages = [stage(t + k) for k in range(n)]
        # Gamma column by column: the response of x_1..x_N to a unit input at stage j.
        gamma, weighted = np.zeros((2 * n, n)), np.zeros((2 * n, n))
        for j in range(n):
            xj = np.zeros(2)
            for k, (a, b, _) in enumerate(stages):
                xj = a @ xj + b[:, 0] * (1.0 if k == j else 0.0)
                gamma[2 * k:2 * k + 2, j] = xj
                weighted[2 * k:2 * k + 2, j] = (q if k + 1 < n else qf) @ xj
        kappa = condition(2 * gamma.T @ weighted + 2 * r_weight * np.eye(n))
        row_norm = np.max(np.linalg.norm(gamma, axis=1))
        qp = Qp(2, 1, n)
        for k, (a, b, c) in enumerate(stages):
            qp.dynamics(k, a, b, c, x)
            uk = qp.u(k).start
            qp.p[uk, uk] += r_weight
            qp.at_most([(uk, 1.0)], u_bound)
            qp.at_most([(uk, -1.0)], u_bound)
            qp.p[qp.x(k + 1), qp.x(k + 1)] += q if k + 1 < n else qf
            for i in range(2):
                qp.at_most([(qp.x(k + 1).start + i, 1.0)], x_max[i])
                qp.at_most([(qp.x(k + 1).start + i, -1.0)], -x_min[i])
        w = qp.solve()
        u0 = w[qp.u(0)][0]
        rows.append((u0, w[1:2 * n:2], kappa, row_norm))
        a, b, c = stage(t)
        x = a @ x + b[:, 0] * u0 + c
    print(f"{name}: kappa(H) up to {max(r[2] for r in rows):.4g}, "
          f"final |x| = {np.linalg.norm(x):.3g}")
    return rows


def time_varying_case():
    rows = regulator_loop("time-varying", time_varying_stage, n=8, steps=60,
                          q=np.diag([1.5, 0.5]), r_weight=0.02, qf=5.0 * np.eye(2),
                          x_min=np.array([-2.0, -0.3]), x_max=np.array([2.0, 1.0]), u_bound=0.5,
                          x0=[0.5, 0.0])
    assert any(abs(u) >= 0.5 - ACTIVE_TOL for u, _, _, _ in rows), "the input bound must bind"
    assert any(v.min() <= -0.3 + ACTIVE_TOL for _, v, _, _ in rows), "the velocity bound must bind"
    return [(u, v.min(), kappa, row_norm) for u, v, kappa, row_norm in rows]


def linear_case():
    a, b = np.array([[1.0, 0.1], [0.0, 1.0]]), np.array([[0.005], [0.1]])
    rows = regulator_loop("linear", lambda k: (a, b, np.zeros(2)), n=20, steps=60, q=np.eye(2),
                          r_weight=0.1, qf=10.0 * np.eye(2), x_min=np.array([-5.0, -1.0]),
                          x_max=np.array([5.0, 1.0]), u_bound=1.0, x0=[4.0, 0.0])
    assert any(np.abs(v).max() >= 1 - ACTIVE_TOL for _, v, _, _ in rows), "|x2| <= 1 must bind"
    return [(u, np.abs(v).max(), kappa, row_norm) for u, v, kappa, row_norm in rows]


def fmt(values):
    return " ".join(f"{v:.17g}" for v in values)


def main():
    out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "mpc_float_reference.txt")
    (kappa, row_norm), delta_u = delta_u_case()
    lines = ["# Closed loops of DeltaUMpc, TimeVaryingMpc and LinearMpc from cvxopt (uncondensed "
             "QPs, polished);",
             "# made by make_mpc_float_reference.py, whose docstring gives the format.",
             "# case u_0 velocity kappa row_norm"]
    lines += [fmt((0, u, v, kappa, row_norm)) for u, v in delta_u]
    lines += [fmt((1,) + row) for row in time_varying_case()]
    lines += [fmt((2,) + row) for row in linear_case()]
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
