"""Plots of examples/cartpole_tracking: LQR tracking of x̄(t) = 10 sin(2πt/10) with θ̄ = π."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot(csv_dir, png_dir):
    path = os.path.join(csv_dir, "cartpole_tracking.csv")
    if not os.path.exists(path):
        return
    d = np.genfromtxt(path, delimiter=",", names=True)
    cases = [("q1", "Q = I"), ("q10", "Q = 10 I"), ("q10ff", "Q = 10 I with defect feedforward")]
    labels = [("x", "x [m]"), ("theta", "θ [rad]"), ("xdot", "ẋ [m/s]"), ("thetadot", "θ̇ [rad/s]")]
    fig, axes = plt.subplots(5, 1, figsize=(8, 11), sharex=True)
    for ax, (key, label) in zip(axes, labels):
        ax.plot(d["t"], d[key + "_ref"], "k--", lw=1.2, label="reference s̄(t)")
        for tag, name in cases:
            ax.plot(d["t"], d[f"{key}_{tag}"], lw=1, label=name)
        ax.set_ylabel(label)
        ax.grid(True)
    axes[0].legend(fontsize=8, loc="upper right")
    for tag, name in cases:
        axes[4].step(d["t"], d[f"u_{tag}"], where="post", lw=1, label=name)
    axes[4].set_ylabel("u [N]")
    axes[4].set_xlabel("t [s]")
    axes[4].grid(True)
    fig.suptitle("cart-pole tracking of x̄ = 10 sin(2πt/10), θ̄ = π (10 Hz, nonlinear plant)")
    fig.tight_layout()
    fig.savefig(os.path.join(png_dir, "cartpole_tracking.png"), dpi=110)
    plt.close(fig)
