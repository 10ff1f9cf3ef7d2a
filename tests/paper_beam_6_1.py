"""The paper's section 6.1 beams with fracture (prm/paper/beam_6_1_{a,b}_fracture.prm),
shortened: on a mesh of 2 mm cells along the beam instead of 0.5 mm, stopped soon after
the first crack, so that the test asserts where and when cracking starts (doc/scenes.md
shows the whole runs). The loading keeps the scene's 8 ms ramp: over 2 ms the first
beam cracks at 2.17 mm instead of 2.94 mm, the beam lagging behind its load line.

- the first beam, [90_3/0_3/90_3]: the first crack is a matrix crack in the bottom
  90-degree ply (tension side) within a cell (2 mm) of midspan, where the facet's normal traction
  reaches Yt = 40 MPa (to 1 %, the law starts there), at a midspan deflection within 15 %
  of beam theory's 2.85 mm (E2 (12 delta / L^2)(h / 2) = Yt; the 15 % of beam_plasticity:
  beam theory leaves out shear and the load line's local bending, and the stress is taken
  at the facet, not at the surface); no 0-degree ply cracks; energy balance within 0.5 %.
"""
import os
import sys

from fracture_tools import Checks, finish, start_included

plydem, source, work = sys.argv[1], sys.argv[2], sys.argv[3]
os.makedirs(work, exist_ok=True)
check = Checks()
d, rows, summary = finish(check, start_included(
    plydem, os.path.join(source, "prm", "paper", "beam_6_1_a_fracture.prm"), work, "beam_a",
    "subsection Mesh\n set Cells in x = 25\nend\n"
    "subsection Time\n set End time = 4.3e-3\nend\n"
    "subsection Output\n set Write VTU = false\nend\n"))
cracks = {c["ply"]: c for c in summary["cracks"]}
check(1 in cracks and cracks[1]["cracked_facets"] > 0, "the bottom ply cracks")
first = min(cracks.values(), key=lambda c: c["first_crack"]["time"] if c["cracked_facets"] else 1e9)
fc = first["first_crack"]
check(first["ply"] == 1, f"the first crack is in ply 1 (bottom, 90 degrees): ply {first['ply']}")
check(fc["position"][0] > 0.0508 - 2.1e-3, f"within a cell of midspan: x = {1e3 * fc['position'][0]:.2f} mm")
check(abs(fc["normal_traction"] - 40e6) < 0.4e6 and abs(fc["shear_traction"]) < 0.1 * 40e6,
      f"a tensile matrix crack at Yt: normal {fc['normal_traction']:.4e} Pa, shear {fc['shear_traction']:.3e} Pa")
at = min(rows, key=lambda r: abs(float(r["time"]) - fc["time"]))
deflection = -float(at["load_line_uz"])
check(abs(deflection - 2.85e-3) < 0.15 * 2.85e-3,
      f"at a midspan deflection of {1e3 * deflection:.3f} mm (beam theory 2.85 mm)")
check(all(cracks.get(k, {"cracked_facets": 0})["cracked_facets"] == 0 for k in (4, 5, 6)),
      "no 0-degree ply cracks")
check(summary["max_balance_error"] < 0.005, f"energy balance {summary['max_balance_error']:.2e} < 0.5 %")

sys.exit(check.finish())
