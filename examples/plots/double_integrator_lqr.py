"""Plots of examples/double_integrator_lqr: infinite- vs finite-horizon LQR of the double integrator."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot(csv_dir, png_dir):
    path = os.path.join(csv_dir, "double_integrator_lqr.csv")
    if not os.path.exists(path):
        return
    d = np.genfromtxt(path, delimiter=",", names=True)
    fig, axes = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    axes[0].plot(d["t"], d["x_inf"], label="x, constant K (care)")
    axes[0].plot(d["t"], d["x_fin"], "--", label="x, K(t) of the DRE")
    axes[0].plot(d["t"], d["v_inf"], label="ẋ, constant K")
    axes[0].plot(d["t"], d["v_fin"], "--", label="ẋ, K(t)")
    axes[0].set_ylabel("state")
    axes[0].legend(fontsize=8)
    axes[1].step(d["t"], d["u_inf"], where="post", label="constant K")
    axes[1].step(d["t"], d["u_fin"], "--", where="post", label="K(t)")
    axes[1].set_ylabel("u")
    axes[1].legend(fontsize=8)
    axes[2].plot(d["t"], d["k1_fin"], label="K₁(t)")
    axes[2].plot(d["t"], d["k2_fin"], label="K₂(t)")
    axes[2].plot(d["t"], d["k1_inf"], "k:", lw=1, label="care K₁ = 1")
    axes[2].plot(d["t"], d["k2_inf"], "k--", lw=1, label="care K₂ = √3")
    axes[2].set_ylabel("gain")
    axes[2].set_xlabel("t [s]")
    axes[2].legend(fontsize=8)
    for ax in axes:
        ax.grid(True)
    fig.suptitle("double integrator: LQR (Q = I, R = 1), finite horizon tf = 10 with Qf = 0")
    fig.tight_layout()
    fig.savefig(os.path.join(png_dir, "double_integrator_lqr.png"), dpi=110)
    plt.close(fig)
