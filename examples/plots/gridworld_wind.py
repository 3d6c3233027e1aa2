"""Plot of examples/gridworld_wind (Figure 3.1): open-loop plan and closed-loop policy on the
calm grid and in the wind."""
import csv
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402


def _rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def plot(csv_dir, png_dir):
    grid_path = os.path.join(csv_dir, "gridworld_wind_grid.csv")
    paths_path = os.path.join(csv_dir, "gridworld_wind_paths.csv")
    if not (os.path.exists(grid_path) and os.path.exists(paths_path)):
        return
    cells = _rows(grid_path)
    width = max(int(c["x"]) for c in cells) + 1
    height = max(int(c["y"]) for c in cells) + 1
    runs = {}
    for r in _rows(paths_path):
        runs.setdefault(r["run"], {"x": [], "y": [], "reached": r["reached_goal"] == "1"})
        runs[r["run"]]["x"].append(int(r["x"]))
        runs[r["run"]]["y"].append(int(r["y"]))

    fig, axes = plt.subplots(1, 2, figsize=(12, 5.2))
    panels = [("No wind", False, "open_loop_calm", "closed_loop_calm"),
              ("Upward wind over the shaded columns", True, "open_loop_wind", "closed_loop_wind")]
    for ax, (title, windy, open_run, closed_run) in zip(axes, panels):
        for c in cells:
            x, y = int(c["x"]), int(c["y"])
            if c["obstacle"] == "1":
                ax.add_patch(Rectangle((x - 0.5, y - 0.5), 1, 1, color="0.25"))
            elif windy and int(c["wind_dy"]) != 0:
                ax.add_patch(Rectangle((x - 0.5, y - 0.5), 1, 1, color="#cfe6f7"))
                ax.annotate("", xy=(x, y + 0.35), xytext=(x, y - 0.35),
                            arrowprops=dict(arrowstyle="->", color="#6a9ec5", lw=1))
            if c["start"] == "1":
                ax.plot(x, y, "s", color="black", ms=10, zorder=5)
            if c["goal"] == "1":
                ax.plot(x, y, "*", color="gold", mec="black", ms=20, zorder=5)
        for run, style, offset, name in ((open_run, "-o", -0.08, "open-loop plan"),
                                         (closed_run, "-s", 0.08, "closed-loop policy")):
            r = runs[run]
            outcome = "reached the goal in" if r["reached"] else "missed the goal after"
            label = f"{name}: {outcome} {len(r['x']) - 1} steps"
            ax.plot([v + offset for v in r["x"]], [v + offset for v in r["y"]], style, ms=4,
                    lw=2, label=label, zorder=4)
        ax.set_xlim(-0.5, width - 0.5)
        ax.set_ylim(-0.5, height - 0.5)
        ax.set_xticks(range(width))
        ax.set_yticks(range(height))
        ax.set_aspect("equal")
        ax.grid(True, color="0.85")
        ax.set_title(title)
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.08), fontsize=9)
    fig.suptitle("Open loop against closed loop in a gridworld (Figure 3.1)")
    fig.tight_layout()
    fig.savefig(os.path.join(png_dir, "gridworld_wind.png"), dpi=110, bbox_inches="tight")
    plt.close(fig)
