#!/usr/bin/env python3
"""How fast a driven delamination test may be loaded before inertia moves what it
reads: the study behind `--check`'s loading-rate warning (doc/theory.md §13,
doc/performance.md "The loading rate").

Cases, each run at several loading rates, every other entry as shipped:
- ENF (prm/verification/enf.prm): its smooth ramp t/T - sin(2 pi t/T)/(2 pi) over
  T = 2, 4, 8 (the scene) and 16 ms;
- DCB-A (prm/verification/dcb_a.prm): its opening at 0.645 m/s per arm, started at once
  (t0 = 0) or by a quadratic start over t0 = 0.1, 0.2, 0.5 (the scene) and 1 ms;
- the first 6.1 beam (prm/paper/beam_6_1_a.prm), undamped, pressed by the scene's ramp
  over T = 2, 4, 8 (the scene) and 16 ms: the stiffness from 10 to 30 % of its largest
  load (a case outside those the warning was set on).
For each run: the lag `--check` reports for its loading, the peak load
(tests/fracture_tools.py onset_peak) and the stiffness of the elastic branch (a least-
squares line through the samples between 30 and 60 % of the peak), each against the
slowest run of its case.
usage: bench/loading_rate_study.py [--plydem build/plydem] [--jobs 2] [--out DIR]
Writes DIR/loading_rate.csv and prints the table (about 30 minutes on two cores)."""
import argparse
import csv
import os
import re
import subprocess
import sys
import tempfile

top = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(top, "tests"))
from fracture_tools import onset_peak  # noqa: E402


def enf_scene(T):
    """The ENF loaded over @p T seconds."""
    text = open(os.path.join(top, "prm", "verification", "enf.prm")).read()
    text = re.sub(r"set Time function = expr\(t < 8e-3 \? t / 8e-3 - sin\(2 \* pi \* t / 8e-3\) / \(2 \* pi\) : 1\)",
                  f"set Time function = expr(t < {T:g} ? t / {T:g} - sin(2 * pi * t / {T:g}) / (2 * pi) : 1)", text)
    text = text.replace("set End time = 8e-3", f"set End time = {T:g}")
    return f"ENF T={1e3 * T:g}ms", text, "enf", T


def dcb_scene(t0):
    """DCB-A with its opening started over @p t0 seconds (0: at once)."""
    text = open(os.path.join(top, "prm", "verification", "dcb_a.prm")).read()
    old = "expr((t < 5e-4 ? t * t / 1e-3 : t - 2.5e-4) / 7.75e-3)"
    assert old in text
    new = (f"expr((t < {t0:g} ? t * t / {2 * t0:g} : t - {t0 / 2:g}) / 7.75e-3)" if t0 > 0
           else "expr(t / 7.75e-3)")
    end = 7.75e-3 + t0 / 2
    text = text.replace(old, new).replace("set End time = 8e-3", f"set End time = {end:g}")
    return f"DCB-A t0={1e3 * t0:g}ms", text, "dcb", t0


def beam_scene(T):
    """The first 6.1 beam (prm/paper/beam_6_1_a.prm) pressed over @p T seconds to
    10 mm, undamped (the scene damps its first mode critically, which would hide what
    the lag predicts): a case outside the range the warning was set on."""
    text = open(os.path.join(top, "prm", "paper", "beam_6_1_a.prm")).read()
    old = "expr(t < 8e-3 ? t / 8e-3 - sin(2 * pi * t / 8e-3) / (2 * pi) : 1)"
    assert old in text
    text = text.replace(old, f"expr(t < {T:g} ? t / {T:g} - sin(2 * pi * t / {T:g}) / (2 * pi) : 1)")
    text = text.replace("set End time = 8e-3", f"set End time = {T:g}").replace("set Damping = 4000", "set Damping = 0")
    return f"beam 6.1a T={1e3 * T:g}ms", text, "beam", T


def runs():
    return ([enf_scene(T) for T in (16e-3, 8e-3, 4e-3, 2e-3)] + [dcb_scene(t0) for t0 in (1e-3, 5e-4, 2e-4, 1e-4, 0)]
            + [beam_scene(T) for T in (16e-3, 8e-3, 4e-3, 2e-3)])


def lag_of(plydem, scene):
    """The largest lag --check reports for @p scene's driven loadings, as a fraction."""
    out = subprocess.run([plydem, "--check", scene], capture_output=True, text=True).stdout
    lags = [float(m) / 100 for m in re.findall(r"lags the prescribed history by ([0-9.e+-]+) %", out)]
    return max(lags) if lags else float("nan")


