"""A plate flattened: one planar face of the exact B-rep mapped into the plate's own 2-D frame (pure).

:func:`planar_face` finds the face (the one planar face whose outward normal is the given
direction and whose plane passes through the given point); :func:`flatten` maps each of
its wires, edge by edge, into the frame: a line stays a line, a circle an arc or a full
circle, an ellipse an ellipse arc (a plane cuts a cylinder that is not square to it in
an ellipse), with the exact centres, radii, axes and end angles OCCT holds. Any other
kind of edge is refused: a plate's contour is made of these. The areas and lengths of
the loops are OCCT's own (:func:`wire_area`, :func:`wire_length`), for the caller to
compare with what it writes.

The frame: ``origin`` and two unit vectors ``x``, ``y`` in the face's plane with
``x × y`` the face's outward normal (the face seen from outside, not mirrored); the
origin is put at the lower-left corner of the outer contour's bounding box, so that
every plate lies in x, y >= 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..exporters.dxf import Arc, Circle, EllipseArc, Entity, Line

#: Two directions are the same when their unit vectors' dot product is above 1 - this.
SAME_DIRECTION = 1e-9
#: A point lies in a plane when it is nearer than this (mm).
ON_PLANE_MM = 1e-6


@dataclass(frozen=True)
class PlateFrame:
    """A plate's 2-D frame in the opener's frame: (X, Y) = ((p - origin)·x, (p - origin)·y), mm."""

    origin: np.ndarray  # (3,) mm
    x: np.ndarray  # (3,) unit
    y: np.ndarray  # (3,) unit

    def to_2d(self, points) -> np.ndarray:
        p = np.atleast_2d(np.asarray(points, dtype=float)) - self.origin
        return np.column_stack([p @ self.x, p @ self.y])

    def vector_2d(self, v) -> np.ndarray:
        """A direction (3,) in the frame (2,)."""
        v = np.asarray(v, dtype=float)
        return np.array([v @ self.x, v @ self.y])

    @property
    def normal(self) -> np.ndarray:
        return np.cross(self.x, self.y)

    def to_text(self) -> str:
        """'origin (x, y, z) mm, X (..), Y (..)' in the opener's frame, for the cutting file."""
        def vec(v, digits):
            return "(" + ", ".join(f"{c:.{digits}f}" for c in v) + ")"
        return f"origin {vec(self.origin, 4)} mm, X {vec(self.x, 9)}, Y {vec(self.y, 9)}"


@dataclass(frozen=True)
class FlatLoop:
    """One wire of the face in the plate's frame, with OCCT's area (of the region it bounds) and length."""

    entities: tuple[Entity, ...]
    area_mm2: float
    length_mm: float


@dataclass(frozen=True)
class FlatFace:
    frame: PlateFrame
    outer: FlatLoop
    inner: tuple[FlatLoop, ...]
    area_mm2: float  # OCCT's area of the face (outer minus inner)
    size_mm: tuple[float, float]  # the outer contour's bounding box in the frame (width along X, height along Y)


# ----------------------------------------------------------------------------- finding the face


def _plane(face):
    """(outward unit normal, a point) of a planar face, or None when it is not planar."""
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.GeomAbs import GeomAbs_Plane
    from OCP.TopAbs import TopAbs_REVERSED

    surface = BRepAdaptor_Surface(face.wrapped)
    if surface.GetType() != GeomAbs_Plane:
        return None
    pos = surface.Plane().Position()
    p = pos.Location()
    # the surface's normal is XDirection x YDirection (the axis' Direction only when the Ax3 is right-handed)
    normal = np.cross(_xyz(pos.XDirection()), _xyz(pos.YDirection()))
    if face.wrapped.Orientation() == TopAbs_REVERSED:
        normal = -normal
    return normal, np.array([p.X(), p.Y(), p.Z()])


def planar_faces(solid, normal) -> list[tuple[object, float]]:
    """(face, offset) of every planar face of ``solid`` whose outward normal is ``normal``; offset is the
    plane's distance from the origin along ``normal`` (mm)."""
    n = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
    out = []
    for face in solid.Faces():
        plane = _plane(face)
        if plane is not None and plane[0] @ n > 1 - SAME_DIRECTION:
            out.append((face, float(plane[1] @ n)))
    return out


