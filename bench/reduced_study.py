#!/usr/bin/env python3
"""One-point hexahedra against full integration on the quick-start plate
(prm/quickstart.prm: impact pulse, four plies, delamination): the centre deflection
history against the degree-2 plate's, the projected delamination area, the hourglass
share of the strain energy, and the wall time, one thread each, one after the other.
usage: bench/reduced_study.py [build/plydem]   (prints a Markdown table)"""
import bisect
import csv
import json
import os
import subprocess
import sys
import tempfile

top = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
plydem = sys.argv[1] if len(sys.argv) > 1 else os.path.join(top, "build", "plydem")
scene = os.path.join(top, "prm", "quickstart.prm")
variants = [("degree 2, full", " set Polynomial degree = 2\n"),
            ("degree 1, full", ""),
            ("degree 1, one-point", " set Integration = reduced\n")]


def run(tmp, name, mesh):
    d = os.path.join(tmp, name.replace(" ", "_").replace(",", ""))
    prm = d + ".prm"
    with open(prm, "w") as f:
        f.write(f"include {scene}\nsubsection Mesh\n{mesh}end\n"
                f"subsection Output\n set Directory = {d}\n set Write VTU = false\nend\n")
    subprocess.run([plydem, "--quiet", "--threads", "1", prm], check=True)
    rows = list(csv.DictReader(open(os.path.join(d, "history.csv"))))
    return ([float(r["time"]) for r in rows], [float(r["centre_top_uz"]) for r in rows],
            json.load(open(os.path.join(d, "summary.json"))))


def at(t, ts, us):
    i = min(max(bisect.bisect_left(ts, t), 1), len(ts) - 1)
    w = (t - ts[i - 1]) / (ts[i] - ts[i - 1])
    return us[i - 1] * (1 - w) + us[i] * w


with tempfile.TemporaryDirectory() as tmp:
    results = [(name, *run(tmp, name, mesh)) for name, mesh in variants]
ref_t, ref_u = results[0][1], results[0][2]
ref_peak = max(abs(u) for u in ref_u)
print("| cells | peak centre deflection (mm) | peak error | largest deviation / peak | "
      "projected delamination (mm², quarter) | hourglass / strain (largest) | steps | wall time (s) |")
print("|---|---|---|---|---|---|---|---|")
for name, t, u, s in results:
    peak = max(abs(x) for x in u)
    dev = max(abs(u[i] - at(t[i], ref_t, ref_u)) for i in range(len(t)) if t[i] <= ref_t[-1]) / ref_peak
    hg = s.get("hourglass", {}).get("max_fraction_of_strain")
    print(f"| {name} | {1e3 * peak:.4f} | {100 * (peak / ref_peak - 1):+.1f} % | {100 * dev:.1f} % | "
          f"{1e6 * s['projected_delamination_area']:.1f} | {'' if hg is None else f'{100 * hg:.0f} %'} | "
          f"{s['steps']} | {s['wall_seconds']:.2f} |")
