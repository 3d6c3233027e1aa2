"""Plain numpy iLQR for the cart-pole swing-up of exercise 3 (the peer of bench_ilqr).

The textbook algorithm a student writes: Euler-discretized cart-pole, closed-form Jacobians,
Riccati backward pass on the deviations (eqs. 3.46-3.47), forward rollout with
u = u_bar + alpha*k + K (s - s_bar) and a halving line search on the cost, until the cost
change is below 1e-10 relative. Prints iterations, final cost and the median and minimum CPU
and wall times over the repetitions (argument, default 5). Run with /usr/bin/python3.
"""
import time

import numpy as np

MP, MC, L, G = 2.0, 10.0, 1.0, 9.81
DT, T = 0.1, 10.0
N = len(np.arange(0.0, T, DT)) - 1  # 99 transitions
Q = np.diag([10.0, 10.0, 2.0, 2.0])
R = 0.01 * np.eye(1)
QN = 100.0 * np.eye(4)
GOAL = np.array([0.0, np.pi, 0.0, 0.0])


def f(s, u):
    x, th, dx, dth = s
    st, ct = np.sin(th), np.cos(th)
    den = MC + MP * st**2
    ddx = (MP * st * (L * dth**2 + G * ct) + u[0]) / den
    ddth = -((MC + MP) * G * st + MP * L * dth**2 * st * ct + u[0] * ct) / (L * den)
    return s + DT * np.array([dx, dth, ddx, ddth])


def jacobians(s, u):
    x, th, dx, dth = s
    st, ct = np.sin(th), np.cos(th)
    den = MC + MP * st**2
    dden = 2 * MP * st * ct
    num_x = MP * st * (L * dth**2 + G * ct) + u[0]
    dnum_x = MP * ct * (L * dth**2 + G * ct) - MP * G * st**2
    num_t = (MC + MP) * G * st + MP * L * dth**2 * st * ct + u[0] * ct
    dnum_t = (MC + MP) * G * ct + MP * L * dth**2 * (ct**2 - st**2) - u[0] * st
    A = np.eye(4)
    A[0, 2] += DT
    A[1, 3] += DT
    A[2, 1] += DT * (dnum_x * den - num_x * dden) / den**2
    A[2, 3] += DT * MP * st * 2 * L * dth / den
    A[3, 1] += -DT * (dnum_t * den - num_t * dden) / (L * den**2)
    A[3, 3] += -DT * MP * L * 2 * dth * st * ct / (L * den)
    B = np.zeros((4, 1))
    B[2, 0] = DT / den
    B[3, 0] = -DT * ct / (L * den)
    return A, B


def cost(s, u):
    e = s[:-1] - GOAL
    eN = s[-1] - GOAL
    return 0.5 * (np.einsum("ti,ij,tj->", e, Q, e) + np.einsum("ti,ij,tj->", u, R, u)
                  + eN @ QN @ eN)


def rollout(s0, u_bar, s_bar, K, k, alpha):
    s = np.zeros((N + 1, 4))
    u = np.zeros((N, 1))
    s[0] = s0
    for t in range(N):
        u[t] = u_bar[t] + alpha * k[t] + K[t] @ (s[t] - s_bar[t])
        s[t + 1] = f(s[t], u[t])
    return s, u


def ilqr(tol=1e-10, max_iters=1000):
    s0 = np.zeros(4)
    u_bar = np.zeros((N, 1))
    s_bar, _ = rollout(s0, u_bar, np.zeros((N + 1, 4)), np.zeros((N, 1, 4)), np.zeros((N, 1)), 0)
    J = cost(s_bar, u_bar)
    K = np.zeros((N, 1, 4))
    k = np.zeros((N, 1))
    for it in range(1, max_iters + 1):
        P = QN
        p = QN @ (s_bar[N] - GOAL)
        for t in reversed(range(N)):
            A, B = jacobians(s_bar[t], u_bar[t])
            q = Q @ (s_bar[t] - GOAL)
            r = R @ u_bar[t]
            hx = q + A.T @ p
            hu = r + B.T @ p
            Hxx = Q + A.T @ P @ A
            Huu = R + B.T @ P @ B
            Hux = B.T @ P @ A
            K[t] = -np.linalg.solve(Huu, Hux)
            k[t] = -np.linalg.solve(Huu, hu)
            P = Hxx + K[t].T @ Huu @ K[t] + K[t].T @ Hux + Hux.T @ K[t]
            P = 0.5 * (P + P.T)
            p = hx + K[t].T @ Huu @ k[t] + K[t].T @ hu + Hux.T @ k[t]
        alpha = 1.0
        while True:
            s, u = rollout(s0, u_bar, s_bar, K, k, alpha)
            J_new = cost(s, u)
            if J_new < J or alpha < 1e-8:
                break
            alpha *= 0.5
        done = J - J_new < tol * max(1.0, abs(J))
        s_bar, u_bar, J = s, u, J_new
        if done:
            return it, J, s_bar, u_bar
    return max_iters, J, s_bar, u_bar


if __name__ == "__main__":
    import sys

    repetitions = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    wall, cpu = [], []
    for _ in range(repetitions):
        start, start_cpu = time.perf_counter(), time.process_time()
        iters, J, s_bar, u_bar = ilqr()
        wall.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    med_wall, med_cpu = float(np.median(wall)), float(np.median(cpu))
    print(f"numpy iLQR: {iters} iterations, cost {J:.12g}; over {repetitions} runs CPU median "
          f"{med_cpu:.3f} s (min {min(cpu):.3f}), wall median {med_wall:.3f} s (min {min(wall):.3f}), "
          f"{1e3 * med_cpu / iters:.2f} ms CPU/iteration")
    print("final state", s_bar[-1])
