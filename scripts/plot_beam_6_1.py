#!/usr/bin/python3
"""The pictures of the paper's section 6.1 beams (doc/scenes.md): the load against the
midspan deflection of the delamination-only and the fracture run, and for each run the
deformed beam seen from the side at the last frame (true scale in x, z stretched) with its
debonded interfaces (red) and inserted crack faces (blue), at their current places, the
paper's Fig. 5.
usage: plot_beam_6_1.py DELAMINATION_OUTPUT FRACTURE_OUTPUT FIGURE.png TITLE"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection, PolyCollection  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import vtu  # noqa: E402

runs = sys.argv[1:3]
figure, title = sys.argv[3], sys.argv[4]


def last_frame(out, stem):
    names = vtu.frames(out, stem)
    return names[-1] if names else None


def cells_of(path):
    a = vtu.arrays(path)
    return a, vtu.cells(a)


def side_view(out):
    """Deformed y = 0 faces of every ply (mm), and the damaged interface and crack faces
    as lines in the x-z plane."""
    frame = last_frame(out, "plies")[len("plies_"):-len(".pvtu")]
    polys = []
    for piece in sorted(os.listdir(out)):
        if not (piece.startswith("ply") and piece.endswith("_" + frame + ".vtu")):
            continue
        a, cells = cells_of(os.path.join(out, piece))
        p, u = a["Points"], a["displacement"]
        for ids in cells:
            side = [i for i in ids if abs(p[3 * i + 1]) < 1e-9]
            if len(side) < 3:
                continue
            side = vtu.ring(p, side, 0, 2)
            polys.append([(1e3 * (p[3 * i] + u[3 * i]), 1e3 * (p[3 * i + 2] + u[3 * i + 2])) for i in side])
    lines = {"interfaces": [], "cracks": []}
    for stem in lines:
        name = last_frame(out, stem)
        if name is None:
            continue
        a, cells = cells_of(os.path.join(out, name))
        for c, ids in enumerate(cells):
            d = vtu.cell_value(a, "damage", c, ids)
            # Every inserted crack face; interfaces where they have debonded.
            if stem == "interfaces" and d < 0.99:
                continue
            pts = [(1e3 * a["Points"][3 * i], 1e3 * a["Points"][3 * i + 2]) for i in ids]
            lines[stem].append([min(pts), max(pts)])
    return polys, lines


fig = plt.figure(figsize=(11, 7.5))
grid = fig.add_gridspec(3, 1, height_ratios=[1.3, 1, 1])
ax = fig.add_subplot(grid[0])
for out, style, name in zip(runs, ("k-", "r-"), ("delamination only", "delamination and fracture")):
    rows = list(csv.DictReader(open(os.path.join(out, "history.csv"))))
    # The load on the whole beam: four times the loader's reaction on the quarter.
    ax.plot([-1e3 * float(r["load_line_uz"]) for r in rows],
            [-4 * float(r["bc4_reaction_z"]) for r in rows], style, label=name)
ax.set_xlabel("midspan deflection of the load line (mm)")
ax.set_ylabel("load P (N, whole beam)")
ax.set_title(title)
ax.legend()
for k, (out, name) in enumerate(zip(runs, ("delamination only", "delamination and fracture"))):
    polys, lines = side_view(out)
    axs = fig.add_subplot(grid[1 + k])
    axs.add_collection(PolyCollection(polys, facecolors="0.85", edgecolors="0.4", linewidths=0.2))
    axs.add_collection(LineCollection(lines["interfaces"], colors="r", linewidths=1.5))
    axs.add_collection(LineCollection(lines["cracks"], colors="b", linewidths=1.5))
    axs.autoscale()
    axs.set_xlabel("x (mm)")
    axs.set_ylabel("z (mm)")
    axs.set_title(f"{name}: deformed at the last frame (side y = 0, z stretched); debonded "
                  f"interfaces red ({len(lines['interfaces'])} faces), crack faces blue "
                  f"({len(lines['cracks'])})", fontsize=9)
fig.tight_layout()
fig.savefig(figure, dpi=100)
print(figure)
