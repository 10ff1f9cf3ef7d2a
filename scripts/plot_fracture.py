#!/usr/bin/python3
"""Runs the transverse tension bar of the intra-ply fracture tests
(prm/verification/transverse_crack.prm with 4 x 4 cells across, a frame every 0.05 us
to 45 us) and draws doc/figures/fracture_tension.png: the mean stress against the pulled
end's displacement, and the traction of every softening crack face against its opening
with the law t_n = Yt (1 - delta / delta_c).
usage: scripts/plot_fracture.py [build/plydem]   (about a minute on 2 cores)"""
import os
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

top = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
plydem = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(top, "build", "plydem"))
figures = os.path.join(top, "doc", "figures")
tests = os.path.join(top, "tests")
sys.path.insert(0, tests)
from fracture_scenes import section, run, history, frames, faces  # noqa: E402

Yt, G_Ic = 40e6, 80.0
with tempfile.TemporaryDirectory() as work:
    bar = open(os.path.join(top, "prm", "verification", "transverse_crack.prm")).read()
    out, err, code = run(plydem, bar + section("Mesh", Cells_in_y=4, Cells_per_ply_thickness=4)
                         + section("Time", End_time="45e-6")
                         + section("Output", VTU_interval="0.05e-6", History_interval="0"), work, "tension_4x4")
    if code != 0:
        sys.exit(f"the run failed: {err}")
    h = history(work, "tension_4x4")
    opening, traction = [], []
    for t, f in frames(work, "tension_4x4"):
        a, corners = faces(f)
        for i in range(len(corners)):
            if 0 < a["damage"][i][0] < 1:
                opening.append(a["opening"][i][0] * 1e6)
                traction.append(a["traction"][i][0] / 1e6)

fig, ax = plt.subplots(1, 2, figsize=(10, 4))


def end_displacement(t):
    """The pulled end: 0.25 m/s reached by a ramp over 10 us."""
    return 0.25 * (t * t / 2e-5 if t < 1e-5 else t - 5e-6)


ax[0].plot([end_displacement(r["time"]) * 1e6 for r in h], [-r["bc1_reaction_x"] / 1e-6 / 1e6 for r in h], lw=1)
ax[0].axhline(Yt / 1e6, ls="--", color="k", lw=0.8, label="Yt = 40 MPa")
ax[0].set_xlabel("displacement of the pulled end (um)")
ax[0].set_ylabel("reaction / area (MPa)")
ax[0].legend()
ax[0].set_title("90-degree bar pulled across its fibres")
dc = 2 * G_Ic / Yt * 1e6
ax[1].plot([0, dc], [Yt / 1e6, 0], "k--", lw=1, label="law: Yt (1 - delta / delta_c)")
ax[1].plot(opening, traction, ".", ms=3, label="crack faces while softening")
ax[1].set_xlabel("normal opening (um)")
ax[1].set_ylabel("normal traction (MPa)")
ax[1].legend()
ax[1].set_title(f"crack faces, delta_c = 2 G_Ic / Yt = {dc:.0f} um")
fig.tight_layout()
fig.savefig(os.path.join(figures, "fracture_tension.png"), dpi=120)
print("wrote doc/figures/fracture_tension.png;", len(opening), "softening faces")
