#!/usr/bin/python3
"""Writes the seed corpus of every fuzz target into tests/fuzz/corpus/<target>/.

Each seed is a problem encoded in the byte format of fuzz_input.hpp: a scalar is one byte
(v*16 + 64) when v is a multiple of 1/16 in [-4, 4), a special-value byte, or byte 160 followed
by the 8 bytes of the double. The regression inputs of past findings are seeds here, named after
what they found, so that ctest replays them on every build.
"""
import math
import os
import struct
import sys

SPECIAL = [0.0, 1.0, -1.0, math.nan, math.inf, -math.inf, 2.2250738585072014e-308,
           5e-324, 1.7976931348623157e308, -1.7976931348623157e308, 1e-300, 1e300,
           6.25e-17, -6.25e-17]


def scalar(v):
    if -4 <= v < 4 and v * 16 == int(v * 16) and not (
            v == 0 and math.copysign(1, v) < 0):
        return bytes([int(v * 16) + 64])
    for i, s in enumerate(SPECIAL):
        if (math.isnan(v) and math.isnan(s)) or v == s:
            return bytes([128 + i])
    return bytes([160]) + struct.pack('<d', v)


def matrix(rows):
    """Column-major bytes of a matrix given as a list of rows."""
    return b''.join(scalar(rows[i][j]) for j in range(len(rows[0])) for i in range(len(rows)))


def are(discrete, cross, through_lqr, A, B, Q, R, S=None):
    mode = (1 if discrete else 0) | (2 if cross else 0) | (4 if through_lqr else 0)
    n, m = len(A), len(B[0])
    out = bytes([mode, n - 1, m - 1]) + matrix(A) + matrix(B)
    out += bytes([0]) + matrix(Q) + bytes([0]) + matrix(R)
    if cross:
        out += matrix(S)
    return out


def pid_params(kp=0, ki=0, kd=0, b=1, c=0, tf=0, u_min=None, u_max=None, rate=None,
               anti_windup=1, tt=1, tustin=False):
    """PidParams in the decoding order of fuzz_pid.cpp; None means no limit."""
    out = b''.join(scalar(v) for v in (kp, ki, kd, b, c, tf))
    out += scalar(u_min if u_min is not None else 0) + scalar(u_max if u_max is not None else 0)
    out += bytes([u_min is not None, u_max is not None, rate is not None])
    if rate is not None:
        out += scalar(rate)
    return out + bytes([anti_windup]) + scalar(tt) + bytes([1 if tustin else 0])


def pid_update(r, y, dt, ff=0):
    return bytes([4]) + scalar(r) + scalar(y) + scalar(dt) + scalar(ff)


def model(params=(2, 10, 1, 9.81), x=(0, 0.125, 0, 0), u=0, K=(0, 0, 0, 0), t_final=1,
          dt=0.0625, substeps=4):
    out = b''.join(scalar(v) for v in params) + b''.join(scalar(v) for v in x) + scalar(u)
    out += b''.join(scalar(v) for v in K) + scalar(t_final) + scalar(dt)
    return out + bytes([substeps])


def mdp(num_states, num_actions, num_successors, pairs, terminal_costs, terminal, discount,
        horizon):
    """A FiniteMdp in the decoding order of fuzz_dp.cpp. pairs[x][u] is (next, cost) for a
    deterministic pair or ([(next, p), ...], cost); discount None means 1."""
    out = bytes([num_states - 1, num_actions - 1, num_successors - 1])
    for x in range(num_states):
        for u in range(num_actions):
            successors, cost = pairs[x][u]
            if isinstance(successors, int):
                out += bytes([1, successors])
            else:
                out += bytes([0]) + b''.join(bytes([n]) + scalar(p) for n, p in successors)
            out += scalar(cost)
        out += scalar(terminal_costs[x]) + bytes([0 if terminal[x] else 64])
    out += bytes([1]) if discount is None else bytes([0]) + scalar(discount)
    return out + bytes([horizon])


BIG = 1.7976931348623157e308
INF = math.inf


def bounds(values):
    """A bound vector in the decoding of fuzz_qp.cpp: ±inf (None) is one odd flag byte."""
    return b''.join(bytes([1]) if v is None else bytes([0]) + scalar(v) for v in values)


def qp(H, g, C=(), l=(), u=(), zl=None, zu=None, box_lo=None, box_hi=None, again=None):
    """A DenseQpSolver problem (and a box QP) in the decoding order of fuzz_qp.cpp; `again` is
    (g, l, u, zl, zu) for the warm second solve (the first data when omitted)."""
    n = len(H)
    zl = zl if zl is not None else [None] * n
    zu = zu if zu is not None else [None] * n
    out = bytes([n - 1, len(C)]) + bytes([0]) + matrix(H) + (matrix(C) if C else b'')
    first = b''.join(scalar(v) for v in g) + bounds(l) + bounds(u) + bounds(zl) + bounds(zu)
    out += first
    out += bounds(box_lo if box_lo is not None else [None] * n)
    out += bounds(box_hi if box_hi is not None else [None] * n)
    if again is None:
        return out + first
    g2, l2, u2, zl2, zu2 = again
    return out + b''.join(scalar(v) for v in g2) + bounds(l2) + bounds(u2) + bounds(zl2) + bounds(zu2)

def mpc(A, B, Q, R, Qf, u_box=(None, None), x_box=((None, None), (None, None)), poly=None,
        terminal_radius=None, steps=((0, (0.5, 0)),) * 4, soft=False):
    """LinearMpc<double, 2, 1, 5, 1, Soft> in the decoding order of fuzz_mpc.cpp; a bound of
    None is infinite; steps are (start mode, x)."""
    out = bytes([1 if soft else 0]) + matrix(A) + matrix(B)
    out += bytes([0]) + matrix(Q) + bytes([0]) + matrix(R) + bytes([0]) + matrix(Qf)
    out += bounds([u_box[0]]) + bounds([u_box[1]])
    for lo, hi in x_box:
        out += bounds([lo]) + bounds([hi])
    if poly is None:
        out += bytes([0])
    else:
        F, G, h = poly
        out += bytes([1]) + matrix(F) + matrix(G) + scalar(h)
    out += bounds([terminal_radius])
    for start, x in steps:
        out += bytes([start]) + scalar(x[0]) + scalar(x[1])
    return out


def delta_u_mpc(A, B, C, Qy, R, u_box=(None, None), du_box=(None, None),
                x_box=((None, None), (None, None)), steps=((0, (0.5, 0), 0, 1),) * 4):
    """DeltaUMpc<double, 2, 1, 1, 5> in the decoding order of fuzz_delta_u_mpc.cpp; a bound of
    None is infinite; steps are (start mode, x, u_prev, reference), u_prev None for the plan's
    first input, the reference a number (constant) or a list of 5 (one per stage)."""
    out = matrix(A) + matrix(B) + matrix(C) + bytes([0]) + matrix(Qy) + bytes([0]) + matrix(R)
    out += bounds([u_box[0]]) + bounds([u_box[1]]) + bounds([du_box[0]]) + bounds([du_box[1]])
    for lo, hi in x_box:
        out += bounds([lo]) + bounds([hi])
    for start, x, u_prev, r in steps:
        out += bytes([start]) + scalar(x[0]) + scalar(x[1]) + bounds([u_prev])
        if isinstance(r, (list, tuple)):
            out += bytes([1]) + b''.join(scalar(v) for v in r)
        else:
            out += bytes([0]) + scalar(r)
    return out


