"""Helpers of the intra-ply fracture tests: write a scene with overrides, run it, read
its history, summary and the crack faces of cracks.pvd (plain ASCII VTU)."""
import csv
import json
import os
import re
import subprocess


def section(name, **entries):
    """A parameter-file section; underscores in entry names stand for spaces."""
    return f"subsection {name}\n" + "".join(
        f" set {k.replace('_', ' ')} = {v}\n" for k, v in entries.items()) + "end\n"


def run(plydem, text, work, name, threads=1, wait=True):
    """Writes @p text as work/name/scene.prm with its output in work/name and runs it."""
    d = os.path.join(work, name)
    os.makedirs(d, exist_ok=True)
    path = os.path.join(d, "scene.prm")
    with open(path, "w") as f:
        f.write(text + section("Output", Directory=d))
    p = subprocess.Popen([plydem, "--quiet", "--threads", str(threads), path], cwd=work,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    return p.communicate() + (p.returncode,) if wait else p


def history(work, name):
    path = os.path.join(work, name, "history.csv")
    return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(open(path))]


def summary(work, name):
    return json.load(open(os.path.join(work, name, "summary.json")))


def frames(work, name, series="cracks"):
    """(time, file) of every frame of series.pvd."""
    text = open(os.path.join(work, name, series + ".pvd")).read()
    return [(float(t), os.path.join(work, name, f))
            for t, f in re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', text)]


def faces(vtu):
    """The cell arrays of a face VTU by name (lists of tuples), and the corner points
    of every face."""
    text = open(vtu).read()
    arrays = {}
    for name, comps, body in re.findall(
            r'<DataArray type="Float64" Name="([^"]+)" NumberOfComponents="(\d)" format="ascii">\n(.*?)</DataArray>',
            text, re.S):
        v = [float(x) for x in body.split()]
        c = int(comps)
        arrays[name] = [tuple(v[i:i + c]) for i in range(0, len(v), c)]
    pts = re.search(r'<Points><DataArray[^>]*>\n(.*?)</DataArray>', text, re.S).group(1).split()
    pts = [tuple(map(float, pts[i:i + 3])) for i in range(0, len(pts), 3)]
    offsets = [int(x) for x in re.search(r'Name="offsets"[^>]*>\n(.*?)</DataArray>', text, re.S).group(1).split()]
    corners, start = [], 0
    for o in offsets:
        corners.append(pts[start:o])
        start = o
    return arrays, corners
