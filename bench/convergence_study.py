#!/usr/bin/env python3
"""Convergence study of the delamination benchmarks: how the cohesive zone's resolution,
the element degree, the interface quadrature, the penalty stiffness and the loading rate
move the double cantilever beam's peak load and growth branch away from corrected beam
theory and LEFM, for three carbon/epoxy and carbon/PEEK materials, and the ENF.

Cases (doc/benchmarks.md, doc/performance.md "Convergence of the delamination benchmarks"):
- DCB-A: T300/977-2, Alfano & Crisfield (2001), G_Ic 280 J/m^2, published strength 57 MPa;
- DCB-B: AS4/PEEK, Camanho et al. (2003), G_Ic 969 J/m^2, published strength 80 MPa;
- DCB-C: a carbon/epoxy with E11 139.4 GPa, E22 = E33 10.16 GPa, G12 = G13 4.6 GPa,
  G23 3.54 GPa, nu12 0.30, nu23 0.436, arms of 1.5 mm, b 25 mm, length 150 mm, a0 30 mm,
  G_Ic 170 J/m^2 (no published strength: Turon's rule sets it);
- ENF: prm/verification/enf.prm (AS4/PEEK, mode II).
Each run's strength is set from the zone-to-cell ratio R = l_cz / h with
l_cz = E22 G_c / tau0^2 (Turon et al. 2007, M = 1) and h the cell length along the crack.

Output per run: the peak (tests/fracture_tools.py onset_peak: running median before the
crack first grows) against corrected
beam theory, the growth branch's least-squares amplitude against LEFM, the ringing
(RMS of P / P_LEFM - 1 over the branch's samples), the largest kinetic/strain ratio while the
crack grows, the energy released per new crack area against G_c, steps and wall time.
usage: bench/convergence_study.py [--plydem build/plydem] [--jobs 2] [--only REGEX]
                                  [--out DIR]   (about an hour on two cores)
Writes DIR/convergence.csv (default bench/results/); --report then writes convergence.md and
convergence.png from it, --evidence FILE the advisor's table (source/driver/advisor_evidence.inc)."""
import argparse
import csv
import json
import math
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

top = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(top, "tests"))
from fracture_tools import dcb_text, onset_peak, williams_chi  # noqa: E402

# Beam data: SI. mat: the scene's material; E33 for the penalty's alpha.
MATERIALS = {
    "A": dict(E11=135.3e9, E22=9.0e9, E33=9.0e9, G13=5.2e9, b=0.020, h=1.5e-3, a0=0.030, L=0.100,
              G=280.0, G2=560.0, tau_pub=57e6, law="mi-crisfield", mat="T300/977-2"),
    "B": dict(E11=122.7e9, E22=10.1e9, E33=10.1e9, G13=5.5e9, b=0.0254, h=1.56e-3, a0=0.0329, L=0.102,
              G=969.0, G2=1719.0, tau_pub=80e6, law="mi-crisfield", mat="AS4/PEEK"),
    "C": dict(E11=139.4e9, E22=10.16e9, E33=10.16e9, G13=4.6e9, b=0.025, h=1.5e-3, a0=0.030, L=0.150,
              G=170.0, G2=340.0, tau_pub=None, law="mi-crisfield", mat="C"),
}
USER_C = """subsection User material
 set Name = C
 set E1 = 139.4e9
 set E2 = 10.16e9
 set E3 = 10.16e9
 set G12 = 4.6e9
 set G13 = 4.6e9
 set G23 = 3.54e9
 set nu12 = 0.30
 set nu13 = 0.30
 set nu23 = 0.436
 set Density = 1600
end
"""


