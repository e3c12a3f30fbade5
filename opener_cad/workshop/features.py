"""The dimensions a workshop needs, read from the exact B-rep of the parts (pure).

Each figure here is measured on the solid, not taken from the design: the circles of
the disk's revolved edges, the radii and axes of cylindrical faces, the planes of
planar faces. The drawings and the bill of materials print these numbers; the tests
compare them with the design's parameters and the closed forms of docs/frame.md.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .flat import SAME_DIRECTION, planar_faces


@dataclass(frozen=True)
class Cylinder:
    radius: float  # mm
    point: np.ndarray  # (3,) a point of the axis
    axis: np.ndarray  # (3,) unit


def cylinders(solid) -> list[Cylinder]:
    """Every cylindrical face of ``solid`` as its radius and axis."""
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.GeomAbs import GeomAbs_Cylinder

    out = []
    for face in solid.Faces():
        s = BRepAdaptor_Surface(face.wrapped)
        if s.GetType() == GeomAbs_Cylinder:
            c = s.Cylinder()
            p, d = c.Location(), c.Axis().Direction()
            out.append(Cylinder(c.Radius(), np.array([p.X(), p.Y(), p.Z()]), np.array([d.X(), d.Y(), d.Z()])))
    return out


def circles(solid) -> list[tuple[float, np.ndarray, np.ndarray]]:
    """(radius, centre (3,), axis (3,)) of every circular edge of ``solid``."""
    from OCP.BRepAdaptor import BRepAdaptor_Curve
    from OCP.GeomAbs import GeomAbs_Circle

    out = []
    for edge in solid.Edges():
        c = BRepAdaptor_Curve(edge.wrapped)
        if c.GetType() == GeomAbs_Circle:
            circ = c.Circle()
            p, d = circ.Location(), circ.Axis().Direction()
            out.append((circ.Radius(), np.array([p.X(), p.Y(), p.Z()]), np.array([d.X(), d.Y(), d.Z()])))
    return out


def _parallel(a, b) -> bool:
    return abs(float(np.asarray(a) @ np.asarray(b))) > 1 - SAME_DIRECTION


@dataclass(frozen=True)
class DiskFeatures:
    """A disk as its drawing dimensions it (mm), read from its revolved edges and planar faces."""

    diameter: float
    thickness: float  # inner face to the flat outer face
    bevel_width: float  # radial, from the rim to where the bevel meets the outer face
    edge_land: float  # the rim's axial height left by the bevel
    hub_diameter: float
    hub_length: float  # from the outer face to the hub's end
    bore: float
    profile: tuple[tuple[float, float], ...]  # every (radius, axial) circle, sorted: the half-section's corners


def disk_features(solid, centre, normal) -> DiskFeatures:
    """The disk ``solid`` whose inner face has ``centre`` and whose outward normal (inner face into the
    body) is ``normal``: every circular edge as (radius, axial offset from the inner face)."""
    n = np.asarray(normal, dtype=float)
    c0 = np.asarray(centre, dtype=float)
    rings = sorted({(round(r, 9), round(float((c - c0) @ n), 9)) for r, c, axis in circles(solid)
                    if _parallel(axis, n)})
    radius = max(r for r, _ in rings)
    bore = min(r for r, _ in rings)
    # the flat outer face: the planar face facing along +n nearest the inner face
    levels = sorted(offset - float(c0 @ n) for _, offset in planar_faces(solid, n))
    t, top = levels[0], levels[-1]
    on_outer = [r for r, a in rings if abs(a - t) < 1e-6]
    land = max(a for r, a in rings if abs(r - radius) < 1e-6)
    hub = max(r for r, a in rings if abs(a - top) < 1e-6)
    return DiskFeatures(diameter=2 * radius, thickness=t, bevel_width=radius - max(on_outer), edge_land=land,
                        hub_diameter=2 * hub, hub_length=top - t, bore=2 * bore, profile=tuple(rings))


@dataclass(frozen=True)
class AxleFeatures:
    """A stub axle of the bracket: its diameter, the point where its axis crosses y = 0, its direction
    (outward) and its length from that point to its end face (mm)."""

    diameter: float
    root: np.ndarray  # (3,) on y = 0
    direction: np.ndarray  # (3,) unit, away from y = 0
    length: float


def axle_features(bracket, direction) -> AxleFeatures:
    """The stub axle of ``bracket`` along ``direction`` (a disk's outward normal, pointing away from y = 0)."""
    d = np.asarray(direction, dtype=float)
    found = [c for c in cylinders(bracket) if _parallel(c.axis, d)]
    if len(found) != 1:
        raise RuntimeError(f"bracket: {len(found)} cylinders along {d.round(6).tolist()}, expected one")
    cyl = found[0]
    root = cyl.point - cyl.axis * (cyl.point[1] / cyl.axis[1])  # where the axis crosses y = 0
    ends = [offset - float(root @ d) for _, offset in planar_faces(bracket, d)]
    length = max(e for e in ends)
    return AxleFeatures(2 * cyl.radius, root, d, length)


def holes_along(solid, axis, radius_below: float | None = None) -> list[Cylinder]:
    """The cylindrical faces of ``solid`` whose axis is parallel to ``axis`` (holes and bosses alike);
    with ``radius_below``, only those of a smaller radius."""
    return [c for c in cylinders(solid) if _parallel(c.axis, axis)
            and (radius_below is None or c.radius < radius_below)]
