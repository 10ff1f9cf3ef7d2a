#!/usr/bin/env python3
"""A user's new delamination scene, outside the convergence study that the advisor's
evidence comes from: a DCB of IM7/8552 (E11 161 GPa, E22 = E33 9.08 GPa, G12 = G13
5.17 GPa, G23 3.1 GPa, nu12 0.32, nu23 0.45; G_Ic 277 J/m^2 and the transverse strength
62.3 MPa of the NASA CompDam data, doc/benchmarks.md), arms of 2 mm, b 20 mm, L 80 mm,
a0 25 mm, 1 mm degree-2 cells, opened at 1 m/s per arm after a smooth start. As a user
would: `--check` the scene; where it warns about the peak, take the fix it lists whose
band lies closest to beam theory (then the cheapest); run; then
- the peak (fracture_tools.onset_peak) lies inside the band that --check predicted for
  the run made, and within 5 % of corrected beam theory where that band promises it;
- the scene as first written is warned about (its zone is a fraction of a cell).
usage: advisor_dcb.py PLYDEM SOURCE_DIR WORK_DIR"""
import math
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fracture_tools import Checks, advisor_band, dcb_text, onset_peak, results, williams_chi  # noqa: E402

plydem, source, work = os.path.abspath(sys.argv[1]), sys.argv[2], os.path.abspath(sys.argv[3])
E11, E22, G13, b, h, a0, L, G, tau = 161e9, 9.08e9, 5.17e9, 0.020, 2e-3, 0.025, 0.080, 277.0, 62.3e6
v, t0 = 1.0, 3e-4


def scene(strength, quadrature="auto"):
    EI = E11 * b * h**3 / 12
    a = a0 + williams_chi(E11, E22, G13) * h
    P = math.sqrt(b * G * EI) / a
    # To 1.3 x the opening of the beam-theory peak: the peak and the first millimetres of
    # growth, all the test reads.
    end = 1.3 * 2 * P * a**3 / (3 * EI) / (2 * v) + t0 / 2
    return """subsection User material
 set Name = IM7/8552
 set E1 = 161e9
 set E2 = 9.08e9
 set E3 = 9.08e9
 set G12 = 5.17e9
 set G13 = 5.17e9
 set G23 = 3.1e9
 set nu12 = 0.32
 set nu13 = 0.32
 set nu23 = 0.45
 set Density = 1590
end
""" + dcb_text(L, b, h, a0, 80, "IM7/8552", "mi-crisfield", strength, G, 2 * G, 1e14, quadrature, v, end,
               t0=t0), P


check = Checks()
d = os.path.join(work, "advisor_dcb")
os.makedirs(d, exist_ok=True)
first = os.path.join(d, "first.prm")
text, P_cbt = scene(tau)
open(first, "w").write(text)
out = subprocess.run([plydem, "--check", first], capture_output=True, text=True).stdout
lines = out.splitlines()
i = next((k for k, l in enumerate(lines) if "mode I  peak load" in l), None)
check(i is not None and "WARNING" in lines[i], f"--check warns about the scene as written: {lines[i].strip() if i is not None else 'no line'}")
# The fixes listed under the warning, with their bands and steps: the one it expects
# closest to beam theory (the smallest largest magnitude of its band), then the cheapest.
fixes = []
for l in lines[i + 1:] if i is not None else []:
    if not l.startswith("        "):
        break
    m = re.search(r"\[([-+0-9.]+), ([-+0-9.]+)\] %(?:, ([0-9.e+]+) steps)?", l)
    if m:
        worst = max(abs(float(m.group(1))), abs(float(m.group(2))))
        fixes.append((round(worst, 1), float(m.group(3) or "inf"), l.strip()))
fixes.sort()
check(len(fixes) > 0, f"--check lists fixes with their bands and costs: {fixes[0][2] if fixes else 'none'}")
chosen = fixes[0][2] if fixes else ""
strength = re.match(r"strength ([0-9.e+-]+) Pa", chosen)
quadrature = "gauss" if chosen.startswith("Gauss") else "auto"
cells = re.match(r"(\d+) x the cells", chosen)
text, _ = scene(float(strength.group(1)) if strength else tau, quadrature)
if cells:
    text = text.replace(" set Cells in x = 80", f" set Cells in x = {80 * int(cells.group(1))}")
fixed = os.path.join(d, "fixed.prm")
open(fixed, "w").write(text + f"subsection Output\n set Directory = {d}/out\nend\n")
band = advisor_band(plydem, fixed)
p = subprocess.run([plydem, "--quiet", fixed], capture_output=True, text=True)
check(p.returncode == 0, f"the fixed scene runs: exit {p.returncode} {p.stderr.strip()[:200]}")
rows, summary = results(d, "out")
load = [r["bc3_reaction_z"] for r in rows]
crack = [r["interface1_debonded_area"] for r in rows]
peak, _ = onset_peak([r["time"] for r in rows], load, crack, 0.5e-3 * b)
err = peak / P_cbt - 1
print(f"fix taken: {chosen}; peak {peak:.1f} N against corrected beam theory {P_cbt:.1f} N ({100 * err:+.1f} %)")
check(band is not None and band[0] <= err <= band[1],
      f"the peak's error {100 * err:+.1f} % lies in the band --check predicted "
      f"{'none' if band is None else f'[{100 * band[0]:+.1f}, {100 * band[1]:+.1f}] %'}")
# Within 5 % of beam theory where the band promises it; else the band is the claim.
if band is not None and max(abs(band[0]), abs(band[1])) <= 0.05:
    check(abs(err) < 0.05, f"the peak within 5 % of corrected beam theory ({100 * err:+.1f} %), as the band promises")
else:
    print(f"the band does not promise 5 % here; the peak is {100 * err:+.1f} % from corrected beam theory")
check(summary["max_balance_error"] < 0.01, f"energy balance within 1 % ({summary['max_balance_error']:.2g})")
sys.exit(check.finish())
