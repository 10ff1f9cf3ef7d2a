#!/usr/bin/env python3
"""Cracks along the fibres of off-axis plies on fibre-aligned meshes (doc/theory.md §8f,
doc/verification.md "Fibre-aligned meshes").

1. The meshes: for 45, -45, 30 and 60 degree plies of hexahedra and of wedges, most cell
   edges run along or across the fibres, the fibre lines reach the plan's edges, the
   smallest edge is not a sliver, and the mesh covers the plan.
2. A 45, -45 and 30 degree T300/976 strip pulled along x (sigma_xx alone: one end free
   to slide in y) cracks first at sigma_c = 1 / sqrt((sin^2 t / Yt)^2 + (sin t cos t /
   S12)^2), the stress at which the matrix plane of the fibres reaches its quadratic
   criterion (within 1.5 %), with the traction ratio of that plane; every cracked facet
   is a matrix facet along the fibres (within 5 degrees); the strip comes apart, and the
   energy given to the cracks lies between G(mix) x the fully open area and G(mix) x
   all the cracked area, G(mix) = c^2 G_Ic + s^2 G_IIc for the plane's mode mix.
3. The same 45 degree strip compressed along x cracks only when the shear on its matrix
   plane reaches the shear strength (compression adds nothing to the criterion).
4. A [45/-45]s strip pulled along x cracks in its plies along each ply's own fibres.
5. A [45/-45]s plate struck hard breaks fibres under the striker, across the fibres, in
   the plies in tension.
Every run keeps its energy balance within 0.5 %.
usage: fibre_aligned_fracture.py PLYDEM SOURCE_DIR WORK_DIR"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts"))
from fracture_scenes import section, run, history, summary, frames, faces  # noqa: E402
from fracture_tools import Checks  # noqa: E402
from plot_ply_mesh import bottom_edges as edges_of  # noqa: E402

plydem, source, work = os.path.abspath(sys.argv[1]), sys.argv[2], os.path.abspath(sys.argv[3])
os.makedirs(work, exist_ok=True)
check = Checks()
Yt, S12, G_Ic, G_IIc = 40e6, 100e6, 80.0, 250.0  # T300/976 preset; the matrix G below
Lx, Ly, t_ply = 4e-3, 2e-3, 0.5e-3


def strip(layup, velocity, end, cell_type="hexahedron", plan=(Lx, Ly, 16, 8)):
    return (section("Laminate", Length_x=plan[0], Length_y=plan[1], Layup=layup,
                    Ply_thickness=t_ply, Material="T300/976")
            + section("Mesh", Cells_in_x=plan[2], Cells_in_y=plan[3],
                      **{"In-plane_mesh": "fibre-aligned"}, Cell_type=cell_type)
            + section("Interfaces", Law="tied")
            + section("Fracture", Plies="true", Matrix_mode_I_fracture_energy=G_Ic,
                      Matrix_mode_II_fracture_energy=G_IIc, Fibre_fracture_energy=40000)
            # x = 0 held in x, one edge of it in y; the pulled end free in y: sigma_xx alone.
            + section("Boundary condition 1", Type="symmetry", Region="x < 1e-9", Components="x")
            + section("Boundary condition 2", Type="fixed", Region="x < 1e-9 && y < 1e-9",
                      Components="y")
            + section("Boundary condition 3", Type="symmetry", Region="z < 1e-9", Components="z")
            + section("Boundary condition 4", Type="velocity", Region=f"x > {Lx} - 1e-9",
                      Components="x", Value=f"{velocity}, 0, 0", Time_function="ramp(10e-6)")
            + section("Time", End_time=end)
            + section("Output", VTU_interval="2e-6", History_interval="2e-7"))


def meshes():
    """A 10 x 6 mm plan of 0.25 mm cells: away from the outline (1 mm, two lattice cells
    of hexahedra) nearly every edge runs along or across the fibres; the fibre lines
    reach the outline; no edge is a sliver."""
    X, Y, h = 10e-3, 6e-3, 0.25e-3
    for cell_type in ("hexahedron", "wedge"):
        for angle in (45, -45, 30, 60):
            name = f"mesh_{cell_type}_{angle}"
            out, err, code = run(plydem, strip(str(angle), 0.1, 1e-8, cell_type, (X, Y, 40, 24)),
                                 work, name)
            check(code == 0, f"{name}: exit code {code} {err[-300:]}")
            if code != 0:
                continue
            edges = edges_of(os.path.join(work, name, "ply1_00000.vtu"))
            along = across = inner = 0
            shortest, reach = 1.0, set()
            for p, q in edges:
                d = math.degrees(math.atan2(q[1] - p[1], q[0] - p[0])) - angle
                d %= 180
                shortest = min(shortest, math.hypot(q[0] - p[0], q[1] - p[1]))
                on_outline = [min(r[0], X - r[0], r[1], Y - r[1]) < 1e-9 for r in (p, q)]
                if min(d, 180 - d) < 5 and any(on_outline):
                    r = p if on_outline[0] else q
                    reach.add(round(r[0] * math.sin(math.radians(angle)) - r[1] * math.cos(math.radians(angle)), 7))
                if min(min(r[0], X - r[0], r[1], Y - r[1]) for r in (p, q)) < 1e-3:
                    continue
                inner += 1
                along += min(d, 180 - d) < 5
                across += abs(d - 90) < 5
            # Each cell of the lattice owns one edge along the fibres and one across, and as
            # wedges a diagonal: 50 % each way, or a third.
            least = 0.45 if cell_type == "hexahedron" else 0.3
            check(along / inner > least and across / inner > least,
                  f"{name}: of {inner} edges 1 mm or more inside, {100 * along / inner:.1f} % along "
                  f"the fibres, {100 * across / inner:.1f} % across (limit {100 * least:.0f} %)")
            check(len(reach) >= 10, f"{name}: {len(reach)} fibre lines reach the outline (at least 10)")
            check(shortest > 0.15 * h, f"{name}: shortest edge {shortest * 1e3:.3f} mm, "
                  f"{shortest / h:.2f} of the cell size {h * 1e3:.3f} mm (limit 0.15)")


def mixed_mode(angle):
    """sigma_c of the strip, the plane's traction ratio and G(mix) (doc/theory.md §8d)."""
    s, c = abs(math.sin(math.radians(angle))), abs(math.cos(math.radians(angle)))
    n, t = s * s / Yt, s * c / S12  # tractions per unit sigma_xx over the strengths
    sigma = 1 / math.hypot(n, t)
    w_I, w_II = n * n / (n * n + t * t), t * t / (n * n + t * t)
    return sigma, (s * s) / (s * c), w_I * G_Ic + w_II * G_IIc