def beam(m):
    """Corrected beam theory of the DCB (doc/benchmarks.md): per-arm EI, a + chi h, the
    peak and its opening, LEFM's amplitude c of P = c / sqrt(delta)."""
    EI = m["E11"] * m["b"] * m["h"] ** 3 / 12
    a = m["a0"] + williams_chi(m["E11"], m["E22"], m["G13"]) * m["h"]
    P = math.sqrt(m["b"] * m["G"] * EI) / a
    return dict(EI=EI, a=a, P=P, delta=2 * P * a**3 / (3 * EI),
                c=math.sqrt((2 / 3) * (m["b"] * m["G"]) ** 1.5 * math.sqrt(EI)))


def dcb_scene(case, h_cell, R, degree=2, quadrature="nodal", integration="full", alpha=None,
              K=1e14, v=0.65, mass_step=0):
    """A DCB of material @p case: cells of length @p h_cell, strength from R; opened at
    @p v per arm after a smooth start of 0.5 ms, to 2.2 x the beam-theory peak opening."""
    m = MATERIALS[case]
    tau = math.sqrt(m["E22"] * m["G"] / (R * h_cell))
    if alpha is not None:
        K = alpha * m["E33"] / m["h"]
    bt = beam(m)
    t0 = 5e-4
    end = (1.1 * bt["delta"] + 1.5e-3) / v + t0 / 2
    h = m["h"]
    cells = round(m["L"] / h_cell)
    text = (USER_C if case == "C" else "") + dcb_text(
        m["L"], m["b"], h, m["a0"], cells, m["mat"], m["law"], tau, m["G"], m["G2"], K, quadrature, v, end,
        degree, integration, t0, f" set Mass scaling step = {mass_step:g}\n set Maximum added mass = 1000\n")
    label = f"DCB-{case} h={1e3 * h_cell:g}mm R={R:g} p{degree}{'r' if integration == 'reduced' else ''} " \
            f"{quadrature} K={K:.2g} v={v:g}" + (f" mass step={mass_step:g}" if mass_step else "")
    info = dict(case=f"DCB-{case}", cell_mm=1e3 * h_cell, R=R, degree=degree, integration=integration,
                quadrature=quadrature, tau_MPa=tau / 1e6, K=K, alpha=K * h / m["E33"], v=v,
                zone_mm=1e3 * R * h_cell, mass_step=mass_step)
    return label, text, info


def growth_measures(rows, grow, load, target, m, G):
    """On the growth rows @p grow: the least-squares amplitude of @p load against
    @p target (the LEFM load of each row), the ringing (RMS of load / target - 1), the
    largest kinetic/strain ratio, the energy per new crack area against @p G."""
    if len(grow) < 10:
        return {}
    fit = sum(load[i] * target[i] for i in grow) / sum(target[i] ** 2 for i in grow)
    rms = math.sqrt(sum((load[i] / target[i] - 1) ** 2 for i in grow) / len(grow))
    i0, i1 = grow[0], grow[-1]
    dA = rows[i1]["interface1_debonded_area"] - rows[i0]["interface1_debonded_area"]
    dG = rows[i1]["interface1_fracture_energy"] - rows[i0]["interface1_fracture_energy"]
    return dict(growth_err=fit - 1, ringing=rms,
                kinetic=max(rows[i]["kinetic"] / max(rows[i]["strain"], 1e-30) for i in grow),
                G_err=(dG / dA) / G - 1 if dA > 0 else float("nan"))


def dcb_measures(rows, case):
    """Peak (fracture_tools.onset_peak) against corrected beam theory; on the growth
    branch (1 mm of opening beyond the peak to the end) the load against LEFM."""
    m = MATERIALS[case[-1]]
    bt = beam(m)
    time_ = [r["time"] for r in rows]
    delta = [r["top_uz"] - r["bottom_uz"] for r in rows]
    load = [r["bc3_reaction_z"] for r in rows]
    crack = [r["interface1_debonded_area"] / m["b"] for r in rows]
    peak, at = onset_peak(time_, load, crack, 0.5e-3)
    grow = [i for i, d in enumerate(delta) if d > delta[at] + 1e-3 and i < len(rows) - 10]
    target = [bt["c"] / math.sqrt(max(d, 1e-12)) for d in delta]
    return dict(peak_N=peak, peak_err=peak / bt["P"] - 1, **growth_measures(rows, grow, load, target, m, m["G"]))


