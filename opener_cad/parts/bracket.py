"""The bracket (shank): a plate in the plane of symmetry with two stub axles and a mounting flange."""

from __future__ import annotations

import cadquery as cq

from ..layout import Layout
from ._kernel import single_solid


def plate_with_boss(layout: Layout) -> cq.Solid:
    """The plate: a strip from the flange down to a round end about the axle point, in one outline.

    One outline (two lines and a half circle) rather than a strip fused with a disk,
    so that each face of the plate is one face without seams near the axles: the
    seams left short edges where the stub axles cross the faces, and slivers in the mesh.
    """
    d = layout.design
    ax, az = layout.boss_centre_xz
    r = layout.boss_radius
    wp = (cq.Workplane("XZ").moveTo(layout.bracket_rear_x, layout.flange_bottom_z)
          .lineTo(layout.bracket_rear_x, az)
          .threePointArc((ax, az - r), (layout.bracket_front_x, az))
          .lineTo(layout.bracket_front_x, layout.flange_bottom_z).close())
    return single_solid(wp.extrude(d.bracket_thickness / 2, both=True).val(), "bracket plate")


def build_bracket(layout: Layout) -> cq.Solid:
    """Plate with a round end at the axle point + stub axle on each disk axis + flange with bolt holes."""
    d = layout.design
    f = layout.frame
    body = plate_with_boss(layout)
    for normal in (f.normal_left, f.normal_right):
        axle = cq.Solid.makeCylinder(d.axle_diameter / 2, layout.axle_length,
                                     cq.Vector(*f.axle_point), cq.Vector(*normal))
        body = body.fuse(axle)
    x0, x1 = layout.flange_x
    w = d.flange_width
    flange = cq.Solid.makeBox(x1 - x0, w, d.flange_thickness, cq.Vector(x0, -w / 2, layout.flange_bottom_z))
    for hx, hy in layout.bolt_holes_xy:
        hole = cq.Solid.makeCylinder(d.bolt_hole_diameter / 2, d.flange_thickness + 2,
                                     cq.Vector(hx, hy, layout.flange_bottom_z - 1), cq.Vector(0, 0, 1))
        flange = flange.cut(hole)
    body = body.fuse(flange).clean()
    return single_solid(body, "bracket")
