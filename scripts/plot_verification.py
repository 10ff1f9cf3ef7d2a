#!/usr/bin/python3
"""Runs the verification scenes through the command line and draws the figures of
doc/verification.md into doc/figures/.
usage: scripts/plot_verification.py [build/plydem]"""
import csv
import math
import os
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

top = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
plydem = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(top, "build", "plydem"))
figures = os.path.join(top, "doc", "figures")
os.makedirs(figures, exist_ok=True)


def run(scene, tmp, extra=""):
    prm = os.path.join(tmp, "scene.prm")
    with open(prm, "w") as f:
        f.write(open(os.path.join(top, scene)).read() + extra +
                f"subsection Output\n set Directory = {tmp}/out\n set Write VTU = false\nend\n")
    subprocess.run([plydem, "--quiet", prm], check=True)
    rows = list(csv.DictReader(open(os.path.join(tmp, "out", "history.csv"))))
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


# Wave in a bar: probe displacements and the stress at the driven end.
with tempfile.TemporaryDirectory() as tmp:
    h = run("prm/verification/wave_bar.prm", tmp)
    rho, v0 = 1540.0, 1.0
    # C11 of the T300/976 preset (uniaxial strain along the fibres).
    E1, E2, nu12, nu23 = 139.3e9, 9.7e9, 0.3, 0.4
    nu21 = nu12 * E2 / E1
    d = 1 - 2 * nu12 * nu21 - nu23**2 - 2 * nu12 * nu21 * nu23
    C11 = E1 * (1 - nu23**2) / d
    c = math.sqrt(C11 / rho)
    t = [x * 1e6 for x in h["time"]]
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8))
    for name, x in [("quarter", 0.025), ("half", 0.05), ("three_quarters", 0.075)]:
        ax[0].plot(t, [u * 1e6 for u in h[name + "_ux"]], label=f"plydem, x = {x * 1e3:.0f} mm")
        ax[0].plot(t, [max(0.0, v0 * (s * 1e-6 - x / c)) * 1e6 for s in t], "k--", lw=0.8)
    ax[0].set_xlabel("time (µs)")
    ax[0].set_ylabel("displacement u_x (µm)")
    ax[0].legend(title="dashed: v0 (t - x/c)", fontsize=8)
    ax[1].plot(t, [r / 1e-6 / 1e6 for r in h["reaction_x"]], label="plydem: reaction / area")
    ax[1].axhline(rho * c * v0 / 1e6, color="k", ls="--", label="ρ c v0")
    ax[1].axvline(2 * 0.1 / c * 1e6, color="grey", ls=":", label="reflection returns (2L/c)")
    ax[1].set_xlabel("time (µs)")
    ax[1].set_ylabel("stress at x = 0 (MPa)")
    ax[1].legend(fontsize=8)
    fig.suptitle("1D wave in a bar, degree-1 hexahedra, 100 cells (prm/verification/wave_bar.prm)")
    fig.tight_layout()
    fig.savefig(os.path.join(figures, "wave_bar.png"), dpi=110)

# Beam vibration: midspan deflection against the Timoshenko mode.
with tempfile.TemporaryDirectory() as tmp:
    h = run("prm/verification/ss_beam_vibration.prm", tmp)
    kappa, b, hh, L, E, G, rho = 5 / 6, 0.002, 0.002, 0.05, 139.3e9, 5.58e9, 1540
    A, I, k = b * hh, b * hh**3 / 12, math.pi / L
    a2 = rho * rho * A * I
    a1 = -(rho * A * E * I * k**2 + rho * A * kappa * G * A + rho * I * kappa * G * A * k**2)
    a0 = kappa * G * A * E * I * k**4
    w = math.sqrt((-a1 - math.sqrt(a1 * a1 - 4 * a2 * a0)) / (2 * a2))
    t = h["time"]
    fig, ax = plt.subplots(figsize=(7, 3.8))
    ax.plot([s * 1e3 for s in t], [u * 1e9 for u in h["midspan_uz"]], label="plydem, degree 2, 10 x 2 cells")
    ax.plot([s * 1e3 for s in t], [0.01 / w * math.sin(w * s) * 1e9 for s in t], "k--",
            label=f"Timoshenko mode 1, f1 = {w / 2 / math.pi:.0f} Hz")
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("midspan deflection (nm)")
    ax.legend(fontsize=8)
    ax.set_title("Simply supported beam, free vibration (prm/verification/ss_beam_vibration.prm)", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(figures, "ss_beam_vibration.png"), dpi=110)

# Quick start: centre deflection, top and bottom, and the energy balance.
with tempfile.TemporaryDirectory() as tmp:
    h = run("prm/quickstart.prm", tmp)
    t = [s * 1e6 for s in h["time"]]
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8))
    ax[0].plot(t, [u * 1e3 for u in h["centre_top_uz"]], label="top")
    ax[0].plot(t, [u * 1e3 for u in h["centre_bottom_uz"]], label="bottom")
    ax[0].set_xlabel("time (µs)")
    ax[0].set_ylabel("centre deflection u_z (mm)")
    ax[0].legend()
    for key, label in [("kinetic", "kinetic"), ("strain", "strain"), ("interface", "interface"),
                       ("fracture_energy", "fracture energy"), ("external_work", "external work")]:
        ax[1].plot(t, [e * 1e3 for e in h[key]], label=label)
    ax[1].plot(t, [e * 1e3 for e in h["balance"]], "k:", label="balance error")
    ax[1].set_xlabel("time (µs)")
    ax[1].set_ylabel("energy (mJ)")
    ax[1].legend(fontsize=8)
    fig.suptitle("Quick start: quarter [0/90]s plate, 5 kN triangular pulse over 5 µs (prm/quickstart.prm)")
    fig.tight_layout()
    fig.savefig(os.path.join(figures, "quickstart.png"), dpi=110)