ENF = dict(E11=122.7e9, E22=10.1e9, G13=5.5e9, b=0.0254, h=1.56e-3, L=0.05, a0=0.04, G=1719.0)


def enf_load(a):
    """ENF growth load at crack length @p a, with Wang & Williams' tip correction
    (tests/enf.py)."""
    m = ENF
    ae = a + 0.42 * williams_chi(m["E11"], m["E22"], m["G13"]) * m["h"]
    return math.sqrt(16 * m["b"] ** 2 * m["h"] ** 3 * m["E11"] * m["G"]) / (3 * ae)


def enf_scene(h_cell, R, degree=2, quadrature="nodal"):
    """prm/verification/enf.prm with cells of @p h_cell and the mode II zone
    E22 G_IIc / S^2 = R h_cell (the normal strength kept at 0.8 S, as the scene's)."""
    tau = math.sqrt(ENF["E22"] * ENF["G"] / (R * h_cell))
    text = open(os.path.join(top, "prm", "verification", "enf.prm")).read() + f"""subsection Mesh
 set Polynomial degree = {degree}
 set Cells in x = {round(0.1 / h_cell)}
end
subsection Interfaces
 set Normal strength = {0.8 * tau:g}
 set Shear strength = {tau:g}
 set Quadrature = {quadrature}
end
subsection Time
 set Threads = 1
end
subsection Output
 set Write VTU = false
end
"""
    label = f"ENF h={1e3 * h_cell:g}mm R={R:g} p{degree} {quadrature}"
    info = dict(case="ENF", cell_mm=1e3 * h_cell, R=R, degree=degree, integration="full", quadrature=quadrature,
                tau_MPa=tau / 1e6, K=1e14, alpha=1e14 * ENF["h"] / ENF["E22"], v=None, zone_mm=1e3 * R * h_cell)
    return label, text, info


def enf_measures(rows):
    """Peak against the growth load at a0; growth (crack from a0 + 1 mm to two arm
    thicknesses short of midspan) against the growth load at the current crack."""
    m = ENF
    time_ = [r["time"] for r in rows]
    load = [-r["bc3_reaction_z"] for r in rows]
    crack = [r["interface1_debonded_area"] / m["b"] for r in rows]
    peak, _ = onset_peak(time_, load, crack, 0.5e-3)
    grow = [i for i, c in enumerate(crack) if m["a0"] + 1e-3 < c < m["L"] - 2 * m["h"]]
    target = [enf_load(c) for c in crack]
    return dict(peak_N=peak, peak_err=peak / enf_load(m["a0"]) - 1,
                **growth_measures(rows, grow, load, target, m, m["G"]))


def grid():
    """The runs: (label, scene text, info)."""
    runs = []
    for case in "ABC":
        for R in (0.5, 1, 1.7, 3, 5, 8):
            runs.append(dcb_scene(case, 1e-3, R))
        for R in (0.5, 1, 1.7, 3):
            runs.append(dcb_scene(case, 1e-3, R, quadrature="gauss"))
        # Degree 1: two cells through each arm (a node line on its mid-plane to load).
        for R in (1, 1.7, 3.4):
            runs.append(dcb_scene(case, 0.5e-3, R, degree=1))
            runs.append(dcb_scene(case, 0.5e-3, R, degree=1, integration="reduced"))
        runs.append(dcb_scene(case, 0.5e-3, 1.7, degree=1, quadrature="gauss"))
        runs.append(dcb_scene(case, 0.5e-3, 3.4))
        runs.append(dcb_scene(case, 2e-3, 1.7))
    for R in (1, 1.7, 3):
        runs.append(enf_scene(1e-3, R))
        runs.append(enf_scene(1e-3, R, quadrature="gauss"))
    # The strengths of R = 1, 1.7 and 3 on cells of half the length: the converged
    # answer of those cases, against which their coarser runs' error is judged.
    for R in (2, 3.4, 6):
        runs.append(enf_scene(0.5e-3, R, quadrature="gauss"))
    # Penalty and loading rate, on the material at Turon's strength.
    for alpha in (10, 50, 200):
        runs.append(dcb_scene("C", 1e-3, 1.7, alpha=alpha))
    for v in (0.32, 1.3, 2.6):
        runs.append(dcb_scene("C", 1e-3, 1.7, v=v))
    # Mass scaling (doc/theory.md §3b) to 2 and 4 x the step of Gauss points on 1 mm cells
    # (2.33e-8 s unscaled, the interface springs' limit).
    for step in (4.7e-8, 9.3e-8):
        runs.append(dcb_scene("C", 1e-3, 1.7, quadrature="gauss", mass_step=step))
    return runs


