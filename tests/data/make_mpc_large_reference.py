#!/usr/bin/python3
"""Optimal plans of large MPC problems for tests/test_mpc_linear_mpc_sizes.cpp and
tests/test_mpc_linear_mpc_quadrotor_float.cpp, from cvxopt.

Each finite-horizon problem (eqs. 3.55-3.57) is posed here in its uncondensed form: the states
x_1..x_N and the inputs u_0..u_{N-1} are all decision variables and the dynamics are equality
constraints, so this is an independent formulation of what ctrl::LinearMpc condenses. Qf is
scipy's DARE solution (P of eq. 3.22). One QP per problem (not a closed loop):

  0. double integrator of bench/bench_mpc.cpp: A = [[1, 0.1], [0, 1]], B = [0.005, 0.1]',
     Q = I, R = 0.1, |u| <= 1, |x_i| <= 5, x0 = (4, 0), N = 200.
  1. quadrotor about hover, N = 50: a Crazyflie-class vehicle (mass 0.027 kg, arm 0.046 m in X
     configuration, inertia diag(1.66e-5, 1.66e-5, 2.93e-5) kg m^2, yaw torque coefficient
     0.006 m, g = 9.81 m/s^2). States (x, y, z, roll, pitch, yaw, vx, vy, vz, p, q, r): world
     position and velocity, ZYX Euler angles, body rates. Inputs u_i = f_i / f_hover - 1, the
     thrust of motor i as a fraction of the hover thrust f_hover = m g / 4, minus one. Motor i
     sits at (a s_x, a s_y) with a = arm / sqrt(2) and (s_x, s_y) = (+,-), (-,-), (-,+), (+,+)
     (front right, back right, back left, front left; x forward, y left, z up) and spins so that
     its drag torque about z is c f_i with c = 0.006 m times -1, +1, -1, +1. The continuous
     linearization at hover (small angles, yaw 0):
         d(position)/dt = velocity,  d(angles)/dt = body rates,
         d(vx)/dt = g pitch,  d(vy)/dt = -g roll,  d(vz)/dt = (f_hover / m) sum_i u_i,
         inertia d(rates)/dt = torque
                             = f_hover (a sum s_y,i u_i, -a sum s_x,i u_i, c sum s_z,i u_i),
     discretized by a zero-order hold over dt = 0.02 s (scipy.linalg.expm of [[A, B], [0, 0]] dt).
     Weights: Q = diag(10, 10, 10, 1, 1, 1, 1, 1, 1, 0.1, 0.1, 0.1) (position first, then
     attitude and velocity, the fast body rates least), R = 0.1 I; |u_i| <= 0.5 (50 % of the
     hover thrust either way), |x_i| <= 5, x0 = (1, -1, 0.5, 0.3, -0.2, 0, 0, ...): a position
     offset of about 1.5 m with 17 deg of roll and 11 deg of pitch, for which the input bounds
     bind at several stages of the optimal plan (and the body-rate bounds at a few).
  2. the same quadrotor with R = 0.001 I and N = 9, for float: its condensed Hessian
     H = 2(Gamma' Qbar Gamma + Rbar) has a condition number near 1.3e5 (printed; the script
     stops unless it lies between 1e4 and 5e5), above what float's input checks (1e-4) accept
     and below 1 / QpOptions<float>::definiteness_tolerance = 5.2e5.

The cost is J = 1/2 x_N' Qf x_N + sum_{k<N} 1/2 (x_k' Q x_k + u_k' R u_k) (ctrl's 1/2-weighted
convention, half of the book's eq. 3.57). cvxopt's interior-point tolerances are tightened
(CVXOPT_OPTIONS); the script checks its inputs against a polished solution (the KKT system of
the active set that cvxopt identified, solved directly) and prints the difference, which is its
accuracy estimate; it stops when that exceeds 1e-8 or when no input bound is active.

Writes tests/data/mpc_large_reference.txt: '#' lines are comments; then for each problem, in
order, whitespace-separated numbers with 17 significant digits:
    nx nu N
    A (nx lines of nx)     B (nx lines of nu)     Q (nx lines)     R (nu lines)     Qf (nx lines)
    u_min (nu)  u_max (nu)  x_min (nx)  x_max (nx)  x0 (nx)
    J (the optimal cost)  active (the number of input bounds active in the plan)
    u_0 ... u_{N-1} (N lines of nu)

Run: /usr/bin/python3 tests/data/make_mpc_large_reference.py
"""
import os

import numpy as np
import scipy.linalg
from cvxopt import matrix, solvers

ACTIVE_TOL = 1e-7  # a bound counts as active when the input is this close to it
# At abstol = reltol = 1e-12 cvxopt stops with a duality gap near 1e-10, which leaves ~3e-8 in
# the inputs; 1e-14 takes one more iteration and leaves ~3e-10 (the printed accuracy estimate).
CVXOPT_OPTIONS = {"show_progress": False, "abstol": 1e-14, "reltol": 1e-14, "feastol": 1e-12,
                  "maxiters": 200}