# Quick start: the delamination map, damage of each interface at the end (from the
# last interfaces VTU frame, on the reference in-plane positions of the faces).
with tempfile.TemporaryDirectory() as tmp:
    prm = os.path.join(tmp, "scene.prm")
    with open(prm, "w") as f:
        f.write(open(os.path.join(top, "prm/quickstart.prm")).read() +
                f"subsection Output\n set Directory = {tmp}/out\n set VTU interval = 0\nend\n")
    subprocess.run([plydem, "--quiet", prm], check=True)
    last = sorted(n for n in os.listdir(os.path.join(tmp, "out")) if n.startswith("interfaces_"))[-1]
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import vtu
    a = vtu.arrays(os.path.join(tmp, "out", last))
    xyz, conn, off = a["Points"], a["connectivity"], a["offsets"]
    # Fields are constant on each face: its first vertex's value.
    first = [0] + [int(e) for e in off[:-1]]
    damage = [a["damage"][int(conn[i])] for i in first]
    which = [a["interface"][int(conn[i])] for i in first]
    from matplotlib.collections import PolyCollection
    n_if = int(max(which))
    fig, axes = plt.subplots(1, n_if, figsize=(3.6 * n_if, 3.4))
    start = 0
    polys = [[] for _ in range(n_if)]
    values = [[] for _ in range(n_if)]
    for c, end in enumerate(off):
        ids = [int(v) for v in conn[start:int(end)]]
        polys[int(which[c]) - 1].append([(xyz[3 * i] * 1e3, xyz[3 * i + 1] * 1e3) for i in ids])
        values[int(which[c]) - 1].append(damage[c])
        start = int(end)
    for k, ax in enumerate(axes):
        pc = PolyCollection(polys[k], array=values[k], cmap="inferno_r", edgecolors="none")
        pc.set_clim(0, 1)
        ax.add_collection(pc)
        ax.set_xlim(0, 25)
        ax.set_ylim(0, 25)
        ax.set_aspect("equal")
        ax.set_title(f"interface {k + 1} (plies {k + 1}/{k + 2})", fontsize=9)
        ax.set_xlabel("x (mm)")
    axes[0].set_ylabel("y (mm)")
    fig.colorbar(pc, ax=axes, label="damage")
    fig.suptitle("Quick start: interface damage at 40 µs (quarter plate, load patch at the origin)", fontsize=9)
    fig.savefig(os.path.join(figures, "quickstart_delamination.png"), dpi=110)
# Hoffman plasticity: the section 6.1 beam (elastic and plastic) and the cyclic shear cell.
build = os.path.dirname(plydem)
with tempfile.TemporaryDirectory() as tmp:
    curve = os.path.join(tmp, "beam.csv")
    subprocess.run([sys.executable, os.path.join(top, "tests", "beam_plasticity.py"), plydem, top, tmp, curve],
                   check=True, stdout=subprocess.DEVNULL)
    rows = list(csv.DictReader(open(curve)))
    d = [float(r["deflection"]) * 1e3 for r in rows]
    E1, E2, L, h, b = 139.3e9, 9.7e9, 0.1016, 2.49e-3, 0.0254
    D = b * (E1 * (h / 3) ** 3 + E2 * (h**3 - (h / 3) ** 3)) / 12
    delta_y = 40e6 * L**2 / (6 * E2 * h) * 1e3
    fig, ax = plt.subplots(figsize=(7, 4.2))
    ax.plot(d, [float(r["load_elastic"]) for r in rows], label="plydem, elastic")
    ax.plot(d, [float(r["load_plastic"]) for r in rows], label="plydem, Hoffman plasticity")
    ax.plot([0, 6], [0, 48 * D / L**3 * 6e-3], "k--", lw=0.8, label="laminated beam theory")
    ax.axvline(delta_y, color="grey", ls=":", label="first yield, beam theory (Yt in the 90° ply)")
    ax.set_xlabel("midspan deflection (mm)")
    ax.set_ylabel("load P = d(internal work)/dδ (N)")
    ax.legend(fontsize=8)
    ax.set_title("[90/0/90] T300/976 beam, three-point bending (prm/paper/beam_90_0_90.prm)", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(figures, "beam_90_0_90.png"), dpi=110)
with tempfile.TemporaryDirectory() as tmp:
    loop = os.path.join(tmp, "loop.csv")
    subprocess.run([os.path.join(build, "tests", "test_hoffman_cell"), loop], check=True, stdout=subprocess.DEVNULL)
    rows = list(csv.DictReader(open(loop)))
    g = [float(r["gamma"]) for r in rows]
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for key, label in [("sigma_12", "σ12"), ("sigma_22", "σ22"), ("sigma_33", "σ33")]:
        ax.plot(g, [float(r[key]) / 1e6 for r in rows], label=label)
    ax.set_xlabel("shear γ (simple shear, lateral motion held)")
    ax.set_ylabel("stress (MPa)")
    ax.legend(fontsize=8)
    ax.set_title("One T300/976 cell under cyclic simple shear, Hoffman plasticity (tests/hoffman_cell.cc)", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(figures, "hoffman_cyclic_shear.png"), dpi=110)
print("figures written to", figures)
