#!/usr/bin/env python3
"""Pictures of an impact run: contact force against time and against the striker's
travel, the energies, and the delamination map of every ply interface with their
projection (what a C-scan shows) from the last interfaces frame.
usage: plot_impact.py OUTPUT_DIR FIGURE.png [TITLE]"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import vtu  # noqa: E402

out, figure = sys.argv[1], sys.argv[2]
title = sys.argv[3] if len(sys.argv) > 3 else os.path.basename(os.path.normpath(out))
rows = list(csv.DictReader(open(os.path.join(out, "history.csv"))))
col = {k: [float(r[k]) for r in rows] for k in rows[0]}
t_ms = [1e3 * t for t in col["time"]]
frames = vtu.frames(out, "interfaces")
a = vtu.arrays(os.path.join(out, frames[-1]))
# The faces in the plan: their reference in-plane corners are not stored, so the
# current x, y (in-plane motion is small beside a cell).
faces, which, damage = [], [], []
for c, ids in enumerate(vtu.cells(a)):
    faces.append([(1e3 * a["Points"][3 * i], 1e3 * a["Points"][3 * i + 1]) for i in ids])
    which.append(int(vtu.cell_value(a, "interface", c, ids)))
    damage.append(vtu.cell_value(a, "damage", c, ids))
n_if = max(which)
# The maps show the damaged region (with a margin), at least 10 mm square.
hurt = [xy for f, d in zip(faces, damage) if d > 0.01 for xy in f] or [(0.0, 0.0)]
x_hi = max(10.0, 1.3 * max(x for x, _ in hurt))
y_hi = max(10.0, 1.3 * max(y for _, y in hurt))
cols = min(n_if + 1, 8)
rows_maps = (n_if + 1 + cols - 1) // cols
fig = plt.figure(figsize=(2.3 * cols, 3.2 + 2.3 * rows_maps))
grid = fig.add_gridspec(1 + rows_maps, cols, height_ratios=[1.4] + [1] * rows_maps)
ax = fig.add_subplot(grid[0, : cols // 2])
ax.plot(t_ms, [1e-3 * f for f in col["impactor_force"]], "k-")
ax.set_xlabel("time (ms)")
ax.set_ylabel("contact force (kN, model)")
ax.set_title(title)
ax2 = fig.add_subplot(grid[0, cols // 2:])
ax2.plot([-1e3 * d for d in col["impactor_displacement"]], [1e-3 * f for f in col["impactor_force"]], "k-")
ax2.set_xlabel("striker travel (mm)")
ax2.set_ylabel("contact force (kN)")
if "projected_delamination_area" in col:
    ax3 = ax2.twinx()
    ax3.plot([-1e3 * d for d in col["impactor_displacement"]], [1e6 * x for x in col["projected_delamination_area"]], "r--")
    ax3.set_ylabel("projected delamination (mm², red)", color="r")
for k in range(1, n_if + 2):
    axm = fig.add_subplot(grid[1 + (k - 1) // cols, (k - 1) % cols])
    if k <= n_if:
        polys = [p for p, w in zip(faces, which) if w == k]
        vals = [d for d, w in zip(damage, which) if w == k]
        label = f"interface {k}"
    else:
        # The projection: the largest damage over the interfaces at each face of the
        # first interface's mesh is not defined for non-matching meshes, so every face
        # of every interface is drawn, fully damaged ones on top.
        order = sorted((i for i in range(len(faces)) if which[i] > 0), key=lambda i: damage[i])
        polys = [faces[i] for i in order]
        vals = [damage[i] for i in order]
        label = "projection"
    pc = PolyCollection(polys, array=vals, cmap="viridis", edgecolors="face", linewidths=0.2)
    pc.set_clim(0, 1)
    axm.add_collection(pc)
    axm.set_xlim(min(x for f in faces for x, _ in f), x_hi)
    axm.set_ylim(min(y for f in faces for _, y in f), y_hi)
    axm.set_aspect("equal")
    axm.set_title(label, fontsize=9)
    axm.tick_params(labelsize=7)
fig.colorbar(pc, ax=fig.axes[-1], shrink=0.8, label="damage")
fig.tight_layout()
fig.savefig(figure, dpi=100)
print(f"{figure}: {len(frames)} frames, last {frames[-1]}, {n_if} interfaces")