def face_area(corners):
    area = 0
    for k in range(1, len(corners) - 1):
        u = [corners[k][j] - corners[0][j] for j in range(3)]
        v = [corners[k + 1][j] - corners[0][j] for j in range(3)]
        w = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
        area += 0.5 * math.sqrt(sum(x * x for x in w))
    return area


def crack_faces(name, first=False):
    """(ply, kind, in-plane direction in degrees, area, fully open) of every crack face
    of the last frame, or of the first that has any (its faces have barely moved: the
    pieces of a strip that has come apart turn)."""
    out = []
    series = [f for t, f in frames(work, name)]
    if first:
        series = [f for f in series if faces(f)[1]][:1]
    a, corners = faces(series[-1])
    for i, c in enumerate(corners):
        # A vertical face: its horizontal edge (largest in-plane extent) gives its direction.
        best = max(((p, q) for p in c for q in c), key=lambda e: math.hypot(e[1][0] - e[0][0], e[1][1] - e[0][1]))
        direction = math.degrees(math.atan2(best[1][1] - best[0][1], best[1][0] - best[0][0]))
        vertical = max(p[2] for p in c) - min(p[2] for p in c) > 0.5 * t_ply / 2
        out.append((int(a["ply"][i][0]), a["crack_kind"][i][0], direction if vertical else None,
                    face_area(c), a["debonded"][i][0] >= 1))
    return out


def along(direction, angle):
    d = (direction - angle) % 180
    return min(d, 180 - d) < 5


