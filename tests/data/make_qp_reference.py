#!/usr/bin/python3
"""Reference solutions of random dense QPs for tests/test_mpc_dense_qp*.cpp, from cvxopt.

    minimize 1/2 z'Hz + g'z  s.t.  l <= Cz <= u,  zl <= z <= zu

Writes tests/data/qp_random.txt: one problem after another, each as
    n m
    H (n rows), g, C (m rows), l, u, zl, zu, z* (cvxopt's solution)
Infinite bounds are written as +-1e300 (the test maps |b| >= 1e300 to infinity). Rows with
l = u are equalities (handed to cvxopt as A z = b). Some problems carry duplicated rows and
rows that are positive multiples of others (redundant, parallel constraints).

Run: /usr/bin/python3 tests/data/make_qp_reference.py
"""
import os

import numpy as np
from cvxopt import matrix, solvers

BIG = 1e300


def random_problem(rng, n, m, n_eq, degenerate):
    a = rng.standard_normal((n, n))
    h = a @ a.T + 0.5 * np.eye(n)
    g = 3.0 * rng.standard_normal(n)
    c = rng.standard_normal((m, n))
    z0 = 0.3 * rng.standard_normal(n)  # a feasible point
    cz0 = c @ z0
    lo = cz0 - rng.uniform(0.05, 1.0, m)
    hi = cz0 + rng.uniform(0.05, 1.0, m)
    for i in range(m):
        r = rng.uniform()
        if r < 0.2:
            lo[i] = -BIG
        elif r < 0.4:
            hi[i] = BIG
    for i in range(min(n_eq, m)):
        lo[i] = hi[i] = cz0[i]
    if degenerate and m >= 6:
        c[m - 1] = c[m - 2]  # duplicated row, same bounds
        lo[m - 1], hi[m - 1] = lo[m - 2], hi[m - 2]
        c[m - 3] = 2.5 * c[m - 4]  # parallel row, consistent tighter bounds
        lo[m - 3] = -BIG if lo[m - 4] <= -BIG else 2.5 * lo[m - 4] + 0.1
        hi[m - 3] = BIG if hi[m - 4] >= BIG else 2.5 * hi[m - 4]
    zl = z0 - rng.uniform(0.1, 1.5, n)
    zu = z0 + rng.uniform(0.1, 1.5, n)
    for j in range(n):
        r = rng.uniform()
        if r < 0.3:
            zl[j] = -BIG
        elif r < 0.5:
            zu[j] = BIG
    return h, g, c, lo, hi, zl, zu


def solve(h, g, c, lo, hi, zl, zu):
    n = len(g)
    rows_g, rhs_g, rows_a, rhs_a = [], [], [], []
    for i in range(c.shape[0]):
        if lo[i] == hi[i]:
            rows_a.append(c[i])
            rhs_a.append(lo[i])
            continue
        if hi[i] < BIG:
            rows_g.append(c[i])
            rhs_g.append(hi[i])
        if lo[i] > -BIG:
            rows_g.append(-c[i])
            rhs_g.append(-lo[i])
    for j in range(n):
        e = np.zeros(n)
        e[j] = 1.0
        if zu[j] < BIG:
            rows_g.append(e)
            rhs_g.append(zu[j])
        if zl[j] > -BIG:
            rows_g.append(-e)
            rhs_g.append(-zl[j])
    solvers.options.update({"show_progress": False, "abstol": 1e-10, "reltol": 1e-10,
                            "feastol": 1e-10, "maxiters": 200})
    args = [matrix(h), matrix(g), matrix(np.array(rows_g)), matrix(np.array(rhs_g))]
    if rows_a:
        a = np.array(rows_a)
        # cvxopt needs rank(A) = rows: keep independent equality rows only
        keep = []
        for i in range(a.shape[0]):
            if np.linalg.matrix_rank(a[keep + [i]]) == len(keep) + 1:
                keep.append(i)
        args += [matrix(a[keep]), matrix(np.array(rhs_a)[keep])]
    sol = solvers.qp(*args)
    assert sol["status"] == "optimal", sol["status"]
    x = np.array(sol["x"]).ravel()
    # Polish: solve the KKT system of the active set cvxopt identified (multiplier > 1e-7),
    # and keep the polished point only when it is feasible with multipliers of the right sign.
    gm, gh = np.array(rows_g), np.array(rhs_g)
    lam = np.array(sol["z"]).ravel()
    act = lam > 1e-7
    eq = np.vstack([args[4]] if len(args) > 4 else [np.zeros((0, n))])
    eqb = np.array(args[5]).ravel() if len(args) > 4 else np.zeros(0)
    nrm = np.vstack([np.array(eq), gm[act]])
    rhs = np.concatenate([eqb, gh[act]])
    k = nrm.shape[0]
    kkt = np.block([[h, nrm.T], [nrm, np.zeros((k, k))]])
    sol_kkt = np.linalg.lstsq(kkt, np.concatenate([-g, rhs]), rcond=None)[0]
    xp, mu = sol_kkt[:n], sol_kkt[n:]
    if (np.all(gm @ xp <= gh + 1e-12) and np.all(mu[len(eqb):] >= -1e-12)
            and np.linalg.norm(xp - x) < 1e-6):
        return xp
    return x


def main():
    rng = np.random.default_rng(20261212)
    cases = []
    for k in range(40):
        n = int(rng.integers(2, 25))
        m = int(rng.integers(0, 2 * n + 1))
        n_eq = int(rng.integers(0, 3)) if k % 3 == 0 else 0
        degenerate = k % 4 == 1
        prob = random_problem(rng, n, m, n_eq, degenerate)
        cases.append(prob + (solve(*prob),))
    out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "qp_random.txt")
    with open(out, "w") as f:
        f.write("# random dense QPs and cvxopt solutions, made by make_qp_reference.py\n")
        for h, g, c, lo, hi, zl, zu, z in cases:
            f.write(f"{len(g)} {c.shape[0]}\n")
            for block in [h, g, c, lo, hi, zl, zu, z]:
                arr = np.atleast_2d(block) if block.ndim == 1 else block
                for row in arr:
                    if row.size:
                        f.write(" ".join(f"{v:.17g}" for v in row) + "\n")
    print(f"wrote {len(cases)} problems to {out}")


if __name__ == "__main__":
    main()
