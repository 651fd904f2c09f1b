"""Peg, hole and plate geometry for the pybullet scene, built as URDF text in SI units.

Why not primitives or a mesh hole (measured while planning, see ``docs/sim3d.md``):

* a concave triangle-mesh hole lets a peg penetrate 13-140 µm into the wall, more than the
  fits we must model: the fit would be fake;
* ``createCollisionShapeArray`` silently keeps only 16 shapes, so the hole wall is a URDF
  link with one ``<collision>`` box per facet (a URDF keeps them all);
* a convex hull is inflated by Bullet's collision margin (1e-3 engine units = 0.1 mm at our
  scale), and ``changeDynamics(collisionMargin=0)`` does not reach a URDF link's hull. The
  peg's hull is therefore *inset* by exactly that margin, so that hull ⊕ margin sphere has the
  nominal radius (its edges become 0.1 mm round, like a deburred real edge).

The hole is a ring of ``n_facets`` boxes whose inner faces are tangent to the nominal hole
circle (an inscribed polygon is exact for a round peg: the peg touches each facet at its
middle). The peg is a hull with ``peg_facets`` vertices on the nominal circle, so its
support radius lies in ``[r cos(pi/N), r]``: for r = 15 mm and N = 128 it is at most
4.5 µm small. Every box lies wholly in material (behind its own facet plane), so the boxes
may overlap each other freely without ever entering the free space of the hole.

A hole is blind: a floor at ``depth``. The plate's top face and each chamfer's top edge are a
separate link, so the scene can make them compliant while the walls, the rest of the chamfers
and the floor stay rigid (``docs/sim3d.md``, flat presses). The rigid body's surface lies
``TOP_TRAVEL`` below the top face, so the compliant top can give way by that much at most; the
top link's shapes reach ``TOP_LAYER`` deep, overlapping the rigid body in material. All dimensions here are in metres; the scene loads the
URDFs with ``globalScaling = units.LENGTH_SCALE``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from peginhole.config import ParameterError
from peginhole.sim import units

HULL_MARGIN = units.from_engine_length(1e-3).item()  # [m] Bullet's hull margin (1e-3 engine units)
PLATE_MARGIN = 0.040  # [m] plate material around each hole, beyond its chamfer
FLOOR_THICKNESS = 0.010  # [m] below a blind hole's floor
WALL_THICKNESS = 0.012  # [m] radial thickness of each facet box (it lies behind its facet)
DUAL_PEG_SPACING = 0.200  # [m] axis distance of the two pegs and holes (paper 001)
ALUMINIUM_DENSITY = 2700.0  # [kg/m^3]
FACET_OVERLAP = 1.1  # [-] tangential half-width of a facet box over the exact polygon half-width


@dataclass(frozen=True)
class PegHoleGeometry:
    """Dimensions of the peg(s) and hole(s), SI.

    ``clearance`` is diametral: hole diameter = peg diameter + clearance (paper 001: 30.00 mm
    hole, 29.96 mm peg → 0.04 mm). A negative clearance is an interference fit and is only
    accepted with ``allow_interference=True`` (physical tests of a blocked fit).
    """

    pegs: int = 1
    peg_diameter: float = 0.030  # [m]
    clearance: float = 0.001  # [m] diametral
    chamfer_width: float = 0.001  # [m] radial width of the hole's chamfer
    chamfer_angle_deg: float = 45.0  # [deg] between the chamfer face and the hole axis
    hole_depth: float = 0.040  # [m]
    peg_length: float = 0.060  # [m]
    peg_chamfer: float = 0.0005  # [m] 45° edge break at the peg tip
    n_facets: int = 48  # convex facets around the hole wall (fewer: faster; 32 let a 200 N push
    # force an interference fit 0.13 mm into the wall, 48 and 64 did not)
    peg_facets: int = 128  # vertices around the peg hull
    allow_interference: bool = False
    peg_collision: str = "cylinder"  # "cylinder" (Bullet's implicit, exact radius) or "hull"

    def __post_init__(self) -> None:
        _check(self)

    @property
    def peg_radius(self) -> float:
        return 0.5 * self.peg_diameter

    @property
    def hole_radius(self) -> float:
        return 0.5 * (self.peg_diameter + self.clearance)

    @property
    def chamfer_height(self) -> float:
        """Axial height of the hole chamfer [m]."""
        if self.chamfer_width == 0.0:
            return 0.0
        return self.chamfer_width / math.tan(math.radians(self.chamfer_angle_deg))

    @property
    def peg_offsets(self) -> np.ndarray:
        """(pegs, 2) xy offsets of the peg axes from the tool axis [m]."""
        if self.pegs == 1:
            return np.zeros((1, 2))
        h = 0.5 * DUAL_PEG_SPACING
        return np.array([[-h, 0.0], [h, 0.0]])

    @property
    def peg_support_error(self) -> float:
        """Largest amount [m] by which the peg hull's radius falls short of the nominal."""
        rv = self.peg_radius - HULL_MARGIN
        return rv * (1.0 - math.cos(math.pi / self.peg_facets))


