"""The disks: flat steel plates with a bevelled cutting edge on the outer face and a bearing hub."""

from __future__ import annotations

import cadquery as cq

from ..design import Design
from ..frame import OpenerFrame
from ..frame import disk_profile as frame_disk_profile
from ._kernel import location_from, single_solid


def disk_profile(design: Design) -> list[tuple[float, float]]:
    """The half-section of :func:`opener_cad.frame.disk_profile` as floats, without the corner (R, e)
    where there is no bevel (it would lie on the rim between (R, 0) and (R, t) and split its edge)."""
    pts = [(float(r), float(a)) for r, a in frame_disk_profile(design)]
    if design.disk_bevel_width <= 0:
        del pts[2]
    return pts


def build_local_disk(design: Design) -> cq.Solid:
    """The disk in its own frame: inner face on z' = 0, body and hub on +z', axis z'."""
    # On the XZ workplane local (x, y) is world (x, z): revolve (r, a) about world z.
    wp = cq.Workplane("XZ").polyline(disk_profile(design)).close()
    solid = wp.revolve(360.0, (0, 0, 0), (0, 1, 0)).val()
    return single_solid(solid, "disk")


def build_disks(frame: OpenerFrame) -> tuple[cq.Solid, cq.Solid]:
    """The left and right disks, placed (left in y >= 0, right its mirror image in y = 0)."""
    local = build_local_disk(frame.design)
    left = local.moved(location_from(frame.rotation_left, frame.centre_left))
    right = left.mirror("XZ", (0, 0, 0))
    return single_solid(left, "disk_left"), single_solid(right, "disk_right")
