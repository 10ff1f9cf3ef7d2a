#!/usr/bin/env python3
"""Runs a scene over a grid of settings and reports the speed-accuracy trade.

    scripts/sweep.py SCENE.prm --vary "Mesh/Cells in x=10,20,40" \\
        [--vary "Mesh/Integration=full,reduced" ...] --measure QUANTITY \\
        [--reference auto|K|value=X] [--tolerance 0.01] [--jobs N] [--threads T] \\
        [--out DIR] [--plydem build/plydem]

Every combination of the --vary values is one run of plydem on a scene that includes
SCENE.prm and sets the entries (a section path with '/', e.g. "Load 1/Force"; values that
hold commas are separated by ';': "Load 1/Force=0, 0, -250; 0, 0, -500"), its output in
DIR/run_K (VTU frames off). QUANTITY, from each run's history.csv or summary.json:

    peak:COLUMN       largest |value| of a history column
    max:COLUMN        largest value        min:COLUMN   smallest value
    final:COLUMN      the last row's value
    at:COLUMN@TIME    the value at TIME (s), interpolated between rows
    summary:KEY[.KEY] a number in summary.json (e.g. summary:projected_delamination_area)

The reference is the run that did the most work (cells x steps; --reference auto), run K
(--reference K, counted from 0 in the table's order), or a known value (value=X, e.g.
an analytic one). Writes DIR/sweep.csv, DIR/sweep.md and, with matplotlib,
DIR/pareto.png (error against wall time); prints the table, the Pareto front (runs no
other run beats in both error and wall time) and the recommendation: the cheapest run
within --tolerance (relative) of the reference.

Exit status: 0, 2 for bad arguments or a quantity no run has (nothing run or written
beyond the runs already made), 3 if every run failed.
"""
import argparse
import bisect
import csv
import itertools
import json
import math
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor


class UsageError(Exception):
    pass


def parse_vary(text):
    """'Section/Sub/Entry=v1,v2' -> (['Section', 'Sub'], 'Entry', ['v1', 'v2'])."""
    if "=" not in text:
        raise UsageError(f"--vary '{text}': expected 'Section/Entry=value1,value2,...'")
    path, values = text.split("=", 1)
    parts = [p.strip() for p in path.split("/")]
    # Values that hold commas themselves (a vector) are separated by ';'.
    values = [v.strip() for v in values.split(";" if ";" in values else ",")]
    if len(parts) < 2 or not all(parts):
        raise UsageError(f"--vary '{text}': '{path}' is not 'Section/Entry' (a section path, then the entry)")
    if not values or not all(values):
        raise UsageError(f"--vary '{text}': an empty value; give values separated by commas")
    for v in values:
        if "\n" in v or "#" in v:
            raise UsageError(f"--vary '{text}': the value '{v}' holds a newline or '#'")
    return parts[:-1], parts[-1], values


def parse_measure(text):
    kinds = ("peak", "max", "min", "final", "at", "summary")
    kind, _, what = text.partition(":")
    if kind not in kinds or not what:
        raise UsageError(f"--measure '{text}': expected one of {', '.join(k + ':...' for k in kinds)}")
    if kind == "at":
        column, sep, t = what.rpartition("@")
        try:
            time = float(t)
        except ValueError:
            time = math.nan
        if not sep or not column or not math.isfinite(time):
            raise UsageError(f"--measure '{text}': expected at:COLUMN@TIME with TIME in seconds")
        return kind, (column, time)
    return kind, what


def overrides(settings):
    """The scene text that sets each (sections, entry, value)."""
    text = ""
    for sections, entry, value in settings:
        text += "".join(f"subsection {s}\n" for s in sections)
        text += f"  set {entry} = {value}\n" + "end\n" * len(sections)
    return text


def measure(kind, what, d):
    """The quantity of the run in directory d; raises KeyError naming what is missing."""
    if kind == "summary":
        value = json.load(open(os.path.join(d, "summary.json")))
        for key in what.split("."):
            if isinstance(value, list) and key.isdigit() and int(key) < len(value):
                value = value[int(key)]
            elif isinstance(value, dict) and key in value:
                value = value[key]
            else:
                raise KeyError(f"summary.json has no '{what}'")
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise KeyError(f"summary.json's '{what}' is {json.dumps(value)[:80]}, not a number; "
                           "allowed: an entry that holds a number")
        return float(value)
    rows = list(csv.DictReader(open(os.path.join(d, "history.csv"))))
    column = what[0] if kind == "at" else what
    if not rows or column not in rows[0]:
        columns = ", ".join(rows[0].keys()) if rows else "none"
        raise KeyError(f"history.csv has no column '{column}' (columns: {columns})")
    values = [float(r[column]) for r in rows]
    if kind == "peak":
        return max(abs(v) for v in values)
    if kind == "max":
        return max(values)
    if kind == "min":
        return min(values)
    if kind == "final":
        return values[-1]
    t = [float(r["time"]) for r in rows]
    time = what[1]
    if not t[0] <= time <= t[-1]:
        raise KeyError(f"the run's history spans {t[0]:g} to {t[-1]:g} s, not {time:g} s")
    i = min(max(bisect.bisect_left(t, time), 1), len(t) - 1)
    w = (time - t[i - 1]) / (t[i] - t[i - 1]) if t[i] > t[i - 1] else 0.0
    return values[i - 1] * (1 - w) + values[i] * w


