"""The quick-start plate at the edges of what users set (doc/verification.md, "Stability
at the extremes"): every run either completes with its energy balance within 0.5 % of
the largest energy, or stops with exit 3 and a message saying what went wrong and where,
or completes with a worse balance that the run itself reports (the balance watch's
growth report, and the warning past 1 %): never a silent "completed" with a bad balance
or non-finite fields.

Cases: safety factor 0.1 and 1.0; penalty stiffness 1e12 and 1e16 N/m^3 (strengths
lowered for 1e12 so that the law is admissible); 10 and 100 times the pulse; wedges;
one-point hexahedra (and 100 times the pulse on them); cells 100 times wider than the
plies are thick (0.05 mm plies under 5 mm cells); plies of 0.02 mm (these two to 10 us,
past the pulse); two threads; degree 2 to 10 us (and 100 times the pulse on it, to 5 us).
DCB-A (prm/verification/dcb_a.prm on 2 mm cells, so that each run takes seconds): 100
times the opening rate (10 mm in 80 us), penalty 1e16 N/m^3 (to 0.25 ms), safety factor
1.0, degree 1 (two cells through each arm), one-point cells; to 2.5 ms (past the peak)
where the step allows, to 0.25 ms under the stiffest penalty.
"""
import json
import os
import sys
import time

from fracture_tools import Checks, start_included

plydem, source, work = sys.argv[1], sys.argv[2], sys.argv[3]
os.makedirs(work, exist_ok=True)
check = Checks()
scene = os.path.join(source, "prm", "quickstart.prm")


def thin(t, cells=20):
    """Plies of thickness t (the load patch on the new top face) and cells x cells."""
    return (f"subsection Laminate\n set Ply thickness = {t}\nend\n"
            # Past the pulse (0-5 us): the thin plies' step is short.
            "subsection Time\n set End time = 10e-6\nend\n"
            f"subsection Mesh\n set Cells in x = {cells}\n set Cells in y = {cells}\nend\n"
            f"subsection Load 1\n set Region = x < 2e-3 + 1e-9 && y < 2e-3 + 1e-9 && z > {4 * t} - 1e-9\nend\n")


pulse = "subsection Load 1\n set Force = 0, 0, {}\nend\n"
one_point = "subsection Mesh\n set Integration = reduced\nend\n"
cases = {
    "safety 0.1": "subsection Time\n set Safety factor = 0.1\n set End time = 10e-6\nend\n",
    "safety 1.0": "subsection Time\n set Safety factor = 1.0\nend\n",
    "penalty 1e12": ("subsection Interfaces\n set Normal stiffness = 1e12\n set Tangential stiffness = 1e12\n"
                     " set Normal strength = 20e6\n set Shear strength = 30e6\nend\n"),
    "penalty 1e16": "subsection Interfaces\n set Normal stiffness = 1e16\n set Tangential stiffness = 1e16\nend\n",
    "10 x pulse": pulse.format(-12500),
    "100 x pulse": pulse.format(-125000),
    "wedges": "subsection Mesh\n set Cell type = wedge\nend\n",
    "one-point": one_point,
    "one-point, 100 x pulse": one_point + pulse.format(-125000),
    "aspect ratio 100": thin(0.05e-3, 5),
    "plies of 0.02 mm": thin(0.02e-3),
    "two threads": "subsection Time\n set Threads = 2\nend\n",
    "degree 2": "subsection Mesh\n set Polynomial degree = 2\nend\nsubsection Time\n set End time = 10e-6\nend\n",
    # To the pulse's end: the balance error peaks at 3 us and falls after (each of its
    # steps re-pairs some 190 crushed interface points, the slowest case by far).
    "degree 2, 100 x pulse": ("subsection Mesh\n set Polynomial degree = 2\nend\nsubsection Time\n"
                              " set End time = 5e-6\nend\n" + pulse.format(-125000)),
}
dcb = os.path.join(source, "prm", "verification", "dcb_a.prm")
coarse = "subsection Mesh\n set Cells in x = 50\nend\n"
fast = "expr(t / 8e-5)"
degree_one = ("subsection Mesh\n set Polynomial degree = 1\n set Cells in x = 100\n set Cells per ply thickness = 2\nend\n"
              "subsection Time\n set End time = 2.5e-3\nend\n")