def run_all(plydem, runs, jobs, work):
    """Runs @p runs, @p jobs at a time; yields (index, rc, wall, rows, summary)."""
    pending = list(enumerate(runs))
    active = []
    while pending or active:
        while pending and len(active) < jobs:
            i, (label, text, info) = pending.pop(0)
            d = os.path.join(work, f"run{i}")
            os.makedirs(d, exist_ok=True)
            with open(os.path.join(d, "scene.prm"), "w") as f:
                f.write(text + f"subsection Output\n set Directory = {d}\nend\n")
            p = subprocess.Popen([plydem, "--quiet", os.path.join(d, "scene.prm")],
                                 stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
            active.append((i, p, time.time(), d))
        time.sleep(0.5)
        for a in list(active):
            i, p, t0, d = a
            if p.poll() is None:
                continue
            active.remove(a)
            wall = time.time() - t0
            rows, summary = [], {}
            if p.returncode == 0:
                rows = [{k: float(v) for k, v in r.items()}
                        for r in csv.DictReader(open(os.path.join(d, "history.csv")))]
                summary = json.load(open(os.path.join(d, "summary.json")))
            yield i, p.returncode, wall, rows, summary


def info_of(text):
    """(label, info) of a run from its scene text: what the grid's generators put in."""
    # The last setting of an entry wins (the ENF's overrides follow its scene file).
    get = lambda key: re.findall(rf" set {key} = (\S+)", text)[-1]  # noqa: E731
    cells, degree = int(get("Cells in x")), int(get("Polynomial degree"))
    quadrature, tau = get("Quadrature"), float(get("Shear strength"))
    if "set Probes = load" in text:
        h = 0.1 / cells
        R = ENF["E22"] * ENF["G"] / (tau**2 * h)
        return enf_scene(h, round(R, 2), degree, quadrature)[::2]
    case = "C" if "Material = C" in text else "A" if "T300/977-2" in text else "B"
    m = MATERIALS[case]
    h = m["L"] / cells
    R = round(m["E22"] * m["G"] / (tau**2 * h), 2)
    integration = get("Integration") if " set Integration" in text else "full"
    v = float(re.search(r"set Value = 0, 0, (\S+)", text).group(1))
    mass = float(get("Mass scaling step")) if " set Mass scaling step" in text else 0
    label, _, info = dcb_scene(case, h, R, degree, quadrature, integration, K=float(get("Normal stiffness")), v=v,
                               mass_step=mass)
    return label, info


def remeasure(dirs):
    """Table rows measured again from the kept output of earlier runs (their scene.prm,
    history.csv, summary.json), e.g. after a change of a measure."""
    table = []
    for d in dirs:
        for run in sorted(os.listdir(d)):
            path = os.path.join(d, run)
            if not os.path.exists(os.path.join(path, "summary.json")):
                continue
            label, info = info_of(open(os.path.join(path, "scene.prm")).read())
            summary = json.load(open(os.path.join(path, "summary.json")))
            rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(open(os.path.join(path, "history.csv")))]
            row = dict(label=label, rc=0 if summary["status"] == "completed" else 3,
                       wall_s=round(summary["wall_seconds"], 1), steps=summary["steps"],
                       balance=summary["max_balance_error"], **info)
            row.update(enf_measures(rows) if info["case"] == "ENF" else dcb_measures(rows, info["case"]))
            table.append(row)
    return table


