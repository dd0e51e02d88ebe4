"""Plots a drape sweep's results.csv: DC against bending rigidity, one line per weight.

    /usr/bin/python3 examples/plot-drape-sweep.py out/drape-sweep   # writes out/drape-sweep/dc.png
"""

import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(folder):
    with open(os.path.join(folder, "results.csv"), newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["status"] == "ok"]
    if not rows:
        sys.exit(f"{folder}/results.csv: no finished case to plot")
    lines = {}
    for r in rows:
        lines.setdefault(float(r["material.density"]), []).append(
            (float(r["material.bend"]), float(r["dc"])))
    fig, ax = plt.subplots(figsize=(6, 4))
    for density, points in sorted(lines.items()):
        points.sort()
        ax.plot([p[0] for p in points], [p[1] for p in points], "o-",
                label=f"{density:g} kg/m$^2$")
    ax.set_xscale("log")
    ax.set_xlabel("bending rigidity B (N m)")
    ax.set_ylabel("drape coefficient DC")
    ax.set_title("Cusick drape test: DC over weight and bending rigidity")
    ax.legend(title="areal density")
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    path = os.path.join(folder, "dc.png")
    fig.savefig(path, dpi=120)
    print(f"wrote {path}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot-drape-sweep.py SWEEP_OUT_FOLDER")
    main(sys.argv[1])
