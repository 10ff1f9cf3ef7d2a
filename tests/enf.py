#!/usr/bin/env python3
"""ENF (prm/verification/enf.prm), mode II, against beam theory with the crack-tip
correction of Wang & Williams (a -> a + 0.42 chi h, chi of the DCB) and the shear term
of doc/benchmarks.md:
- before growth the compliance C = (3 a^3 + 2 L^3) / (8 E11 b h^3) + 3 L / (10 b h G13);
- the peak against P_c = sqrt(16 b^2 h^3 E11 G_IIc) / (3 a);
- while the crack grows towards midspan, the load against the same formula at the
  current crack length (least squares over the growth);
- the energy released per unit new crack area is G_IIc; the balance closes; the crack
  faces slide without instability, with the kinetic energy small.
usage: enf.py PLYDEM SOURCE_DIR WORK_DIR [CSV_OUT]"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fracture_tools import Checks, advisor_band, bins, onset_peak, results, start, williams_chi  # noqa: E402

plydem, source, work = os.path.abspath(sys.argv[1]), sys.argv[2], sys.argv[3]
p = start(plydem, os.path.join(source, "prm", "verification", "enf.prm"), work, "enf",
          "subsection Time\n set Threads = 1\nend\n")
check = Checks()
E11, E22, G13, b, h, L, a0, G = 122.7e3, 10.1e3, 5.5e3, 25.4, 1.56, 50.0, 40.0, 1.719
chi = williams_chi(E11, E22, G13)


def compliance(a):
    ae = a + 0.42 * chi * h
    return (3 * ae**3 + 2 * L**3) / (8 * E11 * b * h**3) + 3 * L / (10 * b * h * G13)


def growth_load(a):
    return math.sqrt(16 * b**2 * h**3 * E11 * G) / (3 * (a + 0.42 * chi * h))


check(p.wait() == 0, "run completes")
rows, summary = results(work, "enf")
delta = [-1e3 * r["load_uz"] for r in rows]
load = [-r["bc3_reaction_z"] for r in rows]
crack = [1e3 * r["interface1_debonded_area"] / (b * 1e-3) for r in rows]
binned = bins(delta, [load, crack], 0.25)
# The peak (fracture_tools.onset_peak): the running median of the load before the crack
# first grows; the largest 0.25 mm bin before the crack reaches the loading line is
# printed beside it.
peak, _ = onset_peak([r["time"] for r in rows], load, crack, 0.5)
peak_bin = max(c[1] for c in binned if c[2] < L)
print(f"peak {peak:.1f} N (the largest 0.25 mm bin {peak_bin:.1f} N)")
check(summary["max_balance_error"] < 0.01, f"energy balance within 1 % ({summary['max_balance_error']:.2g})")
# The stiffness: a least-squares line through the bins between 30 % and 60 % of the peak
# (earlier, the start of the ramp still carries the beam's inertia).
fit = [c for c in binned if 0.3 * peak_bin < c[1] < 0.6 * peak_bin]
mx, my = sum(c[0] for c in fit) / len(fit), sum(c[1] for c in fit) / len(fit)
slope = sum((c[0] - mx) * (c[1] - my) for c in fit) / sum((c[0] - mx) ** 2 for c in fit)
err = slope * compliance(a0) - 1
# 5 %: beam theory's shear term and crack-tip correction are approximations of a few per
# cent each, and it has no local indentation under the loading and support lines.
check(abs(err) < 0.05, f"before growth, stiffness {slope:.1f} N/mm against corrected beam theory "
      f"{1 / compliance(a0):.1f} N/mm ({100 * err:+.2f} %, tolerance 5 %)")
Pc = growth_load(a0)
# 10 %: the mode II process zone of a slender beam is several times the plane estimate
# (Turon's 1.7 mm), so the response softens before the LEFM peak.
check(abs(peak / Pc - 1) < 0.10, f"peak {peak:.1f} N within 10 % of corrected beam theory "
      f"{Pc:.1f} N ({100 * (peak / Pc - 1):+.1f} %)")
band = advisor_band(plydem, os.path.join(work, "enf", "scene.prm"), "II")
check(band is not None and band[0] <= peak / Pc - 1 <= band[1],
      f"the peak's error {100 * (peak / Pc - 1):+.1f} % lies in the mode II band --check predicts "
      f"{'none' if band is None else f'[{100 * band[0]:+.1f}, {100 * band[1]:+.1f}] %'}")
# Growth, with the tip more than two arm thicknesses short of the loading line: beam
# theory ignores the contact stresses under the load, which spread over about the
# beam's depth (2h). The load against the formula at the current crack length, in the
# least-squares sense over every row (the crack runs fast here: a few 0.1 mm bins of
# deflection, each carrying ringing; their largest deviation is printed).
grow = [i for i, c in enumerate(crack) if a0 + 1 < c < L - 2 * h]
ratio = sum(load[i] * growth_load(crack[i]) for i in grow) / sum(growth_load(crack[i]) ** 2 for i in grow)
fine = [c for c in bins(delta, [load, crack], 0.1) if a0 + 1 < c[2] < L - 2 * h]
err = max(abs(c[1] / growth_load(c[2]) - 1) for c in fine)
# 10 %: as for the peak, the cohesive response runs below LEFM's while the process zone
# moves with the tip.
check(len(grow) > 20 and abs(ratio - 1) < 0.10,
      f"growth (crack {crack[grow[0]]:.1f}-{crack[grow[-1]]:.1f} mm, {len(grow)} rows): load against corrected "
      f"beam theory at the current crack length {100 * (ratio - 1):+.2f} % in the least-squares sense "
      f"(largest 0.1 mm bin {100 * err:.1f} %)")
first = next(i for i, c in enumerate(crack) if c > a0 + 1)
ke = max(r["kinetic"] / r["strain"] for r in rows[first:])
check(ke < 0.03, f"quasi-static while the crack grows: kinetic / strain energy below 3 % (largest {100 * ke:.2f} %)")
i1 = len(rows) - 1
G_meas = (rows[i1]["interface1_fracture_energy"] - rows[first]["interface1_fracture_energy"]) / \
    (rows[i1]["interface1_debonded_area"] - rows[first]["interface1_debonded_area"])
check(abs(G_meas / (1e3 * G) - 1) < 0.05, f"released energy per new crack area {G_meas:.1f} J/m^2 = G_IIc "
      f"{1e3 * G:.0f} J/m^2 ({100 * (G_meas / (1e3 * G) - 1):+.2f} %, tolerance 5 %)")
if len(sys.argv) > 4:
    with open(sys.argv[4], "w") as f:
        f.write("delta_mm,load_N,crack_mm\n")
        for c in binned:
            f.write(f"{c[0]},{c[1]},{c[2]}\n")
sys.exit(check.finish())