def measures(d, kind):
    rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(open(os.path.join(d, "history.csv")))]
    t = [r["time"] for r in rows]
    if kind == "enf":
        load = [-r["bc3_reaction_z"] for r in rows]
        disp = [-r["load_uz"] for r in rows]
        crack = [1e3 * r["interface1_debonded_area"] / 0.0254 for r in rows]
    elif kind == "dcb":
        load = [r["bc3_reaction_z"] for r in rows]
        disp = [r["top_uz"] - r["bottom_uz"] for r in rows]
        crack = [1e3 * r["interface1_debonded_area"] / 0.02 for r in rows]
    else:
        # The beam: its stiffness up to the first damage; "peak" is the largest load.
        load = [-r["bc4_reaction_z"] for r in rows]
        disp = [-r["load_line_uz"] for r in rows]
        at = len(rows) - 1
        peak = max(load)
        pts = [(disp[i], load[i]) for i in range(at) if 0.1 * peak < load[i] < 0.3 * peak]
        return peak, slope_of(pts)
    peak, at = onset_peak(t, load, crack, 0.5)
    pts = [(disp[i], load[i]) for i in range(at) if 0.3 * peak < load[i] < 0.6 * peak]
    return peak, slope_of(pts)


def slope_of(pts):
    """The least-squares slope through @p pts (NaN for fewer than two)."""
    n = len(pts)
    if n < 2:
        return float("nan")
    mx, my = sum(p[0] for p in pts) / n, sum(p[1] for p in pts) / n
    return sum((p[0] - mx) * (p[1] - my) for p in pts) / sum((p[0] - mx) ** 2 for p in pts)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--plydem", default=os.path.join(top, "build", "plydem"))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default=os.path.join(top, "bench", "results"))
    ap.add_argument("--only", default="", help="a regular expression: only the runs whose label it matches; "
                    "the others are read from the existing loading_rate.csv")
    args = ap.parse_args()
    csv_path = os.path.join(args.out, "loading_rate.csv")
    kept = {}
    if args.only and os.path.exists(csv_path):
        for r in csv.DictReader(open(csv_path)):
            kept[r["label"]] = dict(label=r["label"], case=r["case"], lag=float(r["lag"]), rc=int(r["rc"]),
                                   peak_N=float(r["peak_N"]), stiffness_N_per_m=float(r["stiffness_N_per_m"]))
    plydem = os.path.abspath(args.plydem)
    table = []
    with tempfile.TemporaryDirectory() as work:
        procs = []
        for i, (label, text, kind, x) in enumerate(runs()):
            if args.only and not re.search(args.only, label):
                if label in kept:
                    table.append(kept[label])
                continue
            d = os.path.join(work, f"run{i}")
            os.makedirs(d)
            scene = os.path.join(d, "scene.prm")
            open(scene, "w").write(text + f"subsection Time\n set Threads = 1\nend\nsubsection Output\n"
                                   f" set Directory = {d}\n set Write VTU = false\nend\n")
            procs.append((label, kind, d, scene))
        pending, active = list(procs), []
        while pending or active:
            while pending and len(active) < args.jobs:
                label, kind, d, scene = pending.pop(0)
                active.append((subprocess.Popen([plydem, "--quiet", scene], stdout=subprocess.DEVNULL),
                               label, kind, d, scene))
            p, label, kind, d, scene = active.pop(0)
            rc = p.wait()
            peak, slope = measures(d, kind) if rc == 0 else (float("nan"), float("nan"))
            table.append(dict(label=label, case=kind, lag=lag_of(plydem, scene), rc=rc, peak_N=peak,
                              stiffness_N_per_m=slope))
            print(table[-1], flush=True)
    order = [r[0] for r in runs()]
    table.sort(key=lambda r: order.index(r["label"]))
    for kind in ("enf", "dcb", "beam"):
        rows = [r for r in table if r["case"] == kind]
        ref = rows[0]
        for r in rows:
            r["peak_change"] = r["peak_N"] / ref["peak_N"] - 1
            r["stiffness_change"] = r["stiffness_N_per_m"] / ref["stiffness_N_per_m"] - 1
    os.makedirs(args.out, exist_ok=True)
    with open(csv_path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(table[0].keys()))
        w.writeheader()
        w.writerows(table)
    print("| run | lag | peak (N) | peak against the slowest | stiffness against the slowest |")
    print("|---|---|---|---|---|")
    for r in table:
        print(f"| {r['label']} | {100 * r['lag']:.2f} % | {r['peak_N']:.1f} | {100 * r['peak_change']:+.2f} % | "
              f"{100 * r['stiffness_change']:+.2f} % |")


if __name__ == "__main__":
    main()
