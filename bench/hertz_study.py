#!/usr/bin/env python3
"""The Hertz study of doc/verification.md: prm/verification/hertz_impact.prm over the
contact penalty factor and three meshes, and a block twice as deep and wide; prints the
peak force and contact time against Hertz, the rebound speed, the time step, steps, wall
time and the largest energy balance error. About 20 minutes on two cores.
usage: hertz_study.py PLYDEM SOURCE_DIR WORK_DIR"""
import json
import math
import os
import subprocess
import sys

plydem, source, work = sys.argv[1:4]
base = open(os.path.join(source, "prm/verification/hertz_impact.prm")).read()
E_star, R, v0, M = 200e9 / (1 - 0.09), 0.01, 5.0, 0.023446
d_m = (15 * 4 * M * v0 ** 2 / 2 / (8 * E_star * math.sqrt(R))) ** 0.4
F = 4 / 3 * E_star * math.sqrt(R) * d_m ** 1.5 / 4
t_c = 2.9432 * d_m / v0

# (name, cells in x and y, cells per ply, alpha, deep block)
runs = [("m16", 16, 11, a, False) for a in (0.3, 1, 10)] + \
       [("m24", 24, 16, a, False) for a in (0.3, 1, 3, 10)] + \
       [("m32", 32, 21, a, False) for a in (1, 10)] + [("deep", 32, 16, 10, True)]
print(f"Hertz (quarter): peak force {F:.5g} N, contact time {t_c:.5g} s")
print("| mesh | cells | alpha | peak force | contact time | rebound speed | time step | steps | wall s | balance |")
print("|---|---|---|---|---|---|---|---|---|---|")
for name, n, nz, alpha, deep in runs:
    d = os.path.join(work, f"{name}_a{alpha}")
    os.makedirs(d, exist_ok=True)
    extra = f"subsection Mesh\n set Cells in x = {n}\n set Cells in y = {n}\n set Cells per ply thickness = {nz}\nend\n" \
            f"subsection Impactor\n set Penalty factor = {alpha}\nend\n" \
            f"subsection Output\n set Directory = {d}\n set Write VTU = false\nend\n"
    if deep:
        extra += "subsection Laminate\n set Length x = 0.02\n set Length y = 0.02\n set Ply thicknesses = 18e-3, 2e-3\nend\n"
    path = os.path.join(d, "scene.prm")
    open(path, "w").write(base + extra)
    subprocess.run([plydem, "--quiet", path], check=True)
    s = json.load(open(os.path.join(d, "summary.json")))
    im = s["impactor"]
    print(f"| {name} | {s['cells']} | {alpha} | {100 * (im['peak_force'] / F - 1):+.2f} % | "
          f"{100 * (im['contact_duration'] / t_c - 1):+.2f} % | {im['velocity'] / v0:.5f} v0 | "
          f"{s['time_step']:.3g} s | {s['steps']} | {s['wall_seconds']:.0f} | {s['max_balance_error']:.1e} |", flush=True)