def time_varying_mpc(u_box=(None, None), x_box=((None, None), (None, None)),
                     terminal_radius=None, stages=(), terminal=((1, 0), (0, 1)), x_ref_N=(0, 0),
                     steps=((0, (0.5, 0), False, None),) * 3):
    """TimeVaryingMpc<double, 2, 1, 4> in the decoding order of fuzz_time_varying_mpc.cpp; a bound
    of None is infinite. stages: 4 tuples (A, B, c, Q, R, x_ref, u_ref), weights raw; steps:
    (start mode, x, shift, new last stage or None for one that the controller rejects)."""
    def stage(s):
        A, B, c, Q, R, x_ref, u_ref = s
        column = lambda v: matrix([[e] for e in v])
        return (matrix(A) + column(B) + column(c) + bytes([0]) + matrix(Q) + bytes([0]) +
                scalar(R) + column(x_ref) + scalar(u_ref))
    rejected = (((1, 0), (0, 1)), (0, 0), (0, 0), ((1, 0), (0, 1)), math.nan, (0, 0), 0)
    out = bounds([u_box[0]]) + bounds([u_box[1]])
    for lo, hi in x_box:
        out += bounds([lo]) + bounds([hi])
    out += bounds([terminal_radius])
    for s in stages:
        out += stage(s)
    out += bytes([0]) + matrix(terminal) + matrix([[v] for v in x_ref_N])
    for start, x, shift, last in steps:
        out += bytes([start]) + scalar(x[0]) + scalar(x[1]) + bytes([1 if shift else 0])
        out += stage(last if last is not None else rejected)
    return out


def ilqr(Q=((1, 0), (0, 0.125)), R=((0.125,),), Qf=((8, 0), (0, 1)), goal=(3.125, 0), hold=0,
         x0=(0, 0), second_order=False, state_regularization=False, bounds_=None, guess=0):
    """An Ilqr pendulum problem in the decoding order of fuzz_ilqr.cpp."""
    out = bytes([0]) + matrix(Q) + bytes([0]) + matrix(Qf) + bytes([0]) + matrix(R)
    out += scalar(goal[0]) + scalar(goal[1]) + scalar(hold) + scalar(x0[0]) + scalar(x0[1])
    out += bytes([1 if second_order else 0, 1 if state_regularization else 0])
    if bounds_ is None:
        out += bytes([0])
    else:
        out += bytes([1]) + scalar(bounds_[0]) + scalar(bounds_[1])
    return out + scalar(guess)


