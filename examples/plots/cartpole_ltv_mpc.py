"""Plots of examples/cartpole_ltv_mpc: the iLQR plan, the tracking policy and the LTV MPC on the
cart-pole whose track ends at |x| = 0.6 m."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

TRACK = 0.6


def plot(csv_dir, png_dir):
    path = os.path.join(csv_dir, "cartpole_ltv_mpc.csv")
    if not os.path.exists(path):
        return
    d = np.genfromtxt(path, delimiter=",", names=True)
    fig, axes = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    runs = [("plan", "iLQR plan (no track)", "k--"), ("tracking", "tracking policy (eq. 3.48)", "C0"),
            ("mpc", "LTV MPC, |x| ≤ 0.6 m", "C1")]
    for key, label, style in runs:
        axes[0].plot(d["t"], d["x_" + key], style, label=label)
        axes[1].plot(d["t"], d["theta_" + key], style, label=label)
        axes[2].step(d["t"], d["u_" + key], style, where="post", label=label)
    for bound in (-TRACK, TRACK):
        axes[0].axhline(bound, color="gray", lw=1, ls=":")
    axes[0].set_ylabel("x [m]")
    axes[1].axhline(np.pi, color="gray", lw=0.5)
    axes[1].set_ylabel("θ [rad]")
    axes[2].set_ylabel("u [N]")
    axes[2].set_xlabel("t [s]")
    for ax in axes:
        ax.grid(True)
    axes[0].legend(loc="best", fontsize=8)
    fig.suptitle("cart-pole swing-up on a 1.2 m track: tracking the plan vs LTV MPC about it")
    fig.tight_layout()
    fig.savefig(os.path.join(png_dir, "cartpole_ltv_mpc.png"), dpi=110)
    plt.close(fig)