def run_one(args, k, settings):
    d = os.path.join(args.out, f"run_{k}")
    os.makedirs(d, exist_ok=True)
    prm = os.path.join(d, "scene.prm")
    with open(prm, "w") as f:
        f.write(f"include {os.path.abspath(args.scene)}\n" + overrides(settings) +
                f"subsection Output\n  set Directory = {d}\n  set Write VTU = false\nend\n")
    # The generated scene lies in the run's directory: the user's scene (and what it
    # includes from its own directory) is allowed to it by --include-dir.
    p = subprocess.run([args.plydem, "--quiet", "--threads", str(args.threads), "--include-dir",
                        os.path.dirname(os.path.abspath(args.scene)), prm],
                       capture_output=True, text=True)
    result = {"run": k, "settings": settings, "exit": p.returncode, "dir": d,
              "message": " ".join(p.stderr.split())[:400]}
    if p.returncode == 0:
        s = json.load(open(os.path.join(d, "summary.json")))
        result.update(wall=s["wall_seconds"], cells=s["cells"], steps=s["steps"],
                      balance=s.get("max_balance_error", 0.0))
    return result


def pareto(results):
    """Runs that no other run beats in both error and wall time."""
    front = []
    for r in results:
        if not any(o is not r and o["error"] <= r["error"] and o["wall"] <= r["wall"] and
                   (o["error"] < r["error"] or o["wall"] < r["wall"]) for o in results):
            front.append(r)
    return sorted(front, key=lambda r: r["wall"])


def plot(results, front, path, title):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return False
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.scatter([r["wall"] for r in results], [max(r["error"], 1e-16) for r in results], c="grey")
    ax.plot([r["wall"] for r in front], [max(r["error"], 1e-16) for r in front], "o-", c="C3", label="Pareto front")
    for r in results:
        ax.annotate(str(r["run"]), (r["wall"], max(r["error"], 1e-16)), fontsize=8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time (s)")
    ax.set_ylabel("relative error against the reference")
    ax.set_title(title, fontsize=9)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path + ".tmp.png", dpi=120)
    os.replace(path + ".tmp.png", path)
    return True


