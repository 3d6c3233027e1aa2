"""Plots of examples/cartpole_nmpc: the two-step design and NMPC on the mismatched plant."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot(csv_dir, png_dir):
    path = os.path.join(csv_dir, "cartpole_nmpc.csv")
    if not os.path.exists(path):
        raise FileNotFoundError(2, "not found", path)
    d = np.genfromtxt(path, delimiter=",", names=True)
    runs = [("two_step", "two-step (plan + eq. 3.48)"), ("rti", "NMPC, real-time iteration"),
            ("converged", "NMPC, converged")]
    fig, axes = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    axes[0].plot(d["t"], d["x_plan"], "k--", label="offline plan (model)")
    axes[1].plot(d["t"], d["theta_plan"], "k--", label="offline plan (model)")
    for key, label in runs:
        axes[0].plot(d["t"], d["x_" + key], label=label)
        axes[1].plot(d["t"], d["theta_" + key], label=label)
        axes[2].step(d["t"], d["u_" + key], where="post", label=label, lw=0.8)
    x_max = d["x_max"][0]
    for sign in (1, -1):
        axes[0].axhline(sign * x_max, color="r", lw=0.8)
    axes[0].set_ylim(-2 * x_max, 2 * x_max)
    axes[0].set_ylabel("x [m] (track ±x_max in red)")
    axes[1].axhline(np.pi, color="gray", lw=0.5)
    axes[1].set_ylim(-2 * np.pi, 3 * np.pi)
    axes[1].set_ylabel("θ [rad]")
    axes[2].set_ylabel("u [N] (push included)")
    axes[2].set_xlabel("t [s]")
    for ax in axes:
        ax.axvspan(11.0, 11.5, color="orange", alpha=0.2)
        ax.grid(True)
    axes[0].legend(loc="upper left", fontsize=7)
    fig.suptitle("cart-pole NMPC: pole +20 %, cart friction, push over [11, 11.5) s")
    fig.tight_layout()
    fig.savefig(os.path.join(png_dir, "cartpole_nmpc.png"), dpi=110)
    plt.close(fig)
