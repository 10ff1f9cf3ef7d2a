"""FE/DE regions (paper section 2): the quick-start plate with a discrete 12 x 12 mm centre
and a continuum rim (prm/verification/fe_de_plate.prm) against the all-discrete plate of
the same 1 mm degree-2 cells.

- Under a fifth of the pulse (no damage) the centre deflection follows the all-discrete
  plate's within 1 % of its peak over the first 30 us (the issue's criterion; the study of
  doc/verification.md measured 0.36 % to 40 us for this continuum, 1.2 % for one twice as
  coarse), with fewer cells, and both keep the energy balance (elastic: 1e-4).
- With one-point hexahedra (degree 1) in the plies and the continuum, the same within
  1 %, and within 3 % of the degree-2 plate's peak (measured 0.47 % and -1.8 %).
- Under the full pulse the plies debond inside the box (the only place with debonding
  interfaces) and the energy balance holds within 0.5 % (as in energy_under_damage).
- With crack insertion in the discrete plies (wedges, T300/976) they crack and debond and
  the energy balance holds within 0.1 % (the all-discrete model of the same cells: 0.06 %).
  Crack-face points slide past their crack's front and come back inside the other face;
  before they came back without a contact force they had not built up, this run's
  balance stepped to 1.3 %.
- The continuum is written as its own VTU piece of the plies' record.
- A run interrupted by SIGTERM and restarted gives the uninterrupted history byte for byte.
"""
import os
import signal
import subprocess
import sys
import time

from fracture_tools import Checks, finish, start_included

plydem, source, work = sys.argv[1], sys.argv[2], sys.argv[3]
os.makedirs(work, exist_ok=True)
check = Checks()
scene = os.path.join(source, "prm", "verification", "fe_de_plate.prm")


def start(name, extra, regions=True):
    # Nodal interface points, the scene's choice before 'auto' made Gauss points the
    # default for debonding degree-2 interfaces: what is tested here is the coupling of
    # the regions and its balance, not a peak load (doc/theory.md §13), and Gauss points
    # would double the cost of this test.
    extra = "subsection Interfaces\n set Quadrature = nodal\nend\n" + extra
    if not regions:
        extra += ("subsection Regions\n set Discrete region =\nend\n"
                  "subsection Mesh\n set Cells in x = 25\n set Cells in y = 25\nend\n")
    return start_included(plydem, scene, work, name, extra)


def interp(t, ts, us):
    lo, hi = 0, len(ts) - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (mid, hi) if ts[mid] <= t else (lo, mid)
    w = (t - ts[lo]) / (ts[hi] - ts[lo])
    return us[lo] * (1 - w) + us[hi] * w


quiet = ("subsection Load 1\n set Force = 0, 0, -250\nend\n"
         "subsection Time\n set End time = 30e-6\nend\n")
runs = [start("all_discrete", quiet + "subsection Output\n set Write VTU = false\nend\n", regions=False),
        start("regions", quiet)]
(_, ref, sref), (dreg, reg, sreg) = (finish(check, r) for r in runs)
tr = [float(r["time"]) for r in ref]
ur = [float(r["centre_top_uz"]) for r in ref]
peak = max(abs(u) for u in ur)
error = max(abs(float(r["centre_top_uz"]) - interp(float(r["time"]), tr, ur)) for r in reg) / peak
check(peak > 1e-5, f"the plate deflects: peak {peak:.3e} m")
check(error <= 0.01, f"centre deflection within 1 % of the all-discrete plate's peak: {100 * error:.3f} %")
check(sreg["cells"] < sref["cells"], f"fewer cells: {sreg['cells']} against {sref['cells']}")
print(f"     wall time: {sreg['wall_seconds']:.1f} s against {sref['wall_seconds']:.1f} s (one core each, side by side)")
check(sreg.get("continuum_cells", 0) > 0, f"summary reports the continuum's cells: {sreg.get('continuum_cells')}")
for name, s in (("regions", sreg), ("all discrete", sref)):
    check(s["max_balance_error"] < 1e-4, f"{name}: elastic energy balance {s['max_balance_error']:.2e} < 1e-4")
check(sreg["energies"]["fracture_energy"] == 0 or max(float(r["interface2_debonded_area"]) for r in reg) == 0,
      "a fifth of the pulse debonds nothing")
pvtu = os.path.join(dreg, "plies_00000.pvtu")
check(os.path.exists(os.path.join(dreg, "continuum_00000.vtu")) and "continuum_00000.vtu" in open(pvtu).read(),
      "the continuum is a piece of the plies' VTU record")

# One-point hexahedra (doc/theory.md §2c), plies and continuum: degree 1 without the
# locking that puts fully integrated degree 1 9 % off here (doc/verification.md).
one_point = quiet + ("subsection Mesh\n set Polynomial degree = 1\n set Integration = reduced\nend\n"
                     "subsection Output\n set Write VTU = false\nend\n")