def _check(g: PegHoleGeometry) -> None:
    if g.pegs not in (1, 2):
        raise ParameterError(f"pegs = {g.pegs!r} is not allowed: choose 1 or 2")
    if not 0.002 <= g.peg_diameter <= 0.08:
        raise ParameterError(f"peg_diameter = {g.peg_diameter * 1e3:g} mm is out of range: allowed [2, 80] mm")
    if g.clearance < 0 and not g.allow_interference:
        raise ParameterError(
            f"clearance = {g.clearance * 1e3:g} mm makes the peg larger than the hole: "
            "pass allow_interference=True for an interference fit")
    if g.clearance > 0.005:
        raise ParameterError(f"clearance = {g.clearance * 1e3:g} mm is out of range: allowed <= 5 mm")
    if -g.clearance >= 0.5 * g.peg_diameter:
        raise ParameterError(f"clearance = {g.clearance * 1e3:g} mm leaves no hole")
    if not 0.0 <= g.chamfer_width <= 0.25 * g.peg_diameter:
        raise ParameterError(
            f"chamfer_mm = {g.chamfer_width * 1e3:g} is out of range: allowed [0, peg_diameter/4]")
    if not 10.0 <= g.chamfer_angle_deg <= 80.0:
        raise ParameterError(f"chamfer_angle_deg = {g.chamfer_angle_deg!r} is out of range: allowed [10, 80]")
    if not 0.002 <= g.hole_depth <= 0.1:
        raise ParameterError(f"hole_depth = {g.hole_depth * 1e3:g} mm is out of range: allowed [2, 100] mm")
    if g.chamfer_height >= g.hole_depth:
        raise ParameterError("chamfer is deeper than the hole: reduce chamfer_mm or raise hole_depth_mm")
    if not g.hole_depth + 0.005 <= g.peg_length <= 0.2:
        raise ParameterError("peg_length must exceed hole_depth by at least 5 mm and be <= 200 mm")
    if not 0.0 <= g.peg_chamfer <= 0.2 * g.peg_diameter:
        raise ParameterError(f"peg_chamfer = {g.peg_chamfer!r} is out of range")
    if g.peg_collision not in ("cylinder", "hull"):
        raise ParameterError(f"peg_collision = {g.peg_collision!r} is not allowed: choose 'cylinder' or 'hull'")
    if g.n_facets < 16 or g.peg_facets < 16:
        raise ParameterError("n_facets and peg_facets must be >= 16")


# ---------------------------------------------------------------------------- peg hull