dcb_cases = {
    "DCB, 100 x the opening rate": (coarse + "subsection Time\n set End time = 8e-5\nend\n" +
                                    "".join(f"subsection Boundary condition {k}\n set Time function = {fast}\nend\n"
                                            for k in (3, 4))),
    "DCB, penalty 1e16": (coarse + "subsection Interfaces\n set Normal stiffness = 1e16\n set Tangential stiffness = 1e16\n"
                          "end\nsubsection Time\n set End time = 2.5e-4\nend\n"),
    "DCB, safety 1.0": coarse + "subsection Time\n set Safety factor = 1.0\n set End time = 2.5e-3\nend\n",
    "DCB, degree 1": degree_one,
    "DCB, one-point": degree_one + "subsection Mesh\n set Integration = reduced\nend\n",
}
cases = {name: (scene, extra) for name, extra in cases.items()}
cases.update({name: (dcb, extra) for name, extra in dcb_cases.items()})
rows = []


def launch(name, base, extra):
    return start_included(plydem, base, work, name.replace(" ", "_").replace(",", ""),
                          extra + "subsection Output\n set Write VTU = false\nend\n",
                          threads=2 if name == "two threads" else 1)


def judge(name, d, p):
    _, err = p.communicate()
    s = json.load(open(os.path.join(d, "summary.json"))) if os.path.exists(os.path.join(d, "summary.json")) else {}
    balance = s.get("max_balance_error", float("nan"))
    if p.returncode == 0:
        # Above 0.5 % the run must have said so: the balance watch's report of the growth
        # in summary.json, and past 1 % the warning (since crushed faces' points are
        # released, doc/theory.md §4b, the 100 x pulses on one-point and degree-2 cells
        # complete at 0.5-1.3 % instead of stopping: a known defect, doc/verification.md).
        reported = "report" in s.get("balance_growth", {}) and (balance <= 0.01 or s.get("balance_warning"))
        ok = s.get("status") == "completed" and (balance <= 0.005 or reported)
        what = f"completed, balance {100 * balance:.3g} %" + (", reported by the run" if balance > 0.005 and reported else "")
    else:
        # --quiet: the failure's message is the summary's.
        msg = " ".join((s.get("message", "") or err).split())
        ok = p.returncode == 3 and s.get("status") == "numerical_failure" and "step" in msg and " at " in msg
        what = f"exit {p.returncode}: {msg[:150]}"
    check(ok, f"{name}: {what}")
    rows.append((name, p.returncode, s.get("steps"), what))


# Two runs at a time on the two cores, the next started as one ends (the two-thread case
# alone); the longest first, so that no long run is left alone at the end.
longest = ["degree 2, 100 x pulse", "100 x pulse", "DCB, penalty 1e16", "DCB, safety 1.0"]
names = longest + [n for n in cases if n not in longest and n != "two threads"]
active = []
for name in names:
    if len(active) == 2:
        # Whichever ends first frees its core.
        while all(dp[1].poll() is None for _, dp in active):
            time.sleep(0.05)
        done = next(a for a in active if a[1][1].poll() is not None)
        active.remove(done)
        judge(done[0], *done[1])
    active.append((name, launch(name, *cases[name])))
for n, dp in active:
    judge(n, *dp)
judge("two threads", *launch("two threads", *cases["two threads"]))
print("| case | exit | steps | outcome |\n|---|---|---|---|")
for r in rows:
    print(f"| {r[0]} | {r[1]} | {r[2]} | {r[3]} |")
sys.exit(check.finish())
