#!/usr/bin/env python3
"""Debonded plies that touch and part again (prm/verification/slapping_plies.prm; doc/
theory.md §4b "Contact of damaged and debonded faces", doc/verification.md): the energy
balance over the scene's full 1 ms, with the mid-plane debonded from the start and with a
pre-crack that spreads (Mi-Crisfield, friction 0.3), at the default released contact
fraction 1/8; and with the full contact penalty (fraction 1), whose error grows to about
0.9 % by 1 ms, the balance watch must name the growth and the interface.
The limit 0.05 % lies a factor of 20 from both sides: the default runs measure 0.003-0.01 %
over 1 ms, the full penalty 0.9 % (the pre-crack that spreads 0.18 % before the contact
penalty of damaged points followed their damage).
usage: slapping_plies.py PLYDEM SOURCE_DIR WORK_DIR"""
import json
import os
import subprocess
import sys

plydem, source, work = os.path.abspath(sys.argv[1]), sys.argv[2], sys.argv[3]
os.makedirs(work, exist_ok=True)
base = open(os.path.join(source, "prm", "verification", "slapping_plies.prm")).read()
failures = 0


def check(ok, what):
    global failures
    print(("PASS: " if ok else "FAIL: ") + what, flush=True)
    failures += 0 if ok else 1


def section(name, **entries):
    return f"subsection {name}\n" + "".join(f" set {k.replace('_', ' ')} = {v}\n" for k, v in entries.items()) + "end\n"


def run(name, extra):
    prm = os.path.join(work, name + ".prm")
    with open(prm, "w") as f:
        f.write(base + extra + section("Output", Directory=name, Write_VTU="false"))
    p = subprocess.run([plydem, "--threads", "1", prm], cwd=work, capture_output=True, text=True)
    check(p.returncode == 0, f"{name}: exit code {p.returncode} {p.stderr[-500:]}")
    return json.load(open(os.path.join(work, name, "summary.json"))), p.stdout


limit = 5e-4
spreading = section("Interfaces", Law="tied, mi-crisfield, tied", Friction_coefficient=0.3,
                    Initial_crack="x < 0.02 && y < 0.015")
for name, extra in {"debonded": "", "spreading_mi_crisfield": spreading}.items():
    s, log = run(name, extra)
    check(s["status"] == "completed" and s["max_balance_error"] < limit,
          f"{name}: largest energy balance error {100 * s['max_balance_error']:.4f} % over 1 ms "
          f"(limit {100 * limit} %)")
    check("balance_growth" not in s and "growing" not in log,
          f"{name}: the balance watch stays quiet")

# Ties with the kinematic contact of released points (doc/theory.md §4d): no penalty at
# the released faces at all, the claps dissipate (measured: 0.003 % with friction 0.3,
# and 1.1 J of the 13 J put in dissipated by the claps without friction); the same with
# the released springs alone measures 0.11 %.
ties = section("Interfaces", Intact_points="tie", Friction_coefficient=0.3)
s, log = run("ties_kinematic", ties)
check(s["status"] == "completed" and s["max_balance_error"] < limit,
      f"ties, kinematic released contact: largest energy balance error "
      f"{100 * s['max_balance_error']:.4f} % over 1 ms (limit {100 * limit} %)")
check(s["energies"]["released_contact"] > 0.01 * s["energies"]["external_work"]
      and s["energies"]["friction_work"] > 0,
      f"ties, kinematic released contact: the claps dissipate {s['energies']['released_contact']:.3g} J "
      f"and friction {s['energies']['friction_work']:.3g} J of {s['energies']['external_work']:.3g} J "
      "put in (at least 1 % and more than zero)")
s, log = run("ties_frictionless", section("Interfaces", Intact_points="tie", Friction_coefficient=0))
check(s["status"] == "completed" and s["max_balance_error"] < limit and s["energies"]["friction_work"] == 0,
      f"ties, kinematic released contact, no friction: largest energy balance error "
      f"{100 * s['max_balance_error']:.4f} % over 1 ms, no frictional work")

s, log = run("full_contact_penalty", section("Interfaces", Released_contact_fraction=1))
growth = s.get("balance_growth", {}).get("report", "")
check(s["max_balance_error"] > 0.005,
      f"full contact penalty: the error grows ({100 * s['max_balance_error']:.3f} % over 1 ms, "
      "more than 0.5 %)")
check("interface 2 (plies 2/3)" in growth and "growing" in log,
      f"full contact penalty: the watch names the growth and the interface: {growth[:300]}")
sys.exit(1 if failures else 0)