FIELDS = ["label", "case", "cell_mm", "R", "zone_mm", "degree", "integration", "quadrature", "tau_MPa",
          "K", "alpha", "v", "rc", "steps", "wall_s", "peak_N", "peak_err", "growth_err", "ringing",
          "kinetic", "G_err", "balance", "mass_step"]
MARGIN = 0.01  # added to each side of a row's envelope: see doc/performance.md


def main_series(r):
    """Rows of the resolution series (the default penalty and opening rate, no mass
    scaling): the ones the advisor's evidence is read from."""
    return (r["rc"] == "0" and float(r["K"]) == 1e14 and r["v"] in ("0.65", "", "None")
            and float(r.get("mass_step") or 0) == 0)


def resolved(r):
    """A run the study counts as converged in its discretisation: degree 2 with at least
    three cells in the cohesive zone (the R from which Gauss and nodal points agree)."""
    return int(r["degree"]) == 2 and float(r["R"]) >= 3 and r["integration"] == "full"


def converged_answers(rows):
    """The converged peak error (against corrected beam theory) of each run's own case,
    by label; runs that are themselves a reference are left out.
    - Mode I (DCB): per material, the median of its resolved runs. Their zones span 1.7
      to 8 mm without a trend in their errors (DCB-A: -1.8 to +5.1 %), so the strength
      does not move the converged answer beyond the scatter of the peak's measure.
    - Mode II (ENF): per strength, the runs on cells of half the length (Gauss points,
      R = 2 and 3.4), or at R = 3 the median of the runs at that strength; the mode II
      zone of a slender beam is long, and its length moves the converged answer."""
    out = {}
    series = [r for r in rows if main_series(r)]
    for case in sorted({r["case"] for r in series}):
        runs = [r for r in series if r["case"] == case]
        if case != "ENF":
            ref = statistics.median(float(r["peak_err"]) for r in runs if resolved(r))
            out.update({r["label"]: ref for r in runs})
            continue
        for tau in sorted({round(float(r["tau_MPa"]), 2) for r in runs}):
            same = [r for r in runs if round(float(r["tau_MPa"]), 2) == tau]
            finest = min(float(r["cell_mm"]) for r in same)
            refs = [r for r in same if float(r["cell_mm"]) == finest and (resolved(r) or len(same) > 1)]
            ref = statistics.median(float(r["peak_err"]) for r in refs)
            out.update({r["label"]: ref for r in same if float(r["cell_mm"]) > finest or len(refs) > 1})
    return out