CORPUS = {
    'are': {
        'dare_double_integrator': are(True, False, False, [[1, 0.125], [0, 1]], [[0], [0.125]],
                                      [[1, 0], [0, 1]], [[0.5]]),
        'care_double_integrator': are(False, False, True, [[0, 1], [0, 0]], [[0], [1]],
                                      [[1, 0], [0, 1]], [[1]]),
        'dlqr_cross': are(True, True, True, [[1, 0.25], [0, 1]], [[0.03125], [0.25]],
                          [[2, 0], [0, 1]], [[1]], [[0.25], [0.125]]),
        'care_unstable_3': are(False, False, False, [[1, 1, 0], [0, 0.5, 1], [0, 0, -1]],
                               [[0], [0], [1]], [[1, 0, 0], [0, 1, 0], [0, 0, 1]], [[1]]),
        # Findings of the first fuzzing run: A = I with one input keeps an uncontrollable mode at
        # 1, which a power-based stability certificate without margin accepted.
        'dare_identity_unstabilizable': are(
            True, False, False, [[1, 0], [0, 1]], [[0.5625], [7.25]],
            [[60.2890625, 19.15625], [19.15625, 36.7890625]], [[53.47265625]]),
        'dare_identity_unstabilizable_cross': are(
            True, True, False, [[1, 0, 0], [0, 1, 0], [0, 0, 1]], [[7.1875], [6.0625], [7.3125]],
            [[7.1875, 0, 0], [0, 4.1875, 0], [0, 0, 6.875]], [[16]],
            [[-4.9375], [-4.9375], [0.703125]]),
        # Finding of the campaign: BR^-1S^T = 960 next to A = 1 cancels in the reduced closed
        # loop, which rounded an eigenvalue of 1 - 2e-98 to 1 - 1e-13 and passed the margin.
        'dlqr_cross_cancelling': are(
            True, True, True, [[1, 0.25], [0, 1]], [[0], [-3.75]],
            [[17.41015625, 1.6487149933514523e+97], [1.6487149933514523e+97,
                                                    1.9276311609453768e+194]],
            [[0.015625]], [[-4], [-4]]),
        # Finding of the campaign (of the oracle): an ill-conditioned CARE (Q - SR^-1S^T
        # indefinite by -92 next to 1e16, closed-loop poles from -7e6 to -6e-4) solved to a
        # residual of 1e-6 of its terms, within the documented eps^(1/3), beyond the oracle's
        # former 1e-6; scipy leaves 1.7e-5.
        'care_cross_ill_conditioned': are(
            False, True, False,
            [[-1.710300303841567e-77, -2.625, 2.875, 2, -4],
             [-1.1662823427140335e-296, -2.625, -4, -1, -1], [-1, -2.625, 0.75, -2.5625, -1],
             [-2.625, -1, -4, -4, -1], [-2.625, -1, -1, -4, -1]],
            [[-1, -1]] * 5,
            [[4.001, -6.8100000000000005, -100000007.81, 9.625, -13.935],
             [-6.8100000000000005, 100.23710000000001, 980999982.3800001, 27.83125, -23.745],
             [-100000007.81, 980999982.3800001, 1.0000000000000194e+16, 187499988.493125,
              188.34720000000002],
             [9.625, 27.83125, 187499988.493125, 52.02053125, -34.475625],
             [-13.935, -23.745, 188.34720000000002, -34.475625, 200.98101250000002]],
            [[193.47220000000002, 192.47220000000002], [192.47220000000002, 193.47220000000002]],
            [[9.81, -3.875], [9.81, 9.81], [9.81, -4], [9.81, 9.81], [-4, -4]]),
        # Finding of the campaign (of the oracle): one entry of 2.5e12 in A put eight singular
        # values of the PBH matrix below its relative threshold for a simple eigenvalue, and the
        # oracle called a controllable pair unstabilizable (scipy agrees with the solution).
        'care_cross_badly_scaled_controllable': are(
            False, True, False,
            [[-1.710300303841567e-77, 1, 2.3125, -1.25, -1],
             [-3.9375, -3.9375, -1.1662823427140335e-296, -4, 0.375],
             [-3.9375, 3, -1, -2.625, 0.375], [-4, 2543968080908.5391, -2.625, -2.625, 0.375],
             [0.125, 1, -2.625, -2.625, 0.375]],
            [[0.375, 0.375]] * 5,
            [[0.704125 if i == j else 0.703125 for j in range(5)] for i in range(5)],
            [[1.28125, 0.28125], [0.28125, 1.28125]], [[0.375, 0.375]] * 5),
        # Finding of the campaign: a pair nearly uncontrollable at 0; the CARE's reduced closed
        # loop passed the certificate while A - BK with the user's gain has a pole at +3.7e-4.
        # Finding of the 1e6 run: B1 P11 + B3 P13 cancels to 1e-6 of its terms, and the CARE
        # residual formed with G = B R^-1 B' read 3.4e-6 of its terms where it was 6.8e-5.
        # Finding of the 1e6 run: PA cancels from 1.7e23 to terms of 3.5e12, and the rounding
        # of the CARE residual in double is as large as the tolerance (true residual 6.64e-6).
        'care_residual_rounding': are(
            False, False, False,
            [[-3.9375, -2.7049442424493675e-11, -4, -4], [-2.7049442424493675e-11, -2.7049442424493675e-11, -4, -4], [-2.7049442424493675e-11, -2.7049442424493675e-11, -4, -2.7049442424493675e-11],
             [-2.7049442424493675e-11, 1.0307327432790676e-309, -4, -2.7049442424493675e-11]],
            [[-2.7049442424493675e-11], [-2.7049442424493675e-11], [-2.7049442424493675e-11], [-2.7049442424493652e-11]],
            [[1, -4, 0.49999999998647532, 0.49999999998647532],
             [-4, 22.81640625, -3.2812499999995, -3.03125],
             [0.49999999998647532, -3.2812499999995, 0.75, 0.75000000000050004],
             [0.49999999998647532, -3.03125, 0.75000000000050004, 1]], [[0.5]]),
        # (Of the oracle) eigenvalues -3.94, -2.6e-11, 7.7e-13 and 1.9e-28, each controllable:
        # an absolute 1e-6 took the last three for one triple eigenvalue.
        'care_tiny_distinct_eigenvalues': are(
            False, False, False,
            [[-3.9375, -2.7049440852400525e-11, -2.3033111081647773e-156, 1e-12],
             [-2.704944081222128e-11, -2.7049440852400525e-11, 1e-12, 1e-12], [-2.7049440852400525e-11, -2.7049440852400525e-11, 1e-12, 1e-12],
             [-2.7049440852400525e-11, -7.2759576141834259e-12, 1e-12, 1e-12]],
            [[1e-12], [-2.7049039968647248e-11], [-2.2761049594728149e-159], [1e-12]],
            [[1e-12, 0, 0, 0], [0, 1e-12, 0, 0], [0, 0, 1e-12, 0], [0, 0, 0, 1e-12]], [[1e-12]]),
        # (Of the oracle) a stable, nearly uncontrollable mode at -1.35e-11 next to |A| = 16,
        # and an exact 0 mode moved by B_3 - B_4 = -2.7e-11: stable is stable.
        'care_stable_mode_near_zero': are(
            False, False, False,
            [[-3.9375, -2.7049442424493675e-11, -7.5508023036744344e-15, -4], [-2.7049442424493675e-11, -2.7049442424493675e-11, -2.7049442424469687e-11, -4],
             [-2.7049442424493675e-11, -2.7049442424493581e-11, -4, -4], [-2.7049442424493675e-11, -2.7049442424493581e-11, -4, -4]],
            [[-4], [-4], [-2.7049442424493675e-11], [2.4389348000817806e-141]],
            [[14.063499999999999 if i == j else 14.0625 for j in range(4)] for i in range(4)],
            [[1.765625]]),
        # (Of the oracle) a stable uncontrollable mode at -2.7e-11 next to |A|_1 = 300, some
        # 400 roundings of a double eigenvalue: A's eigenvalues are taken in long double.
        'care_stable_uncontrollable_mode': are(
            False, False, False,
            [[-3.9375, -2.7049039968647155e-11, -1.0756829247056995e-204, 100],
             [-2.7049029682757474e-11, -2.7049039968647155e-11, 100, 100], [-2.7049039968647155e-11, -2.7049039968647155e-11, 100, 0.001],
             [-2.7049039968647155e-11, -1.4916681462400943e-154, 100, 100]],
            [[100], [100], [100], [100]],
            [[10019.6484375, 248.625, 215.69921875, 871.15625],
             [248.625, 26.46484375, 18.8359375, 489.51953125],
             [215.69921875, 18.8359375, 16.2109375, 256.59765625],
             [871.15625, 489.51953125, 256.59765625, 20014.12890625]], [[10000]]),
        # (Of the oracle) A = [[0, -5.8e303], [2.1e-311, 2.7e-190]] has eigenvalues +-3.5e-4 i:
        # their rounding is relative to the balanced matrix, not to |A| = 5.8e303.
        # Finding of the 1e6 run: Q = 0, P = 0 and A with eigenvalues +-1.35e5 i; rescaling in
        # the stability certificate flushed A_21 = 3.1e-294 to 0.
        'dare_certificate_flushes_entry': are(
            True, False, False, [[0, -5.8290068230832785e+303], [3.132204800834629e-294,
                                                                  2.7292063797921126e-190]],
            [[2.5], [-4.3091033405971299e+214]], [[0, 0], [0, 0]], [[2.8576531597161466e+161]]),
        # (Of the oracle) a nilpotent A with an entry of 2.6e64 and B = 0: eigenvalues exactly 0,
        # where a threshold of 1e-16 |A| from the unit circle is meaningless.
        'dare_nilpotent_large_entry': are(
            True, False, False, [[0, 0], [-2.6328123456160367e+64, 0]], [[0], [0]],
            [[2.0625, 0], [0, 3.125]], [[10.5625]]),
        # (Of the oracle) a mode at 1 + 2.2e-14 with control authority 6.7e-16 moves to its
        # mirror image 1 - 2.2e-14 (Q tiny): closed-loop poles are compared in long double.
        'dare_mode_mirrored_across_one': are(
            True, False, False, [[-5.0497510465371671e-195, 100], [2.2204460492503131e-16, 1]],
            [[-4], [2.2204460492503131e-16]],
            [[2.2204460492503131e-16, 0], [0, 2.2204460492503131e-16]], [[1]]),
        # Finding of the 1e6 run: the closed loop's stability rested on the last digit of K
        # (A_12 = 3.3125 against 3.125 K_2, next to A_21 = 5.4e67).
        'dare_gain_last_digit': are(
            True, False, False, [[-8.5597459243658644e-26, 3.3125], [5.3919893334303506e+67, 2.3125]],
            [[3.125], [2.8125]], [[9.0390625, 6.7890625], [6.7890625, 7.703125]], [[6.56640625]]),
        'dare_unbalanced_stable_a': are(
            True, False, False, [[0, -5.8290068230832785e+303], [2.1212024062169504e-311,
                                                                  2.7292063797921126e-190]],
            [[2.5], [-4.3091033405971299e+214]], [[0, 0], [0, 0]], [[2.8576531597161466e+161]]),
        # (Of the oracle) A of size 1e-16 with a stable uncontrollable mode at -6.25e-17: the
        # continuous boundary scales with |A_bal| alone.
        'care_tiny_a_stable_uncontrollable': are(
            False, False, False,
            [[-6.2500000000000005e-17, -1.8306845872749399e-245, -6.2500000000000005e-17], [-2.1640845568163056e-243, -6.2500000000000005e-17, -6.2500000000000005e-17],
             [-6.2500000000000005e-17, -6.2500000000000005e-17, -6.2500000000000005e-17]], [[-6.2500000000000005e-17], [-6.2500000000000005e-17], [-6.2500000000000005e-17]],
            [[1.1718750000000001e-32] * 3] * 3, [[3.9062500000000003e-33]]),
        # Finding of the 1e6 run: B'P cancels from 1e13 to Z of about 100, whose rounding the
        # CARE's bound left out (Ok at 6.49e-6 against the 6.06e-6 contract).
        'care_residual_rounding_through_z': are(
            False, False, False,
            [[-3.9375, -2.7049442424493675e-11, -0.9375, 2.7756357965182487e-300], [-2.7049442424493675e-11, -2.7049442424493675e-11, -0.9375, -3.875],
             [-2.7049442424493675e-11, -2.7049442424493581e-11, -0.9375, 7.2964673504685109e-304],
             [-2.6382475942450112e-11, 1.0307327432790676e-309, -0.9375,
              -2.6393134083486514e-11]],
            [[4.2352841142973863e-305], [-4], [-0.9375], [-0.9375]],
            [[3.515625, 3.57421875, 3.515625, 3.515625],
             [3.57421875, 3.63671875, 3.57421875, 3.57421875],
             [3.515625, 3.57421875, 3.515625, 3.515625],
             [3.515625, 3.57421875, 3.515625, 3.515625]], [[0.87890625]]),
        'care_feedback_cancels': are(
            False, False, False,
            [[1, 1, 0], [-6.2500000000000005e-17, -4, 0], [2.0312507231719921, 1, 1]],
            [[-2.0625], [-7.3774315856518119e-200], [1000]],
            [[3000000.0010000002, 1004187.5, 3812.5], [1004187.5, 1000011.73928125, 2814.59375],
             [3812.5, 2814.59375, 8.4111562499999994]], [[0.5]]),
        # (Of the oracle) A - BK with entries of 1e131 and 8e-132: the unbalanced Hessenberg QR
        # returned its diagonal (-1.048, 0.79); the poles are -0.25 and -0.0078 (rational
        # arithmetic), which the long double squaring confirms.
        # Finding of the 1e6 run: P_22 ~ q / B_21^2 = 1e357 overflows; the iteration stopped
        # at 3.2e304 with P indefinite, and a residual of inf against terms of inf passed.
        # (Of the oracle) A - BK with 1.7e26 and -8.6e-26 off the diagonal: unbalanced QR gave
        # (3.75, -4), so the mode at -4, controllable only through A_12 = 2.5e-300, looked like
        # a closed-loop pole and thus uncontrollable; the poles are -0.25 and about 0.
        'dare_unbalanced_closed_loop_pbh': are(
            True, False, False,
            [[-8.5597459243658644e-26, 2.4945587543991919e-300], [-8.6367387395371753e-26, -4]],
            [[1], [0]], [[1.0009999999999999, -8.6367387487154352e-26],
                         [-8.6367387487154352e-26, 0.001]], [[1]]),
        # (Of the oracle) a gain system diag(DBL_MIN, 8.3e-317): the reciprocal of the denormal
        # pivot overflowed in the oracle's solve; P = Q = 5e-324 is right (A = -2e-272).
        'dare_denormal_gain_system': are(
            True, False, False, [[-2.1747282033735646e-272]],
            [[4.9406564584124654e-324, 4.9406564584124654e-324]], [[4.9406564584124654e-324]],
            [[2.2250738585072014e-308, 0], [0, 8.2890455643924491e-317]]),
        # (Of the oracle) A_14 = 1e8 and P_44 = 2.3e16: the residual evaluated in double was off
        # by 1.8e-5 of its terms; in rational arithmetic it is 1.5e-8.
        'dare_residual_rounding_in_double': are(
            True, False, False,
            [[100, 0.8125, 2.3125, 100000000, 2.625], [100, 2.0625, 3.125, 10000, 2.625],
             [100, 3.5, 2.0625, 6.2500000000000005e-17, 0.001], [100, 0.5625, 3.25, 2.625, 2.625],
             [100, 3.25, 2.5625, 2.625, 2.625]],
            [[2.9375, 100, 100], [100, 3.0625, 100], [100, 100, 100], [100, 100, 100],
             [100, 100, 100]],
            [[40000.00390625] + [39993.75] * 4] + [[39993.75] + [50000] * 4] * 4,
            [[30000, 19612.5, 9231.25], [19612.5, 20015.015625, -1156.25],
             [9231.25, -1156.25, 10029.56640625]]),
        # (Of the oracle) K nearly cancels A: a - bk is -4.9e55 in double and 4e52 in long
        # double, a r / (r + b^2 p) = -7e-215 exactly, as (I + G P)^-1 A has it.
        'dare_gain_cancels_a': are(
            True, False, False, [[-4.1567458978044021e+71]], [[-4.2525583765009148e+71]],
            [[1.8084252745548096e+143]], [[5.78515625]]),
        'dare_residual_overflows': are(
            True, False, False, [[-0.9375, -4], [1.7404303910103265e-307, -4]],
            [[-4, 0, 0], [-1.6266692489117523e-180, 0, 0]], [[0.001, 0], [0, 0.001]],
            [[32.015625, 31.5, 31.5], [31.5, 49, 48], [31.5, 48, 49]]),
        'dare_unbalanced_closed_loop': are(
            True, False, False, [[-0.875, -4], [1.3286110426434024e-314, -4]],
            [[-4], [1.9160233948008766e-130]],
            [[366.96291406249998, 704.740478515625], [704.740478515625, 1720.3980336914062]],
            [[53.472656279802322]]),
        'care_pole_right_of_zero_in_user_gain': are(
            False, False, False,
            [[-4, -4, 1e4, 1e4], [-4, -4, 1e4, 1e4], [-4, -2.7439921770593628e-225, 1e4, 1e4],
             [-4, 1e4, -4.6397771948285101e-224, 1e4]],
            [[-1.25, 1e4], [-4, 1e4], [1e4, 1e4], [1e4, 1e4]],
            [[4e8, 4e8, 4e8, 99961875], [4e8, 4e8, 4e8, 99961875], [4e8, 4e8, 4e8, 99961875],
             [99961875, 99961875, 99961875, 100000016.06640625]],
            [[27.28125, 26.28125], [26.28125, 27.28125]]),
        # Finding of the campaign (of the oracle): a CARE with a cross term and Q up to 1e16
        # solved to 6.26e-6 of the residual's terms split as A'P + PA - FK + Q, within the
        # 6.06e-6 contract in the reduced split the solver checks (scipy: 1.5e-3, unstable).
        'care_cross_residual_split': are(
            False, True, False,
            [[-1.710300303841567e-77, -2.625, 2.875, 2, -4],
             [-1.1662823427140335e-296, -2.625, -4, -1, -1], [-1, -2.625, 0.75, -2.5625, -1],
             [-2.625, -1, -4, -4, -1], [-2.625, -1, -1, -4, -1]],
            [[-1, -1]] * 5,
            [[4.001, -6.8100000000000005, -100000007.81000002, 9.625, -13.935],
             [-6.8100000000000005, 100.23710000000001, 980999982.3800001, 27.83125, -23.745],
             [-100000007.81, 980999982.3878126, 9999355218034882.0, 187499988.493125,
              188.34720000000002],
             [9.625, 27.83125, 187499988.493125, 52.02053125, -2.9606127012556673e-111],
             [-13.935, -23.745, 188.34720000000002, -34.475625, -3.3125]],
            [[1.390625, -21.547265625], [-21.547265625, 1189.568719140625]],
            [[-13.935, -1.0625], [-3.985470440057035e-128, 2.5], [-1.25, 0], [0.1875, 9.81],
             [-2.25, 9.81]]),
        # Finding of the campaign (of the oracle): B_2 = 1.9e-130 is tiny next to |B| = 4 but
        # exact data; a gain of 2e130 moves the mode at -4 to -0.25 (checked in 400 digits),
        # which the oracle's PBH test, relative to |B|, called uncontrollable.
        'dare_tiny_input_entry': are(
            True, False, False, [[0, -4], [1.3286110426434024e-314, -4]],
            [[-4], [1.9160233948008766e-130]],
            [[366.96291406249998, 704.740478515625], [704.740478515625, 1720.3980336914062]],
            [[53.472656279802322]]),
        # Finding of the campaign (of the oracle): dlqr with a cross term and an ill-conditioned
        # R; the residual is 7.9e-6 of the terms of A'PA - P - FK + Q and within the contract in
        # the reduced split the solver checks (scipy's residual is 5e-10 there, P agrees to 4e-5).
        'dlqr_cross_ill_conditioned_r': are(
            True, True, True, [[1, 0], [-3.5625, 0.25]],
            [[1, 1000, 1000], [-7.3774315742254835e-200, 1000, 1000]],
            [[1000003.0625, 998250], [998250, 2000000]],
            [[3000001, -2000, 1000], [-2000, 11, 1], [1000, 1, 2.125]], [[-4, -4, -4]] * 2),
        # Finding of the campaign (of the oracle): a double integrator with Q/R = 1e-30 has a
        # nearly defective closed-loop pair at 1 - 3e-9 (100 digits), which double eigenvalues
        # put at or beyond 1.
        'dare_nearly_defective_poles_near_one': are(
            True, False, False, [[1, 0.125], [0, 1]], [[0], [0.125]],
            [[1, -3.7206620809969885e-103], [0, 6.9835074892995458e-251]],
            [[7.9317814665607628e+29]]),
        'dare_nan': are(True, False, False, [[math.nan]], [[1]], [[1]], [[1]]),
        'care_denormal_r': are(False, False, False, [[1]], [[1]], [[1]], [[5e-324]]),
        # A's eigenvalue at +7.4e-82 is reached by B only to 2.3e-74 of their norms; rounding
        # put that pole of A − BK at −9.4e-14, inside the certificate's 64ε margin (was Ok).
        'care_uncontrollable_mode_at_zero': are(
            False, False, False,
            [[1, 1, 1e-8, 1e-8, 1e-8], [-6.2500000000000005e-17, -1.9656826079092812e-236, 1e-8,
                                         1e-8, 1e-8],
             [2.0292975981719921, 1e-8, 1e-8, 1e-8, 1e-8], [1, 1e-8, 1e-8, 1e-8, 1e-8],
             [-4, 1e-8, 1e-8, 1e-8, -0.75]],
            [[1e-8]] * 5,
            [[0.0010000000000005001 if i == j else 5.0000000000000004e-16 for j in range(5)]
             for i in range(5)],
            [[1]]),
        # The oracle's (R + Rᵀ)/2 overflowed for R = DBL_MAX (a false alarm); an off-diagonal
        # pair beyond half of DBL_MAX makes the symmetric part overflow: InvalidInput.
        'care_r_largest_finite': are(False, False, False, [[-4]], [[-4]], [[0]],
                                     [[1.7976931348623157e308]]),
        'dare_r_off_diagonal_near_overflow': are(
            True, False, False, [[0.5, 1], [0, 2]], [[1, 0], [0, 1]], [[1, 0], [0, 1]],
            [[1.7976931348623157e308, 1e308], [1e308, 1.7976931348623157e308]]),
        # R is symmetric within the check tolerance but not exactly (R₁₂ − R₂₁ = −1.4e-6), and
        # cond(R) = 1.4e7: the solution of the lower triangle's reading leaves 6.1e-5 in the
        # equation of the symmetric part, which the solvers document that they solve.
        'care_r_asymmetric_within_tolerance': are(
            False, False, False,
            [[100, 0.8125, 2.3125, 1e8, 2.625], [100, 2.0625, 3.125, 10000, 2.625],
             [100, 3.5, 2.0625, 6.25e-17, 0.001], [100, 0.5625, 3.25, 2.625, 2.625],
             [100, 3.25, 2.5625, 2.625, 2.625]],
            [[2.9375, 100, 100], [512, 3.0625, 272], [100, 1984.2499732971191, 100],
             [100, 100, 100], [100, 100, 100.0115966796875]],
            [[40000 if i == j else 0 for j in range(5)] for i in range(5)],
            [[30000, 19612.5 - 1.430511474609375e-06, 9231.25],
             [19612.5, 20015.015625, -1156.25], [9231.25, -1156.25, 10029.558828125004]]),
    },
    'model': {
        'cartpole_hanging': model(x=(0, 3.125, 0, 0)),
        'cartpole_feedback': model(K=(-1, -3.5, -2, -1.5), t_final=2),
        'zero_length_pole': model(params=(2, 10, 0, 9.81)),
        # A horizon of 1e300 samples made simulate reserve without bound (length_error).
        'simulate_huge_horizon': model(t_final=1e300, dt=0.0625),
        'simulate_denormal_step': model(t_final=1, dt=5e-324),
    },
    'dp': {
        'chain_to_goal': mdp(3, 2, 1, [[(1, 1), (0, 2)], [(2, 1), (0, 3)], [(2, 0), (2, 0)]],
                             [0, 0, 0], [False, False, True], None, 5),
        'discounted_loop': mdp(2, 1, 2, [[([(0, 0.5), (1, 0.5)], 1)], [([(1, 1), (0, 0)], -1)]],
                               [0, 0], [False, False], 0.875, 8),
        'probabilities_off': mdp(2, 1, 2, [[([(0, 0.75), (1, 0.5)], 1)], [(1, 0)]], [0, 0],
                                 [False, False], 0.5, 2),
        # Finding of the first fuzzing run: +DBL_MAX and -DBL_MAX costs met in one backup, and
        # backward induction reported the NaN cost-to-go as Ok.
        'backward_induction_overflow': mdp(
            3, 1, 2, [[(0, BIG)], [(1, -BIG)], [([(0, 0.5), (1, 0.5)], 0)]], [0, 0, 0],
            [False, False, False], None, 3),
    },
    'qp': {
        'two_rows_active': qp([[2, 0.5], [0.5, 1]], [1, -1], C=[[1, 1], [1, -1]], l=[None, -0.5],
                              u=[0.25, 0.5], zl=[-1, -1], zu=[1, 1], box_lo=[-0.25, 0],
                              box_hi=[0.25, 1]),
        'equality_and_warm': qp([[1, 0, 0], [0, 2, 0], [0, 0, 3]], [1, 1, 1], C=[[1, 1, 1]],
                                l=[1], u=[1], again=([-1, 2, 0.5], [0.5], [0.5], [None] * 3,
                                                     [None] * 3)),
        'infeasible_rows': qp([[1]], [0], C=[[1], [1]], l=[1, None], u=[None, 0]),
        # Findings of the first fuzzing run: a row of tiny norm went unenforced, a multiplier of
        # -inf came with Optimal, and a denormal Hessian passed setup and gave a wrong
        # infeasibility certificate.
        'tiny_norm_row': qp([[1]], [0.375], C=[[-6.25e-17]], l=[None], u=[0]),
        'infinite_multiplier': qp([[0.375]], [BIG], C=[[0.25]], l=[-0.3125], u=[0]),
        'denormal_hessian': qp([[5e-324]], [0], zl=[7.25], zu=[7.25]),
        # No rows, a bound that enters: the row-value updates have no G to read.
        'bounds_only_row_updates': qp([[2, 0.5], [0.5, 1]], [1, -1], zl=[0, None]),
        # Finding of the second run: overflowing dual steps claimed a feasible problem
        # infeasible with a certificate that proves nothing.
        # Finding of the campaign: the box QP's Armijo test used the unclamped step, gave up
        # and reported x = 0 as optimal against a huge gradient toward the bound x <= 1.
        'box_huge_gradient_near_bound': qp([[0.375]], [-3.12995e105], box_lo=[None],
                                           box_hi=[1]),
        # Finding of the campaign: a tiny H puts the minimizer where the objective overflows;
        # the box QP's line search stopped short with gradient -1.6 and reported Ok.
        'box_objective_overflow': qp([[3.3572440233501396e-308]], [-4], box_lo=[-1.75],
                                     box_hi=[None]),
        # Finding of the campaign (of the oracle): with z near 1e77 the active row's C z
        # cancels to 2.6e61 against l = -3.9; complementarity holds to the rounding of its terms.
        'row_active_under_cancellation': qp(
            [[1, 0, 0], [0, 2, 0], [0, 0, 3]], [2.3160184721593688e+77, -4, -4],
            C=[[1, -1.6875, 1]], l=[-3.9375], u=[None], zu=[None, -4, -4]),
        # Finding of the campaign (of the oracle): a row of norm 7.7e-304 squared to 0 in the
        # oracle's norm, which then judged it a zero row that misses [-4, -1.75].
        'row_norm_underflow': qp([[7.7468241807252183e-304]], [-4], C=[[7.7486111115770921e-304]],
                                 l=[-4], u=[-1.75], zu=[-3.9375]),
        # Finding of the campaign: a row of norm 6e78 has multipliers of 1e-78, below the ratio
        # test's absolute threshold; its multiplier went negative and was clamped to 0.
        'huge_row_ratio_test': qp(
            [[33.009999999999998, 0.25, -11.9375], [0.25, 0.01390625, 0],
             [-11.9375, 0, 19.513906250000002]], [1, 1, 1], C=[[0, 0, 6.0866609252811252e+78]],
            l=[-7.8804012686356134e+115], u=[-1], zl=[-1, -2.25, None]),
        # Finding of the campaign: g_3 = DBL_MAX puts the minimizer beyond the overflow
        # threshold; the polish clamped multipliers of -inf and -DBL_MAX to 0 and reported Ok.
        'overflowing_minimizer_zero_multipliers': qp(
            [[1, 0, 0], [0, 2, 0], [0, 0, 3]], [-0.3125, -4, 1.7976931348623157e+308],
            C=[[1, -4, -4], [1, -4, -4], [1, -4, -4], [0.3125, -4, -4]],
            l=[None, None, None, 0.375], u=[None, 1.7976931348623157e+308, None, None],
            zl=[-4.9092972309216576e+252, 3.1499926577930409e-303, None],
            zu=[None, None, -0.375]),
        # Finding of the campaign: z_1 + z_2 = 0 held only with z_1 off its active bound by
        # the rounding of z_3 = 2.3e77; setting z_1 to its bound broke the row by 2.6e61.
        'equality_row_after_bound_snap': qp(
            [[1, 0.25, 0], [0.25, 2, -2], [0, -2, 3.0625]], [-1.9375, 0, 0], C=[[1, 1, 0]],
            l=[0], u=[0], zl=[1, None, 2.3160184721593688e+77]),
        # Finding of the campaign: an infeasible problem with C up to DBL_MAX; the certificate's
        # terms in C'y overflowed and it was reported as Infeasible.
        'infeasible_certificate_at_overflow': qp(
            [[16, 1.25], [1.25, 16.09765625]], [-4, -4],
            C=[[-4, -3.9375], [1.7976931348623157e+308, -4], [-3.9375, 2.3902831354581345e-310]],
            l=[-4, -4, -4], u=[-4, -4, -4], zl=[-4, -4], zu=[-4, -4]),
        # Finding of the 1e6 run: a multiplier of -4.5e121 on a row of norm 4 was clamped as
        # rounding next to one of 1.6e245 on a row of norm 3e-122 (forces -1.8e122 and 4.7e123).
        # (Of the oracle) rows 2 and 3 nearly parallel with a gap between their bounds: their
        # multipliers of +-1.5e21 cancel in C'y to 4.7e11, with a rounding of 1e6.
        'nearly_parallel_rows_large_multipliers': qp(
            [[15.513906250916545, 15.750121097938687, 7.215668173397288e-06],
             [15.750121097938687, 42.982656249999998, -13.249992669797411],
             [7.215668173397288e-06, -13.249992669797411, 16.010000000003359]],
            [-1.8325506472120096e-06, 2.6419106394460548e-29, -3.9375],
            C=[[-3.125, -1.8325506472120096e-06, -4],
               [-1.8325506472120096e-06, -1.8316193246373942e-06, -4],
               [-1.8325506472120096e-06, -1.8325506472120096e-06, -4],
               [-1.8325506472120096e-06, 1.5810949027040363e-314, -3]],
            l=[None, 0.875, None, -3.9375], u=[1, None, -3.9375, 0]),
        # Finding of the 1e6 run: g_3 = DBL_MAX overflowed the steps to z = (NaN, -inf, NaN),
        # whose NaN missed no bound; the polish's forces mult * |n| overflowed to -inf and its
        # threshold dropped nothing, so Ok came with every multiplier clamped to 0.
        'overflowing_steps_warm': qp(
            [[32.513906249999998, 19.6875, 35.50390625], [19.6875, 31.017812500000002, 31.5],
             [35.50390625, 31.5, 47.513906249999998]], [0, 0, 2.9375],
            C=[[-4, -3.9375, 64.000121593475328], [2.1425796964904289, -3.9375, 0],
               [-4, -3.9375, 0], [-3.9375, -3.875, 2]],
            l=[None, 2.3125, 3.1875, None], u=[1.0625, -1.25, 2.1875, None], zl=[2.25, None, None],
            again=([1, 1.5022100517668606e-307, 1.7976931348623157e+308], [None, None, -2, None],
                   [0, -0.1875, 1, None], [None] * 3, [64.000121593475328, 0, 0])),
        'negative_multiplier_per_unit_normal': qp(
            [[31.654531250000002, 33, 12.2578125], [33, 47.513906249999998, 11.50390625],
             [12.2578125, 11.50390625, 16.295156250000002]],
            [-1.7132422564468183e-122, 7.7485989433795977e-304, -3.9375],
            C=[[-4] + [-1.7132422564468183e-122] * 2, [-1.75] + [-1.7132422564468183e-122] * 2,
               [-1.7132422564468173e-122] + [-1.7132422564468183e-122] * 2,
               [-1.7132422564468183e-122] * 3],
            l=[67.999878411181257, 0, 0, 2.9375], u=[None] * 4,
            zu=[None, 1.7976931348623157e+308, None]),
        'overflow_false_infeasibility': qp([[0.375]], [BIG], C=[[0.25]], l=[-0.3125], u=[0],
                                           zl=[-0.3125], zu=[BIG]),
    },
    'delta_u_mpc': {
        # A double integrator tracking y = x₁ → 1 with |u| ≤ 1 and |δu| ≤ 0.25, the policy's
        # last input fed back, then a per-stage ramp and a fuzzed last input.
        'double_integrator_tracking': delta_u_mpc(
            [[1, 0.125], [0, 1]], [[0], [0.125]], [[1, 0]], [[1]], [[0.125]], u_box=(-1, 1),
            du_box=(-0.25, 0.25), x_box=((-3, 3), (-1, 1)),
            steps=((0, (0, 0), 0, 1), (1, (0, 0.125), None, 1), (2, (0.125, 0.25), None, 1),
                   (2, (0.25, 0.25), 0.5, [0.25, 0.5, 0.75, 1, 1]))),
        # A state box that binds: the velocity may not pass 0.25 on the way to y = 2.
        'state_box_binds': delta_u_mpc(
            [[1, 0.25], [0, 1]], [[0.03125], [0.25]], [[1, 0]], [[2]], [[0.25]],
            u_box=(-2, 2), x_box=((None, None), (-0.25, 0.25)),
            steps=((0, (0, 0), 0, 2), (2, (0.0625, 0.25), None, 2), (1, (0.125, 0.25), None, 2),
                   (0, (3.5, 0.25), None, 2))),
        # Finding: B₁ = 3.7e78 and u₋₁ = −4 put offsets of 1.5e79 into the rows of x₁ ≥ 5e-119;
        # the QP met them with x₁ = −5 … −9 (Ok). Now NumericalFailure, u₋₁ held.
        'state_bound_lost_in_offsets': delta_u_mpc(
            [[1, 0.25], [0, 1]], [[3.6619265544684577e78], [0]], [[0, -4]], [[0]], [[2]],
            x_box=((4.9569236387383092e-119, 0.25), (None, -3.875)),
            steps=((0, (-4, -4), -4, -4),) * 4),
        # Finding: u₋₁ = 3.8e19 against |u| ≤ 2 puts offsets of 3.8e19 into the input rows; the
        # QP met them with u₁ = −1170 (Ok). Now NumericalFailure, u₋₁ held.
        'input_bound_lost_in_offsets': delta_u_mpc(
            [[1, 0.25], [0, 1]], [[0.5625], [2.875]], [[-4, -4]], [[4]], [[3.7758188115060056e19]],
            u_box=(-2, 2), x_box=((None, None), (-0.25, 0.25)),
            steps=((0, (-4, -4), 3.7758188115060056e19, -2),) * 4),
        # Finding: B = (−4, 1.1e5), A₂₂ = −3.94 and u₋₁ = −4 give the rows of x₁ ≥ 0.4375
        # terms of about 1e8; the QP met them to its primal tolerance with x₁ = 0.43743 at the
        # last stage (Ok), a miss of 7e-5. Now NumericalFailure, u₋₁ held.
        'state_bound_missed_by_the_qp_tolerance': delta_u_mpc(
            [[1, 0.125], [0, -3.9375]], [[-4], [111648.14477444066]], [[0.125, 1]], [[0]], [[1]],
            x_box=((0.4375, None), (None, None)), steps=((0, (1, -4), -4, -4),) * 4),
        # Infeasible: the input box [1, 2] against an increment box that cannot reach it from 0.
        'increments_cannot_reach_the_input_box': delta_u_mpc(
            [[0.5, 0], [0, 0.5]], [[1], [0]], [[1, 0]], [[1]], [[1]], u_box=(1, 2),
            du_box=(-0.0625, 0.0625), steps=((0, (1, 0), 0, 1),) * 4),
    },
    'time_varying_mpc': {
        # A double integrator whose stages slow down along the horizon, with an affine drift,
        # |u| ≤ 1, |x₂| ≤ 1 and a terminal box; the horizon is shifted and refilled.
        'double_integrator_stages': time_varying_mpc(
            u_box=(-1, 1), x_box=((None, None), (-1, 1)), terminal_radius=2,
            stages=[(((1, 0.125), (0, 1)), (0, 0.125), (0, 0.0625 * k), ((1, 0), (0, 0.25)),
                     0.125, (0, 0), 0) for k in range(4)],
            steps=((0, (1, 0), True, (((1, 0.0625), (0, 1)), (0, 0.0625), (0, 0),
                                      ((1, 0), (0, 1)), 0.25, (0.5, 0), 0)),
                   (2, (0.875, -0.125), True, None), (1, (0.75, -0.25), False, None))),
        # A reference trajectory to follow with a per-stage input reference.
        'tracking_references': time_varying_mpc(
            u_box=(-2, 2), stages=[(((1, 0.25), (0, 1)), (0.03125, 0.25), (0, 0), ((1, 0), (0, 1)),
                                     0.0625, (0.25 * k, 0.25), 0.5) for k in range(4)],
            x_ref_N=(1, 0.25), steps=((0, (0, 0), True, None),) * 3),
        # Finding: A₂₂ = 2.4e77 in the last stage; the QP met the rows of x_N with a plan whose
        # x_{N,2} was 1.3e61 against |x₂| ≤ 1 (Ok). Now NumericalFailure.
        'last_stage_amplifies_rounding': time_varying_mpc(
            u_box=(-1, 1), x_box=((None, None), (-1, 1)), terminal_radius=2,
            stages=[(((1, 0.125), (0, 1)), (0, 0.125), (0, 0.0625 * k), ((1, 0), (0, 0.25)),
                     0.125, (0, 0), 0) for k in range(3)] +
                   [(((0, -4), (0.0625, 2.3521687147705287e77)), (0, 0), (1, 0),
                     ((-4, -4), (-4, 0)), 1, (0, -3.9375), 1)],
            terminal=((0.125, 0), (0, 0)), x_ref_N=(1, 0), steps=((0, (1, 0), False, None),) * 3),
        # Infeasible: the state box cannot be reached from x₁ = 3 with |u| ≤ 0.125.
        'infeasible_state_box': time_varying_mpc(
            u_box=(-0.125, 0.125), x_box=((-1, 1), (-1, 1)),
            stages=[(((1, 0.125), (0, 1)), (0, 0.125), (0, 0), ((1, 0), (0, 1)), 1, (0, 0), 0)
                    for k in range(4)],
            steps=((0, (3, 0), False, None),) * 3),
    },
    'mpc': {
        'double_integrator_boxes': mpc([[1, 0.125], [0, 1]], [[0], [0.125]], [[1, 0], [0, 1]],
                                       [[0.125]], [[4, 0], [0, 2]], u_box=(-1, 1),
                                       x_box=((-3, 3), (-1, 1)),
                                       steps=((0, (2, 0)), (1, (1.75, -0.25)), (2, (1.5, -0.5)),
                                              (2, (1.25, -0.5)))),
        'soft_states': mpc([[1, 0.125], [0, 1]], [[0], [0.125]], [[1, 0], [0, 1]], [[0.125]],
                           [[1, 0], [0, 1]], u_box=(-0.5, 0.5), x_box=((-1, 1), (-0.25, 0.25)),
                           steps=((0, (2, 0.5)),) * 4, soft=True),
        'polyhedral_terminal': mpc([[1, 0.25], [0, 1]], [[0.03125], [0.25]], [[1, 0], [0, 1]],
                                   [[1]], [[1, 0], [0, 1]], poly=([[1, 1]], [[0.5]], 1),
                                   terminal_radius=0.5),
        # Finding of the first fuzzing run: the QP's partial step reached drop(leave) with
        # leave == -1 (an out-of-bounds read).
        'partial_step_without_leaving': mpc(
            [[0, 2.1875], [0, 2.1875]], [[-5.5], [2.2250738585072014e-308]], [[1, 0], [0, 1]],
            [[-1]], [[1, 0], [0, 1]], poly=([[-6.25e-10, -6.25e-10]], [[0.3125]], -0.3125),
            terminal_radius=0, steps=((0, (0, 0)),) * 4),
        # Finding of the campaign: B's second entry is -6.3e66, so inputs of 1e-67 move x_2 by
        # 3 while missing x_2 <= 6.8e-282 by only 5e-67 along the row's unit normal; the QP's
        # absolute tolerance took that for met and the plan left the state box.
        'state_box_tiny_inputs': mpc(
            [[0, 1], [0, 0]], [[0.25], [-6.2774385622041925e+66]], [[32, 32], [32, 32]], [[-4]],
            [[32, 16], [16, 16]], u_box=(-2.4375, None),
            x_box=((None, None), (-3.5, 6.7661608431844234e-282)),
            steps=((2, (-4, 0)), (0, (0, 0)), (0, (-4, -4)), (0, (-4, -4)))),
        # Finding of the campaign: the soft slacks of x_2 = 4.4e40 dwarf the inputs, and z = J v
        # met the active input bounds |u| <= 0.5 only to its rounding (u_0 = 1.9e23).
        'soft_inputs_at_bounds_under_huge_slacks': mpc(
            [[1, 0.125], [0, 1]], [[0], [0.125]], [[1, 0], [0, 1]], [[0.125]],
            [[-1.1875, 0], [0, 1]], u_box=(-0.5, 0.5), x_box=((-1, 1), (-0.25, 0.25)),
            steps=((0, (2, 4.3559149305939546e+40)),) + ((0, (-4, -4)),) * 3, soft=True),
        # Finding of the campaign: Qf_11 = 5.4e113 drives the first inputs to 1e40 while the
        # last stage's row binds at u_4 = -92; z = J v put the rounding of 1e40 into u_4, which
        # came out as 3.5e24 with the row in the working set.
        'active_row_beside_huge_inputs': mpc(
            [[0, 2.1875], [0, 2.1875]], [[1.0420702321372507e-202], [1.7610745802320821e-77]],
            [[1, 0], [0, -1.5852630103178479e-154]], [[1]],
            [[5.4310538725850741e+113, 1.4375], [1.4375, 1.4375]],
            poly=([[1.4375, 1.4375]], [[1.4375]], 1.4375),
            steps=((0, (-1, 2.0289416165753158)),) + ((0, (0, 0)),) * 3),
        # Finding of the campaign: A_21 = 2.2e6 and inputs of 1e83 make the condensed terminal
        # row a sum of terms of 2e20, met to their rounding; the predicted x_5 = (0.03, -16776)
        # left the terminal set r = 0 under an Ok.
        'terminal_state_under_condensing_cancellation': mpc(
            [[-0.3125, 2.1875], [2228223.9999999995, 2.1875]],
            [[1.0420702321372507e-202], [1.7610745802320821e-77]],
            [[1, 0], [0, -1.5852630103178479e-154]], [[1]],
            [[5.4310538725850741e+113, 1.4375], [1.4375, 1.277607165028965e+111]],
            poly=([[1.103326592096629e-19, 0.25]], [[0]], 0), terminal_radius=0,
            steps=((1, (-4, -4)),) + ((0, (-4, -4)),) * 3),
        # Finding of the second run: the condensed rows of stages k >= 1 were written down a
        # column of C, so plans violated F x_k + G u_k <= h.
        'polyhedral_rows_later_stages': mpc(
            [[1, 0.25], [0, 1]], [[0.03125], [0.25]], [[1, 0], [0, 1]], [[1]], [[1, 0], [0, 1]],
            poly=([[1, -3.9375]], [[1]], 0.5), steps=((0, (0, 0.5)), (0, (-0.25, 0.25)),
                                                      (0, (-4, -4)), (1, (-4, -4)))),
    },
    'ilqr': {
        'swing_up': ilqr(),
        'swing_up_ddp_bounded': ilqr(second_order=True, bounds_=(-2, 2)),
        'hold_at_angle': ilqr(goal=(0.5, 0), hold=-2.75, x0=(0.5, 0)),
        'state_regularization': ilqr(state_regularization=True, x0=(0.25, -1), guess=0.5),
        'crossed_bounds': ilqr(bounds_=(1, -1)),
    },
    'pid': {
        'pi_step': pid_params(kp=2, ki=1) + b''.join(pid_update(1, 0.125 * k, 0.0625)
                                                     for k in range(8)),
        'pid_limits_tustin': pid_params(kp=1, ki=0.5, kd=0.25, tf=0.125, u_min=-1, u_max=1,
                                        tustin=True) + pid_update(3, 0, 0.0625) * 4,
        # Findings of the first fuzzing run: 0·∞ in Tustin's integral gave Ok with NaN, and a
        # lowered u_max under a rate limit gave an output above it.
        'tustin_huge_measurement': pid_params(tustin=True)
        + pid_update(-0.54375, 1.7976931348623157e308, 0.001) + pid_update(0, 0, 0.001),
        'huge_error_overflow': pid_params(kp=2) + pid_update(1.7976931348623157e308,
                                                             -1.7976931348623157e308, 0.001),
        'rate_limit_then_lower_u_max': pid_params(kp=1, rate=1) + pid_update(10, 0, 0.1)
        + bytes([0]) + pid_params(kp=1, rate=1, u_max=0) + pid_update(10, 0, 0.1),
    },
}


def main():
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'corpus')
    targets = sys.argv[1:] or CORPUS.keys()
    for target in targets:
        folder = os.path.join(root, target)
        os.makedirs(folder, exist_ok=True)
        for name, data in CORPUS[target].items():
            with open(os.path.join(folder, name), 'wb') as f:
                f.write(data)
        print(f'{target}: {len(CORPUS[target])} seeds in {folder}')


if __name__ == '__main__':
    main()
