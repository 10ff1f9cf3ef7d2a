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
- With fracture (the quick start in T300/976 cracking at 4 x its pulse): mass goes by
  cells, the same after every rebuild, the run holds its balance and restarts byte for byte.
- Hostile: a step that needs more mass than 'Maximum added mass' allows, one the springs of
  a cracking scene forbid, a fixed step above or below the scaling step, a scaling step beyond the
  end time, and one that the impactor limits (the quick start under a 1e-9 kg striker,
  whose own mass on its contact springs no added mass changes): exit 2, the entry named,
  nothing written.
"""
import csv
import json
import os
import subprocess
import sys
import time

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

# With fracture: the quick start in T300/976 cracking at 4 x its pulse (ties, crack faces
# fitted to the step), scaled to 3.5e-8 s (1.5 x its step). Mass goes by cells, so that a
# crack splits it as it splits the cell's own: after every rebuild the model carries the
# mass the first one added, to the last digit; the run starts at the asked step, cracks,
# and keeps its energy balance within 0.1 % (measured 0.013 %; unscaled: 0.0073 %); a run stopped by SIGTERM
# after its first cracks and restarted ends with the uninterrupted history byte for byte
# (the checkpoint keeps the first model's targets).
quickstart = os.path.join(source, "prm", "quickstart.prm")
cracking = ("subsection Laminate\n set Material = T300/976\nend\nsubsection Interfaces\n set Intact points = tie\nend\n"
            "subsection Fracture\n set Plies = true\n set Matrix mode I fracture energy = 80\n"
            " set Matrix mode II fracture energy = 250\n set Fibre fracture energy = 40000\n set Crack faces = fitted\nend\n"
            "subsection Load 1\n set Force = 0, 0, -5000\nend\nsubsection Time\n set End time = 15e-6\nend\n"
            "subsection Output\n set Write VTU = false\nend\n")
cracking_scaled = cracking + "subsection Time\n set Mass scaling step = 3.5e-8\n set Maximum added mass = 1\nend\n"
d, p = start_included(plydem, quickstart, work, "fracture_check", cracking_scaled)
p.communicate()
probe = subprocess.run([plydem, "--check", os.path.join(d, "scene.prm")], capture_output=True, text=True)
first = [l for l in probe.stdout.splitlines() if l.strip().startswith("mass scaling")]
added0 = float(first[0].split(":")[1].split("kg")[0]) if first else float("nan")
d, p = start_included(plydem, quickstart, work, "fracture_scaled", cracking_scaled + "subsection Output\n set History interval = 0\n"
                      " set Checkpoint interval = 4e-6\nend\n")
_, rows, s = finish(check, (d, p))
facets = sum(c["cracked_facets"] for c in s["cracks"])
ms = s["mass_scaling"]
check(facets > 0 and abs(ms["added_mass"] / added0 - 1) < 1e-5,
      f"with fracture: {facets} cracked facets, {ms['added_mass']:.6g} kg added at the end against "
      f"{added0:.6g} kg at the start")
check(abs(rows[1]["time"] - 3.5e-8) <= 1e-20, f"with fracture: the run starts at the asked step ({rows[1]['time']:.6g} s)")
check(s["max_balance_error"] < 1e-3, f"with fracture: energy balance {100 * s['max_balance_error']:.3g} %")
whole = open(os.path.join(d, "history.csv"), "rb").read()
d, p = start_included(plydem, quickstart, work, "fracture_cut", cracking_scaled + "subsection Output\n set History interval = 0\n"
                      " set Checkpoint interval = 4e-6\nend\n")
ckpt = os.path.join(d, "checkpoint.h5")
while p.poll() is None and not (os.path.exists(ckpt) and os.path.getmtime(ckpt) > 0 and
                                sum(1 for _ in open(os.path.join(d, "history.csv"))) > 0.6 * whole.count(b"\n")):
    time.sleep(0.01)
if p.poll() is None:
    p.send_signal(15)
p.communicate()
again = subprocess.run([plydem, "--quiet", "--restart", d], capture_output=True, text=True)
check(again.returncode == 0 and open(os.path.join(d, "history.csv"), "rb").read() == whole,
      f"with fracture: SIGTERM (exit {p.returncode}) and restart give the uninterrupted history byte for byte "
      f"({again.stderr.strip()[:200]})")

for name, extra, what in [
        ("too_much", scaled(1e-7, 1.0), ["Time / Mass scaling step' = 1e-07", "Maximum added mass", "allowed"]),
        # With fracture the springs of interfaces and cracks are not lowered: a step they
        # forbid is refused, naming them (the quick start's interface 1 alone allows 5.8e-8 s).
        ("springs_limit_fracture", cracking + "subsection Time\n set Mass scaling step = 6e-8\n"
         " set Maximum added mass = 10\nend\n", ["Mass scaling step' = 6e-08", "cannot be reached", "interface 1", "allowed"]),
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
    base = os.path.join(source, "prm", "quickstart.prm") if name in ("impactor_limits", "springs_limit_fracture") else scene
    d, p = start_included(plydem, base, work, name, extra)
    _, err = p.communicate()
    written = [f for f in os.listdir(d) if f != "scene.prm"]
    check(p.returncode == 2 and all(w in err for w in what) and not written,
          f"{name}: exit {p.returncode}, entry named, nothing written ({written}): {err.strip()[:160]}")
sys.exit(check.finish())
