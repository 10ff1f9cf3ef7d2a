"""Shared helpers of the fracture-mechanics verification scripts (DCB, ENF, MMB): run a
scene with overrides, read its history, average over bins of the loading displacement,
and count checks."""
import csv
import json
import math
import os
import shutil
import subprocess


class Checks:
    def __init__(self):
        self.failures = 0

    def __call__(self, ok, what):
        print(("PASS: " if ok else "FAIL: ") + what, flush=True)
        self.failures += 0 if ok else 1

    def finish(self):
        print(f"{'OK' if self.failures == 0 else 'FAILED'}: {self.failures} check(s) failed")
        return 1 if self.failures else 0


def start(plydem, prm, work, name, overrides=""):
    """Starts plydem on @p prm with @p overrides appended (later entries win) in
    work/name; returns the process."""
    d = os.path.join(work, name)
    os.makedirs(d, exist_ok=True)
    text = open(prm).read() + overrides + \
        f"\nsubsection Output\n set Directory = {d}\n set Write VTU = false\nend\n"
    path = os.path.join(d, "scene.prm")
    with open(path, "w") as f:
        f.write(text)
    return subprocess.Popen([plydem, "--quiet", path], cwd=work)


def start_included(plydem, scene, work, name, overrides="", threads=1):
    """Starts plydem in work/name on a scene that INCLUDEs @p scene (so that file names in
    it are taken from its own directory) followed by @p overrides, its output there;
    returns (directory, process), stdout and stderr captured. The directory starts empty
    (no output of an earlier run, e.g. a checkpoint, is taken for this one's)."""
    d = os.path.join(work, name)
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    path = os.path.join(d, "scene.prm")
    with open(path, "w") as f:
        f.write(f"include {scene}\n" + overrides + f"subsection Output\n set Directory = {d}\nend\n")
    return d, subprocess.Popen([plydem, "--quiet", "--threads", str(threads), path],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def finish(check, run):
    """Waits for a run of start_included and checks that it completed; returns its
    directory, history rows and summary."""
    d, p = run
    _, err = p.communicate()
    check(p.returncode == 0, f"{os.path.basename(d)} completes: exit {p.returncode} {err.strip()[:300]}")
    rows, summary = results(*os.path.split(d))
    return d, rows, summary


def results(work, name):
    d = os.path.join(work, name)
    rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(open(os.path.join(d, "history.csv")))]
    return rows, json.load(open(os.path.join(d, "summary.json")))


