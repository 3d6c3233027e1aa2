"""Plots of examples/unicycle_obstacles: NMPC around three discs against the flatness tracker on
the straight path, under exercise 5's noise (one seed's paths, and every seed's clearance and
final distance)."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot(csv_dir, png_dir):
    paths = {name: os.path.join(csv_dir, f"unicycle_obstacles{name}.csv")
             for name in ("", "_seeds", "_discs")}
    for path in paths.values():
        if not os.path.exists(path):
            raise FileNotFoundError(2, "not found", path)
    d = np.genfromtxt(paths[""], delimiter=",", names=True)
    s = np.genfromtxt(paths["_seeds"], delimiter=",", names=True)
    discs = np.atleast_1d(np.genfromtxt(paths["_discs"], delimiter=",", names=True))

    fig = plt.figure(figsize=(11, 5.5))
    ax = fig.add_subplot(1, 2, 1)
    for i, c in enumerate(discs):
        ax.add_patch(plt.Circle((c["cx"], c["cy"]), c["r"], color="gray", alpha=0.5,
                                label="obstacle" if i == 0 else None))
        ax.add_patch(plt.Circle((c["cx"], c["cy"]), c["r"] + c["margin"], fill=False, ls="--",
                                color="gray", label="constraint (with margin)" if i == 0 else None))
    ax.plot(d["x_ref"], d["y_ref"], "k:", label="reference of the tracker (straight path)")
    ax.plot(d["x_flat"], d["y_flat"], label="flatness tracker (eq. 3.7)")
    ax.plot(d["x_nmpc"], d["y_nmpc"], label="NMPC, real-time iteration")
    ax.plot([0], [0], "ko")
    ax.plot([5], [5], "k*", markersize=12, label="goal")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"paths, seed {int(d['seed'][0])}")
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(True, alpha=0.3)

    ax1 = fig.add_subplot(2, 2, 2)
    ax1.plot(s["seed"], s["clearance_flat"], "o", ms=3, label="flatness tracker")
    ax1.plot(s["seed"], s["clearance_nmpc"], "o", ms=3, label="NMPC")
    ax1.axhline(0, color="r", lw=0.8)
    ax1.set_ylabel("smallest clearance [m]")
    ax1.set_title("per seed (< 0: inside an obstacle)")
    ax1.legend(fontsize=7)
    ax1.grid(True, alpha=0.3)
    ax2 = fig.add_subplot(2, 2, 4, sharex=ax1)
    ax2.plot(s["seed"], s["final_error_flat"], "o", ms=3, label="flatness tracker")
    ax2.plot(s["seed"], s["final_error_nmpc"], "o", ms=3, label="NMPC")
    ax2.set_ylabel("final distance to goal [m]")
    ax2.set_xlabel("seed")
    ax2.legend(fontsize=7)
    ax2.grid(True, alpha=0.3)
    fig.suptitle("unicycle around three obstacles under noise on v and ω (variance 0.2)")
    fig.tight_layout()
    fig.savefig(os.path.join(png_dir, "unicycle_obstacles.png"), dpi=110)
    plt.close(fig)
