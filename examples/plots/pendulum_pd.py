"""Plot of examples/pendulum_pd: the PD-controlled inverted pendulum from 80 degrees."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot(csv_dir, png_dir):
    path = os.path.join(csv_dir, "pendulum_pd.csv")
    if not os.path.exists(path):
        return
    c = np.genfromtxt(path, delimiter=",", names=True)
    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    ax1.plot(c["t"], np.degrees(c["theta"]), label="state-feedback PD")
    ax1.plot(c["t"], np.degrees(c["theta_pid"]), "--", label="ctrl::Pid (theta only, filtered D)")
    # Envelope of the linearized loop: |lambda| real part -kd/2 = -0.25.
    ax1.plot(c["t"], 80 * np.exp(-0.25 * c["t"]), ":", color="gray", label="exp(-0.25 t) envelope")
    ax1.plot(c["t"], -80 * np.exp(-0.25 * c["t"]), ":", color="gray")
    ax1.set_ylabel("theta [deg]")
    ax1.set_title("Inverted pendulum, u = -10 theta - 0.5 theta_dot (exercise 1)")
    ax1.legend(fontsize=8)
    ax1.grid(True, alpha=0.3)
    ax2.plot(c["t"], c["u"], label="state-feedback PD")
    ax2.plot(c["t"], c["u_pid"], "--", label="ctrl::Pid")
    ax2.set_xlabel("t [s]")
    ax2.set_ylabel("u [N m]")
    ax2.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(png_dir, "pendulum_pd.png"), dpi=110)
    plt.close(fig)
