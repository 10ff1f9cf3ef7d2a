#!/usr/bin/env python3
"""The quick-start plate (tied plies, wedges) on unstructured Gmsh meshes
(prm/meshes/quarter_plate_*.msh) against the structured grid of the scene (20 x 20) and
one twice as fine (40 x 40): the largest centre deflection of the fine unstructured
mesh (766 triangles per ply, graded to 0.5 mm at the load) lies within a quarter of the
structured meshes' own difference from the 40 x 40 grid (a convergence check: it is
as converged as the fine grid at a quarter of its cells); plies on different meshes
(fine, coarse, coarse, fine: non-matching tied interfaces) run with the energy balance
held. usage: unstructured_plate.py PLYDEM SOURCE_DIR WORK_DIR"""
import csv
import json
import os
import shutil
import subprocess
import sys

from fracture_tools import Checks

plydem, source, work = sys.argv[1:4]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
check = Checks()


meshes = os.path.join(source, "prm/meshes")
fine, coarse = os.path.join(meshes, "quarter_plate_fine.msh"), os.path.join(meshes, "quarter_plate_coarse.msh")
variants = {
    "grid20": "",
    "grid40": " set Cells in x = 40\n set Cells in y = 40\n",
    "fine": f" set Mesh file = {fine}\n",
    "mixed": f" set Ply mesh files = {fine}, {coarse}, {coarse}, {fine}\n",
}
result = {}
for name, mesh in variants.items():
    d = os.path.join(work, name)
    os.makedirs(d)
    text = open(os.path.join(source, "prm/quickstart.prm")).read() + \
        "subsection Interfaces\n set Law = tied\nend\n" + \
        f"subsection Mesh\n set Cell type = wedge\n{mesh}end\n" + \
        f"subsection Output\n set Directory = {d}\n set Write VTU = false\nend\n"
    path = os.path.join(d, "scene.prm")
    open(path, "w").write(text)
    p = subprocess.run([plydem, "--quiet", path], capture_output=True, text=True)
    check(p.returncode == 0, f"{name}: exit {p.returncode} {p.stderr.strip()[:300]}")
    s = json.load(open(os.path.join(d, "summary.json")))
    rows = list(csv.DictReader(open(os.path.join(d, "history.csv"))))
    result[name] = (min(float(r["centre_bottom_uz"]) for r in rows), s)
    print(f"{name}: {s['cells']} cells, {s['steps']} steps, {s['wall_seconds']:.1f} s, largest centre "
          f"deflection {-1e6 * result[name][0]:.2f} um, largest balance error {s['max_balance_error']:.2g}")
    check(s["max_balance_error"] < 1e-3, f"{name}: energy balance {s['max_balance_error']:.2g} of the largest energy (limit 1e-3)")

ref = result["grid40"][0]
spread = abs(result["grid20"][0] - ref)
off = abs(result["fine"][0] - ref)
check(off < 0.25 * spread,
      f"fine unstructured mesh: {1e6 * off:.3f} um from the 40 x 40 grid, against the 20 x 20 grid's {1e6 * spread:.3f} um "
      f"(limit a quarter of it)")
sys.exit(check.finish())
