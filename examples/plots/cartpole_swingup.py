"""Plots of examples/cartpole_swingup: plan, open loop and closed loop on the continuous model."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot(csv_dir, png_dir):
    for case in ("ilqr", "ddp", "ilqr_limited", "ilqr_limited_rk4"):
        path = os.path.join(csv_dir, f"cartpole_swingup_{case}.csv")
        if not os.path.exists(path):
            continue
        d = np.genfromtxt(path, delimiter=",", names=True)
        model = "RK4" if case.endswith("_rk4") else "Euler"
        fig, axes = plt.subplots(5, 1, figsize=(7, 10), sharex=True)
        labels = [("x", "x [m]"), ("theta", "θ [rad]"), ("v", "ẋ [m/s]"), ("omega", "θ̇ [rad/s]")]
        for ax, (key, label) in zip(axes, labels):
            ax.plot(d["t"], d[key + "_plan"], "k--", label=f"plan ({model} model)")
            ax.plot(d["t"], d[key + "_open"], label="open loop")
            ax.plot(d["t"], d[key + "_closed"], label="closed loop")
            ax.set_ylabel(label)
            ax.grid(True)
        axes[1].axhline(np.pi, color="gray", lw=0.5)
        axes[0].legend(loc="best", fontsize=8)
        axes[4].step(d["t"], d["u_plan"], "k--", where="post", label="ū (plan)")
        axes[4].step(d["t"], d["u_closed"], where="post", label="u closed loop")
        axes[4].set_ylabel("u [N]")
        axes[4].set_xlabel("t [s]")
        axes[4].grid(True)
        axes[4].legend(loc="best", fontsize=8)
        fig.suptitle(f"cart-pole swing-up ({case}), continuous plant integrated by RK4")
        fig.tight_layout()
        fig.savefig(os.path.join(png_dir, f"cartpole_swingup_{case}.png"), dpi=110)
        plt.close(fig)