def planar_face(solid, normal, through, what: str):
    """The one planar face of ``solid`` with outward ``normal`` whose plane passes through ``through``."""
    n = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
    level = float(np.asarray(through, dtype=float) @ n)
    found = [f for f, offset in planar_faces(solid, n) if abs(offset - level) < ON_PLANE_MM]
    if len(found) != 1:
        raise RuntimeError(f"{what}: {len(found)} planar faces with normal {n.round(6).tolist()} through "
                           f"{np.round(through, 4).tolist()}, expected one")
    return found[0]


def plate_thickness(solid, face) -> float:
    """The distance from ``face`` to the nearest parallel planar face of ``solid`` facing the other way (mm)."""
    normal, point = _plane(face)
    level = float(point @ normal)
    gaps = [level + offset for _, offset in planar_faces(solid, -normal)]  # -(offset along -n) = level there
    gaps = [g for g in gaps if g > ON_PLANE_MM]
    if not gaps:
        raise RuntimeError("no parallel face opposite the plate's face")
    return min(gaps)


# ----------------------------------------------------------------------------- mapping the edges


def _xyz(p) -> np.ndarray:
    return np.array([p.X(), p.Y(), p.Z()])


def _edge_entity(edge, frame: PlateFrame) -> Entity:
    """The exact 2-D entity of one edge (its orientation does not matter: DXF arcs run counter-clockwise)."""
    from OCP.BRepAdaptor import BRepAdaptor_Curve
    from OCP.GeomAbs import GeomAbs_Circle, GeomAbs_Ellipse, GeomAbs_Line

    curve = BRepAdaptor_Curve(edge)
    u0, u1 = curve.FirstParameter(), curve.LastParameter()
    kind = curve.GetType()
    a, b = frame.to_2d([_xyz(curve.Value(u0)), _xyz(curve.Value(u1))])
    if kind == GeomAbs_Line:
        return Line(tuple(a), tuple(b))
    if kind == GeomAbs_Circle:
        circ = curve.Circle()
        centre = frame.to_2d([_xyz(circ.Location())])[0]
        sweep = u1 - u0
        if abs(sweep - 2 * math.pi) < 1e-9:
            return Circle(tuple(centre), circ.Radius())
        ccw = _xyz(circ.Axis().Direction()) @ frame.normal > 0
        start = b if not ccw else a  # a clockwise arc is the counter-clockwise one from its end
        angle = math.degrees(math.atan2(start[1] - centre[1], start[0] - centre[0])) % 360.0
        return Arc(tuple(centre), circ.Radius(), angle, angle + math.degrees(sweep))
    if kind == GeomAbs_Ellipse:
        e = curve.Ellipse()
        centre = frame.to_2d([_xyz(e.Location())])[0]
        major = e.MajorRadius() * frame.vector_2d(_xyz(e.XAxis().Direction()))
        minor = e.MinorRadius() * frame.vector_2d(_xyz(e.YAxis().Direction()))
        ccw = major[0] * minor[1] - major[1] * minor[0] > 0
        # clockwise in the frame: t = -u runs counter-clockwise over the same points
        t0, t1 = (u0, u1) if ccw else (-u1, -u0)
        start = t0 % (2 * math.pi)
        return EllipseArc(tuple(centre), tuple(major), e.MinorRadius() / e.MajorRadius(), start, start + (t1 - t0))
    raise RuntimeError(f"a plate's edge of kind {kind}: only lines, circles and ellipses are flattened")


def _ordered_edges(wire, face) -> list:
    from OCP.BRepTools import BRepTools_WireExplorer

    out = []
    explorer = BRepTools_WireExplorer(wire.wrapped, face.wrapped)
    while explorer.More():
        out.append(explorer.Current())
        explorer.Next()
    return out


def wire_length(wire) -> float:
    """OCCT's length of a wire (mm)."""
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps

    props = GProp_GProps()
    BRepGProp.LinearProperties_s(wire.wrapped, props)
    return props.Mass()


