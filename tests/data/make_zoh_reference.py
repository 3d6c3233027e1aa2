#!/usr/bin/env python3
"""Writes zoh_reference.txt: continuous pairs (A, B), a step dt, and their exact zero-order-hold
discretization computed by scipy.linalg.expm of the block matrix [[A, B], [0, 0]] dt.

Run from this folder with Debian's Python: /usr/bin/python3 make_zoh_reference.py
Layout: for each case a line "n m dt", then A (n rows), B (n rows), Ad (n rows), Bd (n rows)."""
import numpy as np
from scipy.linalg import expm


def cases():
    mp, mc, l, g = 2.0, 10.0, 1.0, 9.81
    A = np.zeros((4, 4))
    A[0, 2] = A[1, 3] = 1.0
    A[2, 1] = mp * g / mc
    A[3, 1] = (mc + mp) * g / (mc * l)
    B = np.array([[0.0], [0.0], [1.0 / mc], [1.0 / (mc * l)]])
    yield A, B, 0.1
    rng = np.random.default_rng(20261212)
    yield rng.standard_normal((3, 3)), rng.standard_normal((3, 2)), 0.25
    yield rng.standard_normal((5, 5)) - 2.0 * np.eye(5), rng.standard_normal((5, 2)), 0.7


def main():
    with open("zoh_reference.txt", "w") as out:
        out.write("# made by make_zoh_reference.py (scipy.linalg.expm)\n")
        for A, B, dt in cases():
            n, m = B.shape
            M = np.zeros((n + m, n + m))
            M[:n, :n] = A * dt
            M[:n, n:] = B * dt
            E = expm(M)
            out.write(f"{n} {m} {dt!r}\n")
            for block in (A, B, E[:n, :n], E[:n, n:]):
                for row in block:
                    out.write(" ".join(repr(float(v)) for v in row) + "\n")


if __name__ == "__main__":
    main()