runs = [start("all_discrete_one_point", one_point, regions=False), start("regions_one_point", one_point)]
(_, ref1, _), (_, reg1, sreg1) = (finish(check, r) for r in runs)
t1 = [float(r["time"]) for r in ref1]
u1 = [float(r["centre_top_uz"]) for r in ref1]
peak1 = max(abs(u) for u in u1)
error1 = max(abs(float(r["centre_top_uz"]) - interp(float(r["time"]), t1, u1)) for r in reg1) / peak1
check(error1 <= 0.01, f"one-point cells: centre deflection within 1 % of the all-discrete plate's peak: {100 * error1:.3f} %")
check(abs(peak1 / peak - 1) <= 0.03,
      f"one-point all-discrete peak within 3 % of the degree-2 plate's: {100 * (peak1 / peak - 1):+.2f} %")
check(sreg1["max_balance_error"] < 1e-4, f"one-point regions: elastic energy balance {sreg1['max_balance_error']:.2e} < 1e-4")

# The full pulse: delamination inside the discrete box.
d, rows, s = finish(check, start("damage", "subsection Time\n set End time = 20e-6\nend\n"
                                    "subsection Output\n set Write VTU = false\nend\n"))
area = float(rows[-1]["projected_delamination_area"])
check(area > 0, f"the full pulse delaminates the discrete centre: projected area {area:.3e} m^2")
check(s["status"] == "completed" and s["max_balance_error"] < 0.005,
      f"energy balance under damage {s['max_balance_error']:.2e} < 0.5 %")
first = next(r for r in rows if float(r["projected_delamination_area"]) > 0)
print(f"     first delamination at t = {float(first['time']):.3e} s")

# Crack insertion in the discrete box: T300/976 wedges, matrix and fibre cracks.
fracture = ("subsection Laminate\n set Material = T300/976\nend\n"
            "subsection Mesh\n set Cell type = wedge\n set Polynomial degree = 1\nend\n"
            "subsection Interfaces\n set Normal strength = 40e6\n set Shear strength = 56e6\n"
            " set Mode I fracture energy = 280\n set Mode II fracture energy = 560\nend\n"
            "subsection Fracture\n set Plies = true\n set Matrix mode I fracture energy = 280\n"
            " set Matrix mode II fracture energy = 560\n set Fibre fracture energy = 40000\nend\n"
            "subsection Regions\n set Discrete region = 0, 0.01, 0, 0.012\n"
            " set Continuum cell size = 1e-3\nend\n"
            "subsection Time\n set End time = 15e-6\nend\n"
            "subsection Output\n set Write VTU = false\nend\n")
d, rows, s = finish(check, start_included(plydem, scene, work, "fracture", fracture, threads=2))
facets = sum(c["cracked_facets"] for c in s.get("cracks", []))
check(facets > 20 and s["rebuilds"] > 10, f"the discrete plies crack: {facets} facets, {s['rebuilds']} rebuilds")
check(float(rows[-1]["projected_delamination_area"]) > 0, "and delaminate")
check(s["status"] == "completed" and s["max_balance_error"] < 1e-3,
      f"energy balance with cracks in the discrete box {s['max_balance_error']:.2e} < 0.1 %")

# A restart of the regions model: SIGTERM mid-run, continue, the same history as a run
# straight through (the continuum and the transition ties are rebuilt from the scene).
straight = start("straight", "subsection Time\n set End time = 6e-6\nend\n"
                              "subsection Output\n set Write VTU = false\nend\n")
d_cut, p_cut = start("interrupted", "subsection Time\n set End time = 6e-6\nend\n"
                                    "subsection Output\n set Write VTU = false\n"
                                    " set Checkpoint interval = 1e-6\nend\n")
while not os.path.exists(os.path.join(d_cut, "checkpoint.h5")) and p_cut.poll() is None:
    time.sleep(0.05)
time.sleep(0.5)
p_cut.send_signal(signal.SIGTERM)
p_cut.communicate()
check(p_cut.returncode in (0, 143), f"interrupted run stops (exit {p_cut.returncode})")
again = subprocess.run([plydem, "--quiet", "--threads", "1", "--restart", d_cut,
                        os.path.join(d_cut, "scene.prm")], capture_output=True, text=True)
check(again.returncode == 0, f"restart completes (exit {again.returncode}) {again.stderr.strip()[:200]}")
d_straight, _, _ = finish(check, straight)
same = open(os.path.join(d_straight, "history.csv")).read() == open(os.path.join(d_cut, "history.csv")).read()
check(same, "the restarted history equals the uninterrupted one, byte for byte")

sys.exit(check.finish())
