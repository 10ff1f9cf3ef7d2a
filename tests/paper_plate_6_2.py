"""The paper's section 6.2 scene (prm/paper/plate_6_2_{coarse,fine}.prm), shortened to
its first 12 us (the pulse and the first delamination; doc/scenes.md shows the whole
0.18 ms):

- before any point debonds the coarse and the fine mesh give the same centre deflection
  within 2 % of the fine mesh's value there: the two differ by their discretisation error,
  about 1 % for such a pair (the study of FE/DE regions in doc/verification.md: 1.2 % for
  continuum cells 2.5 times the discrete ones; measured here 0.85 %); 2 % fails when the
  meshes stop describing the same plate (a loaded patch that a grid line does not bound
  changes its area with the mesh, and the pressure with it);
- the first fully debonded faces lie under the load: within 4 mm of the centre (the
  patch is 2 mm wide in the quarter), in the interface the figure shows first;
- both runs keep the energy balance within 0.5 %.
"""
import os
import sys

from fracture_tools import Checks, finish, start_included

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts"))
import vtu  # noqa: E402

plydem, source, work = sys.argv[1], sys.argv[2], sys.argv[3]
os.makedirs(work, exist_ok=True)
check = Checks()
runs = {mesh: start_included(plydem, os.path.join(source, "prm", "paper", f"plate_6_2_{mesh}.prm"),
                             work, mesh, "subsection Time\n set End time = 12e-6\nend\n"
                             "subsection Output\n set VTU interval = 0.5e-6\nend\n")
        for mesh in ("coarse", "fine")}
results = {}
for mesh, run in runs.items():
    d, rows, summary = finish(check, run)
    check(summary["max_balance_error"] < 0.005,
          f"{mesh}: energy balance {summary['max_balance_error']:.2e} < 0.5 %")
    results[mesh] = (d, rows)

# The first time a point of either mesh debonds; the deflections just before it.
onset = min(next(float(r["time"]) for r in rows if float(r["projected_delamination_area"]) > 0)
            for _, rows in results.values())
before = {}
for mesh, (_, rows) in results.items():
    r = max((r for r in rows if float(r["time"]) < onset), key=lambda r: float(r["time"]))
    before[mesh] = float(r["centre_top_uz"])
diff = abs(before["coarse"] - before["fine"]) / abs(before["fine"])
check(diff < 0.02, f"centre deflection before damage (t < {onset:.3e} s): coarse {before['coarse']:.4e}, "
      f"fine {before['fine']:.4e} m, {100 * diff:.2f} % apart")

# Where the fine mesh first debonds: its first interfaces frame with a face of damage 1.
d, _ = results["fine"]
found = None
for name in vtu.frames(d, "interfaces"):
    a = vtu.arrays(os.path.join(d, name))
    hits = []
    for c, ids in enumerate(vtu.cells(a)):
        if vtu.cell_value(a, "damage", c, ids) >= 0.999 and vtu.cell_value(a, "interface", c, ids) > 0:
            x = sum(a["Points"][3 * i] for i in ids) / len(ids)
            y = sum(a["Points"][3 * i + 1] for i in ids) / len(ids)
            hits.append((int(vtu.cell_value(a, "interface", c, ids)), (x * x + y * y) ** 0.5))
    if hits:
        found = (name, hits)
        break
check(found is not None, "the fine mesh debonds within 12 us")
if found:
    name, hits = found
    far = max(r for _, r in hits)
    print(f"     first debonded faces in {name}: interfaces {sorted(set(k for k, _ in hits))}")
    check(far < 4e-3, f"the first debonded faces lie under the load: farthest {1e3 * far:.2f} mm from the centre")

sys.exit(check.finish())
