#!/usr/bin/env python3
"""A drop-weight run against the engineering estimates confirmed by tests
(doc/theory.md §8g, doc/verification.md "The drop-weight coupon against Olsson and
Davies & Zhang"):

- Olsson's quasi-static large-mass model (Olsson, Compos. A 31 (2000) 879): the striker
  of mass M on the plate's static stiffness K_b in series with Hertz's contact,
  M x'' = -F, x = F / K_b + (F / k)^(2/3), k = 4/3 E* sqrt(R). K_b = D* / (beta a^2) of a
  rectangular plate of sides a <= b under a central load (Timoshenko & Woinowsky-Krieger
  1959; Roark, Table 11.4, cases 1b and 8b, nu = 0.3), D* Olsson's effective bending
  stiffness of the laminate. It holds while the plate is elastic (before the first
  delamination), its deflection small against its thickness and the striker much heavier
  than the plate.
- Davies & Zhang's delamination threshold P_c = pi sqrt(32 D* G_IIc / 9) (Davies & Olsson,
  Aeronaut. J. 108 (2004) 541): the load at which a delamination grows.

D*, P_c, E* and the striker come from `plydem --check SCENE`; the force, travel and
delaminated area from the run's history.csv.

usage: impact_estimates.py PLYDEM SCENE RUN_DIR [--support clamped|simple]
                           [--span A B] [--plot FILE]"""
import argparse
import csv
import math
import re
import subprocess
import sys

# Central deflection w = beta P a^2 / D of a rectangular plate (a the shorter side)
# against b / a, nu = 0.3: Roark Table 11.4 (alpha / (12 (1 - nu^2))), case 1b (simply
# supported) and case 8b (clamped).
BETA = {"simple": [(1.0, 0.01160), (1.2, 0.01353), (1.4, 0.01484), (1.6, 0.01570),
                   (1.8, 0.01620), (2.0, 0.01651)],
        "clamped": [(1.0, 0.00560), (1.2, 0.00647), (1.4, 0.00691), (1.6, 0.00712),
                    (1.8, 0.00720), (2.0, 0.00722)]}


def beta(support, ratio):
    table = BETA[support]
    if ratio >= table[-1][0]:
        return table[-1][1]
    for (r0, b0), (r1, b1) in zip(table, table[1:]):
        if r0 <= ratio <= r1:
            return b0 + (b1 - b0) * (ratio - r0) / (r1 - r0)
    raise ValueError(ratio)


def check_numbers(plydem, scene):
    out = subprocess.run([plydem, "--check", scene], capture_output=True, text=True).stdout
    number = r"([-+0-9.eE]+)"
    get = lambda pattern: float(re.search(pattern, out).group(1))
    return {"D*": get(r"effective D\* " + number),
            "P_c": get(r"Davies & Zhang delamination threshold " + number),
            "E3": get(r"isotropic, E3 " + number),
            "nu23": get(r"nu23 " + number),
            "mass": get(r"mass " + number + " kg"),
            "velocity": get(r"kg at " + number + " m/s"),
            "radius": get(r"hemisphere, radius " + number)}


def olsson(c, K_b, t_end, dt=1e-7):
    """Force history of the striker on the plate's stiffness and Hertz's contact in series
    (RK4 on the striker's travel x)."""
    k = 4.0 / 3.0 * c["E3"] / (1 - c["nu23"] ** 2) * math.sqrt(c["radius"])

    def force(x):
        # x = F / K_b + (F / k)^(2/3): bisection on F (monotonic).
        if x <= 0:
            return 0.0
        lo, hi = 0.0, K_b * x
        for _ in range(80):
            F = 0.5 * (lo + hi)
            if F / K_b + (F / k) ** (2.0 / 3.0) > x:
                hi = F
            else:
                lo = F
        return 0.5 * (lo + hi)

    M, x, v, t = c["mass"], 0.0, c["velocity"], 0.0
    out = [(0.0, 0.0, 0.0)]
    while t < t_end and x >= 0 and not (t > 0 and v < 0 and x <= 0):
        def rate(state):
            return (state[1], -force(state[0]) / M)
        s = (x, v)
        k1 = rate(s)
        k2 = rate((x + 0.5 * dt * k1[0], v + 0.5 * dt * k1[1]))
        k3 = rate((x + 0.5 * dt * k2[0], v + 0.5 * dt * k2[1]))
        k4 = rate((x + dt * k3[0], v + dt * k3[1]))
        x += dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        v += dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        t += dt
        out.append((t, force(x), x))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("plydem")
    ap.add_argument("scene")
    ap.add_argument("run")
    ap.add_argument("--support", default="clamped", choices=list(BETA))
    ap.add_argument("--span", nargs=2, type=float, default=[0.125, 0.075],
                    help="the opening of the fixture (m); ASTM D7136: 125 x 75 mm")
    ap.add_argument("--plot")
    a = ap.parse_args()
    c = check_numbers(a.plydem, a.scene)
    short, long_ = min(a.span), max(a.span)
    K_b = c["D*"] / (beta(a.support, long_ / short) * short ** 2)
    rows = list(csv.DictReader(open(a.run + "/history.csv")))
    t = [float(r["time"]) for r in rows]
    F = [float(r["impactor_force"]) for r in rows]
    area = [float(r["projected_delamination_area"]) for r in rows]
    first = next((i for i, A in enumerate(area) if A > 0), len(rows) - 1)
    est = olsson(c, K_b, t[first])
    print(f"D* {c['D*']:.4g} N m, plate stiffness K_b {K_b:.4g} N/m ({a.support}, "
          f"{1e3 * long_:.0f} x {1e3 * short:.0f} mm)")
    print("| t (ms) | force, run (kN) | force, Olsson (kN) | run / Olsson |")
    print("|---|---|---|---|")
    step = max(1, first // 8)
    for i in list(range(step, first + 1, step)):
        Fe = min(est, key=lambda e: abs(e[0] - t[i]))[1]
        print(f"| {1e3 * t[i]:.3f} | {1e-3 * F[i]:.3f} | {1e-3 * Fe:.3f} | "
              f"{F[i] / Fe if Fe > 0 else float('nan'):.3f} |")
    # Where the delamination starts and how fast it grows, against P_c.
    print(f"Davies & Zhang threshold P_c {1e-3 * c['P_c']:.3f} kN")
    for target in (1e-6, 20e-6, 100e-6):
        i = next((i for i, A in enumerate(area) if A >= target), None)
        if i is not None:
            print(f"projected delamination {1e6 * area[i]:.1f} mm^2 (first above "
                  f"{1e6 * target:g} mm^2) at t = {1e3 * t[i]:.3f} ms, force {1e-3 * F[i]:.3f} kN "
                  f"({F[i] / c['P_c']:.3f} P_c)")
    if a.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.plot([1e3 * x for x in t], [1e-3 * f for f in F], label="plydem")
        # The whole elastic pulse of both supports: what the plate would do undamaged.
        for support, style in (("simple", "--"), ("clamped", ":")):
            K = c["D*"] / (beta(support, long_ / short) * short ** 2)
            pulse = olsson(c, K, t[-1], dt=1e-6)
            ax.plot([1e3 * e[0] for e in pulse], [1e-3 * e[1] for e in pulse], style,
                    label=f"Olsson, quasi-static, elastic ({support} edges)")
        ax.axhline(1e-3 * c["P_c"], color="k", lw=0.8, ls="-.", label="Davies & Zhang P_c")
        ax.set_xlabel("time (ms)")
        ax.set_ylabel("contact force (kN)")
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(a.plot, dpi=120)


if __name__ == "__main__":
    sys.exit(main())