def peg_hull_vertices(g: PegHoleGeometry) -> np.ndarray:
    """Vertices [m] of the inset peg hull in the peg frame: axis +z, base z=0, tip z=peg_length.

    Inset by ``HULL_MARGIN`` radially and at the tip, so the margin-inflated hull Bullet
    collides with has the nominal radius and length.
    """
    n = g.peg_facets
    m = HULL_MARGIN
    r = g.peg_radius - m
    c = max(g.peg_chamfer, 0.0)
    ang = 2.0 * math.pi * np.arange(n) / n
    cs, sn = np.cos(ang), np.sin(ang)
    tip = g.peg_length - m
    rings = [(r, 0.0), (r, tip - c)]
    if c > 0:
        rings.append((r - c, tip))
    else:
        rings[-1] = (r, tip)
    verts = [np.stack([rr * cs, rr * sn, np.full(n, z)], axis=1) for rr, z in rings]
    return np.concatenate(verts, axis=0)


def write_peg_obj(g: PegHoleGeometry, path: Path) -> None:
    """Write the peg hull as a closed OBJ mesh (faces only matter for the visual)."""
    v = peg_hull_vertices(g)
    n = g.peg_facets
    rings = len(v) // n
    lines = [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in v]
    for k in range(rings - 1):
        for i in range(n):
            a, b = k * n + i + 1, k * n + (i + 1) % n + 1
            lines.append(f"f {a} {b} {b + n} {a + n}")
    lines.append("f " + " ".join(str(i + 1) for i in reversed(range(n))))
    lines.append("f " + " ".join(str((rings - 1) * n + i + 1) for i in range(n)))
    path.write_text("\n".join(lines) + "\n")


# ---------------------------------------------------------------------------- hole plate

def _box(xyz, rpy, size, rgba=None, visual=True) -> str:
    o = f'<origin xyz="{xyz[0]:.9g} {xyz[1]:.9g} {xyz[2]:.9g}" rpy="{rpy[0]:.9g} {rpy[1]:.9g} {rpy[2]:.9g}"/>'
    geom = f'<geometry><box size="{size[0]:.9g} {size[1]:.9g} {size[2]:.9g}"/></geometry>'
    s = f"<collision>{o}{geom}</collision>\n"
    if visual:
        s += f'<visual>{o}{geom}<material name="alu"/></visual>\n'
    return s


def _ring(cx: float, cy: float, n: int, r_in: float, thick: float, z_top: float, z_bot: float,
          visual: bool, phase: float = 0.0) -> list[str]:
    """``n`` boxes whose inner faces are tangent to the circle ``r_in`` (an inscribed polygon)."""
    out = []
    half_w = FACET_OVERLAP * (r_in + thick) * math.tan(math.pi / n)
    rc = r_in + 0.5 * thick
    for i in range(n):
        phi = phase + 2.0 * math.pi * i / n
        out.append(_box((cx + rc * math.cos(phi), cy + rc * math.sin(phi), 0.5 * (z_top + z_bot)), (0, 0, phi),
                        (thick, 2 * half_w, z_top - z_bot), visual=visual))
    return out


def _line_intersection(p1, d1, p2, d2) -> np.ndarray:
    """Intersection of the 2D lines p1 + t d1 and p2 + s d2."""
    A = np.array([[d1[0], -d2[0]], [d1[1], -d2[1]]])
    t = np.linalg.solve(A, np.asarray(p2, float) - np.asarray(p1, float))[0]
    return np.asarray(p1, float) + t * np.asarray(d1, float)


