#!/usr/bin/python3
"""Peer of bench/bench_mpc.cpp: the same condensed double-integrator MPC QPs solved by cvxopt's
solvers.qp (interior point, no warm start), the tool the chapter's readers use.

A = [[1, 0.1], [0, 1]], B = [0.005, 0.1]', Q = I, R = 0.1, Qf = P (scipy's DARE), |u| <= 1,
|x_i| <= 5 (easy) or also |velocity| <= 1 (hard), x0 = (4, 0), 50 closed-loop steps, N = 10, 20,
50. Prints, per case, the median time of one solvers.qp call (the matrices are built outside the
timed region) and its mean interior-point iterations.

Run: /usr/bin/python3 bench/mpc_cvxopt_peer.py [repeats]
"""
import statistics
import sys
import time

import numpy as np
import scipy.linalg
from cvxopt import matrix, solvers

A = np.array([[1.0, 0.1], [0.0, 1.0]])
B = np.array([[0.005], [0.1]])
Q = np.eye(2)
R = np.array([[0.1]])


def condensed(n, hard):
    """H, F (g = F x0), inequality rows G U <= h0 - E x0 of the condensed MPC (eqs. 3.55-3.57)."""
    qf = scipy.linalg.solve_discrete_are(A, B, Q, R)
    phi = np.vstack([np.linalg.matrix_power(A, k + 1) for k in range(n)])
    gamma = np.zeros((2 * n, n))
    for k in range(n):
        for j in range(k + 1):
            gamma[2 * k:2 * k + 2, j:j + 1] = np.linalg.matrix_power(A, k - j) @ B
    qbar = scipy.linalg.block_diag(*([Q] * (n - 1) + [qf]))
    h = 2 * (gamma.T @ qbar @ gamma + np.kron(np.eye(n), R))
    f = 2 * gamma.T @ qbar @ phi
    x_max = np.array([5.0, 1.0 if hard else 5.0])
    g_rows = np.vstack([gamma, -gamma, np.eye(n), -np.eye(n)])
    h0 = np.concatenate([np.tile(x_max, n), np.tile(x_max, n), np.ones(n), np.ones(n)])
    e = np.vstack([phi, -phi, np.zeros((2 * n, 2))])
    return h, f, g_rows, h0, e


def run(n, hard, repeats):
    h, f, g_rows, h0, e = condensed(n, hard)
    solvers.options.update({"show_progress": False})
    times, iters = [], []
    for _ in range(repeats):
        x = np.array([4.0, 0.0])
        for _ in range(50):
            args = (matrix(h), matrix(f @ x), matrix(g_rows), matrix(h0 - e @ x))
            t0 = time.perf_counter()
            sol = solvers.qp(*args)
            times.append(time.perf_counter() - t0)
            assert sol["status"] == "optimal"
            iters.append(sol["iterations"])
            u = np.array(sol["x"]).ravel()[0]
            x = A @ x + B.ravel() * u
    return statistics.median(times), statistics.mean(iters)


def main():
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    print("case,N,median_step_us,iterations_per_step")
    for hard in (False, True):
        for n in (10, 20, 50):
            med, it = run(n, hard, repeats)
            print(f"{'hard' if hard else 'easy'},{n},{1e6 * med:.1f},{it:.1f}", flush=True)


if __name__ == "__main__":
    main()
