#!/usr/bin/env python3
"""What --check and the run say about a model that is not what the layup promises
(doc/theory.md §7 "Symmetry conditions", §8d): a symmetry condition whose mirror plane a
ply lacks (fibres neither along nor across it) is named with those plies, by --check and
by the run's log; the shipped quarter sketch of the drop-weight test gets both of its
planes named, the whole coupon and the [0/90]s quick start none. A ply with fracture on
and no facet that can crack (a +-45 ply on the laminate grid) is named too, and --check
lists each ply's facets that may crack.
usage: model_warnings.py PLYDEM SOURCE_DIR WORK_DIR"""
import os
import re
import subprocess
import sys

plydem, source, work = os.path.abspath(sys.argv[1]), sys.argv[2], sys.argv[3]
os.makedirs(work, exist_ok=True)
failures = 0


def check(ok, what):
    global failures
    print(("PASS: " if ok else "FAIL: ") + what, flush=True)
    failures += 0 if ok else 1


def run(args):
    p = subprocess.run([plydem, *args], cwd=work, capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


def warnings(text, what):
    return [l for l in text.splitlines() if "WARNING" in l and what in l]


prm = os.path.join(source, "prm")
code, out = run(["--check", os.path.join(prm, "impact", "astm_d7136_quarter.prm")])
mirror = warnings(out, "mirror plane")
check(code == 0 and len(mirror) == 2 and "Boundary condition 1" in mirror[0] and "normal to x" in mirror[0]
      and "Boundary condition 2" in mirror[1] and "1 (45°), 3 (-45°)" in mirror[0] and "2 (0°)" not in mirror[0],
      f"quarter sketch: --check names both mirror planes and the +-45 plies only: {mirror[:1]}")
for scene in (os.path.join("impact", "astm_d7136.prm"), "quickstart.prm"):
    code, out = run(["--check", os.path.join(prm, scene)])
    check(code == 0 and not warnings(out, "mirror plane"), f"{scene}: no mirror-plane warning")

# The run says it too, and a +-45 laminate with fracture on says its plies cannot crack.
quick = open(os.path.join(prm, "quickstart.prm")).read()
crack = open(os.path.join(prm, "verification", "transverse_crack.prm")).read()
fracture = re.search(r"subsection Fracture.*?\nend\n", crack, re.S).group(0)
text = quick + ("subsection Laminate\n set Layup = [45/-45]s\n set Material = T300/976\nend\n" + fracture +
                "subsection Time\n set End time = 1e-7\nend\nsubsection Output\n set Directory = angled\n"
                " set Write VTU = false\nend\n")
open(os.path.join(work, "angled.prm"), "w").write(text)
code, out = run(["angled.prm"])
check(code == 0 and len(warnings(out, "mirror plane")) == 2, "the run names the mirror planes of a [45/-45]s quarter")
none = warnings(out, "no facet that can crack")
check(len(none) == 4 and "ply 1 (45°)" in none[0], f"the run names the 4 plies that cannot crack: {none[:1]}")
code, out = run(["--check", "angled.prm"])
counts = re.findall(r"ply (\d) facets that may crack: (\d+) along the fibres, (\d+) across them", out)
check(len(counts) == 4 and all(a == "0" and b == "0" for _, a, b in counts)
      and len(warnings(out, "no facet that can crack")) == 4,
      f"--check: no ply of [45/-45]s has a facet that may crack ({counts})")
# [0/90]s with fracture on: every ply has both kinds, and nothing is said.
text = quick + "subsection Laminate\n set Material = T300/976\nend\n" + fracture
open(os.path.join(work, "square.prm"), "w").write(text)
code, out = run(["--check", "square.prm"])
counts = re.findall(r"ply (\d) facets that may crack: (\d+) along the fibres, (\d+) across them", out)
check(code == 0 and len(counts) == 4 and all(int(a) > 0 and int(b) > 0 for _, a, b in counts)
      and not warnings(out, "facet") and not warnings(out, "mirror plane"),
      f"[0/90]s with fracture: every ply has facets of both kinds, no warning ({counts})")
sys.exit(1 if failures else 0)
