#!/usr/bin/env python3
"""DCB-A (prm/verification/dcb_a.prm, 1 mm cells) or DCB-B (prm/verification/dcb_b.prm,
on the reference mesh of 1 mm cells and on one of 0.75 mm), against beam theory
(doc/benchmarks.md):
- before growth the load follows corrected beam theory (Williams: a -> a + chi h);
- the peak (fracture_tools.onset_peak: the running median of the load before the crack
  first grows) lies within 5 % of corrected beam theory, as the advisor promises a user
  who follows `--check`, and inside the band `--check` predicts for the scene (its
  evidence: bench/convergence_study.py; DCB-B's runs, B-K law at R = 1.53 and 2.04,
  are not among the study's); DCB-A within 10 % of the published FE peak (61.5 N);
  DCB-B within 10 % of the test (147.1 N) (its published FE peak, 155.3 N, lies 5.6 %
  above the test: 1 mm linear interface elements for a 1.5 mm cohesive zone; it is
  reported);
- on the propagation branch the load follows LEFM, P = c / sqrt(delta) with
  c = sqrt((2/3) (b G_Ic)^(3/2) EI^(1/2)) (the same for simple and corrected beam
  theory): the least-squares c within 5 %, and every 2 mm bin within 5 %; the crack
  length follows a + chi h = sqrt(b G_Ic EI) / P;
- quasi-static: the kinetic energy stays below 3 % of the strain energy while the crack
  grows;
- mesh objectivity: the energy released per unit of new crack area is G_Ic within 5 % on
  every mesh; the energy balance closes within 1 %.
usage: dcb.py A|B|B:1mm|B:0.75mm PLYDEM SOURCE_DIR WORK_DIR [CSV_OUT]"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fracture_tools import Checks, advisor_band, bins, onset_peak, results, start, williams_chi  # noqa: E402

# "B" runs both meshes; "B:1mm" or "B:0.75mm" one (ctest runs them as two tests, so
# that the shorter one's core goes to the next test when it ends).
case, _, only = sys.argv[1].partition(":")
plydem, source, work = os.path.abspath(sys.argv[2]), sys.argv[3], sys.argv[4]
prm = os.path.join(source, "prm", "verification", f"dcb_{case.lower()}.prm")
# Beam data (mm, N, MPa) and the published FE peak.
if case == "A":
    E11, E22, G13, b, h, a0, G, P_published = 135.3e3, 9.0e3, 5.2e3, 20.0, 1.5, 30.0, 0.28, 61.5
    P_test = None
    meshes = {"1mm": 100}
    # To 5 ms (6.2 mm of opening): the peak at 2.1 mm and a branch of 3 mm.
    end = {"1mm": 5e-3}
else:
    E11, E22, G13, b, h, a0, G, P_published = 122.7e3, 10.1e3, 5.5e3, 25.4, 1.56, 32.9, 0.969, 155.3
    P_test = 147.1
    meshes = {"1mm": 102, "0.75mm": 136}
    # The peak at 4.5 mm of opening; both to 5.5 ms (6.9 mm, a branch of 1.4 mm: enough
    # for its least squares, a 2 mm bin and the energy per area, at 70 % of the cost).
    end = {"1mm": 5.5e-3, "0.75mm": 5.5e-3}
if only:
    meshes = {only: meshes[only]}
runs = {name: start(plydem, prm, work, name, f"subsection Mesh\n set Cells in x = {n}\nend\n"
                    f"subsection Time\n set Threads = 1\n set End time = {end[name]:g}\nend\n")
        for name, n in meshes.items()}
check = Checks()

# E11 b h^3 / 12 per arm; Williams' chi.
EI = E11 * b * h**3 / 12
chi = williams_chi(E11, E22, G13)
a_cbt = a0 + chi * h
P_peak_cbt = math.sqrt(b * G * EI) / a_cbt


def lefm(delta):
    return math.sqrt((2 / 3) * (b * G) ** 1.5 * math.sqrt(EI) / delta)


curves = {}
for name, p in runs.items():
    check(p.wait() == 0, f"{name}: run completes")
    rows, summary = results(work, name)
    delta = [1e3 * (r["top_uz"] - r["bottom_uz"]) for r in rows]
    load = [r["bc3_reaction_z"] for r in rows]
    crack = [1e3 * r["interface1_debonded_area"] / (b * 1e-3) for r in rows]
    binned = bins(delta, [load, crack], 0.5)
    curves[name] = binned
    peak_bin = max(c[1] for c in binned)
    i_peak = max(range(len(binned)), key=lambda i: binned[i][1])
    peak, at_peak = onset_peak([r["time"] for r in rows], load, crack, 0.5)
    band = advisor_band(plydem, os.path.join(work, name, "scene.prm"))
    check(summary["max_balance_error"] < 0.01,
          f"{name}: energy balance within 1 % ({summary['max_balance_error']:.2g})")
    # Elastic branch, from 30 % to 80 % of the peak (below, the start of the ramp; above,
    # the process zone softens the tip): corrected beam theory, 3 % (the plane-strain
    # modulus and the root rotation beyond Williams' chi are each about 1 %).
    worst = max(abs(c[1] / (3 * EI * c[0] / (2 * a_cbt**3)) - 1) for c in binned[:i_peak]
                if 0.3 * peak_bin < c[1] < 0.8 * peak_bin)
    check(worst < 0.03, f"{name}: before growth, load against corrected beam theory within 3 % "
          f"(largest deviation {100 * worst:.2f} %)")
    err_cbt = peak / P_peak_cbt - 1
    print(f"{name}: peak {peak:.1f} N at {delta[at_peak]:.2f} mm (published FE {P_published} N, "
          f"corrected beam theory {P_peak_cbt:.1f} N; the largest 0.5 mm bin {peak_bin:.1f} N)")
    # 5 %: what the scene is held to. The band --check predicts (its discretisation
    # within 5 % of the converged answer, and beam theory's own gap) must hold it too.
    check(abs(err_cbt) < 0.05, f"{name}: peak {peak:.1f} N within 5 % of corrected beam theory "
          f"{P_peak_cbt:.1f} N ({100 * err_cbt:+.1f} %)")
    check(band is not None and band[0] <= err_cbt <= band[1],
          f"{name}: the peak's error {100 * err_cbt:+.1f} % lies in the band --check predicts "
          f"{'none' if band is None else f'[{100 * band[0]:+.1f}, {100 * band[1]:+.1f}] %'}")
    # Growth: from 1 mm beyond the peak to 0.5 mm before the end. The branch as a whole:
    # the least-squares amplitude c of P = c / sqrt(delta) against LEFM's. And in 2 mm
    # bins (about one period of the arms' first mode, 0.5-1 kHz as the crack grows, at
    # 1.3 m/s), the mean load against the mean of LEFM over the same samples, and the mean
    # crack length against corrected beam theory's.
    C_lefm = math.sqrt((2 / 3) * (b * G) ** 1.5 * math.sqrt(EI))
    grow = [i for i, d in enumerate(delta) if binned[i_peak][0] + 1.0 < d < delta[-1] - 0.5]
    c_fit = sum(load[i] / math.sqrt(delta[i]) for i in grow) / sum(1 / delta[i] for i in grow)
    err_fit = c_fit / C_lefm - 1
    acc = {}
    for i in grow:
        x = acc.setdefault(int(delta[i] // 2.0), [0.0, 0.0, 0.0, 0.0])
        x[0] += load[i]
        x[1] += C_lefm / math.sqrt(delta[i])
        x[2] += crack[i] + chi * h
        x[3] += math.sqrt(b * G * EI) / (C_lefm / math.sqrt(delta[i]))
    err = max(abs(x[0] / x[1] - 1) for x in acc.values())
    n_in = {k: sum(1 for i in grow if int(delta[i] // 2.0) == k) for k in acc}
    err_a = max(abs(x[2] - x[3]) / n_in[k] for k, x in acc.items())
    first = grow[0]
    ke = max(rows[i]["kinetic"] / rows[i]["strain"] for i in grow)
    # Energy per unit new crack area over the branch: fracture energy against the
    # debonded area (the process zone ahead of the tip is in the same state at both ends).
    i0, i1 = first, len(rows) - 1
    G_meas = (rows[i1]["interface1_fracture_energy"] - rows[i0]["interface1_fracture_energy"]) / \
        (rows[i1]["interface1_debonded_area"] - rows[i0]["interface1_debonded_area"])
    check(abs(G_meas / (1e3 * G) - 1) < 0.05,
          f"{name}: released energy per new crack area {G_meas:.1f} J/m^2 = G_Ic {1e3 * G:.0f} J/m^2 "
          f"({100 * (G_meas / (1e3 * G) - 1):+.2f} %, tolerance 5 %)")
    if P_test is None:
        check(abs(peak / P_published - 1) < 0.10, f"{name}: peak {peak:.1f} N within 10 % of the published "
              f"FE peak {P_published} N ({100 * (peak / P_published - 1):+.1f} %)")
    else:
        check(abs(peak / P_test - 1) < 0.10, f"{name}: peak {peak:.1f} N within 10 % of the test {P_test} N "
              f"({100 * (peak / P_test - 1):+.1f} %; published FE {P_published} N: {100 * (peak / P_published - 1):+.1f} %)")
    # 5 %: LEFM with corrected beam theory is itself good to a few per cent; over a bin
    # the load still carries some of the ringing that each release of an interface point
    # (every 0.5 mm of crack) excites.
    span = f"{delta[grow[0]]:.2f}-{delta[grow[-1]]:.2f} mm"
    check(abs(err_fit) < 0.05, f"{name}: growth branch ({span}), least-squares c of P = c / sqrt(delta) "
          f"within 5 % of LEFM / corrected beam theory ({100 * err_fit:+.2f} %)")
    check(err < 0.05, f"{name}: growth branch in 2 mm bins within 5 % of LEFM (largest bin deviation "
          f"{100 * err:.2f} %)")
    # 2 mm: one cohesive zone (up to 1.7 mm) plus a point spacing.
    check(err_a < 2.0, f"{name}: crack length within 2 mm of corrected beam theory's a(delta) "
          f"(largest deviation {err_a:.2f} mm)")
    # 3 %: below that the inertia forces are a few per cent of the reaction.
    check(ke < 0.03, f"{name}: quasi-static, kinetic / strain energy below 3 % while the crack grows "
          f"(largest {100 * ke:.2f} %)")

if len(sys.argv) > 5:
    with open(sys.argv[5], "w") as f:
        f.write("mesh,delta_mm,load_N,crack_mm\n")
        for name, binned in curves.items():
            for c in binned:
                f.write(f"{name},{c[0]},{c[1]},{c[2]}\n")
sys.exit(check.finish())
