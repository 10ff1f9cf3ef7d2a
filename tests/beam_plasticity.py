#!/usr/bin/env python3
"""The [90/0/90] beam of the paper's section 6.1 (prm/paper/beam_90_0_90.prm), loaded
quasi-statically in three-point bending beyond first yield, once elastic and once with
Hoffman plasticity: the elastic load at rest matches laminated beam theory, yielding
starts where beam theory puts first yield of the outer 90 degree ply (Yt), and the
plastic load falls below the elastic one after it. The quasi-static load along the
path is the rate of internal work, P = d(strain + interface energy + plastic
dissipation)/d(deflection): the loader's reaction also carries the mass-proportional
damping drag and inertia while the beam moves, and equals it once the beam is at rest.
usage: beam_plasticity.py PLYDEM SOURCE_DIR WORK_DIR [CSV_OUT]"""
import csv
import json
import os
import subprocess
import sys

plydem, source, work = os.path.abspath(sys.argv[1]), sys.argv[2], sys.argv[3]
os.makedirs(work, exist_ok=True)
base = open(os.path.join(source, "prm", "paper", "beam_90_0_90.prm")).read()
runs = {}
for name, extra in [("elastic", "subsection Plasticity\n set Model = elastic\nend\n"), ("plastic", "")]:
    prm = os.path.join(work, name + ".prm")
    with open(prm, "w") as f:
        f.write(base + extra + f"subsection Output\n set Directory = {name}\n set Write VTU = false\nend\n")
    runs[name] = subprocess.Popen([plydem, "--quiet", prm], cwd=work)
failures = 0


def check(ok, what):
    global failures
    print(("PASS: " if ok else "FAIL: ") + what, flush=True)
    failures += 0 if ok else 1


curves = {}
for name, p in runs.items():
    check(p.wait() == 0, f"{name} run completes")
    rows = list(csv.DictReader(open(os.path.join(work, name, "history.csv"))))
    # A quarter is modelled: loads are 4 x those of the model.
    delta = [-float(r["load_line_uz"]) for r in rows]
    internal = [float(r["strain"]) + float(r["interface"]) + float(r["plastic_dissipation"]) for r in rows]
    load = [4 * (internal[min(i + 1, len(rows) - 1)] - internal[max(i - 1, 0)]) /
            max(1e-30, delta[min(i + 1, len(rows) - 1)] - delta[max(i - 1, 0)]) for i in range(len(rows))]
    curves[name] = [(delta[i], load[i], float(r["plastic_dissipation"]), float(r["kinetic"]), float(r["strain"]),
                     float(r["balance_fraction"]), -4 * float(r["bc4_reaction_z"])) for i, r in enumerate(rows)]
    last = curves[name][-1]
    # The internal-work load over the last 2 % of the deflection (the ramp slows to rest
    # there, so a single row's difference is too short) against the reaction at rest:
    # 2 %, the change of the load over that window.
    a = next(i for i, x in enumerate(delta) if x >= 0.98 * delta[-1])
    window = 4 * (internal[-1] - internal[a]) / (delta[-1] - delta[a])
    check(abs(last[6] / window - 1) < 0.02,
          f"{name}: at rest the loader's reaction {last[6]:.2f} N equals the internal-work load {window:.2f} N "
          f"over the last 2 % of the deflection (2 %)")
    check(last[3] < 1e-3 * last[4], f"{name}: at rest at the end (kinetic / strain energy {last[3] / last[4]:.2g})")
    # The largest imbalance of the run against its largest energy (summary.json); the
    # history's running fraction is meaningless in the first steps, when every energy is ~0.
    summary = json.load(open(os.path.join(work, name, "summary.json")))
    check(summary["max_balance_error"] < 0.01,
          f"{name}: energy balance within 1 % ({summary['max_balance_error']:.2g} over the run)")

# Laminated beam theory: D = b [E1 (h/3)^3 + E2 (h^3 - (h/3)^3)] / 12, delta = P L^3 / (48 D).
E1, E2, Yt = 139.3e9, 9.7e9, 40e6
L, h, b = 0.1016, 2.49e-3, 0.0254
D = b * (E1 * (h / 3) ** 3 + E2 * (h**3 - (h / 3) ** 3)) / 12
delta_end, P_end = curves["elastic"][-1][0], curves["elastic"][-1][6]
P_theory = 48 * D / L**3 * delta_end
err = P_end / P_theory - 1
# 3 %: beam theory leaves out the transverse shear and the width's Poisson coupling of
# the 3D model, and the tie's compliance; each is about 1 % here.
check(abs(err) < 0.03, f"elastic load at rest at {delta_end * 1e3:.2f} mm: {P_end:.2f} N, beam theory "
      f"{P_theory:.2f} N ({100 * err:+.2f} %, tolerance 3 %)")
worst = max(abs(c[1] / (48 * D / L**3 * c[0]) - 1) for c in curves["elastic"][:-1] if c[0] > 0.5e-3)
check(worst < 0.03, f"elastic load along the path (deflection > 0.5 mm) against beam theory: largest deviation "
      f"{100 * worst:.2f} % (tolerance 3 %)")

# First yield: the outer 90 degree ply reaches Yt in tension at the bottom,
# E2 (12 delta / L^2) (h / 2) = Yt.
delta_y = Yt * L**2 / (6 * E2 * h)
final_diss = curves["plastic"][-1][2]
first = next(r[0] for r in curves["plastic"] if r[2] > 1e-6 * final_diss)
# 15 %: beam theory's surface stress against the 3D stress at the quadrature points
# nearest the surface (about a sixth of a ply in), under the loading line.
check(abs(first / delta_y - 1) < 0.15, f"first yield at {first * 1e3:.2f} mm, beam theory {delta_y * 1e3:.2f} mm "
      f"(tolerance 15 %)")
P_plastic = curves["plastic"][-1][6]
check(P_plastic < 0.97 * P_end, f"beyond yield the plastic load {P_plastic:.2f} N is below the elastic {P_end:.2f} N "
      f"by {100 * (1 - P_plastic / P_end):.1f} %")
check(all(p[1] <= e[1] * 1.001 + 0.01 for p, e in zip(curves["plastic"][:-1], curves["elastic"][:-1])),
      "the plastic load never exceeds the elastic one")
check(final_diss > 0, f"plastic dissipation {final_diss:.4g} J in the energy balance")

if len(sys.argv) > 4:
    with open(sys.argv[4], "w") as f:
        f.write("deflection,load_elastic,load_plastic\n")
        for e, p in zip(curves["elastic"][:-1], curves["plastic"][:-1]):
            f.write(f"{e[0]},{e[1]},{p[1]}\n")
print(f"{'OK' if failures == 0 else 'FAILED'}: {failures} check(s) failed")
sys.exit(1 if failures else 0)
