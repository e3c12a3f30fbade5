"""Exact clearance and interference between two solids (OCCT), as records (pure, no printing).

``measure_pair`` gives the smallest distance (``BRepExtrema_DistShapeShape``)
and the two points where it is attained; when the solids touch it computes
their common part (``BRepAlgoAPI_Common``): a zero overlap volume is contact, a
positive one interference. For interference the clearance is negative: minus
the depth of the overlap. That depth is the larger of (a) the largest distance
from a vertex of the common part to the boundary of the solid it has entered
(exact for a corner that pokes in), and (b) when ``b`` is a disk plate (or a
hub), how far the part reaches past the disk's inner-face plane over the disk
(or past the hub's root over the hub): the largest (v - c).n over the vertices
of the part's portion inside that face's cylinder, so that a baffle pushed
right through a thin disk still reports its full depth.
The overlap volume is reported beside it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: Overlap volumes (mm^3) below this are boolean noise of solids that touch face to face.
VOLUME_NOISE_MM3 = 1e-6


@dataclass(frozen=True)
class PairClearance:
    """Clearance between solids ``a`` and ``b`` (mm, mm^3)."""

    a: str
    b: str
    distance: float  # smallest distance, >= 0 (0 when touching or overlapping)
    point_a: tuple[float, float, float]  # where it is attained on a
    point_b: tuple[float, float, float]
    overlap_volume: float = 0.0
    depth: float = 0.0  # depth of the overlap, > 0 only for interference
    points: tuple = field(default=())  # every solution pair [(pa, pb), ...] at the minimum

    @property
    def interferes(self) -> bool:
        return self.overlap_volume > VOLUME_NOISE_MM3

    @property
    def clearance(self) -> float:
        """Signed: the distance, or minus the overlap depth when the solids interfere."""
        return -self.depth if self.interferes else self.distance

    @property
    def state(self) -> str:
        if self.interferes:
            return "interference"
        return "contact" if self.distance <= 1e-6 else "clear"


def distance(a, b) -> tuple[float, list[tuple[tuple, tuple]]]:
    """(smallest distance in mm, [(point on a, point on b), ...]) of two CadQuery shapes."""
    from OCP.BRepExtrema import BRepExtrema_DistShapeShape

    dss = BRepExtrema_DistShapeShape()
    dss.SetMultiThread(True)  # OCCT's own threads over the pairs of sub-shapes; same result
    dss.LoadS1(a.wrapped)
    dss.LoadS2(b.wrapped)
    dss.Perform()
    if not dss.IsDone():
        raise RuntimeError("OCCT could not compute the distance")
    pts = [(dss.PointOnShape1(i).Coord(), dss.PointOnShape2(i).Coord()) for i in range(1, dss.NbSolution() + 1)]
    return float(dss.Value()), pts


def common(a, b):
    """The common part of two solids (a CadQuery shape) and its volume (mm^3)."""
    import cadquery as cq
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Common

    op = BRepAlgoAPI_Common(a.wrapped, b.wrapped)  # this constructor performs the operation (a Build() would redo it)
    if not op.IsDone():
        raise RuntimeError("OCCT could not compute the common part")
    shape = cq.Shape.cast(op.Shape())
    return shape, float(shape.Volume())  # 0 for the empty compound of solids that only touch


def _boundary(solid):
    import cadquery as cq

    return cq.Compound.makeCompound(solid.Shells())


def overlap_depth(overlap, a, b) -> tuple[float, tuple, tuple]:
    """(depth, deepest point, nearest boundary point): the largest distance from a vertex of ``overlap``
    to the boundary of ``a`` or ``b`` (a vertex on one boundary lies inside the other)."""
    ba, bb = _boundary(a), _boundary(b)
    best = (0.0, (np.nan,) * 3, (np.nan,) * 3)
    for v in overlap.Vertices():
        for boundary in (ba, bb):
            d, pts = distance(v, boundary)
            if d > best[0]:
                best = (d, pts[0][0], pts[0][1])
    return best


def depth_past_inner_face(part, inner_face) -> tuple[float, tuple]:
    """(depth, point): how far ``part`` reaches past a disk's inner-face plane, over the disk's material.

    ``inner_face`` = (centre (3,), outward unit normal (3,), outer radius, inner radius): the face is
    the plane through the centre with that normal, the disk's body on the side the normal points to.
    Only the portion of the part inside the tube between the two radii about the disk's axis counts,
    so an axle passing through the bore is not counted.
    """
    import cadquery as cq

    c, n = np.asarray(inner_face[0], float), np.asarray(inner_face[1], float)
    r_out, r_in = float(inner_face[2]), float(inner_face[3])
    reach = 8 * r_out
    start = cq.Vector(*(c - n * reach / 2))
    tube = cq.Solid.makeCylinder(r_out, reach, start, cq.Vector(*n))
    if r_in > 0:
        tube = tube.cut(cq.Solid.makeCylinder(r_in, reach, start, cq.Vector(*n)))
    over, volume = common(part, tube)
    best, point = 0.0, (np.nan,) * 3
    for v in over.Vertices():
        q = np.array(v.toTuple())
        d = float((q - c) @ n)
        if d > best:
            best, point = d, tuple(q)
    return best, point


def measure_pair(a_name: str, a, b_name: str, b, contact: float = 1e-6, inner_face=None) -> PairClearance:
    """Exact clearance between solids ``a`` and ``b``; the common part is computed only when they touch.

    ``inner_face``: (centre, normal, outer radius, inner radius) when ``b`` is a disk plate or hub
    (see :func:`depth_past_inner_face`).
    """
    d, pts = distance(a, b)
    pa, pb = pts[0] if pts else ((np.nan,) * 3, (np.nan,) * 3)
    if d > contact:
        return PairClearance(a_name, b_name, d, tuple(pa), tuple(pb), points=tuple(pts))
    overlap, volume = common(a, b)
    if volume <= VOLUME_NOISE_MM3:
        return PairClearance(a_name, b_name, d, tuple(pa), tuple(pb), overlap_volume=volume, points=tuple(pts))
    depth, deep, near = overlap_depth(overlap, a, b)
    if inner_face is not None:
        d_face, q = depth_past_inner_face(a, inner_face)
        if d_face > depth:
            n = np.asarray(inner_face[1], float)
            depth, deep, near = d_face, q, tuple(np.asarray(q) - d_face * n)
    return PairClearance(a_name, b_name, d, tuple(deep), tuple(near), overlap_volume=volume, depth=depth,
                         points=tuple(pts))