def evidence(rows):
    """The advisor's tables (source/driver/advisor_evidence.inc):
    - per scheme and mode, per R, the smallest and largest discretisation error of the
      peak over the cases (against the converged answer of the same case), widened by
      MARGIN;
    - per mode, the range of the converged answers against corrected beam theory
      (beam theory's own gap), widened by MARGIN."""
    ref = converged_answers(rows)
    groups, gaps = {}, {False: {}, True: {}}
    for r in filter(main_series, rows):
        if r["label"] not in ref:
            continue
        mode_two = r["case"] == "ENF"
        gaps[mode_two][r["case"] + " " + r["tau_MPa"]] = (ref[r["label"]], r["case"])
        err = (1 + float(r["peak_err"])) / (1 + ref[r["label"]]) - 1
        key = (int(r["degree"]), r["quadrature"] == "nodal", r["integration"] == "reduced", mode_two)
        groups.setdefault(key, {}).setdefault(float(r["R"]), []).append((err, r["case"]))
    lines = ["// Generated by bench/convergence_study.py --evidence from its convergence.csv; do not",
             "// edit by hand.",
             "// {degree, nodal, reduced, mode II, {{R, lowest, highest error against the converged",
             "// answer}}, source}",
             "const std::vector<Evidence> evidence_table = {"]
    for key in sorted(groups):
        per_R = groups[key]
        cases = sorted({c for v in per_R.values() for _, c in v})
        cells = ", ".join(f"{{{R:g}, {min(e for e, _ in v) - MARGIN:.4f}, {max(e for e, _ in v) + MARGIN:.4f}}}"
                          for R, v in sorted(per_R.items()))
        span = f"{min(per_R):g}" if len(per_R) == 1 else f"{min(per_R):g} to {max(per_R):g}"
        src = (f"convergence study: {'/'.join(cases)}, R {span}, degree {key[0]}"
               f"{' one-point' if key[2] else ''}, {'nodal' if key[1] else 'Gauss'} points")
        lines.append(f"  {{{key[0]}, {'true' if key[1] else 'false'}, {'true' if key[2] else 'false'}, "
                     f"{'true' if key[3] else 'false'}, {{{cells}}}, \"{src}\"}},")
    lines += ["};", "// {lowest, highest converged peak against corrected beam theory, source}, mode I then II",
              "const BeamTheoryGap beam_theory_gap_table[2] = {"]
    for mode_two in (False, True):
        v = gaps[mode_two].values()
        cases = sorted({c for _, c in v})
        what = "converged DCB runs of " if not mode_two else "converged ENF runs at zones of "
        if mode_two:
            zones = sorted({float(r["zone_mm"]) for r in rows if r["case"] == "ENF" and float(r["cell_mm"]) == 1})
            what += f"{zones[0]:g} to {zones[-1]:g} mm"
        else:
            what += "/".join(cases)
        lines.append(f"  {{{min(e for e, _ in v) - MARGIN:.4f}, {max(e for e, _ in v) + MARGIN:.4f}, "
                     f"\"{what}\"}},")
    return "\n".join(lines + ["};"]) + "\n"


