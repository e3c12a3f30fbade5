"""Auxiliary exact solids the checker measures against (CadQuery/OCCT, pure).

The disk solid of :mod:`opener_cad.parts.disk` includes its hub. To measure "to
the disk" and "to the hub" separately, the disk's half-section
(:func:`opener_cad.parts.disk.disk_profile`) is split at the outer face
(axial offset t) into the plate (bevel included, from the inner face to the
outer face) and the hub ring (from the outer face to t + hub_length); each is
revolved and placed exactly as the disk is (left: ``frame.rotation_left`` and
``frame.centre_left``; right: the mirror image in y = 0). Plate and hub share
the annulus at z' = t, so plate + hub = the disk solid (tests check the volumes).

:func:`shelter_volume` measures a part against the region the disks shelter from the
soil: between both inner faces and inside both rims.
"""

from __future__ import annotations

from dataclasses import dataclass

import cadquery as cq

from ..design import Design
from ..frame import OpenerFrame
from ..parts._kernel import location_from, single_solid
from ..parts.disk import disk_profile


def split_profile(design: Design) -> tuple[list[tuple[float, float]], list[tuple[float, float]]]:
    """(plate, hub) half-sections (r, axial) in mm, split from ``disk_profile`` at the outer face a = t."""
    t = design.disk_thickness
    rb, rh = design.bore_diameter / 2, design.hub_diameter / 2
    eps = 1e-9
    prof = disk_profile(design)
    plate = [p for p in prof if p[1] <= t + eps] + [(rb, t)]
    hub = [(rb, t)] + [p for p in prof if p[1] >= t - eps and p[0] <= rh + eps]
    return plate, hub


def _revolve(profile) -> cq.Solid:
    wp = cq.Workplane("XZ").polyline(profile).close()
    return single_solid(wp.revolve(360.0, (0, 0, 0), (0, 1, 0)).val(), "disk section")


@dataclass(frozen=True)
class DiskPieces:
    """Plate and hub of each disk, placed (CadQuery solids, mm)."""

    plate_left: cq.Solid
    plate_right: cq.Solid
    hub_left: cq.Solid
    hub_right: cq.Solid

    def plate(self, side: str) -> cq.Solid:
        return self.plate_left if side == "left" else self.plate_right

    def hub(self, side: str) -> cq.Solid:
        return self.hub_left if side == "left" else self.hub_right


def disk_pieces(frame: OpenerFrame) -> DiskPieces:
    """Split both placed disks into plate and hub (same numbers, same placement as the parts)."""
    plate_p, hub_p = split_profile(frame.design)
    loc = location_from(frame.rotation_left, frame.centre_left)
    out = {}
    for name, prof in (("plate", plate_p), ("hub", hub_p)):
        left = single_solid(_revolve(prof).moved(loc), name)
        right = single_solid(left.mirror("XZ", (0, 0, 0)), name)
        out[f"{name}_left"], out[f"{name}_right"] = left, right
    return DiskPieces(**out)


def shelter_cylinders(frame: OpenerFrame) -> tuple[cq.Solid, cq.Solid]:
    """The two solids whose common part is the disks' shelter: inside both rims and between both inner faces.

    Each disk contributes a cylinder of radius R on its axis that starts at its
    inner face and runs inward (away from its body) for 2R.
    """
    R = frame.radius
    return tuple(cq.Solid.makeCylinder(R, 2 * R, cq.Vector(*centre), cq.Vector(*(-normal)))
                 for centre, normal in ((frame.centre_left, frame.normal_left),
                                        (frame.centre_right, frame.normal_right)))


def shelter_volume(frame: OpenerFrame, part, volume: float) -> tuple[float, tuple | None]:
    """(volume outside the disks' shelter (mm^3), the lowest vertex of that portion or None) of ``part``,
    a solid of ``volume`` mm^3.

    The shelter itself is never built: the two cylinders are nearly tangent at a small
    disk angle, and OCCT's common of them fails below about 0.2 deg. The part is
    intersected with one cylinder and then the other (each a robust boolean), and its
    portion outside the shelter is what either cylinder cuts away.
    """
    from .clearance import VOLUME_NOISE_MM3, common

    left, right = shelter_cylinders(frame)
    inside, _ = common(part, left)
    _, inside_volume = common(inside, right)
    outside = volume - inside_volume
    if outside <= VOLUME_NOISE_MM3:
        return outside, None
    cut = [part.cut(c) for c in (left, right)]
    lowest = min((v for piece in cut if piece.Solids() for v in piece.Vertices()), key=lambda v: v.Z)
    return outside, (lowest.X, lowest.Y, lowest.Z)


def below_surface_box(frame: OpenerFrame) -> cq.Solid:
    """A box holding everything of the opener below z = 0 (mm)."""
    R = frame.radius
    size = 8 * R
    return cq.Solid.makeBox(size, size, size, cq.Vector(-size / 2, -size / 2, -size))


def piece_face(frame: OpenerFrame, side: str, piece: str):
    """(centre, outward normal, outer radius, inner radius) of the face through which a part between
    the disks would enter a disk's ``piece``: the inner face (bore to R) for the plate, the hub's root
    on the outer face (axial offset t, bore to hub_diameter/2) for the hub. See
    ``clearance.depth_past_inner_face``."""
    c = frame.centre_left if side == "left" else frame.centre_right
    n = frame.normal_left if side == "left" else frame.normal_right
    d = frame.design
    if piece == "plate":
        return c, n, frame.radius, d.bore_diameter / 2
    return c + d.disk_thickness * n, n, d.hub_diameter / 2, d.bore_diameter / 2