def wire_area(wire, face) -> float:
    """OCCT's area of the region ``wire`` bounds in ``face``'s plane (mm^2)."""
    from OCP.BRep import BRep_Tool
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps

    surface = BRep_Tool.Surface_s(face.wrapped)
    made = BRepBuilderAPI_MakeFace(surface, wire.wrapped, True).Face()
    props = GProp_GProps()
    BRepGProp.SurfaceProperties_s(made, props)
    return abs(props.Mass())


def face_area(face) -> float:
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps

    props = GProp_GProps()
    BRepGProp.SurfaceProperties_s(face.wrapped, props)
    return props.Mass()


# ----------------------------------------------------------------------------- bounds


def _angles_within(start: float, sweep: float, candidates) -> list[float]:
    """The candidate angles (rad) that lie on the counter-clockwise sweep from ``start``."""
    return [c for c in candidates if (c - start) % (2 * math.pi) <= sweep + 1e-12]


def entity_points(entity: Entity) -> np.ndarray:
    """The points of an entity where its bounding box can touch: its ends and its extremes in X and Y."""
    if isinstance(entity, Line):
        return np.array([entity.start, entity.end])
    if isinstance(entity, (Arc, Circle)):
        c, r = np.asarray(entity.centre), entity.radius
        if isinstance(entity, Circle):
            start, sweep = 0.0, 2 * math.pi
        else:
            start, sweep = math.radians(entity.start_deg), math.radians(entity.end_deg - entity.start_deg)
        ts = [start, start + sweep] + _angles_within(start, sweep, [k * math.pi / 2 for k in range(4)])
        return np.array([c + r * np.array([math.cos(t), math.sin(t)]) for t in ts])
    c, major = np.asarray(entity.centre), np.asarray(entity.major)
    minor = entity.ratio * np.array([-major[1], major[0]])
    sweep = entity.end - entity.start
    # x(t) = cx + Mx cos t + mx sin t is extreme where tan t = mx / Mx, and likewise y
    extremes = [math.atan2(minor[i], major[i]) + k * math.pi for i in (0, 1) for k in (0, 1)]
    ts = [entity.start, entity.end] + _angles_within(entity.start, sweep, [t % (2 * math.pi) for t in extremes])
    return np.array([c + math.cos(t) * major + math.sin(t) * minor for t in ts])


def loop_bounds(entities) -> tuple[np.ndarray, np.ndarray]:
    pts = np.vstack([entity_points(e) for e in entities])
    return pts.min(axis=0), pts.max(axis=0)


def _shifted(entity: Entity, d: np.ndarray) -> Entity:
    if isinstance(entity, Line):
        return Line(tuple(np.asarray(entity.start) - d), tuple(np.asarray(entity.end) - d))
    return replace(entity, centre=tuple(np.asarray(entity.centre) - d))


# ----------------------------------------------------------------------------- the face flattened


def flatten(face, x_axis, y_axis) -> FlatFace:
    """``face`` (a planar CadQuery face) in the frame of unit vectors ``x_axis``, ``y_axis`` (in its plane,
    ``x × y`` its outward normal), the origin at the lower-left of the outer contour."""
    normal, point = _plane(face)
    x, y = np.asarray(x_axis, dtype=float), np.asarray(y_axis, dtype=float)
    if np.cross(x, y) @ normal < 1 - SAME_DIRECTION:
        raise ValueError("the plate frame's x × y is not the face's outward normal")
    provisional = PlateFrame(point, x, y)

    def loop(wire) -> FlatLoop:
        ents = tuple(_edge_entity(e, provisional) for e in _ordered_edges(wire, face))
        return FlatLoop(ents, wire_area(wire, face), wire_length(wire))

    outer = loop(face.outerWire())
    inner = tuple(loop(w) for w in face.innerWires())
    lo, hi = loop_bounds(outer.entities)
    frame = PlateFrame(point + lo[0] * x + lo[1] * y, x, y)

    def moved(fl: FlatLoop) -> FlatLoop:
        return replace(fl, entities=tuple(_shifted(e, lo) for e in fl.entities))

    return FlatFace(frame, moved(outer), tuple(moved(fl) for fl in inner), face_area(face),
                    (float(hi[0] - lo[0]), float(hi[1] - lo[1])))
