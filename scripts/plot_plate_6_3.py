#!/usr/bin/python3
"""The pictures of the paper's section 6.3 scene (doc/scenes.md): the crack faces of every
ply seen from above at the last frame (the paper's Fig. 10), the damage of every ply
interface (Fig. 11), and the growth of the model's nodes and cells against time next to
the paper's 30 000 -> 38 000 elements and 25 000 -> 40 000 nodes.
usage: plot_plate_6_3.py OUTPUT FIGURE_PREFIX
  writes FIGURE_PREFIX_maps.png and FIGURE_PREFIX_growth.png"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection, PolyCollection  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import vtu  # noqa: E402

out, prefix = sys.argv[1:3]


def last(stem):
    names = vtu.frames(out, stem)
    return os.path.join(out, names[-1]) if names else None


def faces(path, fields):
    """Each face's corners (current x, y in mm) and its values of @p fields."""
    a = vtu.arrays(path)
    return [([(1e3 * a["Points"][3 * i], 1e3 * a["Points"][3 * i + 1]) for i in ids],
             [vtu.cell_value(a, f, c, ids) for f in fields]) for c, ids in enumerate(vtu.cells(a))]


def plan(ax, span, title):
    """An axis over the plan [0, span]^2 mm, equal scales."""
    ax.set_xlim(0, span)
    ax.set_ylim(0, span)
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=9)
    ax.tick_params(labelsize=7)


rows = list(csv.DictReader(open(os.path.join(out, "history.csv"))))
n_plies = sum(1 for k in rows[0] if k.startswith("ply") and k.endswith("_cracked_facets"))
interfaces = faces(last("interfaces"), ["damage", "interface"])
n_if = int(max(v[1] for _, v in interfaces))
cracks = faces(last("cracks"), ["damage", "ply"]) if last("cracks") else []
# The plan around the damage (with a margin), at least 12 mm square.
hot = [xy for f, v in interfaces if v[0] > 0.01 for xy in f] + [xy for f, _ in cracks for xy in f]
span = max([12.0] + [1.3 * max(x, y) for x, y in hot])
fig, axes = plt.subplots(2, max(n_plies, n_if), figsize=(3.2 * max(n_plies, n_if), 6.6), squeeze=False)
for p in range(1, n_plies + 1):
    ax = axes[0][p - 1]
    # A crack facet stands upright: seen from above it is a segment; its colour the damage.
    segs = [(min(f), max(f)) for f, v in cracks if int(v[1]) == p]
    lc = LineCollection(segs, array=[v[0] for f, v in cracks if int(v[1]) == p], cmap="plasma",
                        linewidths=1.2)
    lc.set_clim(0, 1)
    ax.add_collection(lc)
    plan(ax, span, f"ply {p}: {len(segs)} crack faces")
for k in range(1, n_if + 1):
    ax = axes[1][k - 1]
    pc = PolyCollection([f for f, v in interfaces if int(v[1]) == k],
                        array=[v[0] for f, v in interfaces if int(v[1]) == k], cmap="viridis",
                        edgecolors="face", linewidths=0.1)
    pc.set_clim(0, 1)
    ax.add_collection(pc)
    plan(ax, span, f"interface {k} (plies {k}/{k + 1}): damage")
for ax in axes[1][n_if:]:
    ax.axis("off")
t_end = 1e3 * float(rows[-1]["time"])
fig.suptitle(f"Section 6.3 at t = {t_end:.3f} ms: crack faces per ply (top, colour: damage) "
             f"and delamination per interface (bottom); x, y in mm", fontsize=10)
fig.tight_layout()
fig.savefig(prefix + "_maps.png", dpi=100)

fig, ax = plt.subplots(figsize=(6.4, 3.8))
t = [1e3 * float(r["time"]) for r in rows]
ax.plot(t, [float(r["nodes"]) for r in rows], "k-", label="nodes")
ax.plot(t, [float(r["cells"]) for r in rows], "b-", label="cells")
ax.set_xlabel("time (ms)")
ax.set_ylabel("count")
ax.set_title("growth of the model (paper: 30 000 -> 38 000 elements, 25 000 -> 40 000 nodes)",
             fontsize=9)
ax.legend()
fig.tight_layout()
fig.savefig(prefix + "_growth.png", dpi=100)
print(f"{prefix}_maps.png, {prefix}_growth.png")
