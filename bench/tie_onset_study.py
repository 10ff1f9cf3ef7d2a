#!/usr/bin/env python3
"""Objectivity of the onset with kinematic ties: the quick start (prm/quickstart.prm) to
12 us with penalty springs and with ties released at onset, on 20 x 20 and 40 x 40 cells
and at safety factors 0.9 and 0.45: when the first point is fully debonded, when 5 mm^2
are, and the area at the end. Prints a Markdown table (doc/performance.md, "Ties against
penalty springs").

usage: tie_onset_study.py PLYDEM SOURCE_DIR WORK_DIR"""
import csv
import json
import os
import subprocess
import sys

plydem, source, work = (os.path.abspath(a) for a in sys.argv[1:4])
print("| form | cells | safety factor | steps | first debonded (us) | 5 mm^2 debonded (us) | area at 12 us (mm^2) |")
print("|---|---|---|---|---|---|---|")
for form in ("penalty", "tie"):
    for cells in (20, 40):
        for sf in (0.9, 0.45):
            d = os.path.join(work, f"onset_{form}_{cells}_{sf}")
            os.makedirs(d, exist_ok=True)
            with open(os.path.join(d, "scene.prm"), "w") as f:
                f.write(f"include {os.path.join(source, 'prm', 'quickstart.prm')}\n"
                        f"subsection Mesh\n set Cells in x = {cells}\n set Cells in y = {cells}\nend\n"
                        f"subsection Interfaces\n set Intact points = {form}\nend\n"
                        f"subsection Time\n set Safety factor = {sf}\n set Threads = 1\n set End time = 1.2e-5\nend\n"
                        f"subsection Output\n set Directory = {d}\n set Write VTU = false\n"
                        " set History interval = 2e-8\nend\n")
            subprocess.run([plydem, "--quiet", os.path.join(d, "scene.prm")], check=True)
            rows = list(csv.DictReader(open(os.path.join(d, "history.csv"))))
            area = [float(r["projected_delamination_area"]) for r in rows]
            time = [float(r["time"]) for r in rows]
            first = next((t for t, a in zip(time, area) if a > 0), float("nan"))
            five = next((t for t, a in zip(time, area) if a > 5e-6), float("nan"))
            steps = json.load(open(os.path.join(d, "summary.json")))["steps"]
            print(f"| {form} | {cells} x {cells} | {sf} | {steps} | {1e6 * first:.3f} | {1e6 * five:.3f} | "
                  f"{1e6 * area[-1]:.2f} |", flush=True)