def tension(angle):
    name = f"strip_{angle}"
    sigma_c, ratio, G = mixed_mode(angle)
    out, err, code = run(plydem, strip(str(angle), 0.1, 400e-6), work, name)
    check(code == 0, f"{name}: exit code {code} {err[-300:]}")
    if code != 0:
        return
    h, s = history(work, name), summary(work, name)
    first = next(i for i, r in enumerate(h) if r["ply1_cracked_facets"] > 0)
    sigma = max(abs(r["bc4_reaction_x"]) for r in h[:first + 1]) / (Ly * t_ply)
    check(abs(sigma / sigma_c - 1) < 0.015,
          f"{name}: first crack at sigma_xx = {sigma / 1e6:.2f} MPa, sigma_c = {sigma_c / 1e6:.2f} MPa "
          f"({100 * (sigma / sigma_c - 1):+.2f} %, limit 1.5 %)")
    c = s["cracks"][0]
    fc = c["first_crack"]
    got = fc["normal_traction"] / fc["shear_traction"]
    check(abs(got / ratio - 1) < 0.03,
          f"{name}: first crack traction ratio t_n / t_s = {got:.3f}, the fibre plane's {ratio:.3f} (limit 3 %)")
    fs, early = crack_faces(name), crack_faces(name, first=True)
    bad = [f for f in early if f[2] is not None and not along(f[2], angle)]
    check(early and not bad, f"{name}: of the {len(early)} first crack faces, {len(bad)} not along the fibres (5 degrees)")
    check(fs and all(f[1] == 0 for f in fs), f"{name}: all {len(fs)} crack faces are matrix cracks")
    full = sum(f[3] for f in fs if f[4])
    cut = Ly / abs(math.sin(math.radians(angle))) * t_ply
    check(s["fragments"] >= 2 and full >= 0.99 * cut,
          f"{name}: {s['fragments']} fragments, fully open crack area {full * 1e6:.3f} mm^2 "
          f"(a cut across the strip along the fibres: {cut * 1e6:.3f} mm^2)")
    given = c["crack_release"] - c["crack_insertion"]
    check(G * full * 0.99 <= given <= G * c["crack_area"] * 1.01,
          f"{name}: energy given to the cracks {given * 1e6:.2f} uJ between G(mix) x open area "
          f"{G * full * 1e6:.2f} and G(mix) x cracked area {G * c['crack_area'] * 1e6:.2f} uJ "
          f"(G(mix) = {G:.1f} J/m^2)")
    check(s["max_balance_error"] < 0.005, f"{name}: energy balance within {100 * s['max_balance_error']:.3f} % (limit 0.5 %)")


def compression():
    """Compression along x: the matrix plane carries t_n < 0 and t_s = |sigma| / 2, so
    the first crack waits for the shear alone, at |sigma| = S12 / (sin t cos t). A matrix
    shear strength of 40 MPa keeps the strain near that of the tension runs: the strip's
    end, held flat, cannot take the rotation its shear coupling asks for, which raises
    the stress at its edges in proportion to the strain (-4.7 % at S12 = 100 MPa, -1.8 %
    at 40 MPa; -0.6 % and -1.2 % in the tension runs)."""
    name = "strip_45_compressed"
    S = 40e6
    sigma_shear = S / (math.sin(math.radians(45)) * math.cos(math.radians(45)))
    text = strip("45", -0.1, 300e-6).replace("Fibre fracture energy", "Matrix shear strength = 40e6\n set Fibre fracture energy")
    out, err, code = run(plydem, text, work, name)
    check(code == 0, f"{name}: exit code {code} {err[-300:]}")
    if code != 0:
        return
    h = history(work, name)
    first = next((i for i, r in enumerate(h) if r["ply1_cracked_facets"] > 0), len(h) - 1)
    sigma = max(abs(r["bc4_reaction_x"]) for r in h[:first + 1]) / (Ly * t_ply)
    cracked = h[first]["ply1_cracked_facets"] > 0
    check(cracked and abs(sigma / sigma_shear - 1) < 0.025,
          f"{name}: first crack at {sigma / 1e6:.1f} MPa of compression, S12 / (sin cos) = "
          f"{sigma_shear / 1e6:.1f} MPa ({100 * (sigma / sigma_shear - 1):+.2f} %, limit 2.5 %; "
          f"{'cracked' if cracked else 'no crack'})")


