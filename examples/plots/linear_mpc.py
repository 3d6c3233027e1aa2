"""Plots of examples/linear_mpc.cpp (exercise 4): phase plane with every step's prediction
against the closed loop, the inputs over time, and the horizon sweep with x_N = 0."""
import csv
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def _rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def plot(csv_dir, png_dir):
    loop = _rows(os.path.join(csv_dir, "linear_mpc_closed_loop.csv"))
    pred = _rows(os.path.join(csv_dir, "linear_mpc_predictions.csv"))
    horizon = _rows(os.path.join(csv_dir, "linear_mpc_horizon.csv"))
    runs = [("qf_q", "3", "N = 3, Qf = Q"), ("qf_dare", "3", "N = 3, Qf = P (DARE)"),
            ("terminal_zero", "5", "N = 5, x_N = 0")]

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6), sharex=True, sharey=True)
    for ax, (name, n, title) in zip(axes, runs):
        steps = sorted({int(r["t"]) for r in pred if r["run"] == name and r["N"] == n})
        for t in steps:
            pts = [r for r in pred if r["run"] == name and r["N"] == n and int(r["t"]) == t]
            ax.plot([float(r["x1"]) for r in pts], [float(r["x2"]) for r in pts], "-o",
                    color="tab:orange", lw=0.8, ms=2.5, alpha=0.6,
                    label="prediction at each step" if t == 0 else None)
        cl = [r for r in loop if r["run"] == name and r["N"] == n]
        ax.plot([float(r["x1"]) for r in cl], [float(r["x2"]) for r in cl], "-s",
                color="tab:blue", lw=2, ms=3.5, label="closed loop")
        ax.axvline(1.0, color="k", ls="--", lw=0.8)
        ax.axvline(-6.0, color="k", ls="--", lw=0.8)
        ax.set_title(title)
        ax.set_xlabel("x1")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("x2")
    axes[0].legend(loc="upper right")
    fig.tight_layout()
    fig.savefig(os.path.join(png_dir, "linear_mpc_phase.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7.5, 4))
    for name, n, title in runs:
        cl = [r for r in loop if r["run"] == name and r["N"] == n and r["u"] != ""]
        ax.step([int(r["t"]) for r in cl], [float(r["u"]) for r in cl], where="post", label=title)
    ax.axhline(1.0, color="k", ls="--", lw=0.8)
    ax.axhline(-1.0, color="k", ls="--", lw=0.8)
    ax.set_xlabel("step t")
    ax.set_ylabel("u")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(png_dir, "linear_mpc_inputs.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7.5, 4))
    ns = [int(r["N"]) for r in horizon if r["feasible"] == "1"]
    costs = [float(r["cost"]) for r in horizon if r["feasible"] == "1"]
    bad = [int(r["N"]) for r in horizon if r["feasible"] != "1"]
    ax.plot(ns, costs, "-o", label="feasible: closed-loop cost")
    if bad:
        ax.plot(bad, [min(costs)] * len(bad), "x", color="tab:red", ms=9,
                label="infeasible from x0")
    ax.set_xlabel("horizon N (terminal constraint x_N = 0)")
    ax.set_ylabel("closed-loop cost")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(png_dir, "linear_mpc_horizon.png"), dpi=110)
    plt.close(fig)