def facet_section(g: PegHoleGeometry, plate_thickness: float, r_out: float, inset: float) -> np.ndarray:
    """(r, z) polygon [m] of one facet's whole section: wall, chamfer cone, top, back, floor.

    The wall, chamfer and top lines are moved ``inset`` into the material, so that Bullet's
    margin (added around the hull) puts the surfaces back at their nominal places. The plate
    builds its shapes from two pieces of it, :func:`rigid_facet_section` and
    :func:`top_facet_section`.
    """
    R, w, h = g.hole_radius, g.chamfer_width, g.chamfer_height
    zb = -plate_thickness
    wall_p, wall_d = (R + inset, 0.0), (0.0, 1.0)
    top_p, top_d = (0.0, -inset), (1.0, 0.0)
    if w > 0:
        beta = math.atan2(w, h)
        n_in = np.array([math.cos(beta), -math.sin(beta)])  # into the material
        cone_p, cone_d = np.array([R, -h]) + inset * n_in, (w, h)
        c1 = _line_intersection(wall_p, wall_d, cone_p, cone_d)
        c2 = _line_intersection(cone_p, cone_d, top_p, top_d)
        pts = [(R + inset, zb), tuple(c1), tuple(c2)]
    else:
        pts = [(R + inset, zb), (R + inset, -inset)]
    pts += [(r_out, -inset), (r_out, zb)]
    return np.array(pts)


def _clip_z(poly: np.ndarray, z0: float, keep_above: bool) -> np.ndarray:
    """The part of a convex (r, z) polygon above (or below) the line z = z0 (Sutherland-Hodgman)."""
    out = []
    n = len(poly)
    inside = (lambda p: p[1] >= z0) if keep_above else (lambda p: p[1] <= z0)
    for i in range(n):
        a, b = poly[i], poly[(i + 1) % n]
        if inside(a):
            out.append(tuple(a))
        if inside(a) != inside(b):
            t = (z0 - a[1]) / (b[1] - a[1])
            out.append((a[0] + t * (b[0] - a[0]), z0))
    res = []
    for p in out:  # drop repeated vertices (a vertex on the cut line)
        if not res or np.hypot(p[0] - res[-1][0], p[1] - res[-1][1]) > 1e-12:
            res.append(p)
    if len(res) > 1 and np.hypot(res[0][0] - res[-1][0], res[0][1] - res[-1][1]) <= 1e-12:
        res.pop()
    return np.array(res)


def rigid_facet_section(g: PegHoleGeometry, plate_thickness: float, r_out: float, inset: float) -> np.ndarray:
    """(r, z) polygon [m] of a rigid facet: wall and chamfer up to ``TOP_TRAVEL`` below the top,
    where its top face lies (nominal z = -TOP_TRAVEL, inset like the others)."""
    return _clip_z(facet_section(g, plate_thickness, r_out, inset), -TOP_TRAVEL - inset, keep_above=False)


def top_facet_section(g: PegHoleGeometry, r_out: float, inset: float) -> np.ndarray:
    """(r, z) polygon [m] of a facet of the compliant top layer: the top face out to ``r_out``,
    the chamfer's top edge and the top ``TOP_LAYER`` of the chamfer (or wall, without one).
    Its underside at z = -TOP_LAYER lies inside the rigid facet and is not inset (it is in
    material); below ``TOP_TRAVEL`` its chamfer face coincides with the rigid one's."""
    return _clip_z(facet_section(g, TOP_LAYER + 0.001, r_out, inset), -TOP_LAYER, keep_above=True)


def _write_prism_obj(sec: np.ndarray, n_facets: int, path: Path) -> None:
    """Extrude an (r, z) section into a wedge about the hole axis (± FACET_OVERLAP·pi/n_facets)."""
    k = FACET_OVERLAP * math.tan(math.pi / n_facets)
    verts = []
    for sign in (-1.0, 1.0):
        for r, z in sec:
            verts.append((r, sign * k * r, z))
    n = len(sec)
    lines = [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in verts]
    for i in range(n):
        j = (i + 1) % n
        lines.append(f"f {i + 1} {j + 1} {j + n + 1} {i + n + 1}")
    lines.append("f " + " ".join(str(i + 1) for i in range(n)))
    lines.append("f " + " ".join(str(n + i + 1) for i in reversed(range(n))))
    path.write_text("\n".join(lines) + "\n")


