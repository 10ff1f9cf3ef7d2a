#!/usr/bin/env python3
"""Speed-accuracy table of the simply supported beam vibration
(prm/verification/ss_beam_vibration.prm): polynomial degree and mesh against the error
of the first frequency (reference: Timoshenko beam theory) and wall time; degree 1 with
full and with one-point integration (Mesh / Integration = reduced).
usage: bench/vibration_table.py [build/plydem]   (prints a Markdown table)"""
import csv
import json
import math
import os
import subprocess
import sys
import tempfile

top = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
plydem = sys.argv[1] if len(sys.argv) > 1 else os.path.join(top, "build", "plydem")
base = open(os.path.join(top, "prm", "verification", "ss_beam_vibration.prm")).read()


def timoshenko_f1(E, G, rho, L, b, h):
    kappa, A, I, k = 5 / 6, b * h, b * h**3 / 12, math.pi / L
    a2 = rho * rho * A * I
    a1 = -(rho * A * E * I * k**2 + rho * A * kappa * G * A + rho * I * kappa * G * A * k**2)
    a0 = kappa * G * A * E * I * k**4
    return math.sqrt((-a1 - math.sqrt(a1 * a1 - 4 * a2 * a0)) / (2 * a2)) / (2 * math.pi)


f_ref = timoshenko_f1(139.3e9, 5.58e9, 1540, 0.05, 0.002, 0.002)
print(f"Reference (Timoshenko beam): f1 = {f_ref:.1f} Hz\n")
print("| element | cells (half span x thickness) | nodes | steps | f1 (Hz) | error | wall time (s) |")
print("|---|---|---|---|---|---|---|")
with tempfile.TemporaryDirectory() as tmp:
    for degree, integration, cz, cxs in [(1, "full", 4, [10, 20, 40, 80]), (1, "reduced", 4, [5, 10, 20]),
                                         (1, "reduced", 2, [10]), (2, "full", 2, [5, 10, 20])]:
        for cx in cxs:
            prm = os.path.join(tmp, "s.prm")
            with open(prm, "w") as f:
                f.write(base + f"subsection Mesh\n set Polynomial degree = {degree}\n set Cells in x = {cx}\n"
                        f" set Cells per ply thickness = {cz}\n set Integration = {integration}\nend\n"
                        f"subsection Output\n set Directory = {tmp}/o\nend\n")
            subprocess.run([plydem, "--quiet", "--threads", "1", prm], check=True)
            rows = list(csv.DictReader(open(os.path.join(tmp, "o", "history.csv"))))
            t = [float(r["time"]) for r in rows]
            w = [float(r["midspan_uz"]) for r in rows]
            down = [t[i - 1] + (t[i] - t[i - 1]) * w[i - 1] / (w[i - 1] - w[i])
                    for i in range(1, len(w)) if w[i - 1] > 0 >= w[i]]
            f1 = (len(down) - 1) / (down[-1] - down[0])
            s = json.load(open(os.path.join(tmp, "o", "summary.json")))
            name = f"degree {degree}" + (", one-point" if integration == "reduced" else "")
            print(f"| {name} | {cx} x {cz} | {s['nodes']} | {s['steps']} | {f1:.1f} | {100 * (f1 / f_ref - 1):+.2f} % "
                  f"| {s['wall_seconds']:.2f} |")
