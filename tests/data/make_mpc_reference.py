#!/usr/bin/python3
"""Closed-loop reference of the exercise-4 MPC for tests/test_mpc_linear_mpc*.cpp, from cvxopt.

The finite-horizon problem (eqs. 3.55-3.57) is posed here in its uncondensed form: states and
inputs are both decision variables and the dynamics are equality constraints, so this is an
independent formulation of what ctrl::LinearMpc condenses. P of eq. 3.22 comes from scipy.

System: A = [[1, 1], [0, 1]], B = [0, 1]', Q = I, R = 10, x0 = (-5.5, 3), -6 <= x1 <= 1,
-5 <= x2 <= 5, |u| <= 1, 20 closed-loop steps.

Writes tests/data/mpc_exercise.txt, one line per case:
    case_id N terminal_radius(-1 for none) qf(0: Q, 1: DARE) feasible cost u_0 ... u_19
(cost is the closed-loop sum of x'Qx + u'Ru over the 20 steps; when the first problem is
infeasible, feasible = 0 and the rest is zero).

Run: /usr/bin/python3 tests/data/make_mpc_reference.py
"""
import os

import numpy as np
import scipy.linalg
from cvxopt import matrix, solvers

A = np.array([[1.0, 1.0], [0.0, 1.0]])
B = np.array([[0.0], [1.0]])
Q = np.eye(2)
R = np.array([[10.0]])
X_MIN, X_MAX = np.array([-6.0, -5.0]), np.array([1.0, 5.0])
U_MAX = 1.0
X0 = np.array([-5.5, 3.0])
STEPS = 20


def solve_mpc(x0, n, qf, r_n):
    """Uncondensed QP in w = (x_1..x_N, u_0..u_{N-1}); returns u_0 or None when infeasible."""
    nx, nu = 2, 1
    nw = n * nx + n * nu
    xi = lambda k: slice((k - 1) * nx, k * nx)  # x_k, k = 1..N
    ui = lambda k: slice(n * nx + k * nu, n * nx + (k + 1) * nu)
    p = np.zeros((nw, nw))
    for k in range(1, n + 1):
        p[xi(k), xi(k)] = 2 * (qf if k == n else Q)
    for k in range(n):
        p[ui(k), ui(k)] = 2 * R
    q = np.zeros(nw)
    aeq, beq = [], []
    for k in range(n):  # x_{k+1} - A x_k - B u_k = 0
        rows = np.zeros((nx, nw))
        rows[:, xi(k + 1)] = np.eye(nx)
        if k > 0:
            rows[:, xi(k)] = -A
        rows[:, ui(k)] = -B
        aeq.append(rows)
        beq.append(A @ x0 if k == 0 else np.zeros(nx))
    if r_n == 0:
        rows = np.zeros((nx, nw))
        rows[:, xi(n)] = np.eye(nx)
        aeq.append(rows)
        beq.append(np.zeros(nx))
    gin, hin = [], []
    for k in range(1, n + 1):
        for i in range(nx):
            e = np.zeros(nw)
            e[xi(k).start + i] = 1
            gin += [e, -e]
            hin += [X_MAX[i], -X_MIN[i]]
            if k == n and r_n > 0 and np.isfinite(r_n):
                gin += [e, -e]
                hin += [r_n, r_n]
    for k in range(n):
        e = np.zeros(nw)
        e[ui(k).start] = 1
        gin += [e, -e]
        hin += [U_MAX, U_MAX]
    solvers.options.update({"show_progress": False, "abstol": 1e-11, "reltol": 1e-11,
                            "feastol": 1e-11, "maxiters": 200})
    sol = solvers.qp(matrix(p), matrix(q), matrix(np.array(gin)), matrix(np.array(hin)),
                     matrix(np.vstack(aeq)), matrix(np.concatenate(beq)))
    if sol["status"] != "optimal":
        return None
    w = np.array(sol["x"]).ravel()
    # An infeasible QP can end as "optimal" only with violated constraints: verify.
    if np.max(np.array(gin) @ w - np.array(hin)) > 1e-6 or \
            np.max(np.abs(np.vstack(aeq) @ w - np.concatenate(beq))) > 1e-6:
        return None
    return w[ui(0)]


def closed_loop(n, qf, r_n):
    x = X0.copy()
    cost, inputs = 0.0, []
    for _ in range(STEPS):
        u = solve_mpc(x, n, qf, r_n)
        if u is None:
            return None
        cost += x @ Q @ x + u @ R @ u
        inputs.append(u[0])
        x = A @ x + B @ u
    return cost, inputs


def main():
    p_dare = scipy.linalg.solve_discrete_are(A, B, Q, R)
    cases = [(0, 3, -1.0, 0), (1, 3, -1.0, 1)]
    cases += [(2 + n, n, 0.0, 1) for n in range(2, 11)]
    out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "mpc_exercise.txt")
    with open(out, "w") as f:
        f.write("# case N r_N(-1: none) qf(0: Q, 1: DARE) feasible cost u_0..u_19; "
                "made by make_mpc_reference.py\n")
        for case, n, r_n, qf_kind in cases:
            qf = p_dare if qf_kind else Q
            res = closed_loop(n, qf, np.inf if r_n < 0 else r_n)
            feasible = res is not None
            cost, inputs = res if feasible else (0.0, [0.0] * STEPS)
            f.write(f"{case} {n} {r_n:g} {qf_kind} {int(feasible)} {cost:.17g} " +
                    " ".join(f"{u:.17g}" for u in inputs) + "\n")
            print(case, n, r_n, qf_kind, feasible, round(cost, 2))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