def report(rows, out):
    """convergence.md (the table of doc/performance.md) and convergence.png."""
    cols = ["case", "cell_mm", "R", "degree", "integration", "quadrature", "tau_MPa", "alpha", "v", "mass_step", "steps",
            "wall_s", "peak_err", "growth_err", "ringing", "kinetic", "G_err"]
    pct = {"peak_err", "growth_err", "ringing", "kinetic", "G_err"}

    def cell(r, c):
        v = r.get(c, "")
        if v in ("", "None"):
            return "-"
        if c in pct:
            return f"{100 * float(v):+.1f} %" if c != "ringing" and c != "kinetic" else f"{100 * float(v):.1f} %"
        if c in ("tau_MPa", "alpha", "R", "cell_mm", "mass_step"):
            return f"{float(v):.3g}" if float(v) != 0 or c != "mass_step" else "-"
        return v if c != "wall_s" else f"{float(v):.0f}"
    names = {"cell_mm": "cell (mm)", "integration": "cells", "quadrature": "points", "tau_MPa": "τ0 (MPa)",
             "alpha": "α", "v": "v (m/s)", "mass_step": "mass scaling step (s)", "wall_s": "wall (s)", "peak_err": "peak vs beam theory",
             "growth_err": "branch vs LEFM", "ringing": "ringing", "kinetic": "kinetic/strain",
             "G_err": "G per area vs G_c"}
    lines = ["| " + " | ".join(names.get(c, c) for c in cols) + " |", "|" + "---|" * len(cols)]
    for r in rows:
        if r["rc"] != "0":
            lines.append(f"| {r['label']} | exit {r['rc']} |" + " |" * (len(cols) - 2))
            continue
        lines.append("| " + " | ".join(cell(r, c) for c in cols) + " |")
    with open(os.path.join(out, "convergence.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not installed: no convergence.png")
        return
    ref = converged_answers(rows)
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5), sharex=True)
    marks = {"DCB-A": "o", "DCB-B": "s", "DCB-C": "^", "ENF": "D"}
    schemes = {}
    for r in filter(main_series, rows):
        name = f"degree {r['degree']}{' one-point' if r['integration'] == 'reduced' else ''}, {r['quadrature']}"
        schemes.setdefault(name, []).append(r)
    for i, (name, rs) in enumerate(sorted(schemes.items())):
        colour = f"C{i}"
        for r in rs:
            e = float(r["peak_err"])
            axes[0].plot(float(r["R"]), 100 * e, marks.get(r["case"], "x"), color=colour)
            if r["label"] in ref:
                axes[1].plot(float(r["R"]), 100 * ((1 + e) / (1 + ref[r["label"]]) - 1), marks.get(r["case"], "x"),
                             color=colour)
        axes[0].plot([], [], "-", color=colour, label=name)
    for c, m in marks.items():
        axes[0].plot([], [], m, color="grey", label=c)
    for ax, what in zip(axes, ["against corrected beam theory", "against the converged answer of the same test"]):
        ax.axhspan(-5, 5, color="0.92", zorder=0)
        ax.set_xscale("log")
        ax.set_xlabel("cohesive zone length / cell length, R = E22 G_c / (tau0^2 h)")
        ax.set_ylabel(f"peak load {what} (%)")
        ax.set_ylim(-15, 75)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "convergence.png"), dpi=110)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--plydem", default=os.path.join(top, "build", "plydem"))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--only", default="", help="a regular expression: only the runs whose label it matches")
    ap.add_argument("--out", default=os.path.join(top, "bench", "results"))
    ap.add_argument("--work", default=None, help="keep the runs' output here (default: a temporary directory)")
    ap.add_argument("--report", action="store_true", help="only write convergence.md/.png from convergence.csv")
    ap.add_argument("--evidence", default=None, help="only write the advisor's table from convergence.csv")
    ap.add_argument("--append", action="store_true", help="add the runs to convergence.csv (replacing equal labels)")
    ap.add_argument("--remeasure", nargs="+", default=None, metavar="WORK",
                    help="only measure again the kept runs in these --work directories into convergence.csv")
    args = ap.parse_args()
    csv_path = os.path.join(args.out, "convergence.csv")
    if args.remeasure:
        table = sorted(remeasure(args.remeasure), key=lambda r: (r["case"], r["label"]))
        os.makedirs(args.out, exist_ok=True)
        with open(csv_path, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=FIELDS, extrasaction="ignore")
            w.writeheader()
            w.writerows(table)
        return
    if args.report or args.evidence:
        rows = list(csv.DictReader(open(csv_path)))
        if args.evidence:
            with open(args.evidence, "w") as f:
                f.write(evidence(rows))
        if args.report:
            report(rows, args.out)
        return
    runs = [r for r in grid() if re.search(args.only, r[0])]
    os.makedirs(args.out, exist_ok=True)
    fields = FIELDS
    table = []
    if args.append and os.path.exists(csv_path):
        labels = {r[0] for r in runs}
        table = [r for r in csv.DictReader(open(csv_path)) if r["label"] not in labels]
    with tempfile.TemporaryDirectory() as tmp:
        work = os.path.abspath(args.work) if args.work else tmp
        for i, rc, wall, rows, summary in run_all(os.path.abspath(args.plydem), runs, args.jobs, work):
            label, _, info = runs[i]
            row = dict(label=label, rc=rc, wall_s=round(wall, 1), **info)
            if rc == 0:
                measures = enf_measures(rows) if info["case"] == "ENF" else dcb_measures(rows, info["case"])
                row.update(measures, steps=summary.get("steps"),
                           balance=summary.get("max_balance_error"))
            table.append(row)
            print(label, {k: (f"{v:.4g}" if isinstance(v, float) else v) for k, v in row.items()
                          if k in ("rc", "wall_s", "peak_err", "growth_err", "ringing", "kinetic", "G_err")},
                  flush=True)
            with open(csv_path, "w", newline="") as f:
                w = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
                w.writeheader()
                w.writerows(table)


if __name__ == "__main__":
    main()
