#!/usr/bin/env python3
"""The in-plane mesh of one ply, seen from above: the edges of its cells' bottom faces,
those within 5 degrees of the fibres or normal to them (the faces a crack may open,
doc/theory.md §8d) in colour.
usage: plot_ply_mesh.py PLY_VTU ANGLE_DEGREES OUT.png [TITLE]"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import vtu  # noqa: E402


def bottom_edges(path):
    """Edges (p, q) of the faces at the bottom of every cell, once each."""
    a = vtu.arrays(path)
    pts, conn, offs = a["Points"], [int(x) for x in a["connectivity"]], [int(x) for x in a["offsets"]]
    edges, start = set(), 0
    for o in offs:
        c = conn[start:o]
        start = o
        # VTK hexahedra and wedges list the bottom face first: 4 or 3 corners.
        bottom = c[:4] if len(c) == 8 else c[:3]
        for k in range(len(bottom)):
            p = tuple(round(v, 9) for v in pts[3 * bottom[k]:3 * bottom[k] + 2])
            q = tuple(round(v, 9) for v in pts[3 * bottom[(k + 1) % len(bottom)]:3 * bottom[(k + 1) % len(bottom)] + 2])
            edges.add(tuple(sorted((p, q))))
    return list(edges)


def main():
    # Drawing only here: the tests read the edges without matplotlib.
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection
    path, angle, out = sys.argv[1], float(sys.argv[2]), sys.argv[3]
    title = sys.argv[4] if len(sys.argv) > 4 else os.path.basename(path)
    along, across, other = [], [], []
    for p, q in bottom_edges(path):
        d = math.degrees(math.atan2(q[1] - p[1], q[0] - p[0])) - angle
        d = d % 180
        if min(d, 180 - d) < 5:
            along.append((p, q))
        elif abs(d - 90) < 5:
            across.append((p, q))
        else:
            other.append((p, q))
    n = len(along) + len(across) + len(other)
    fig, ax = plt.subplots(figsize=(8, 5.6))
    ax.add_collection(LineCollection([[(1e3 * x, 1e3 * y) for x, y in e] for e in other], colors="0.6", lw=0.4))
    ax.add_collection(LineCollection([[(1e3 * x, 1e3 * y) for x, y in e] for e in along], colors="tab:blue", lw=0.5))
    ax.add_collection(LineCollection([[(1e3 * x, 1e3 * y) for x, y in e] for e in across], colors="tab:red", lw=0.5))
    ax.autoscale()
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(f"{title}: {100 * len(along) / n:.0f} % of edges along the fibres (blue), "
                 f"{100 * len(across) / n:.0f} % across (red)", fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=130)


if __name__ == "__main__":
    main()