def write_facet_obj(g: PegHoleGeometry, plate_thickness: float, r_out: float, path: Path, *,
                    part: str = "rigid") -> None:
    """One facet as a convex hull (OBJ), centred on the +x axis; the ring rotates copies.

    ``part="rigid"``: wall and chamfer below the top layer; ``part="top"``: the top layer's
    piece (top rim and the chamfer's top edge). Its side planes pass through the hole axis at
    ± FACET_OVERLAP·pi/n_facets: they and the back lie in material, so neighbouring facets may
    overlap. The inner faces are flat (tangent to the nominal circle at the facet's middle, an
    inscribed polygon).
    """
    if part == "rigid":
        sec = rigid_facet_section(g, plate_thickness, r_out, HULL_MARGIN)
    elif part == "top":
        sec = top_facet_section(g, r_out, HULL_MARGIN)
    else:
        raise ParameterError(f"part = {part!r} is not allowed: choose 'rigid' or 'top'")
    _write_prism_obj(sec, g.n_facets, path)


def _mesh(xyz, rpy, filename: str, visual: bool) -> str:
    o = f'<origin xyz="{xyz[0]:.9g} {xyz[1]:.9g} {xyz[2]:.9g}" rpy="{rpy[0]:.9g} {rpy[1]:.9g} {rpy[2]:.9g}"/>'
    geom = f'<geometry><mesh filename="{filename}"/></geometry>'
    s = f"<collision>{o}{geom}</collision>\n"
    if visual:
        s += f'<visual>{o}{geom}<material name="alu"/></visual>\n'
    return s


RIM_WIDTH = 0.002  # [m] radial width of the facet hulls' top face beyond the chamfer
COARSE_GAP = 0.0004  # [m] coarse ring's inner face behind the chamfer's outer edge
N_COARSE = 16  # boxes of the coarse ring behind the facets
TOP_TRAVEL = 0.00005  # [m] how far the compliant top can give way: the rigid body's surface lies
# this far below the top face (a flat 5 N press sinks 10-15 µm; an edge or a tilted peg's corner
# on a few contact points would sink far more without this stop)
TOP_LAYER = 0.00025  # [m] depth of the top link's shapes ("top"): more than Bullet's 0.1 mm
# margin needs, overlapping the rigid body from TOP_TRAVEL down (in material)
TOP_LINK = 0  # link index of the top layer in the plate's URDF (the base, -1, is rigid)


def _hole_parts(g: PegHoleGeometry, cx: float, cy: float, plate_thickness: float, half_cell: float,
                facet_obj: str, visual: bool, layer: str) -> list[str]:
    """Collision shapes of one hole centred at (cx, cy); plate top at z = 0.

    ``layer="rigid"``: ``n_facets`` convex hulls, each holding one facet's wall and chamfer
    below the top layer (the wall-chamfer edge is then an edge *of one convex shape*, rounded
    by the margin, so a peg corner gets a correct contact normal there: separate boxes meeting
    at the edge gave a wrong normal that let an oversized peg slip past the chamfer); behind
    them a coarse box ring fills the plate out to the square cell of the frame; the floor.
    ``layer="top"``: facet hulls with the rim of the top face, the chamfer's top edge and the
    top ``TOP_LAYER`` of the chamfer, and the coarse ring's top slab. The rigid layer ends
    ``TOP_TRAVEL`` below the top face.
    """
    out = []
    for i in range(g.n_facets):
        phi = 2.0 * math.pi * i / g.n_facets
        out.append(_mesh((cx, cy, 0.0), (0, 0, phi), facet_obj, visual))
    r_coarse = g.hole_radius + g.chamfer_width + COARSE_GAP
    reach = half_cell * math.sqrt(2.0) + 0.002 - r_coarse
    if layer == "top":
        out += _ring(cx, cy, N_COARSE, r_coarse, reach, 0.0, -TOP_LAYER, visual)
    else:
        out += _ring(cx, cy, N_COARSE, r_coarse, reach, -TOP_TRAVEL, -plate_thickness, visual)
        out.append(_box((cx, cy, -g.hole_depth - 0.5 * FLOOR_THICKNESS), (0, 0, 0),
                        (2 * g.hole_radius + 0.004, 2 * g.hole_radius + 0.004, FLOOR_THICKNESS), visual=visual))
    return out