def bins(x, columns, width):
    """Means of each column over bins [k w, (k + 1) w) of x; returns (centre, means...)
    for every non-empty bin, in order."""
    acc = {}
    for i, xi in enumerate(x):
        k = int(xi // width)
        a = acc.setdefault(k, [0, [0.0] * len(columns)])
        a[0] += 1
        for j, c in enumerate(columns):
            a[1][j] += c[i]
    return [((k + 0.5) * width, *[s / n for s in sums]) for k, (n, sums) in sorted(acc.items())]


def onset_peak(time, load, crack, advance, window=5e-5):
    """The peak of a delamination test's load: the largest running median of @p load
    over @p window seconds until the crack has grown @p advance (in the units of
    @p crack; 0.5 mm in the tests: one interface point spacing of their meshes, a third
    of an arm) beyond its initial length. The median takes out the loaded line's local
    ringing (tens of kHz) and the spikes that a failing interface point sends through it,
    not the arms' bending. A coarse cohesive zone holds the load above beam theory and
    then lets the crack jump ahead (the load drops while the arms ring); a resolved one
    peaks as its first points fail, or a little after where the crack starts stably.
    Averages over bins of opening take in the drop and the ringing after it and hide the
    overshoot; a median over the whole run takes in the ringing of a crack that runs in
    jumps. Returns (peak, index of its sample)."""
    start = crack[0]
    end = next((i for i, c in enumerate(crack) if c > start + advance), len(crack))
    best, at, j = -math.inf, 0, 0
    for i in range(end):
        while time[i] - time[j] > window:
            j += 1
        w = sorted(load[j:i + 1])
        med = 0.5 * (w[(len(w) - 1) // 2] + w[len(w) // 2])
        if med > best:
            best, at = med, i
    return best, at


def dcb_text(L, b, h, a0, cells, material, law, strength, G_I, G_II, K, quadrature, v, end,
             degree=2, integration="full", t0=5e-4, time_extra=""):
    """A double cantilever beam of two plies of @p h on @p cells cells along L (one
    across b; two through each arm for degree 1, so that its mid-plane has a node line
    to load), far end clamped, plane strain, pre-cracked to a0, each arm's mid-plane line
    at x = 0 opened at @p v after a smooth start over @p t0, to @p end; probes top and
    bottom on those lines, no VTU. SI units; @p material the Laminate's 'Material'."""
    fn = f"expr(t < {t0:g} ? t * t / {2 * t0:g} : t - {t0 / 2:g})"
    bcs = "".join(f"""subsection Boundary condition {k}
 set Type = displacement
 set Region = x < 1e-9 && abs(z - {z * h:g}) < 1e-9
 set Components = z
 set Value = 0, 0, {sign * v:g}
 set Time function = {fn}
end
""" for k, z, sign in ((3, 1.5, 1), (4, 0.5, -1)))
    return f"""subsection Laminate
 set Length x = {L:g}
 set Length y = {b:g}
 set Layup = 0/0
 set Ply thickness = {h:g}
 set Material = {material}
end
subsection Mesh
 set Polynomial degree = {degree}
 set Integration = {integration}
 set Cells in x = {cells}
 set Cells in y = 1
 set Cells per ply thickness = {1 if degree == 2 else 2}
end
subsection Interfaces
 set Law = {law}
 set Normal strength = {strength:g}
 set Shear strength = {strength:g}
 set Mode I fracture energy = {G_I:g}
 set Mode II fracture energy = {G_II:g}
 set Normal stiffness = {K:g}
 set Tangential stiffness = {K:g}
 set Quadrature = {quadrature}
 set Initial crack = x < {a0:g}
end
subsection Boundary condition 1
 set Type = fixed
 set Region = x > {L:g} - 1e-9
end
subsection Boundary condition 2
 set Type = fixed
 set Region = 1
 set Components = y
end
{bcs}subsection Time
 set End time = {end:g}
 set Threads = 1
{time_extra}end
subsection Output
 set Write VTU = false
 set History interval = 2e-6
 set Probes = top: 0, 0, {1.5 * h:g}; bottom: 0, 0, {0.5 * h:g}
end
"""


def williams_chi(E11, E22, G13):
    """Williams' crack-tip correction of beam theory, a -> a + chi h
    (doc/benchmarks.md)."""
    gamma = 1.18 * math.sqrt(E11 * E22) / G13
    return math.sqrt(E11 / (11 * G13) * (3 - 2 * (gamma / (1 + gamma)) ** 2))


def advisor_band(plydem, scene, mode="I", reference="corrected beam theory"):
    """The peak-error band `plydem --check` predicts for @p scene's first debonding
    interface in @p mode ("I" or "II") against @p reference ("corrected beam theory" or
    "the converged answer"), as fractions (low, high); None where it claims nothing (no
    evidence) and (low, inf) beyond the study's range."""
    import re
    out = subprocess.run([plydem, "--check", scene], capture_output=True, text=True).stdout
    for line in out.splitlines():
        if not re.match(rf"\s*mode {mode}\s+peak load ", line):
            continue
        band = re.search(rf"\[([-+0-9.]+), ([-+0-9.inf]+)\] % from {reference}", line)
        if band:
            return float(band.group(1)) / 100, float(band.group(2)) / 100
        above = re.search(rf"above ([-+0-9.]+) % from {reference}", line)
        if above:
            return float(above.group(1)) / 100, math.inf
        return None
    return None
