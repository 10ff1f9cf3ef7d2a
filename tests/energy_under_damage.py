#!/usr/bin/env python3
"""Energy conservation while the plies of the quick-start plate come apart under impact
(doc/theory.md §4b, doc/verification.md): prm/quickstart.prm with one change each (a
4 x and a 10 x pulse, both laws, friction 0, half the time step, Gauss interface points,
fracture energies of 1 and 2 J/m^2 with 1 MPa strengths, every interface tied) closes its
energy balance within 0.5 % of the largest energy over the whole run. Before the frame
forces, the exact release and friction records and the boundary tolerance of the
re-pairing, these runs ended 1.2-3.2 % out (0.015 % tied). A run that writes
balance_warning in summary.json must not raise it here.
usage: energy_under_damage.py PLYDEM SOURCE_DIR WORK_DIR"""
import json
import os
import subprocess
import sys

plydem, source, work = os.path.abspath(sys.argv[1]), sys.argv[2], sys.argv[3]
os.makedirs(work, exist_ok=True)
base = open(os.path.join(source, "prm", "quickstart.prm")).read()


def section(name, **entries):
    return f"subsection {name}\n" + "".join(f" set {k.replace('_', ' ')} = {v}\n" for k, v in entries.items()) + "end\n"


x4 = section("Load 1", Force="0, 0, -5000")
x10 = section("Load 1", Force="0, 0, -12500")
cases = {
    "pulse_4x": x4,
    "pulse_10x": x10,
    "pulse_4x_mi_crisfield": x4 + section("Interfaces", Law="mi-crisfield"),
    "pulse_10x_mi_crisfield": x10 + section("Interfaces", Law="mi-crisfield"),
    "pulse_10x_friction_0": x10 + section("Interfaces", Friction_coefficient=0),
    "pulse_10x_half_step": x10 + section("Time", Safety_factor=0.45),
    "pulse_10x_gauss": x10 + section("Interfaces", Quadrature="gauss"),
    "low_fracture_energy": section("Interfaces", Normal_strength="1e6", Shear_strength="1e6",
                                   Mode_I_fracture_energy=1, Mode_II_fracture_energy=2),
    "pulse_10x_tied": x10 + section("Interfaces", Law="tied"),
}
failures = 0


def check(ok, what):
    global failures
    print(("PASS: " if ok else "FAIL: ") + what, flush=True)
    failures += 0 if ok else 1


limit = 0.005
for name, extra in cases.items():
    prm = os.path.join(work, name + ".prm")
    with open(prm, "w") as f:
        f.write(base + extra + section("Output", Directory=name, Write_VTU="false"))
    p = subprocess.run([plydem, "--quiet", "--threads", "1", prm], cwd=work, capture_output=True, text=True)
    check(p.returncode == 0, f"{name}: exit code {p.returncode} {p.stderr[-500:]}")
    s = json.load(open(os.path.join(work, name, "summary.json")))
    e = s["energies"]
    check(s["status"] == "completed" and s["max_balance_error"] < limit,
          f"{name}: energy balance error {100 * s['balance_error']:.3f} % at the end, "
          f"{100 * s['max_balance_error']:.3f} % over the run (limit {100 * limit} %); "
          f"external work {e.get('external_work', float('nan')):.4g} J, fracture "
          f"{e.get('fracture_energy', float('nan')):.4g} J, friction {e.get('friction_work', float('nan')):.4g} J")
    if "balance_warning" in s:
        check(s["balance_warning"] is False, f"{name}: no balance warning")
print(f"{'OK' if failures == 0 else 'FAILED'}: {failures} check(s) failed")
sys.exit(1 if failures else 0)