def double_integrator():
    a = np.array([[1.0, 0.1], [0.0, 1.0]])
    b = np.array([[0.005], [0.1]])
    q = np.eye(2)
    r = np.array([[0.1]])
    return dict(name="double integrator", A=a, B=b, Q=q, R=r, N=200,
                u_max=np.ones(1), x_max=np.full(2, 5.0), x0=np.array([4.0, 0.0]))


def quadrotor():
    mass, arm, g, c = 0.027, 0.046, 9.81, 0.006
    inertia = np.diag([1.66e-5, 1.66e-5, 2.93e-5])
    dt = 0.02
    f_hover = mass * g / 4
    a = arm / np.sqrt(2)
    s_x = np.array([1.0, -1.0, -1.0, 1.0])
    s_y = np.array([-1.0, -1.0, 1.0, 1.0])
    s_z = np.array([-1.0, 1.0, -1.0, 1.0])
    ac = np.zeros((12, 12))
    ac[0:3, 6:9] = np.eye(3)  # position' = velocity
    ac[3:6, 9:12] = np.eye(3)  # angles' = body rates (small angles)
    ac[6, 4] = g  # vx' = g pitch
    ac[7, 3] = -g  # vy' = -g roll
    bc = np.zeros((12, 4))
    bc[8, :] = f_hover / mass  # vz' = (f_hover / m) sum u_i
    torque = f_hover * np.vstack([a * s_y, -a * s_x, c * s_z])
    bc[9:12, :] = np.linalg.solve(inertia, torque)
    m = np.zeros((16, 16))
    m[:12, :12] = ac * dt
    m[:12, 12:] = bc * dt
    e = scipy.linalg.expm(m)
    q = np.diag([10.0, 10.0, 10.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.1, 0.1, 0.1])
    r = 0.1 * np.eye(4)
    x0 = np.zeros(12)
    x0[0:6] = [1.0, -1.0, 0.5, 0.3, -0.2, 0.0]
    return dict(name="quadrotor", A=e[:12, :12], B=e[:12, 12:], Q=q, R=r, N=50,
                u_max=np.full(4, 0.5), x_max=np.full(12, 5.0), x0=x0)


def quadrotor_for_float():
    prob = quadrotor()
    prob.update(name="quadrotor, R = 0.001 I, N = 9", R=0.001 * np.eye(4), N=9)
    return prob


def condensed_hessian_condition(prob):
    """kappa(H) of the condensed Hessian H = 2(Gamma' Qbar Gamma + Rbar) of eq. 3.55."""
    a, b, n = prob["A"], prob["B"], prob["N"]
    nx, nu = b.shape
    gamma = np.zeros((n * nx, n * nu))
    for i in range(n):
        for j in range(i + 1):
            gamma[i * nx:(i + 1) * nx, j * nu:(j + 1) * nu] = np.linalg.matrix_power(a, i - j) @ b
    qbar = scipy.linalg.block_diag(*([prob["Q"]] * (n - 1) + [prob["Qf"]]))
    rbar = scipy.linalg.block_diag(*([prob["R"]] * n))
    eig = np.linalg.eigvalsh(2 * (gamma.T @ qbar @ gamma + rbar))
    return eig[-1] / eig[0]


