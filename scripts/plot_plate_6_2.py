#!/usr/bin/python3
"""The pictures of the paper's section 6.2 scene (doc/scenes.md): the centre's top and
bottom deflection of the coarse and the fine mesh (the paper's Fig. 7b), the deformed top
surface of the fine mesh at the last frame (Fig. 7a), and the damage map of every ply
interface of the fine mesh at 0.12 and 0.18 ms (Fig. 8).
usage: plot_plate_6_2.py COARSE_OUTPUT FINE_OUTPUT FIGURE_PREFIX
  writes FIGURE_PREFIX_deflection.png, _deformed.png and _delamination.png"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import vtu  # noqa: E402

coarse, fine, prefix = sys.argv[1:4]


def history(out):
    rows = list(csv.DictReader(open(os.path.join(out, "history.csv"))))
    return {k: [float(r[k]) for r in rows] for k in ("time", "centre_top_uz", "centre_bottom_uz")}


fig, ax = plt.subplots(figsize=(6.4, 4))
for out, style, name in ((coarse, "--", "coarse"), (fine, "-", "fine")):
    h = history(out)
    t = [1e3 * x for x in h["time"]]
    ax.plot(t, [1e3 * u for u in h["centre_top_uz"]], "k" + style, label=f"top, {name} mesh")
    ax.plot(t, [1e3 * u for u in h["centre_bottom_uz"]], "r" + style, label=f"bottom, {name} mesh")
ax.set_xlabel("time (ms)")
ax.set_ylabel("centre deflection u_z (mm)")
ax.set_title("Section 6.2: displacement history of the centre (cf. paper Fig. 7b)")
ax.legend()
fig.tight_layout()
fig.savefig(prefix + "_deflection.png", dpi=100)


frames = vtu.frames


def faces_of(path, field):
    """Faces (current x, y in mm), their field value and their interface number."""
    a = vtu.arrays(path)
    polys, values, which = [], [], []
    for c, ids in enumerate(vtu.cells(a)):
        polys.append([(1e3 * a["Points"][3 * i], 1e3 * a["Points"][3 * i + 1]) for i in ids])
        values.append(vtu.cell_value(a, field, c, ids))
        which.append(int(vtu.cell_value(a, "interface", c, ids)))
    return polys, values, which


# The deformed top surface: the top faces of the top ply and the continuum, coloured by
# u_z, on the reference plan.
last = frames(fine, "plies")[-1][len("plies_"):-len(".pvtu")]
n_plies = max(int(p[3:p.index("_")]) for p in os.listdir(fine) if p.startswith("ply") and "_" in p)
fig, ax = plt.subplots(figsize=(6.4, 4.2))
polys, values = [], []
for piece in sorted(os.listdir(fine)):
    if not piece.endswith("_" + last + ".vtu") or piece.startswith(("interfaces", "cracks", "impactor")):
        continue
    if piece.startswith("ply") and piece != f"ply{n_plies}_{last}.vtu":
        continue
    a = vtu.arrays(os.path.join(fine, piece))
    pts, disp = a["Points"], a["displacement"]
    # Points are the reference positions (Float32): the top layer's are at the largest z.
    z_top = max(pts[3 * i + 2] for i in range(len(pts) // 3))
    for ids in vtu.cells(a):
        top = [i for i in ids if abs(pts[3 * i + 2] - z_top) < 1e-6 * z_top]
        if len(top) < 3:
            continue
        top = vtu.ring(pts, top)
        polys.append([(1e3 * pts[3 * i], 1e3 * pts[3 * i + 1]) for i in top])
        values.append(1e3 * sum(disp[3 * i + 2] for i in top) / len(top))
pc = PolyCollection(polys, array=values, cmap="viridis", edgecolors="face", linewidths=0.1)
ax.add_collection(pc)
ax.autoscale()
ax.set_aspect("equal")
ax.set_xlabel("x (mm)")
ax.set_ylabel("y (mm)")
ax.set_title(f"fine mesh: u_z of the top surface at frame {int(last)} (cf. Fig. 7a)")
fig.colorbar(pc, ax=ax, label="u_z (mm)")
fig.tight_layout()
fig.savefig(prefix + "_deformed.png", dpi=100)

# Fig. 8: the damage of each interface at 0.12 and 0.18 ms (frames 2 and 3).
names = frames(fine, "interfaces")
picked = [n for n in names if int(n[len("interfaces_"):-4]) in (2, 3)]
n_if = max(faces_of(os.path.join(fine, names[0]), "damage")[2])
fig, axes = plt.subplots(len(picked), n_if, figsize=(3 * n_if, 3 * len(picked)), squeeze=False)
for row, name in enumerate(picked):
    polys, damage, which = faces_of(os.path.join(fine, name), "damage")
    t = 0.06 * int(name[len("interfaces_"):-4])
    for k in range(1, n_if + 1):
        axm = axes[row][k - 1]
        pc = PolyCollection([p for p, w in zip(polys, which) if w == k],
                            array=[d for d, w in zip(damage, which) if w == k],
                            cmap="viridis", edgecolors="face", linewidths=0.2)
        pc.set_clim(0, 1)
        axm.add_collection(pc)
        axm.autoscale()
        axm.set_aspect("equal")
        axm.set_title(f"interface {k} (plies {k}/{k + 1}), t = {t:.2f} ms", fontsize=8)
        axm.tick_params(labelsize=7)
fig.colorbar(pc, ax=axes.ravel().tolist(), shrink=0.8, label="damage")
fig.savefig(prefix + "_delamination.png", dpi=100)
print(f"{prefix}_*.png: {len(picked)} interface frames, {n_if} interfaces")
