"""Selective mass scaling (Time / Mass scaling step, doc/theory.md §3b) on the simply
supported beam of prm/verification/ss_beam_vibration.prm with one-point cells graded
towards the support (exponent 2: the cells at x = 0 are 16 times shorter than the
mid-span ones and set the step).

- The run takes the asked step, its cells and nodes get mass only where the step needed
  it (the few short cells; 2.9 % and 27 % of the mass), the summary's per-ply masses add
  up, and the first frequency of the beam stays within 0.2 % of the unscaled beam's (the added mass
  sits near the support, where the mode barely moves) at 3.4 and 8.5 times fewer steps.
- The energy balance holds as unscaled (1e-6), and the largest kinetic energy of the
  added mass (history column added_mass_kinetic) is below 1 % of the largest kinetic
  energy (measured 0.05 % and 0.37 %: the mass sits where the beam hardly moves).
- Hostile: a step that needs more mass than 'Maximum added mass' allows, mass scaling
  with fracture, a fixed step above or below the scaling step, a scaling step beyond the
  end time, and one that the impactor limits (the quick start under a 1e-9 kg striker,
  whose own mass on its contact springs no added mass changes): exit 2, the entry named,
  nothing written.
"""
import csv
import json
import os
import subprocess
import sys

from fracture_tools import Checks, finish, start_included

plydem, source, work = sys.argv[1], sys.argv[2], sys.argv[3]
os.makedirs(work, exist_ok=True)
check = Checks()
scene = os.path.join(source, "prm", "verification", "ss_beam_vibration.prm")
graded = ("subsection Mesh\n set Polynomial degree = 1\n set Integration = reduced\n set Cells in x = 20\n"
          " set Cells per ply thickness = 4\n set Grading = line x\n set Grading point = 0, 0\n"
          " set Grading exponent = 2\nend\nsubsection Output\n set Write VTU = false\nend\n")


def scaled(step, limit=1.0):
    return graded + f"subsection Time\n set Mass scaling step = {step}\n set Maximum added mass = {limit}\nend\n"


def frequency(rows):
    t = [float(r["time"]) for r in rows]
    w = [float(r["midspan_uz"]) for r in rows]
    down = [t[i - 1] + (t[i] - t[i - 1]) * w[i - 1] / (w[i - 1] - w[i]) for i in range(1, len(w)) if w[i - 1] > 0 >= w[i]]
    return (len(down) - 1) / (down[-1] - down[0])


runs = [start_included(plydem, scene, work, "unscaled", graded),
        start_included(plydem, scene, work, "scaled_2e-8", scaled(2e-8)),
        start_included(plydem, scene, work, "scaled_5e-8", scaled(5e-8))]
(_, r0, s0), *rest = (finish(check, r) for r in runs)
f0 = frequency(r0)
for (d, rows, s), step, fewer in zip(rest, (2e-8, 5e-8), (3.0, 8.0)):
    ms = s["mass_scaling"]
    name = f"step {step:g} s"
    check(abs(s["time_step"] - step) <= 1e-12 * step, f"{name}: the run takes it ({s['time_step']:.4g} s)")
    check(s0["steps"] / s["steps"] >= fewer, f"{name}: {s0['steps'] / s['steps']:.2f} times fewer steps")
    check(0 < ms["cells"] < s["cells"] / 2 and ms["added_mass"] > 0,
          f"{name}: mass on {ms['cells']} of {s['cells']} cells, {100 * ms['fraction']:.2f} % added")
    check(abs(sum(ms["added_per_ply"]) - ms["added_mass"]) <= 1e-12 * ms["added_mass"], f"{name}: per-ply sums add up")
    f = frequency(rows)
    check(abs(f / f0 - 1) <= 0.002, f"{name}: f1 {f:.2f} Hz against {f0:.2f} Hz unscaled ({100 * (f / f0 - 1):+.3f} %)")
    check(s["max_balance_error"] < 1e-6, f"{name}: energy balance {s['max_balance_error']:.2e}")
    # Largest against largest: near the turning points the kinetic energy passes zero.
    ratio = max(float(r["added_mass_kinetic"]) for r in rows) / max(float(r["kinetic"]) for r in rows)
    check(ratio < 0.01, f"{name}: the added mass's largest kinetic energy {100 * ratio:.3f} % of the largest kinetic energy")

for name, extra, what in [
        ("too_much", scaled(1e-7, 1.0), ["Time / Mass scaling step' = 1e-07", "Maximum added mass", "allowed"]),
        ("with_fracture", scaled(2e-8) + "subsection Laminate\n set Material = T300/976\nend\nsubsection Fracture\n"
         " set Plies = true\n set Matrix mode I fracture energy = 200\n set Matrix mode II fracture energy = 1000\n"
         " set Fibre fracture energy = 40000\nend\n", ["Mass scaling step", "Fracture / Plies", "allowed"]),
        ("fixed_above", scaled(2e-8) + "subsection Time\n set Time step = 3e-8\nend\n", ["Time / Time step", "Mass scaling step"]),
        # Mass that buys nothing: a fixed step below the scaling step (the run would take
        # it, not the scaled one), a scaling step beyond the end time (one step), a step
        # the impactor's own mass on its contact springs limits (the added mass cannot
        # raise it).
        ("fixed_below", scaled(2e-8) + "subsection Time\n set Time step = 1e-8\nend\n",
         ["Time / Time step' = 1e-08", "Mass scaling step' = 2e-08", "allowed with mass scaling: 0"]),
        ("beyond_end", scaled(1e-3), ["Time / Mass scaling step' = 0.001", "End time' = 0.0007", "allowed"]),
        ("impactor_limits", "subsection Impactor\n set Shape = hemisphere\n set Radius = 0.005\n"
         " set Position = 0, 0\n set Mass = 1e-9\n set Velocity = 5\nend\nsubsection Time\n"
         " set Mass scaling step = 3e-8\n set Maximum added mass = 100\nend\n",
         ["Time / Mass scaling step' = 3e-08", "cannot be reached", "Impactor / Mass", "allowed"])]:
    base = os.path.join(source, "prm", "quickstart.prm") if name == "impactor_limits" else scene
    d, p = start_included(plydem, base, work, name, extra)
    _, err = p.communicate()
    written = [f for f in os.listdir(d) if f != "scene.prm"]
    check(p.returncode == 2 and all(w in err for w in what) and not written,
          f"{name}: exit {p.returncode}, entry named, nothing written ({written}): {err.strip()[:160]}")
sys.exit(check.finish())