def solve(prob):
    """Uncondensed QP in w = (x_1..x_N, u_0..u_{N-1}); returns the inputs (N x nu), the cost,
    cvxopt's solution dictionary, the polished inputs, w, and the QP's rows G w <= h and
    A_eq w = b_eq."""
    a, b, q, r, qf = prob["A"], prob["B"], prob["Q"], prob["R"], prob["Qf"]
    n, x0 = prob["N"], prob["x0"]
    nx, nu = b.shape
    nw = n * nx + n * nu
    xi = lambda k: slice((k - 1) * nx, k * nx)  # x_k, k = 1..N
    ui = lambda k: slice(n * nx + k * nu, n * nx + (k + 1) * nu)
    p = np.zeros((nw, nw))
    for k in range(1, n + 1):
        p[xi(k), xi(k)] = qf if k == n else q
    for k in range(n):
        p[ui(k), ui(k)] = r
    aeq = np.zeros((n * nx, nw))
    beq = np.zeros(n * nx)
    for k in range(n):  # x_{k+1} - A x_k - B u_k = 0
        rows = slice(k * nx, (k + 1) * nx)
        aeq[rows, xi(k + 1)] = np.eye(nx)
        if k > 0:
            aeq[rows, xi(k)] = -a
        aeq[rows, ui(k)] = -b
        if k == 0:
            beq[rows] = a @ x0
    # |x_k| <= x_max (k = 1..N) and |u_k| <= u_max as G w <= h
    eye = np.eye(nw)
    gin = np.vstack([eye, -eye])
    bound = np.concatenate([np.tile(prob["x_max"], n), np.tile(prob["u_max"], n)])
    hin = np.concatenate([bound, bound])
    solvers.options.clear()
    solvers.options.update(CVXOPT_OPTIONS)
    sol = solvers.qp(matrix(p), matrix(np.zeros(nw)), matrix(gin), matrix(hin), matrix(aeq),
                     matrix(beq))
    w = np.array(sol["x"]).ravel()
    z = np.array(sol["z"]).ravel()
    x_first = x0 @ q @ x0  # x_0 is data, not a variable
    cost = 0.5 * (w @ p @ w + x_first)
    # Polish: the active rows (positive multiplier or a slack at zero) as equalities, and the
    # KKT system [P A'; A 0] of that equality-constrained QP solved directly.
    slack = hin - gin @ w
    active = (z > 1e-6 * max(1.0, z.max())) | (slack < 1e-9)
    ae = np.vstack([aeq, gin[active]])
    be = np.concatenate([beq, hin[active]])
    kkt = np.block([[p, ae.T], [ae, np.zeros((ae.shape[0], ae.shape[0]))]])
    polished = np.linalg.lstsq(kkt, np.concatenate([np.zeros(nw), be]), rcond=None)[0][:nw]
    inputs = w[n * nx:].reshape(n, nu)
    return inputs, cost, sol, polished[n * nx:].reshape(n, nu), w, gin, hin, aeq, beq


def fmt(values):
    return " ".join(f"{v:.17g}" for v in np.atleast_1d(values))


def main():
    out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "mpc_large_reference.txt")
    lines = ["# Three large MPC problems and their optimal inputs from cvxopt (uncondensed QP, "
             "tolerances 1e-14);",
             "# made by make_mpc_large_reference.py, whose docstring gives the format. Per "
             "problem: nx nu N; A; B; Q; R; Qf;",
             "# u_min; u_max; x_min; x_max; x0; J active; u_0 .. u_{N-1} (one line per stage)."]
    for prob in (double_integrator(), quadrotor(), quadrotor_for_float()):
        prob["Qf"] = scipy.linalg.solve_discrete_are(prob["A"], prob["B"], prob["Q"], prob["R"])
        kappa = condensed_hessian_condition(prob)
        print(f"{prob['name']}: condition number of the condensed Hessian {kappa:.3g}")
        if prob["N"] == 9:
            assert 1e4 < kappa < 5e5, "the float problem must need the QP's definiteness tolerance"
        inputs, cost, sol, polished, w, gin, hin, aeq, beq = solve(prob)
        u_max = prob["u_max"]
        nx_ = prob["B"].shape[0]
        active = int(np.sum(np.abs(np.abs(inputs) - u_max) <= ACTIVE_TOL))
        feasibility = max(np.max(gin @ w - hin), np.max(np.abs(aeq @ w - beq)))
        print(f"{prob['name']}: status {sol['status']}, iterations {sol['iterations']}, "
              f"primal infeasibility {sol['primal infeasibility']:.3g}, "
              f"dual infeasibility {sol['dual infeasibility']:.3g}, gap {sol['gap']:.3g}")
        print(f"  worst constraint violation {feasibility:.3g}, cost J = {cost:.17g}")
        states = w[:prob["N"] * nx_].reshape(prob["N"], nx_)
        state_active = int(np.sum(np.abs(np.abs(states) - prob["x_max"]) <= ACTIVE_TOL))
        print(f"  active state bounds {state_active}, max |x_k| = {np.max(np.abs(states)):.3g}")
        print(f"  active input bounds {active} of {inputs.size}, "
              f"max |u - u_polished| = {np.max(np.abs(inputs - polished)):.3g}")
        assert sol["status"] == "optimal"
        assert active > 0, "no input bound is active"
        assert np.max(np.abs(inputs - polished)) <= 1e-8, "cvxopt's inputs are not accurate"
        nx, nu = prob["B"].shape
        lines.append(f"# {prob['name']}")
        lines.append(f"{nx} {nu} {prob['N']}")
        for name in ("A", "B", "Q", "R", "Qf"):
            lines.append(f"# {name}")
            lines += [fmt(row) for row in prob[name]]
        lines.append("# u_min, u_max, x_min, x_max, x0")
        lines += [fmt(-u_max), fmt(u_max), fmt(-prob["x_max"]), fmt(prob["x_max"]),
                  fmt(prob["x0"])]
        lines.append("# J active")
        lines.append(f"{cost:.17g} {active}")
        lines.append("# u_0 .. u_{N-1}")
        lines += [fmt(u) for u in inputs]
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
