#!/usr/bin/env python3
"""Turns the examples' CSV into PNG pictures.

Usage: /usr/bin/python3 examples/plot.py CSV_DIR [PNG_DIR]
(any Python 3 with matplotlib; on Debian and Ubuntu that is the system interpreter with the
package python3-matplotlib)

Every module examples/plots/<example>.py defines plot(csv_dir, png_dir) for the CSV files of
that example; CSV files no module claims get a generic plot of every column against the first.
The default PNG_DIR is CSV_DIR. Every figure gets the house style of `house_style` before it is
saved (dotted symbols such as θ̇ drawn by mathtext, reference curves above legends).

To regenerate the pictures of docs/images, build the examples, run them with an output
directory, and plot from there, e.g.
    cd build/examples && ./pendulum_pd /tmp/csv && /usr/bin/python3 ../../examples/plot.py /tmp/csv
then copy the PNGs that changed into docs/images."""
import csv
import importlib.util
import pathlib
import sys

try:
    import matplotlib
except ImportError:
    sys.exit(f"plot.py needs matplotlib, which {sys.executable} does not have: run it with "
             "/usr/bin/python3 after `sudo apt-get install python3-matplotlib`, or install "
             "matplotlib for this interpreter")

matplotlib.use("Agg")
import matplotlib.figure  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent

# Symbols with a combining dot that the default font cannot place: the dot of "θ̇" sits at the
# height of an x and vanishes inside the θ, so the label reads "θ [rad/s]". Mathtext draws them.
DOTTED = {"θ̇": r"$\dot{\theta}$", "ω̇": r"$\dot{\omega}$", "φ̇": r"$\dot{\varphi}$"}


def house_style(fig):
    """Applied to every figure before it is saved: dotted Greek symbols in labels, titles and
    legends go through mathtext, and a curve whose label starts with "reference" is drawn above
    the legend box, so a legend never hides the reference."""
    texts = [t for ax in fig.axes for t in (ax.xaxis.label, ax.yaxis.label, ax.title)]
    texts += [fig._suptitle] if fig._suptitle is not None else []
    for ax in fig.axes:
        legend = ax.get_legend()
        if legend is not None:
            texts += legend.get_texts()
            for line in ax.get_lines():
                if line.get_label().startswith("reference"):
                    line.set_zorder(legend.get_zorder() + 1)
    for t in texts:
        text = t.get_text()
        for symbol, math in DOTTED.items():
            text = text.replace(symbol, math)
        if text != t.get_text():
            t.set_text(text)


_savefig = matplotlib.figure.Figure.savefig


def _styled_savefig(fig, *args, **kwargs):
    house_style(fig)
    return _savefig(fig, *args, **kwargs)


matplotlib.figure.Figure.savefig = _styled_savefig


def read_csv(path):
    """Columns of a CSV file with a header row, as a dict of name -> list of floats."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], rows[1:]
    return {name: [float(r[i]) for r in data] for i, name in enumerate(header)}


def generic_plot(path, png_dir):
    cols = read_csv(path)
    names = list(cols)
    x = names[0]
    fig, axes = plt.subplots(len(names) - 1, 1, sharex=True, figsize=(7, 1.8 * (len(names) - 1)))
    if len(names) == 2:
        axes = [axes]
    for ax, name in zip(axes, names[1:]):
        ax.plot(cols[x], cols[name])
        ax.set_ylabel(name)
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel(x)
    fig.suptitle(path.stem)
    fig.tight_layout()
    out = png_dir / f"{path.stem}.png"
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def main():
    if len(sys.argv) < 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0 if len(sys.argv) >= 2 else 2
    csv_dir = pathlib.Path(sys.argv[1])
    png_dir = pathlib.Path(sys.argv[2]) if len(sys.argv) > 2 else csv_dir
    png_dir.mkdir(parents=True, exist_ok=True)
    claimed = set()
    for module_path in sorted((HERE / "plots").glob("*.py")):
        spec = importlib.util.spec_from_file_location(module_path.stem, module_path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        before = set(p.name for p in png_dir.glob("*.png"))
        try:
            module.plot(str(csv_dir), str(png_dir))
        except FileNotFoundError as missing:
            print(f"skipped {module_path.stem}: {missing.filename} not found")
        after = set(p.name for p in png_dir.glob("*.png"))
        claimed.update(p.name for p in csv_dir.glob(f"{module_path.stem}*.csv"))
        for name in sorted(after - before):
            print(f"wrote {png_dir / name}")
    for path in sorted(csv_dir.glob("*.csv")):
        if path.name not in claimed:
            print(f"wrote {generic_plot(path, png_dir)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
