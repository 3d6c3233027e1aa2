"""Plots of examples/unicycle_tracking: paths, position errors and inputs (exercise 5)."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot(csv_dir, png_dir):
    path = os.path.join(csv_dir, "unicycle_tracking.csv")
    if not os.path.exists(path):
        return
    c = np.genfromtxt(path, delimiter=",", names=True)

    fig, ax = plt.subplots(figsize=(6, 6))
    ax.plot(c["x_d"], c["y_d"], "k--", label="reference (cubic flat outputs)")
    ax.plot(c["x_ol"], c["y_ol"], label="open loop, disturbed")
    ax.plot(c["x_cl"], c["y_cl"], label="closed loop (eq. 3.7), disturbed")
    ax.plot([0], [0], "ko")
    ax.plot([5], [5], "k*", markersize=12, label="goal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title("Unicycle tracking under noise on v and omega")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(png_dir, "unicycle_tracking_paths.png"), dpi=110)
    plt.close(fig)

    e_ol = np.hypot(c["x_ol"] - c["x_d"], c["y_ol"] - c["y_d"])
    e_cl = np.hypot(c["x_cl"] - c["x_d"], c["y_cl"] - c["y_d"])
    fig, (ax1, ax2, ax3) = plt.subplots(3, 1, sharex=True, figsize=(7, 7))
    ax1.plot(c["t"], e_ol, label="open loop")
    ax1.plot(c["t"], e_cl, label="closed loop")
    ax1.set_ylabel("|z_d - z| [m]")
    ax1.set_title("Position error and inputs")
    ax1.legend(fontsize=8)
    ax1.grid(True, alpha=0.3)
    ax2.plot(c["t"], c["a_d"], "k--", label="open-loop a_d")
    ax2.plot(c["t"], c["a_cl"], label="closed-loop a as applied")
    ax2.set_ylabel("a [m/s^2]")
    ax2.legend(fontsize=8)
    ax2.grid(True, alpha=0.3)
    ax3.plot(c["t"], c["omega_d"], "k--", label="open-loop omega_d")
    ax3.plot(c["t"], c["omega_cl"], label="closed-loop omega as applied (|command| <= 1, plus noise)")
    ax3.set_ylabel("omega [rad/s]")
    ax3.set_xlabel("t [s]")
    ax3.legend(fontsize=8)
    ax3.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(png_dir, "unicycle_tracking_errors.png"), dpi=110)
    plt.close(fig)