def write_atomic(path, text):
    with open(path + ".tmp", "w") as f:
        f.write(text)
    os.replace(path + ".tmp", path)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene")
    ap.add_argument("--vary", action="append", required=True)
    ap.add_argument("--measure", required=True)
    ap.add_argument("--reference", default="auto")
    ap.add_argument("--tolerance", type=float, default=0.01)
    ap.add_argument("--jobs", type=int, default=0)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--out", default="sweep")
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--plydem", default=os.path.join(os.path.dirname(here), "build", "plydem"))
    args = ap.parse_args(argv)
    try:
        if not os.path.isfile(args.scene):
            raise UsageError(f"scene '{args.scene}': no such file")
        if not (os.path.isfile(args.plydem) and os.access(args.plydem, os.X_OK)):
            raise UsageError(f"--plydem '{args.plydem}': not an executable (build plydem first)")
        grid = [parse_vary(v) for v in args.vary]
        kind, what = parse_measure(args.measure)
        if not (args.tolerance > 0 and math.isfinite(args.tolerance)):
            raise UsageError(f"--tolerance {args.tolerance}: allowed: a fraction > 0")
        if args.threads < 1:
            raise UsageError(f"--threads {args.threads}: allowed: 1 or more")
        if args.jobs < 0:
            raise UsageError(f"--jobs {args.jobs}: allowed: 0 (the cores over --threads) or more")
        reference_value = None
        if args.reference.startswith("value="):
            try:
                reference_value = float(args.reference[6:])
            except ValueError:
                reference_value = math.nan
            if not math.isfinite(reference_value):
                raise UsageError(f"--reference '{args.reference}': value=X needs a finite number")
        elif args.reference != "auto" and not args.reference.isdigit():
            raise UsageError(f"--reference '{args.reference}': allowed: auto, a run number, value=X")
        combos = list(itertools.product(*[[(s, e, v) for v in values] for s, e, values in grid]))
        if args.reference.isdigit() and int(args.reference) >= len(combos):
            raise UsageError(f"--reference {args.reference}: the sweep has runs 0 to {len(combos) - 1}")
        os.makedirs(args.out, exist_ok=True)
        if not os.access(args.out, os.W_OK):
            raise UsageError(f"--out '{args.out}': not writable")
    except (UsageError, OSError) as e:
        print(f"sweep: {e}", file=sys.stderr)
        return 2

    jobs = args.jobs or max(1, (os.cpu_count() or 1) // args.threads)
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        results = list(pool.map(lambda kc: run_one(args, *kc), enumerate(combos)))
    ok = [r for r in results if r["exit"] == 0]
    for r in results:
        if r["exit"] != 0:
            print(f"sweep: run {r['run']} failed (exit {r['exit']}): {r['message']}", file=sys.stderr)
    if not ok:
        print("sweep: every run failed", file=sys.stderr)
        return 3
    try:
        for r in ok:
            r["value"] = measure(kind, what, r["dir"])
    except KeyError as e:
        print(f"sweep: --measure '{args.measure}': {e.args[0]}", file=sys.stderr)
        return 2

    if reference_value is not None:
        ref, ref_name = reference_value, f"the given value {reference_value:g}"
    else:
        if args.reference.isdigit():
            chosen = results[int(args.reference)]
            if chosen["exit"] != 0:
                print(f"sweep: the reference run {chosen['run']} failed", file=sys.stderr)
                return 3
        else:
            work = max(r["cells"] * r["steps"] for r in ok)
            tied = [r for r in ok if r["cells"] * r["steps"] == work]
            chosen = tied[0]
        ref, ref_name = chosen["value"], f"run {chosen['run']} ({chosen['value']:.6g})"
        if args.reference == "auto":
            ref_name += ", the most work (cells x steps)"
            if len(tied) > 1:
                ref_name += (f"; runs {', '.join(str(r['run']) for r in tied)} did as much: the first is "
                             "taken, give --reference to choose")
    for r in ok:
        r["error"] = abs(r["value"] - ref) / abs(ref) if ref != 0 else abs(r["value"])
    front = pareto(ok)
    fine = [r for r in ok if r["error"] <= args.tolerance]
    best = min(fine, key=lambda r: r["wall"]) if fine else None

    names = ["/".join(s + [e]) for s, e, _ in grid]
    lines = ["| run | " + " | ".join(names) + f" | {args.measure} | error | wall time (s) | cells | steps | balance |",
             "|---|" + "---|" * len(names) + "---|---|---|---|---|---|"]
    rows = []
    for r in results:
        vals = [v for _, _, v in r["settings"]]
        if r["exit"] == 0:
            mark = " (front)" if r in front else ""
            lines.append(f"| {r['run']}{mark} | " + " | ".join(vals) +
                         f" | {r['value']:.6g} | {100 * r['error']:.3g} % | {r['wall']:.2f} | {r['cells']} | "
                         f"{r['steps']} | {100 * r['balance']:.2g} % |")
            rows.append([r["run"], *vals, r["value"], r["error"], r["wall"], r["cells"], r["steps"], r["balance"], ""])
        else:
            lines.append(f"| {r['run']} | " + " | ".join(vals) + f" | failed (exit {r['exit']}) | | | | | |")
            rows.append([r["run"], *vals, "", "", "", "", "", "", r["message"]])
    summary = [f"Reference: {ref_name}.",
               "Pareto front (error against wall time): " + ", ".join(f"run {r['run']}" for r in front) + "."]
    if best:
        setting = ", ".join(f"{'/'.join(s + [e])} = {v}" for s, e, v in best["settings"])
        summary.append(f"Recommendation: {setting} (run {best['run']}): within {100 * best['error']:.3g} % of the "
                       f"reference in {best['wall']:.2f} s, the cheapest run within {100 * args.tolerance:g} %.")
    else:
        summary.append(f"Recommendation: none of the runs is within {100 * args.tolerance:g} % of the reference; "
                       "refine further.")
    text = "\n".join(lines + [""] + summary) + "\n"
    print(text, end="")
    buf = [["run", *names, "value", "error", "wall_seconds", "cells", "steps", "max_balance_error", "failure"]] + rows
    write_atomic(os.path.join(args.out, "sweep.csv"),
                 "".join(",".join(f'"{c}"' if isinstance(c, str) and "," in c else str(c) for c in row) + "\n"
                         for row in buf))
    write_atomic(os.path.join(args.out, "sweep.md"), text)
    if not plot(ok, front, os.path.join(args.out, "pareto.png"), f"{os.path.basename(args.scene)}: {args.measure}"):
        print("sweep: matplotlib not available: no pareto.png", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