def laminate():
    name = "strip_pm45"
    out, err, code = run(plydem, strip("[45/-45]s", 0.1, 300e-6), work, name)
    check(code == 0, f"{name}: exit code {code} {err[-300:]}")
    if code != 0:
        return
    fs, early = crack_faces(name), crack_faces(name, first=True)
    angles = {1: 45, 2: -45, 3: -45, 4: 45}
    plies = {f[0] for f in fs}
    bad = [f for f in early if f[2] is not None and not along(f[2], angles[f[0]])]
    check({angles[p] for p in plies} == {45, -45} and all(f[1] == 0 for f in fs),
          f"{name}: matrix crack faces in plies {sorted(plies)} (of both angles)")
    check(early and not bad, f"{name}: of the {len(early)} first crack faces, {len(bad)} not along their ply's fibres")
    s = summary(work, name)
    check(s["max_balance_error"] < 0.005, f"{name}: energy balance within {100 * s['max_balance_error']:.3f} % (limit 0.5 %)")


def striker():
    """A 20 x 20 mm [45/-45]s plate, clamped, struck at 30 m/s by a 50 g hemisphere of
    5 mm: the bottom plies, in tension under the striker, break their fibres there (a
    fibre tensile strength of 500 MPa brings the first breaks within 10 us on this
    coarse mesh)."""
    name = "striker_pm45"
    text = (section("Laminate", Length_x=0.02, Length_y=0.02, Layup="[45/-45]s",
                    Ply_thickness=t_ply, Material="T300/976")
            + section("Mesh", Cells_in_x=16, Cells_in_y=16, Grading="point",
                      Grading_point="0.01, 0.01", Grading_exponent=1.5,
                      **{"In-plane_mesh": "fibre-aligned"})
            + section("Interfaces", Law="tied", Intact_points="tie")
            + section("Fracture", Plies="true", Matrix_mode_I_fracture_energy=G_Ic,
                      Matrix_mode_II_fracture_energy=G_IIc, Fibre_fracture_energy=40000,
                      Fibre_tensile_strength=500e6)
            + section("Boundary condition 1", Type="fixed",
                      Region="x < 1e-9 || x > 0.02 - 1e-9 || y < 1e-9 || y > 0.02 - 1e-9")
            + section("Impactor", Shape="hemisphere", Radius=0.005, Position="0.01, 0.01",
                      Mass=0.05, Velocity=30)
            + section("Time", End_time=10e-6)
            + section("Output", VTU_interval="1e-6", History_interval="1e-7"))
    out, err, code = run(plydem, text, work, name)
    check(code == 0, f"{name}: exit code {code} {err[-300:]}")
    if code != 0:
        return
    angles = {1: 45, 2: -45, 3: -45, 4: 45}
    breaks = []
    for t, f in frames(work, name):
        a, corners = faces(f)
        for i, c in enumerate(corners):
            if a["crack_kind"][i][0] == 1:
                x = sum(p[0] for p in c) / len(c) - 0.01
                y = sum(p[1] for p in c) / len(c) - 0.01
                breaks.append((t, int(a["ply"][i][0]), math.hypot(x, y), c))
        if breaks:
            break
    check(len(breaks) > 0, f"{name}: {len(breaks)} fibre breaks in the first frame that has any")
    if not breaks:
        return
    plies = {b[1] for b in breaks}
    far = max(b[2] for b in breaks)
    check(plies <= {1, 2} and far < 1e-3,
          f"{name}: the first fibre breaks ({breaks[0][0] * 1e6:.0f} us) in plies {sorted(plies)} "
          f"(the bottom two, in tension), at most {far * 1e3:.2f} mm from the striker's axis (limit 1 mm)")
    across = 0
    for t, ply, r, c in breaks:
        best = max(((p, q) for p in c for q in c), key=lambda e: math.hypot(e[1][0] - e[0][0], e[1][1] - e[0][1]))
        d = math.degrees(math.atan2(best[1][1] - best[0][1], best[1][0] - best[0][0])) - angles[ply]
        across += abs(d % 180 - 90) < 5
    check(across == len(breaks), f"{name}: {across} of {len(breaks)} fibre-break faces across their ply's fibres")
    s = summary(work, name)
    check(s["max_balance_error"] < 0.005, f"{name}: energy balance within {100 * s['max_balance_error']:.3f} % (limit 0.5 %)")


meshes()
striker()
for a in (45, -45, 30):
    tension(a)
compression()
laminate()
check.finish()
