#!/usr/bin/env python3
"""Mass scaling on the DCB-A of prm/verification/dcb_a.prm: the run as it is against the
same run at 5 times its step (Time / Mass scaling step = 1.4e-7 s, which on this uniform
mesh scales every cell and node), side by side on two cores, one thread each. Prints
steps, wall time, the peak of the load averaged over 0.5 mm bins of opening, the
released fracture energy and the largest kinetic / largest strain energy.

    bench/mass_scaling_dcb.py [build/plydem]     (about two minutes)
"""
import csv
import json
import os
import subprocess
import sys
import tempfile

top = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
plydem = sys.argv[1] if len(sys.argv) > 1 else os.path.join(top, "build", "plydem")
scene = os.path.join(top, "prm", "verification", "dcb_a.prm")


def opening(t):
    # Both arms' prescribed displacement (Boundary conditions 3 and 4 of dcb_a.prm).
    return 2 * 5e-3 * ((t * t / 1e-3 if t < 5e-4 else t - 2.5e-4) / 7.75e-3)


with tempfile.TemporaryDirectory() as tmp:
    procs = []
    for step in (0, 1.4e-7):
        d = os.path.join(tmp, f"dcb_{step}")
        with open(d + ".prm", "w") as f:
            f.write(f"include {scene}\nsubsection Time\n set Mass scaling step = {step}\n"
                    f" set Maximum added mass = 40\nend\nsubsection Output\n set Directory = {d}\n"
                    " set Write VTU = false\nend\n")
        procs.append((step, d, subprocess.Popen([plydem, "--quiet", "--threads", "1", d + ".prm"])))
    print("| mass scaling step | added mass | steps | wall time (s) | peak load (N, 0.5 mm bins) | "
          "fracture energy (J) | largest kinetic / largest strain |")
    print("|---|---|---|---|---|---|---|")
    for step, d, p in procs:
        if p.wait() != 0:
            sys.exit(f"run {d} failed")
        rows = list(csv.DictReader(open(os.path.join(d, "history.csv"))))
        s = json.load(open(os.path.join(d, "summary.json")))
        bins = {}
        for r in rows:
            bins.setdefault(int(opening(float(r["time"])) / 0.5e-3), []).append(float(r["bc3_reaction_z"]))
        peak = max(sum(v) / len(v) for v in bins.values())
        ratio = max(float(r["kinetic"]) for r in rows) / max(float(r["strain"]) for r in rows)
        added = s.get("mass_scaling", {}).get("fraction", 0)
        print(f"| {step if step else 'off'} | {100 * added:.0f} % | {s['steps']} | {s['wall_seconds']:.1f} | "
              f"{peak:.1f} | {s['energies']['fracture_energy']:.4f} | {100 * ratio:.1f} % |")
