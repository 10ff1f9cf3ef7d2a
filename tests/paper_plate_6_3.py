"""The paper's section 6.3 scene (prm/paper/plate_6_3.prm: a square plate on an imported
mesh of more than 30 000 wedges, delamination and fracture), shortened to its first 5 us
(the first crack comes at 2 us), run from another directory so that the scene's relative
mesh file is found from the scene's own directory:

- the model has at least the paper's 30 000 cells;
- the first crack lies under the load (within 4 mm of the centre; the loaded patch is
  2 mm wide in the quarter), and the plies delaminate;
- crack insertion grows the node count (twins) and not the cell count;
- the energy balance stays within 0.5 %.
"""
import os
import sys

from fracture_tools import Checks, finish, start_included

plydem, source, work = sys.argv[1], sys.argv[2], sys.argv[3]
os.makedirs(work, exist_ok=True)
check = Checks()
d, rows, summary = finish(check, start_included(
    plydem, os.path.join(source, "prm", "paper", "plate_6_3.prm"), work, "plate",
    "subsection Time\n set End time = 5e-6\nend\nsubsection Output\n set Write VTU = false\nend\n",
    threads=2))
first_row, last_row = rows[0], rows[-1]
check(int(float(first_row["cells"])) >= 30000, f"at least 30 000 cells: {first_row['cells']}")
cracks = [c for c in summary["cracks"] if c["cracked_facets"] > 0]
check(bool(cracks), f"plies crack: {[(c['ply'], c['cracked_facets']) for c in summary['cracks']]}")
if cracks:
    fc = min(cracks, key=lambda c: c["first_crack"]["time"])["first_crack"]
    r = (fc["position"][0] ** 2 + fc["position"][1] ** 2) ** 0.5
    check(r < 4e-3, f"the first crack lies under the load: {1e3 * r:.2f} mm from the centre")
grew = int(float(last_row["nodes"])) - int(float(first_row["nodes"]))
check(grew > 0 and last_row["cells"] == first_row["cells"],
      f"cracks add nodes ({grew}) and no cells ({first_row['cells']} -> {last_row['cells']})")
check(float(last_row["projected_delamination_area"]) > 0,
      f"the plies delaminate: {1e6 * float(last_row['projected_delamination_area']):.2f} mm^2")
check(summary["max_balance_error"] < 0.005, f"energy balance {summary['max_balance_error']:.2e} < 0.5 %")


# With intact points held by kinematic ties (doc/theory.md §4c): cracks are inserted
# beside released interface points, whose springs keep their stiffness across every
# rebuild of their plies (an insertion once changed it, and each lost some 0.3 mJ of the
# released springs' energy: 1 % of the largest energy by 3.2 us).
d, rows, tied = finish(check, start_included(
    plydem, os.path.join(source, "prm", "paper", "plate_6_3.prm"), work, "plate_ties",
    "subsection Interfaces\n set Intact points = tie\nend\n"
    "subsection Time\n set End time = 3.2e-6\nend\nsubsection Output\n set Write VTU = false\nend\n",
    threads=2))
released = float(rows[-1]["tie_release"]) if rows else 0.0
check(tied.get("rebuilds", 0) > 10 and released > 0,
      f"ties: {tied.get('rebuilds', 0)} rebuilds with points released at onset ({released:.3g} J in their springs)")
# 1e-4: ten times the penalty form's balance on this scene, a hundredth of the defect's.
check(tied["max_balance_error"] < 1e-4, f"ties: energy balance {tied['max_balance_error']:.2e} < 1e-4")
sys.exit(check.finish())
