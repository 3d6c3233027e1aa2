"""Plots of examples/cartpole_lqr: the nonlinear cart-pole balanced by discrete LQR at 10 Hz."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot(csv_dir, png_dir):
    path = os.path.join(csv_dir, "cartpole_lqr.csv")
    if not os.path.exists(path):
        return
    d = np.genfromtxt(path, delimiter=",", names=True)
    fig, axes = plt.subplots(5, 1, figsize=(7, 10), sharex=True)
    labels = [("x", "x [m]", 0.0), ("theta", "θ [rad]", np.pi), ("xdot", "ẋ [m/s]", 0.0),
              ("thetadot", "θ̇ [rad/s]", 0.0)]
    for ax, (key, label, ref) in zip(axes, labels):
        ax.plot(d["t"], d[key])
        ax.axhline(ref, color="k", ls="--", lw=0.8)
        ax.set_ylabel(label)
        ax.grid(True)
    axes[4].step(d["t"], d["u"], where="post")
    axes[4].set_ylabel("u [N]")
    axes[4].set_xlabel("t [s]")
    axes[4].grid(True)
    fig.suptitle("cart-pole LQR from s0 = (0, 3π/4, 0, 0), u = −K(s − s̄) at 10 Hz")
    fig.tight_layout()
    fig.savefig(os.path.join(png_dir, "cartpole_lqr.png"), dpi=110)
    plt.close(fig)
