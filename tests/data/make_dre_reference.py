#!/usr/bin/python3
"""Reference solution of the differential Riccati equation (eqs. 3.15-3.16) for
tests/test_lqr_finite_horizon_continuous.cpp.

    -dP/dt = A'P + PA - P B R^-1 B' P + Q,   P(tf) = Qf,

integrated backward from tf = 2 with scipy's DOP853 at rtol = atol = 1e-13. Writes
dre_reference.csv: one row per time t = 0, 0.1, ..., 2 holding t and P(t) row by row (9 numbers),
and care_reference.csv: scipy's solve_continuous_are for the same (A, B, Q, R), row by row.
Run with /usr/bin/python3 from tests/data.
"""
import numpy as np
from scipy.integrate import solve_ivp
from scipy.linalg import solve_continuous_are

A = np.array([[0.5, 1.0, 0.0], [0.0, -0.3, 1.0], [0.2, 0.0, -1.0]])
B = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
Q = np.array([[1.0, 0.1, 0.0], [0.1, 2.0, 0.0], [0.0, 0.0, 0.5]])
R = np.array([[1.0, 0.2], [0.2, 0.5]])
Qf = np.diag([3.0, 1.0, 2.0])
tf = 2.0
G = B @ np.linalg.solve(R, B.T)


def rhs(t, y):
    P = y.reshape(3, 3)
    dP = -(A.T @ P + P @ A - P @ G @ P + Q)
    return dP.ravel()


times = np.linspace(0.0, tf, 21)
sol = solve_ivp(rhs, (tf, 0.0), Qf.ravel(), method="DOP853", rtol=1e-13, atol=1e-13,
                t_eval=times[::-1], dense_output=False)
assert sol.success
with open("dre_reference.csv", "w") as f:
    f.write("# t, P(t) row-major; A, B, Q, R, Qf, tf in make_dre_reference.py\n")
    for t, y in sorted(zip(sol.t, sol.y.T), key=lambda r: r[0]):
        P = 0.5 * (y.reshape(3, 3) + y.reshape(3, 3).T)
        f.write(",".join(f"{v:.17g}" for v in [t, *P.ravel()]) + "\n")

Pc = solve_continuous_are(A, B, Q, R)
with open("care_reference.csv", "w") as f:
    f.write("# scipy.linalg.solve_continuous_are(A, B, Q, R), row-major; data in make_dre_reference.py\n")
    for row in Pc:
        f.write(",".join(f"{v:.17g}" for v in row) + "\n")
