"""scripts/sweep.py on the beam of prm/verification/ss_beam_vibration.prm: a 2 x 2 grid
(integration x cells along x) measured by the midspan deflection at 0.2 ms.

- Four runs, each a row of sweep.csv and sweep.md; each error is |value - reference| /
  |reference| with the reference the run of most work; no run of the Pareto front is
  beaten by another in both error and wall time; a recommendation within the tolerance.
- A given reference value (value=X) is used as given.
- A run whose setting plydem refuses is reported failed; the others still count.
- Bad arguments (no '=' in --vary, an unknown column, a time outside the run, a summary
  entry that is no number, a negative --jobs) exit 2 and write no table (--jobs: no
  directory); every run failing exits 3.
- A scene outside the source tree is swept like one under prm/.
"""
import csv
import os
import shutil
import subprocess
import sys

from fracture_tools import Checks

plydem, source, work = sys.argv[1], sys.argv[2], sys.argv[3]
check = Checks()
sweep = [sys.executable, os.path.join(source, "scripts", "sweep.py"),
         os.path.join(source, "prm", "verification", "ss_beam_vibration.prm"), "--plydem", plydem]
grid = ["--vary", "Mesh/Polynomial degree=1", "--vary", "Mesh/Integration=full,reduced",
        "--vary", "Mesh/Cells in x=5,10", "--vary", "Mesh/Cells per ply thickness=4"]


def run(name, *extra):
    out = os.path.join(work, name)
    shutil.rmtree(out, ignore_errors=True)
    p = subprocess.run(sweep + ["--out", out, "--jobs", "2"] + list(extra), capture_output=True, text=True)
    return p, out


p, out = run("grid", *grid, "--measure", "at:midspan_uz@2e-4", "--tolerance", "0.05")
check(p.returncode == 0, f"the sweep completes (exit {p.returncode}) {p.stderr.strip()[:200]}")
rows = list(csv.DictReader(open(os.path.join(out, "sweep.csv"))))
check(len(rows) == 4 and os.path.exists(os.path.join(out, "sweep.md")), f"four runs in sweep.csv: {len(rows)}")
work_of = [int(r["cells"]) * int(r["steps"]) for r in rows]
ref = float(rows[work_of.index(max(work_of))]["value"])
worst = max(abs(float(r["error"]) - abs(float(r["value"]) - ref) / abs(ref)) for r in rows)
check(worst < 1e-12, f"errors against the run of most work: largest discrepancy {worst:.2e}")
front = [int(line.split()[1]) for line in p.stdout.splitlines() if line.startswith("| ") and "(front)" in line]
beaten = [k for k in front for r in rows if int(r["run"]) != k
          and float(r["error"]) <= float(rows[k]["error"]) and float(r["wall_seconds"]) <= float(rows[k]["wall_seconds"])
          and (float(r["error"]) < float(rows[k]["error"]) or float(r["wall_seconds"]) < float(rows[k]["wall_seconds"]))]
check(front and not beaten, f"Pareto front {front}, none of it beaten in both error and time: {beaten}")
check("Recommendation: " in p.stdout and "within" in p.stdout, "a recommendation within the tolerance")

p, out = run("value", *grid[:4], "--measure", "peak:midspan_uz", "--reference", "value=4e-7")
rows = list(csv.DictReader(open(os.path.join(out, "sweep.csv"))))
worst = max(abs(float(r["error"]) - abs(float(r["value"]) - 4e-7) / 4e-7) for r in rows)
check(p.returncode == 0 and worst < 1e-12, f"a given reference value is used: discrepancy {worst:.2e}")

p, out = run("one_fails", "--vary", "Mesh/Cells in x=5,0", "--measure", "peak:midspan_uz")
table = open(os.path.join(out, "sweep.md")).read() if os.path.exists(os.path.join(out, "sweep.md")) else ""
check(p.returncode == 0 and "failed (exit 2)" in table and "Cells in x" in p.stderr,
      f"a refused setting is a failed run, the other counts (exit {p.returncode})")
p, out = run("all_fail", "--vary", "Mesh/Cells in x=0", "--measure", "peak:midspan_uz")
check(p.returncode == 3 and not os.path.exists(os.path.join(out, "sweep.csv")), f"every run failing: exit {p.returncode}")
for name, args, what in [("no_equals", ["--vary", "Mesh/Cells in x", "--measure", "peak:midspan_uz"], "Section/Entry=value"),
                         ("no_column", ["--vary", "Mesh/Cells in x=5", "--measure", "peak:nothing"], "no column 'nothing'"),
                         ("late_time", ["--vary", "Mesh/Cells in x=5", "--measure", "at:midspan_uz@1"], "not 1 s")]:
    p, out = run(name, *args)
    check(p.returncode == 2 and what in p.stderr and not os.path.exists(os.path.join(out, "sweep.csv")),
          f"{name}: exit {p.returncode}, '{what}' in the message, no table: {p.stderr.strip()[:120]}")

# A scene outside the source tree (its generated scenes include it from elsewhere).
outside = os.path.join(work, "elsewhere")
os.makedirs(outside, exist_ok=True)
shutil.rmtree(os.path.join(work, "outside"), ignore_errors=True)
shutil.copy(os.path.join(source, "prm", "verification", "ss_beam_vibration.prm"), os.path.join(outside, "beam.prm"))
p = subprocess.run([sys.executable, os.path.join(source, "scripts", "sweep.py"), os.path.join(outside, "beam.prm"),
                    "--plydem", plydem, "--out", os.path.join(work, "outside"), "--vary", "Mesh/Cells in x=5",
                    "--measure", "peak:midspan_uz"], capture_output=True, text=True)
check(p.returncode == 0 and "Recommendation" in p.stdout,
      f"a scene outside the source tree is swept: exit {p.returncode} {p.stderr.strip()[:200]}")
# Arguments that once ended in a traceback: a summary entry that is no number, and a
# negative job count (refused before the output directory is made).
p, out = run("status", "--vary", "Mesh/Cells in x=5", "--measure", "summary:status")
check(p.returncode == 2 and "not a number" in p.stderr and "Traceback" not in p.stderr
      and not os.path.exists(os.path.join(out, "sweep.csv")),
      f"--measure summary:status: exit {p.returncode}, {p.stderr.strip()[-160:]!r}")
out = os.path.join(work, "jobs")
shutil.rmtree(out, ignore_errors=True)
p = subprocess.run(sweep + ["--out", out, "--jobs", "-1", "--vary", "Mesh/Cells in x=5", "--measure",
                            "peak:midspan_uz"], capture_output=True, text=True)
check(p.returncode == 2 and "--jobs -1" in p.stderr and "Traceback" not in p.stderr and not os.path.exists(out),
      f"--jobs -1: exit {p.returncode}, nothing made: {p.stderr.strip()[-160:]!r}")
sys.exit(check.finish())
