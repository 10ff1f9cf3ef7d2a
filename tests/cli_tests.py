#!/usr/bin/env python3
"""Command-line behaviour: bad input exits 2 naming the entry and writes nothing,
numerical failure exits 3 and writes the last good state, --check reports the model,
--print-parameters equals doc/parameters.md, and a run writes every promised output."""
import json
import re
import os
import resource
import subprocess
import sys
import tempfile

plydem, source = sys.argv[1], sys.argv[2]
failures = 0


def check(ok, what):
    global failures
    print(("PASS: " if ok else "FAIL: ") + what, flush=True)
    failures += 0 if ok else 1


def run(args, cwd):
    p = subprocess.run([plydem] + args, cwd=cwd, capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


SMALL = """subsection Laminate
  set Length x = 0.01
  set Length y = 0.01
  set Layup = 0/90
  set Ply thickness = 0.5e-3
end
subsection Mesh
  set Cells in x = 4
  set Cells in y = 4
end
subsection Boundary condition 1
  set Type = fixed
  set Region = x < 1e-9
end
subsection Load 1
  set Type = point
  set Point = 0.01, 0.01, 1e-3
  set Force = 0, 0, -10
  set Time function = ramp(1e-6)
end
subsection Time
  set End time = 2e-6
end
subsection Output
  set Directory = out
  set VTU interval = 1e-6
  set Probes = tip: 0.01, 0.01, 1e-3
end
"""

BAD = {
    "unknown entry": ("subsection Laminate\n  set Colour = red\nend\n", "Colour"),
    "wrong type": ("subsection Mesh\n  set Cells in x = many\nend\n", "Cells in x"),
    "negative thickness": ("subsection Laminate\n  set Ply thickness = -1e-3\nend\n", "Ply thickness"),
    "unknown material": ("subsection Laminate\n  set Material = unobtainium\nend\n", "Material"),
    "empty layup": ("subsection Laminate\n  set Layup =\nend\n", "Layup"),
    "bad layup token": ("subsection Laminate\n  set Layup = 0/ninety\nend\n", "ninety"),
    "per-ply list of the wrong length": ("subsection Laminate\n  set Ply thicknesses = 1e-3\n  set Layup = 0/90/0\nend\n",
                                          "Ply thicknesses"),
    "per-interface list of the wrong length": ("subsection Laminate\n  set Layup = 0/90/0\nend\n"
                                               "subsection Interfaces\n  set Penalty factor = 50, 60, 70\nend\n",
                                               "Interfaces / Penalty factor"),
    "bad region expression": ("subsection Boundary condition 2\n  set Type = fixed\n  set Region = x <<< 2\nend\n",
                              "Boundary condition 2 / Region"),
    "region selecting nothing": ("subsection Boundary condition 2\n  set Type = fixed\n  set Region = x > 1\nend\n",
                                 "Boundary condition 2 / Region"),
    "bad time function": ("subsection Load 2\n  set Type = point\n  set Time function = wobble(3)\nend\n",
                          "Load 2 / Time function"),
    "time step above the stable one": ("subsection Time\n  set Time step = 1e-3\nend\n", "Time / Time step"),
    "some but not all Hoffman strengths": ("subsection Plasticity\n  set Model = hoffman\nend\n"
                                           "subsection User material\n  set Xt = 1e9\n  set Yt = 4e7\nend\n"
                                           "subsection Laminate\n  set Material = user\nend\n", "Hoffman strengths"),
    "non positive-definite material": ("subsection User material\n  set nu12 = 0.95\n  set nu13 = 0.95\n  set nu23 = 0.95\n"
                                       "end\nsubsection Laminate\n  set Material = user\nend\n", "Material 'user'"),
}

# Hostile input (each a case of the project's issue): every one exits 2 naming the file
# and the entry, writes nothing, under a run and under --check, and shows no deal.II
# internal error. (extra scene text, modes, strings the message must hold)
PASSWD_FIRST_LINE = open("/etc/passwd").readline().strip()
HOSTILE = {
    "ties with Gauss interface points": ("subsection Interfaces\n  set Intact points = tie\n"
                                         "  set Quadrature = gauss\nend\n", "both",
                                         ["Intact points' = 'tie'", "Quadrature' = 'gauss'", "allowed"]),
    "ties of another kind": ("subsection Interfaces\n  set Intact points = glue\nend\n", "both",
                             ["Intact points", "glue"]),
    "a support of two components": ("subsection Boundary condition 4\n  set Type = support\n"
                                    "  set Region = z < 1e-9\n  set Components = y, z\nend\n", "both",
                                    ["Components", "y, z", "exactly one component"]),
    "a released contact of another kind": ("subsection Interfaces\n  set Intact points = tie\n"
                                           "  set Released contact = glued\nend\n", "both",
                                           ["Released contact", "glued"]),
    "an in-plane mesh of another kind": ("subsection Mesh\n  set In-plane mesh = rotated\nend\n", "both",
                                         ["In-plane mesh", "rotated"]),
    "fibre-aligned plies graded towards a line": (
        "subsection Laminate\n  set Layup = 45/-45\nend\nsubsection Mesh\n  set In-plane mesh = fibre-aligned\n"
        "  set Grading = line x\nend\n", "both", ["Mesh / Grading' = 'line x'", "ply 1 (45°)", "allowed"]),
    "fibre-aligned plies distorted": (
        "subsection Laminate\n  set Layup = 45/-45\nend\nsubsection Mesh\n  set In-plane mesh = fibre-aligned\n"
        "  set Random distortion = 0.1\nend\n", "both", ["Random distortion' = 0.1", "fibre-aligned", "allowed"]),
    "tiny fixed time step": ("subsection Time\n  set Time step = 1e-25\nend\n", "both",
                             ["Time / Time step' = 1e-25", "steps", "allowed"]),
    "grading that makes the step tiny": ("subsection Mesh\n  set Cells in x = 100\n  set Cells in y = 100\n"
                                         "  set Grading = point\n  set Grading exponent = 10\nend\n", "both",
                                         ["Mesh / Grading exponent' = 10", "100 cells", "steps"]),
    "density that makes the step tiny": ("subsection User material\n  set Density = 1e-300\nend\n"
                                         "subsection Laminate\n  set Material = user\nend\n", "both",
                                         ["User material / Density' = 1e-300", "steps"]),
    "end time shorter than a step": ("subsection Time\n  set End time = 1e-30\nend\n", "both",
                                     ["Time / End time' = 1e-30", "do nothing"]),
    "scene that includes itself": ("INCLUDE scene.prm\n", "both", ["includes itself"]),
    "length of 1e300": ("subsection Laminate\n  set Length x = 1e300\nend\n", "both", ["Length x", "1e300"]),
    "lengths of 1e150": ("subsection Laminate\n  set Length x = 1e150\n  set Length y = 1e150\nend\n", "both",
                         ["Length x", "1e150"]),
    "nu23 = -1": ("subsection User material\n  set nu23 = -1\nend\nsubsection Laminate\n  set Material = user\nend\n",
                  "both", ["User material / nu23' = -1", "positive definite"]),
    "NaN ply angle": ("subsection Laminate\n  set Layup = nan/90\nend\n", "both", ["Layup", "'nan'", "allowed"]),
    "two billion cells": ("subsection Mesh\n  set Cells in x = 2000000000\nend\n", "both", ["cells", "Cells in x"]),
    "a model larger than the memory": ("subsection Mesh\n  set Cells in x = 5000\n  set Cells in y = 5000\n"
                                       "  set Cells per ply thickness = 4\nend\n",
                                       "both", ["MiB", "MemAvailable", "Cells in x"]),
    "runaway layup": ("subsection Laminate\n  set Layup = [0/90]100000\nend\n", "both",
                      ["Layup' = '[0/90]100000'", "at most 1000"]),
    "INCLUDE /etc/passwd": ("INCLUDE /etc/passwd\n", "both", ["INCLUDE '/etc/passwd'", ".prm"]),
    "INCLUDE /etc/shadow": ("INCLUDE /etc/shadow\n", "check", ["INCLUDE '/etc/shadow'", ".prm"]),
    "INCLUDE of a file that is no scene": ("INCLUDE notes.prm\n", "both", ["notes.prm", "not a parameter file"]),
    "INCLUDE outside the scene's directory": ("INCLUDE ../elsewhere.prm\n", "both",
                                              ["INCLUDE '../elsewhere.prm'", "scene's directory"]),
    "NaN initial velocity": ("subsection Initial velocity 1\n  set Region = 1\n  set Velocity x = sqrt(-1)\nend\n",
                             "both", ["Initial velocity 1 / Velocity x' = 'sqrt(-1)'", "nan"]),
    "infinite time function": ("subsection Load 1\n  set Time function = expr(1/0)\nend\n", "both",
                               ["Load 1 / Time function' = 'expr(1/0)'", "inf"]),
    "region that is NaN at some nodes": ("subsection Boundary condition 2\n  set Type = fixed\n"
                                         "  set Region = abs(x - 0.005) < 1e-9 ? sqrt(-1) : 0\nend\n", "both",
                                         ["Boundary condition 2 / Region'", "at the node"]),
    "initial crack with a tied law": ("subsection Interfaces\n  set Initial crack = x < 0.005\nend\n", "both",
                                      ["Interfaces / Initial crack' = 'x < 0.005'", "'tied'"]),
    "probe 100 m outside the body": ("subsection Output\n  set Probes = far: 100, 0, 0\nend\n", "both",
                                     ["Output / Probes", "'far'", "one cell size"]),
    "probe names given twice": ("subsection Output\n  set Probes = tip: 0, 0, 0; tip: 0.01, 0, 0\nend\n", "both",
                                ["Output / Probes", "'tip'", "twice"]),
    "fracture without fracture energies": ("subsection Fracture\n  set Plies = true\nend\n", "both",
                                           ["Fracture / Matrix mode I fracture energy' = 0", "allowed"]),
    "fracture per-ply list of the wrong length": ("subsection Fracture\n  set Plies = true, false, true\nend\n",
                                                  "both", ["Fracture / Plies", "3 values", "2 plies"]),
    "fracture in a ply without strengths": (
        "subsection Laminate\n  set Material = AS4/PEEK\nend\nsubsection Fracture\n  set Plies = true\n"
        "  set Matrix mode I fracture energy = 200\n  set Matrix mode II fracture energy = 1000\n"
        "  set Fibre fracture energy = 40000\nend\n", "both",
        ["Fracture / Plies", "Fracture / Matrix tensile strength' = 0", "AS4/PEEK", "Yt"]),
    "fracture with degree-2 elements": (
        "subsection Laminate\n  set Material = T300/976\nend\nsubsection Mesh\n  set Polynomial degree = 2\nend\n"
        "subsection Fracture\n  set Plies = true\n  set Matrix mode I fracture energy = 200\n"
        "  set Matrix mode II fracture energy = 1000\n  set Fibre fracture energy = 40000\nend\n", "both",
        ["Mesh / Polynomial degree' = 2", "degree 1"]),
    "NaN fracture energy": ("subsection Fracture\n  set Plies = true\n  set Matrix mode I fracture energy = nan\nend\n",
                            "both", ["Matrix mode I fracture energy", "nan"]),
    "negative crack penalty": ("subsection Fracture\n  set Penalty factor = -2\nend\n", "both",
                               ["Penalty factor", "-2", "0.1...1e+06"]),
    "impactor without a mass": ("subsection Impactor\n  set Shape = hemisphere\n  set Radius = 0.004\nend\n",
                                "both", ["Impactor / Mass' = 0", "allowed"]),
    "impactor without a radius": ("subsection Impactor\n  set Shape = flat\n  set Mass = 1\nend\n",
                                  "both", ["Impactor / Radius' = 0", "allowed"]),
    "cylinder impactor without a length": (
        "subsection Impactor\n  set Shape = cylinder\n  set Radius = 0.004\n  set Mass = 1\nend\n",
        "both", ["Impactor / Length' = 0", "allowed"]),
    "impactor beside the laminate": (
        "subsection Impactor\n  set Shape = hemisphere\n  set Radius = 0.004\n  set Mass = 1\n"
        "  set Position = 0.05, 0.005\nend\n", "both", ["Impactor / Position' = '0.05, 0.005'", "misses"]),
    "NaN impactor velocity": ("subsection Impactor\n  set Velocity = nan\nend\n", "both",
                              ["Velocity", "nan"]),
    "negative impactor mass": ("subsection Impactor\n  set Mass = -1\nend\n", "both", ["Mass", "-1"]),
    "unknown impactor shape": ("subsection Impactor\n  set Shape = cube\nend\n", "both", ["Shape", "cube"]),
    "discrete region outside the plan": ("subsection Regions\n  set Discrete region = 0, 0.02, 0, 0.005\n"
                                         "  set Continuum cell size = 0.002\nend\n", "both",
                                         ["Regions / Discrete region' = '0, 0.02, 0, 0.005'", "allowed"]),
    "discrete region covering the plan": ("subsection Regions\n  set Discrete region = 0, 0.01, 0, 0.01\n"
                                          "  set Continuum cell size = 0.002\nend\n", "both",
                                          ["Regions / Discrete region'", "no continuum", "allowed"]),
    "discrete region of three values": ("subsection Regions\n  set Discrete region = 0, 0.005, 0\nend\n", "both",
                                        ["Regions / Discrete region' = '0, 0.005, 0'", "four"]),
    "discrete region without a continuum cell size": (
        "subsection Regions\n  set Discrete region = 0, 0.005, 0, 0.005\nend\n", "both",
        ["Regions / Continuum cell size' = 0", "allowed"]),
    "NaN continuum cell size": ("subsection Regions\n  set Discrete region = 0, 0.005, 0, 0.005\n"
                                "  set Continuum cell size = nan\nend\n", "both", ["Continuum cell size", "nan"]),
    "absurdly small continuum cells": ("subsection Regions\n  set Discrete region = 0, 0.005, 0, 0.005\n"
                                       "  set Continuum cell size = 1e-9\nend\n", "both",
                                       ["Regions / Continuum cell size'", "at most"]),
    "discrete region with an imported mesh": (
        "subsection Regions\n  set Discrete region = 0, 0.005, 0, 0.005\n  set Continuum cell size = 0.002\nend\n"
        "subsection Mesh\n  set Cell type = wedge\n  set Mesh file = " + os.path.join(source, "prm", "meshes", "quarter_plate_coarse.msh") +
        "\nend\n", "both", ["Regions / Discrete region'", "imported mesh", "allowed"]),
    "one-point wedges": ("subsection Mesh\n  set Cell type = wedge\n  set Integration = reduced\nend\n", "both",
                         ["Mesh / Integration' = 'reduced'", "wedge", "allowed"]),
    "one-point degree 2": ("subsection Mesh\n  set Polynomial degree = 2\n  set Integration = reduced\nend\n", "both",
                           ["Mesh / Integration' = 'reduced'", "degree' = 2", "allowed"]),
    "unknown integration": ("subsection Mesh\n  set Integration = selective\nend\n", "both",
                            ["Integration", "selective", "full|reduced"]),
    "missing mesh file": ("subsection Mesh\n  set Cell type = wedge\n  set Mesh file = nothere.msh\nend\n", "both",
                          ["Mesh / Mesh file' = 'nothere.msh'", "no readable file", "allowed"]),
    "mesh file of the wrong cells": ("subsection Mesh\n  set Mesh file = notes.prm\nend\n", "both",
                                     ["Mesh / Mesh file' = ", "not a Gmsh mesh"]),
    "zero modulus": ("subsection User material\n  set E2 = 0\nend\nsubsection Laminate\n  set Material = user\nend\n",
                     "both", ["User material / E2' = 0"]),
    "fracture energy too small for the strength": (
        "subsection Interfaces\n  set Law = benzeggagh-kenane\n  set Normal strength = 80e6\n  set Shear strength = 100e6\n"
        "  set Mode I fracture energy = 1e-6\n  set Mode II fracture energy = 1719\nend\n", "both",
        ["Interfaces / Mode I fracture energy' = 1e-06", "Normal strength' = 8e+07", "allowed"]),
    "fracture energy of 1e-300": (
        "subsection Laminate\n  set Material = T300/976\nend\nsubsection Fracture\n  set Plies = true\n"
        "  set Matrix mode I fracture energy = 1e-300\n  set Matrix mode II fracture energy = 1000\n"
        "  set Fibre fracture energy = 40000\nend\n", "both",
        ["Fracture / Matrix mode I fracture energy' = 1e-300", "ply 1", "allowed: a fracture energy >="]),
    "fibre fracture energy of 1e-12": (
        "subsection Laminate\n  set Material = T300/976\nend\nsubsection Fracture\n  set Plies = false, true\n"
        "  set Matrix mode I fracture energy = 200\n  set Matrix mode II fracture energy = 1000\n"
        "  set Fibre fracture energy = 1e-12\nend\n", "both",
        ["Fracture / Fibre fracture energy' = 1e-12", "ply 2", "allowed"]),
    "damping of 1e200": ("subsection Time\n  set Damping = 1e200\nend\n", "both",
                         ["Time / Damping' = 1e+200", "reverses the velocities", "allowed: 0 to"]),
    "probe name starting with a quote": ("subsection Output\n  set Probes = \"tip: 0.01, 0.01, 1e-3\nend\n", "both",
                                         ["Output / Probes", "'\"tip'", "letters, digits", "history.csv"]),
    "probe name with a quote inside": ("subsection Output\n  set Probes = a\"b: 0.01, 0.01, 1e-3\nend\n",
                                                 "check", ["Output / Probes", "letters, digits"]),
    "ply cells for plies that all have mesh files": (
        "subsection Mesh\n  set Cell type = wedge\n  set Ply cells in x = 4, 8\n  set Mesh file = " +
        os.path.join(source, "prm", "meshes", "quarter_plate_coarse.msh") + "\nend\n", "both",
        ["Mesh / Ply cells in x' = '4, 8'", "no ply uses", "allowed"]),
    "continuum cells of 1e-7 m": ("subsection Regions\n  set Discrete region = 0, 0.005, 0, 0.005\n"
                                  "  set Continuum cell size = 1e-7\nend\n", "both",
                                  ["Regions / Continuum cell size' = 1e-07", "about 1e+10 cells", "at most"]),
    "fixed step above a small mass scaling step": ("subsection Time\n  set Time step = 1e-9\n"
                                                   "  set Mass scaling step = 1e-10\nend\n", "both",
                                                   ["Time / Time step' = 1e-09", "1e-10 s", "allowed"]),
    "binary bytes in a value": ("subsection Laminate\n  set Layup = 0/\x01\xff/90\nend\n", "check", ["Layup", "\\x01"]),
    "a very long value": ("subsection Boundary condition 2\n  set Type = fixed\n  set Region = x <<< " + "1 + " * 3000 +
                          "1\nend\n", "check", ["Boundary condition 2 / Region", "..."]),
}


def printable_utf8(data):
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        return False
    return all(c == "\n" or c.isprintable() for c in text)


def hostile_case(tmp, name, extra, mode, needles):
    d = os.path.join(tmp, "hostile", name.replace(" ", "_").replace("/", "_"))
    os.makedirs(d)
    with open(os.path.join(d, "scene.prm"), "wb") as f:
        f.write((SMALL + extra).encode("latin-1"))
    with open(os.path.join(d, "notes.prm"), "w") as f:
        f.write(open("/etc/passwd").read())
    with open(os.path.join(os.path.dirname(d), "elsewhere.prm"), "w") as f:
        f.write("subsection Time\n  set End time = 1e-6\nend\n")
    for args in ([["scene.prm"]] if mode != "check" else []) + [["--check", "scene.prm"]]:
        p = subprocess.run([plydem] + args, cwd=d, capture_output=True)
        err = p.stderr.decode("utf-8", "replace")
        what = f"{name} ({' '.join(args[:-1]) or 'run'})"
        check(p.returncode == 2, f"{what}: exit code {p.returncode} (expected 2)")
        missing = [n for n in needles + ["scene.prm"] if n not in err]
        check(not missing, f"{what}: message names {needles}: {err.strip()[:600]!r}")
        check("contact the" not in err and "internal error" not in err and "Formula:" not in err,
              f"{what}: no internal error text or muParser report")
        check(PASSWD_FIRST_LINE not in err and printable_utf8(p.stderr), f"{what}: no file content or raw bytes echoed")
        check(len(err) < 3000, f"{what}: message of {len(err)} characters")
        check(".000000" not in err, f"{what}: numbers in engineering notation, not fixed-point")
        check(not os.path.exists(os.path.join(d, "out")) and not os.path.exists(os.path.join(d, "output")),
              f"{what}: nothing written")


with tempfile.TemporaryDirectory() as tmp:
    for name, (extra, mode, needles) in HOSTILE.items():
        hostile_case(tmp, name, extra, mode, needles)

    # A process limit on the address space (ulimit -v; a batch system's cgroup likewise) is
    # a limit on the model: a model whose estimate exceeds what the process may still map
    # is refused before anything is allocated or written.
    d = os.path.join(tmp, "address_space")
    os.makedirs(d)
    with open(os.path.join(d, "scene.prm"), "w") as f:
        f.write(SMALL + "subsection Mesh\n  set Cells in x = 400\n  set Cells in y = 400\nend\n")
    limit = 800 * 1048576  # the estimate is about 1 GiB, more than the process may map
    for args in (["scene.prm"], ["--check", "scene.prm"]):
        p = subprocess.run([plydem] + args, cwd=d, capture_output=True, text=True,
                           preexec_fn=lambda: resource.setrlimit(resource.RLIMIT_AS, (limit, limit)))
        check(p.returncode == 2 and "address space" in p.stderr and "ulimit -v" in p.stderr
              and "bad_alloc" not in p.stderr and not os.path.exists(os.path.join(d, "output")),
              f"an address-space limit below the model's estimate ({' '.join(args)}): exit {p.returncode}, "
              f"{p.stderr.strip()[:300]!r}, nothing written")

    # A directory given as the scene file is refused, and nothing (./output) is written.
    d = os.path.join(tmp, "directory")
    os.makedirs(os.path.join(d, "scene_dir"))
    for args in (["scene_dir"], ["--check", "scene_dir"]):
        code, out, err = run(args, d)
        check(code == 2 and "scene_dir" in err and "directory" in err and not os.path.exists(os.path.join(d, "output")),
              f"a directory as the scene file ({' '.join(args)}): exit {code}, {err.strip()!r}, nothing written")

    # --check lists overridden entries with their lines, and warns above 1e8 steps.
    d = os.path.join(tmp, "overrides")
    os.makedirs(os.path.join(d, "sub"))
    with open(os.path.join(d, "sub", "common.prm"), "w") as f:
        f.write("# shared settings\nsubsection Time\n  set End time = 3e-6\nend\n")
    with open(os.path.join(d, "scene.prm"), "w") as f:
        f.write(SMALL + "INCLUDE sub/common.prm\nsubsection Time\n  set End time = 4e-6\nend\n")
    line = SMALL.splitlines().index("  set End time = 2e-6") + 1
    n = len(SMALL.splitlines())
    code, out, err = run(["--check", "scene.prm"], d)
    check(code == 0 and f"overridden: 'Time / End time' = 2e-6 (line {line}) by 3e-6 (sub/common.prm line 3)" in out
          and f"overridden: 'Time / End time' = 3e-6 (sub/common.prm line 3) by 4e-6 (line {n + 3})" in out
          and " to 4e-06 s" in out,
          f"--check lists overridden entries (an INCLUDE below the scene's directory is read): exit {code} {err.strip()}")
    with open(os.path.join(d, "many.prm"), "w") as f:
        f.write(SMALL + "subsection Time\n  set Time step = 1e-14\nend\n")
    code, out, err = run(["--check", "many.prm"], d)
    check(code == 0 and "WARNING: more than 1e+08 steps" in out, f"--check warns above 1e8 steps: exit {code} {err.strip()}")
    with open(os.path.join(d, "shipped.prm"), "w") as f:
        f.write(f"INCLUDE {os.path.join(source, 'prm', 'quickstart.prm')}\n")
    code, out, err = run(["--check", "shipped.prm"], d)
    check(code == 0 and "plies            4" in out, f"INCLUDE of a scene under prm/ by its absolute name: exit {code} {err.strip()}")
    # An unknown subsection or entry in an included file (two levels deep) is reported
    # against that file and its own line, with the INCLUDEs that reached it; in the top
    # file against its own line.
    with open(os.path.join(d, "sub", "inner.prm"), "w") as f:
        f.write("# three lines\nsubsection Nonsense\nend\n")
    with open(os.path.join(d, "sub", "outer.prm"), "w") as f:
        f.write("# one level\nINCLUDE inner.prm\n")
    with open(os.path.join(d, "nested.prm"), "w") as f:
        f.write(SMALL + "INCLUDE sub/outer.prm\n")
    chain = f"(INCLUDE in nested.prm line {n + 1}, INCLUDE in sub/outer.prm line 2)"
    for what, text, where in (
            ("an unknown subsection", "# three lines\nsubsection Nonsense\nend\n", "Line <2> of file <inner.prm> " + chain),
            ("an unknown entry", "subsection Time\n  set Bogus = 1\nend\n", "Line <2> of file <inner.prm> " + chain)):
        with open(os.path.join(d, "sub", "inner.prm"), "w") as f:
            f.write(text)
        code, out, err = run(["--check", "nested.prm"], d)
        check(code == 2 and err.startswith("plydem: bad input in inner.prm:") and where in err,
              f"{what} in an included file: exit {code}, named with its own line and the INCLUDE chain: {err.strip()[:300]}")
    with open(os.path.join(d, "top.prm"), "w") as f:
        f.write(SMALL + "subsection Nonsense\nend\n")
    code, out, err = run(["--check", "top.prm"], d)
    check(code == 2 and f"Line <{n + 1}> of file <top.prm>: There is no such subsection" in err,
          f"an unknown subsection in the top file: exit {code}, its line: {err.strip()[:200]}")

# What a parameter file is: blank lines, '#' comments, 'subsection NAME', 'set ENTRY =
# VALUE', 'end' and 'INCLUDE FILE'. Any other line makes it none, and no line of it is
# quoted (a shell script's secret); a UTF-8 byte-order mark is accepted, UTF-16 named.
with tempfile.TemporaryDirectory() as tmp:
    SECRET = "hunter2-s3cret-token"
    not_scenes = {
        "shell script": ("deploy.sh", f"#!/bin/sh\nset -euo pipefail\nexport API_TOKEN={SECRET}\n".encode()),
        "scene with a stray line": ("stray.prm", (SMALL + SECRET + "\n").encode()),
        "set without '='": ("noeq.prm", f"subsection Time\n  set {SECRET}\nend\n".encode()),
        "UTF-16 scene": ("utf16.prm", SMALL.encode("utf-16")),
    }
    for name, (file, data) in not_scenes.items():
        with open(os.path.join(tmp, file), "wb") as f:
            f.write(data)
        for args in ([file], ["--check", file]):
            code, out, err = run(args, tmp)
            check(code == 2 and file in err and SECRET not in err and SECRET not in out
                  and ("not a parameter file" in err or "UTF-16" in err)
                  and not os.path.exists(os.path.join(tmp, "out")),
                  f"{name} ({' '.join(args)}): exit {code}, refused without quoting it: {err.strip()[:300]!r}")
    with open(os.path.join(tmp, "stray.prm"), "wb") as f:
        f.write((SMALL + "oops\n").encode())
    code, out, err = run(["--check", "stray.prm"], tmp)
    check(code == 2 and f"line {len(SMALL.splitlines()) + 1}" in err and "oops" not in err,
          f"a stray line is named by its line number only: {err.strip()[:200]!r}")
    with open(os.path.join(tmp, "bom.prm"), "wb") as f:
        f.write(b"\xef\xbb\xbf" + SMALL.encode())
    code, out, err = run(["--check", "bom.prm"], tmp)
    check(code == 0 and "valid" in out, f"a scene with a UTF-8 byte-order mark is read: exit {code} {err.strip()[:200]}")

    # Options without their value say so; --include-dir lets a scene include files below it.
    for option in ("--threads", "--restart", "--include-dir"):
        code, out, err = run(["scene.prm", option], tmp)
        check(code == 2 and f"'{option}' needs a value" in err and "unknown option" not in err,
              f"{option} without a value: exit {code}, {err.strip().splitlines()[0] if err.strip() else ''!r}")
    os.makedirs(os.path.join(tmp, "runs"))
    os.makedirs(os.path.join(tmp, "base"))
    with open(os.path.join(tmp, "base", "plate.prm"), "w") as f:
        f.write(SMALL)
    with open(os.path.join(tmp, "runs", "scene.prm"), "w") as f:
        f.write(f"INCLUDE {os.path.join(tmp, 'base', 'plate.prm')}\nsubsection Time\n  set End time = 1e-6\nend\n")
    code, out, err = run(["--check", "runs/scene.prm"], tmp)
    check(code == 2 and "--include-dir" in err, f"an INCLUDE beside the scene's directory is refused: exit {code}")
    code, out, err = run(["--check", "--include-dir", "base", "runs/scene.prm"], tmp)
    check(code == 0 and "valid" in out, f"... and read with --include-dir: exit {code} {err.strip()[:200]}")
    code, out, err = run(["--check", "--include-dir", "nowhere", "runs/scene.prm"], tmp)
    check(code == 2 and "--include-dir 'nowhere'" in err, f"--include-dir of no directory: exit {code} {err.strip()[:200]}")

    # A scene in which nothing ever loads the model says so (--check and the run); a
    # thread count the scene gives is honoured on a small model.
    unloaded = {"no load": SMALL + "subsection Load 1\n  set Type = none\nend\n",
                "an impactor 1 m away": SMALL + "subsection Load 1\n  set Type = none\nend\n"
                "subsection Impactor\n  set Shape = hemisphere\n  set Radius = 0.004\n  set Mass = 1\n"
                "  set Velocity = 1\n  set Gap = 1\n  set Position = 0.005, 0.005\nend\n",
                "a zero amplitude": SMALL + "subsection Load 1\n  set Time function = expr(0)\nend\n"}
    for name, text in unloaded.items():
        with open(os.path.join(tmp, "unloaded.prm"), "w") as f:
            f.write(text + "subsection Output\n  set Directory = unloaded_out\nend\n")
        code, out, err = run(["--check", "unloaded.prm"], tmp)
        check(code == 0 and "WARNING: nothing loads the model" in out and
              ("impactor" in out.split("nothing loads")[1]) == ("impactor" in name),
              f"--check of a scene with {name} warns that nothing loads it: exit {code}")
    code, out, err = run(["unloaded.prm"], tmp)
    check(code == 0 and "WARNING: nothing loads the model" in out, f"... and so does the run: exit {code}")
    with open(os.path.join(tmp, "loaded.prm"), "w") as f:
        f.write(SMALL + "subsection Time\n  set Threads = 2\nend\nsubsection Output\n  set Directory = loaded_out\nend\n")
    code, out, err = run(["--check", "loaded.prm"], tmp)
    check(code == 0 and "nothing loads" not in out, f"a loaded scene has no such warning: exit {code}")
    code, out, err = run(["loaded.prm"], tmp)
    check(code == 0 and "2 thread(s)" in out, f"'Time / Threads = 2' on a small model runs 2 threads: {out.splitlines()[:1]}")

with tempfile.TemporaryDirectory() as tmp:
    for name, (extra, entry) in BAD.items():
        d = os.path.join(tmp, name.replace(" ", "_"))
        os.makedirs(d)
        with open(os.path.join(d, "scene.prm"), "w") as f:
            f.write(SMALL + extra)
        code, out, err = run(["scene.prm"], d)
        check(code == 2, f"{name}: exit code {code} (expected 2)")
        check(entry in err and "scene.prm" in err, f"{name}: message names the file and '{entry}': {err.strip()!r}")
        check(not os.path.exists(os.path.join(d, "out")), f"{name}: nothing written")

    code, out, err = run(["missing.prm"], tmp)
    check(code == 2 and "missing.prm" in err, f"missing scene file: exit {code}, {err.strip()!r}")
    code, out, err = run(["--bogus"], tmp)
    check(code == 2, f"unknown option: exit {code}")

    # A good scene: --check, then a run and its outputs.
    d = os.path.join(tmp, "good")
    os.makedirs(d)
    with open(os.path.join(d, "scene.prm"), "w") as f:
        f.write(SMALL)
    code, out, err = run(["--check", "scene.prm"], d)
    check(code == 0 and all(k in out for k in ["plies            2", "cells            32", "interface pairs",
                                                "stable step", "limited by", "memory estimate"]),
          f"--check reports the model: exit {code}")
    check(not os.path.exists(os.path.join(d, "out")), "--check writes nothing")
    with open(os.path.join(d, "debond.prm"), "w") as f:
        f.write(SMALL + "subsection Interfaces\n  set Law = mi-crisfield\n  set Normal strength = 80e6\n"
                "  set Shear strength = 100e6\n  set Mode I fracture energy = 969\n  set Mode II fracture energy = 1719\n"
                "end\n")
    code, out, err = run(["--check", "debond.prm"], d)
    zone = [l for l in out.splitlines() if "mode I  peak load" in l]
    check(code == 0 and "mode I  cohesive zone length" in out and zone and "WARNING: beyond 5 %" in zone[0]
          and "x the cells along the crack" in out,
          f"--check of a debonding interface reports the cohesive zone, warns when it is unresolved and says "
          f"what would resolve it: exit {code}")
    with open(os.path.join(d, "debond.prm"), "a") as f:
        f.write("subsection Output\n  set Directory = debond_out\nend\n")
    code, out, err = run(["--quiet", "debond.prm"], d)
    header = open(os.path.join(d, "debond_out", "history.csv")).readline()
    s = json.load(open(os.path.join(d, "debond_out", "summary.json")))
    vtu = open(os.path.join(d, "debond_out", "interfaces_00001.vtu")).read()
    check(code == 0 and "interface1_debonded_area" in header and "interface1_fracture_energy" in header and
          s["interfaces"][0]["interface"] == 1 and all(n in vtu for n in ["damage", "kappa", "debonded", "mode_mixity"]),
          "a debonding run reports debonded area and energies per interface and writes damage, kappa, debonded, "
          "mode mixity")
    # Where the damage went: the quick start at 4 x its load delaminates into its graded
    # mesh's coarse cells, where its zone spans fewer than the 3.4 cells that --check's
    # bands accept for degree-1 nodal points (from 1.25 mm): the run measures the largest
    # damaged cell (at most the mesh's largest, 1.85 mm) and warns; as shipped its damage
    # stays in finer cells.
    with open(os.path.join(d, "qs4.prm"), "w") as f:
        f.write(f"include {os.path.join(source, 'prm', 'quickstart.prm')}\nsubsection Load 1\n"
                " set Force = 0, 0, -5000\nend\nsubsection Output\n set Directory = qs4_out\n"
                " set Write VTU = false\nend\n")
    code, out, err = run(["--quiet", "qs4.prm"], d)
    cells = [i["largest_damaged_cell"] for i in json.load(open(os.path.join(d, "qs4_out", "summary.json")))["interfaces"]]
    said = (out + err).count("damage reached cells")
    check(code == 0 and all(1.25e-3 < c <= 1.86e-3 for c in cells) and said == 3,
          f"a run whose damage reaches cells too coarse for its zone says so: exit {code}, largest damaged cells "
          f"{cells}, {said} warnings")
    # Laws per interface: in a three-ply scene the lower interface debonds, the upper
    # stays tied, and only the lower appears in the history as a debonding interface.
    with open(os.path.join(d, "mixed.prm"), "w") as f:
        f.write(SMALL + "subsection Laminate\n  set Layup = 0/90/0\nend\n"
                "subsection Interfaces\n  set Law = benzeggagh-kenane, tied\n  set Normal strength = 80e6\n"
                "  set Shear strength = 100e6, 0\n  set Mode I fracture energy = 969\n"
                "  set Mode II fracture energy = 1719\nend\nsubsection Output\n  set Directory = mixed_out\nend\n")
    code, out, err = run(["--check", "mixed.prm"], d)
    check(code == 0 and "interface 1 (plies 1/2): benzeggagh-kenane" in out and "interface 2 (plies 2/3): tied" in out,
          f"--check shows one law per interface: exit {code}")
    code, out, err = run(["--quiet", "mixed.prm"], d)
    header = open(os.path.join(d, "mixed_out", "history.csv")).readline()
    check(code == 0 and "interface1_debonded_area" in header and "interface2_" not in header,
          "a scene with laws per interface runs and reports only its debonding interface")
    code, out, err = run(["--quiet", "scene.prm"], d)
    check(code == 0, f"run: exit code {code} {err.strip()}")
    o = os.path.join(d, "out")
    for f in ["plies.pvd", "interfaces.pvd", "history.csv", "summary.json", "plies_00000.pvtu", "ply1_00000.vtu",
              "ply2_00002.vtu", "interfaces_00001.vtu"]:
        check(os.path.exists(os.path.join(o, f)), f"run writes {f}")
    s = json.load(open(os.path.join(o, "summary.json")))
    for k in ["steps", "end_time", "time_step", "time_step_limited_by", "cells", "nodes", "wall_seconds",
              "element_steps_per_second", "energies", "balance_error"]:
        check(k in s, f"summary.json has '{k}'")
    check(s["status"] == "completed" and s["cells"] == 32 and s["end_time"] >= 2e-6, "summary.json: completed, 32 cells")
    check(s["balance_error"] < 0.01, f"summary.json: energy balance error {s['balance_error']:.3g} < 1 %")
    header = open(os.path.join(o, "history.csv")).readline().strip().split(",")
    check(header[:3] == ["time", "kinetic", "strain"] and "tip_uz" in header and "reaction_z" in header,
          "history.csv has energies, reactions and the probe")
    vtu = open(os.path.join(o, "ply1_00001.vtu")).read()
    check(all(n in vtu for n in ["displacement", "velocity", "strain_11", "stress_12", "ply"]), "ply VTU fields")

    # Numerical failure: a finite load amplitude that after 1 us is large enough to make
    # the displacements overflow (a NaN amplitude is refused as input).
    d = os.path.join(tmp, "nan")
    os.makedirs(d)
    with open(os.path.join(d, "scene.prm"), "w") as f:
        f.write(SMALL + "subsection Load 1\n  set Time function = expr(t < 1e-6 ? 1 : 1e300)\nend\n")
    code, out, err = run(["scene.prm"], d)
    check(code == 3, f"NaN load: exit code {code} (expected 3)")
    check("non-finite" in out and "t = " in out and ("in the loads" in out or "first in ply" in out),
          "NaN load: the message says what, when and where")
    s = json.load(open(os.path.join(d, "out", "summary.json")))
    check(s["status"] == "numerical_failure", "NaN load: summary says numerical_failure")
    good = os.path.join(d, "out", "ply1_last_good.vtu")
    check(os.path.exists(good) and "nan" not in open(good).read().lower(), "NaN load: last good state written, no NaN in it")

    # Plasticity: the VTU carries its fields; a return mapping that cannot converge
    # (one Newton iteration, no substeps, strengths a million times too low) exits 3.
    plastic = SMALL + ("subsection Plasticity\n  set Model = hoffman\nend\n"
                       "subsection Load 1\n  set Force = 0, 0, -2000\nend\n")
    d = os.path.join(tmp, "plastic")
    os.makedirs(d)
    with open(os.path.join(d, "scene.prm"), "w") as f:
        f.write(plastic)
    code, out, err = run(["--quiet", "scene.prm"], d)
    check(code == 0, f"plastic run: exit code {code} {err.strip()}")
    vtu = open(os.path.join(d, "out", "ply1_00002.vtu")).read()
    check(all(n in vtu for n in ["hoffman_index", "equivalent_plastic_strain", "plastic_strain_12"]),
          "plastic run: VTU has the Hoffman index, equivalent plastic strain and plastic strain")
    s = json.load(open(os.path.join(d, "out", "summary.json")))
    check(s["energies"]["plastic_dissipation"] > 0, f"plastic run: dissipation {s['energies']['plastic_dissipation']:.3g} J")
    d = os.path.join(tmp, "plastic_fail")
    os.makedirs(d)
    with open(os.path.join(d, "scene.prm"), "w") as f:
        f.write(plastic + "subsection Plasticity\n  set Maximum iterations = 1\n  set Maximum substeps = 1\nend\n"
                "subsection User material\n  set Xt = 1150\n  set Xc = 1120\n  set Yt = 40\n  set Yc = 170\n"
                "  set Zt = 40\n  set Zc = 170\n  set S12 = 100\n  set S13 = 100\n  set S23 = 68\nend\n"
                "subsection Laminate\n  set Material = user\nend\n")
    code, out, err = run(["scene.prm"], d)
    check(code == 3 and "Hoffman return mapping did not converge in ply" in out and "cell" in out,
          f"return mapping failure: exit code {code} (expected 3), says where")
    check(os.path.exists(os.path.join(d, "out", "ply1_last_good.vtu")), "return mapping failure: last good state written")

# --check says what a frame every step costs, and the blow-up of an absurd initial
# velocity is caught within a few steps with the state before it.
with tempfile.TemporaryDirectory() as tmp:
    quick = open(os.path.join(source, "prm", "quickstart.prm")).read()
    with open(os.path.join(tmp, "frames.prm"), "w") as f:
        f.write(quick + "subsection Output\n  set VTU interval = 1e-12\n  set Directory = out\nend\n")
    code, out, err = run(["--check", "frames.prm"], tmp)
    check(code == 0 and "WARNING: 'Output / VTU interval'" in out and not os.path.exists(os.path.join(tmp, "out")),
          "--check warns of a VTU interval below the time step and writes nothing")
    with open(os.path.join(tmp, "fast.prm"), "w") as f:
        f.write(quick + "subsection Initial velocity 1\n  set Region = 1\n  set Velocity z = 1e6\nend\n"
                "subsection Output\n  set Directory = out\nend\n")
    code, out, err = run(["--threads", "1", "fast.prm"], tmp)
    m = re.search(r"at step (\d+)", out)
    # Caught as an energy blow-up or as cells stretched beyond any laminate's strain.
    check(code == 3 and ("energy blow-up" in out or "cells stretched" in out) and m and
          int(m.group(1)) <= 20 and "e+" in out,
          f"1e6 m/s initial velocity: exit {code}, caught at step {m.group(1) if m else '?'} "
          "(engineering notation)")
    check(os.path.exists(os.path.join(tmp, "out", "ply1_last_good.vtu")), "1e6 m/s: last good state written")
    # A load of 1e10 N with a row every step: the blow-up is caught where it starts (the
    # kinetic energy turns negative), the last good state is a step before the failing
    # one, and history.csv holds no row of the failing step or after it.
    with open(os.path.join(tmp, "huge.prm"), "w") as f:
        f.write(quick + "subsection Load 1\n  set Force = 0, 0, -1e10\nend\n"
                "subsection Output\n  set Directory = huge_out\n  set History interval = 0\nend\n")
    code, out, err = run(["--threads", "1", "huge.prm"], tmp)
    m = re.search(r"at step (\d+), t = (\S+) s.*last good state \(step (\d+), t = (\S+) s\)", out)
    with open(os.path.join(tmp, "huge_out", "history.csv")) as f:
        hist = [l.split(",") for l in f.read().splitlines()[1:]]
    check(code == 3 and m and int(m.group(3)) < int(m.group(1)),
          f"1e10 N load: exit {code}, failing step {m.group(1) if m else '?'}, "
          f"last good step {m.group(3) if m else '?'} (a step before it)")
    check(m and hist and all(float(r[1]) >= 0 for r in hist) and
          float(hist[-1][0]) <= float(m.group(4)) * (1 + 1e-3) < float(m.group(2)),
          f"1e10 N load: {len(hist)} history rows, none of the failing step, no negative kinetic energy "
          f"(last row t = {hist[-1][0] if hist else '?'} s)")
    with open(os.path.join(tmp, "far.prm"), "w") as f:
        f.write(quick + "subsection Load 1\n  set Type = point\n  set Point = 100, 0, 0\nend\n"
                "subsection Output\n  set Directory = far_out\nend\n")
    code, out, err = run(["--check", "far.prm"], tmp)
    check(code == 2 and "Load 1 / Point" in err and not os.path.exists(os.path.join(tmp, "far_out")),
          f"a point force 100 m off the body: exit {code}, names the entry, writes nothing")

# The parameter reference is generated from the declarations.
code, out, err = run(["--print-parameters"], source)
doc = open(os.path.join(source, "doc", "parameters.md")).read()
check(code == 0 and out == doc, "doc/parameters.md equals `plydem --print-parameters` (run scripts/gen-parameters.sh)")
code, out, err = run(["--help"], source)
check(code == 0 and "--check" in out, "--help")

print(f"{'OK' if failures == 0 else 'FAILED'}: {failures} check(s) failed")
sys.exit(1 if failures else 0)