def plate_urdf(g: PegHoleGeometry, directory: Path, *, visual: bool = True) -> tuple[str, float, float]:
    """URDF text of the static plate; plate top at z = 0 of the base frame, holes on the x axis.

    Two links: the base ``plate`` (rigid: walls, chamfers below the top layer, floor, the plate
    body, its surface ``TOP_TRAVEL`` below the top face) and ``top`` (link index ``TOP_LINK``,
    fixed to it: the top face and each chamfer's top edge, ``TOP_LAYER`` deep), so that the scene can give the top its own contact
    compliance. Writes the facet hulls ``facet.obj`` and ``facet_top.obj`` into ``directory``.
    Returns ``(urdf, half_length_x, half_width_y)`` of the plate in metres.
    """
    R2 = g.hole_radius + g.chamfer_width
    half_cell = R2 + 0.003
    thickness = g.hole_depth + FLOOR_THICKNESS
    xs = g.peg_offsets[:, 0]
    half_y = half_cell + PLATE_MARGIN
    half_x = float(np.max(np.abs(xs))) + half_cell + PLATE_MARGIN
    r_out = g.hole_radius + g.chamfer_width + RIM_WIDTH
    # the coarse ring's polygon corners must stay under the facets' rim
    assert (g.hole_radius + g.chamfer_width + COARSE_GAP) / math.cos(math.pi / N_COARSE) < r_out
    facet_obj, top_obj = Path(directory) / "facet.obj", Path(directory) / "facet_top.obj"
    write_facet_obj(g, thickness, r_out, facet_obj, part="rigid")
    write_facet_obj(g, thickness, r_out, top_obj, part="top")
    layers = {"rigid": [], "top": []}
    for x in xs:
        layers["rigid"] += _hole_parts(g, float(x), 0.0, thickness, half_cell, str(facet_obj), visual, "rigid")
        layers["top"] += _hole_parts(g, float(x), 0.0, thickness, half_cell, str(top_obj), visual, "top")
    # frame around the square cells: two long strips in y and blocks between the cells in x,
    # each split into the rigid body and the top layer
    strip = half_y - half_cell
    edges = [-half_x] + [e for x in sorted(xs) for e in (x - half_cell, x + half_cell)] + [half_x]
    for layer, (z_top, z_bot) in (("rigid", (-TOP_TRAVEL, -thickness)), ("top", (0.0, -TOP_LAYER))):
        zc, dz = 0.5 * (z_top + z_bot), z_top - z_bot
        for sgn in (-1, 1):
            layers[layer].append(_box((0, sgn * (half_cell + 0.5 * strip), zc), (0, 0, 0),
                                      (2 * half_x, strip, dz), visual=visual))
        for a, b in zip(edges[0::2], edges[1::2]):
            if b - a > 1e-9:
                layers[layer].append(_box((0.5 * (a + b), 0, zc), (0, 0, 0), (b - a, 2 * half_cell, dz),
                                          visual=visual))
    static = '<inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>'
    urdf = ('<?xml version="1.0"?><robot name="plate"><material name="alu"><color rgba="0.72 0.74 0.78 1"/>'
            f'</material>\n<link name="plate">{static}\n' + "".join(layers["rigid"]) + "</link>\n"
            '<joint name="top_joint" type="fixed"><parent link="plate"/><child link="top"/>'
            '<origin xyz="0 0 0" rpy="0 0 0"/></joint>\n'
            f'<link name="top">{static}\n' + "".join(layers["top"]) + "</link></robot>")
    return urdf, half_x, half_y
