#!/usr/bin/env python3
"""Runs a scene through the command line and checks what every run promises: exit 0,
status completed, the energy balance error below a limit, and the output files.
usage: run_scene_check.py PLYDEM SCENE.prm WORKDIR MAX_BALANCE"""
import json
import os
import subprocess
import sys

plydem, scene, work, limit = sys.argv[1], os.path.abspath(sys.argv[2]), sys.argv[3], float(sys.argv[4])
os.makedirs(work, exist_ok=True)
p = subprocess.run([plydem, scene], cwd=work, capture_output=True, text=True)
print(p.stdout[-3000:], p.stderr[-3000:])
failures = 0


def check(ok, what):
    global failures
    print(("PASS: " if ok else "FAIL: ") + what, flush=True)
    failures += 0 if ok else 1


check(p.returncode == 0, f"exit code {p.returncode}")
check("step " in p.stdout or "completed" in p.stdout, "progress and completion lines printed")
summaries = [os.path.join(r, f) for r, _, fs in os.walk(work) for f in fs if f == "summary.json"]
check(len(summaries) == 1, "one summary.json written")
if summaries:
    s = json.load(open(summaries[0]))
    out = os.path.dirname(summaries[0])
    check(s["status"] == "completed", "status completed")
    check(s["balance_error"] < limit and s["max_balance_error"] < limit,
          f"energy balance error {s['balance_error']:.3g} (max over the run {s['max_balance_error']:.3g}) < {limit}")
    for f in ["plies.pvd", "history.csv"]:
        check(os.path.exists(os.path.join(out, f)), f"{f} written")
print(f"{'OK' if failures == 0 else 'FAILED'}: {failures} check(s) failed")
sys.exit(1 if failures else 0)
