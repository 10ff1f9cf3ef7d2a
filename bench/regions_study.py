#!/usr/bin/env python3
"""FE/DE regions against the all-discrete plate: the quick-start quarter plate under a
fifth of its pulse (no damage), its centre deflection over 100 us with a discrete 12 x 12 mm
centre and a continuum rim, for continuum cell sizes, degrees and transition penalties,
against the all-discrete plate of the same 1 mm cells. Prints the Markdown table of
doc/verification.md (FE/DE regions).

    bench/regions_study.py build/plydem . /tmp/regions   (about 6 minutes, 2 threads)
"""
import csv
import math
import os
import subprocess
import sys
import time

plydem, source, work = (os.path.abspath(a) for a in sys.argv[1:4])
os.makedirs(work, exist_ok=True)
quickstart = os.path.join(source, "prm", "quickstart.prm")


def scene(name, degree, cells, regions):
    d = os.path.join(work, name)
    text = (f"include {quickstart}\n"
            f"subsection Mesh\n set Polynomial degree = {degree}\n set Cells in x = {cells}\n"
            f" set Cells in y = {cells}\n set Grading = none\nend\n"
            "subsection Load 1\n set Force = 0, 0, -250\nend\n"
            "subsection Time\n set End time = 100e-6\nend\n"
            f"subsection Output\n set Directory = {d}\n set Write VTU = false\nend\n")
    if regions:
        h, alpha = regions
        text += ("subsection Regions\n set Discrete region = 0, 0.012, 0, 0.012\n"
                 f" set Continuum cell size = {h}\n set Transition penalty factor = {alpha}\nend\n")
    path = os.path.join(work, name + ".prm")
    with open(path, "w") as f:
        f.write(text)
    start = time.time()
    subprocess.run([plydem, "--quiet", "--threads", "2", path], check=True)
    wall = time.time() - start
    with open(os.path.join(d, "history.csv")) as f:
        rows = list(csv.DictReader(f))
    with open(os.path.join(d, "summary.json")) as f:
        cells = int(f.read().split('"cells": ')[1].split(",")[0])
    return ([float(r["time"]) for r in rows], [float(r["centre_top_uz"]) for r in rows], wall,
            cells)


def interp(t, ts, us):
    lo, hi = 0, len(ts) - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if ts[mid] <= t:
            lo = mid
        else:
            hi = mid
    w = (t - ts[lo]) / (ts[hi] - ts[lo])
    return us[lo] * (1 - w) + us[hi] * w


print("| degree | continuum cells | transition alpha | cells | wall (s) | max error 0-40 us | "
      "max error 0-100 us | rms 0-100 us |")
print("|---|---|---|---|---|---|---|---|")
for degree, cases in ((1, [(1e-3, 10), (2.5e-3, 10)]),
                      (2, [(1.25e-3, 10), (2.5e-3, 1), (2.5e-3, 10), (2.5e-3, 100)])):
    tr, ur, wr, cr = scene(f"all_discrete_{degree}", degree, 25, None)
    peak = max(abs(u) for u in ur)
    print(f"| {degree} | all discrete (25 x 25) | - | {cr} | {wr:.1f} | - | - | - |")
    for h, alpha in cases:
        t, u, w, c = scene(f"regions_{degree}_{h}_{alpha}", degree, 12, (h, alpha))
        d = [(x - interp(s, tr, ur)) / peak for s, x in zip(t, u)]
        early = max(abs(x) for s, x in zip(t, d) if s <= 40e-6)
        rms = math.sqrt(sum(x * x for x in d) / len(d))
        print(f"| {degree} | {h * 1e3:g} mm | {alpha:g} | {c} | {w:.1f} | {100 * early:.2f} % | "
              f"{100 * max(map(abs, d)):.2f} % | {100 * rms:.2f} % |")
