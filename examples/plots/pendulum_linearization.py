"""Plot of examples/pendulum_linearization: the nonlinear fall against the linear model."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot(csv_dir, png_dir):
    path = os.path.join(csv_dir, "pendulum_linearization.csv")
    if not os.path.exists(path):
        return
    c = np.genfromtxt(path, delimiter=",", names=True)
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(c["t"], c["theta"], label="nonlinear pendulum")
    ax.plot(c["t"], c["theta_linear"], "--", label="linearized at upright")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("theta [rad]")
    ax.set_ylim(-0.5, 4.0)
    ax.set_title("Uncontrolled fall from 2 degrees (Example 3.3.1)")
    ax.legend()
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(png_dir, "pendulum_linearization.png"), dpi=110)
    plt.close(fig)
