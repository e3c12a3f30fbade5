"""Where the secondary parts go: the pure numbers behind the bracket and baffles (numpy only).

Every position here follows from the frame (D, phi, beta, h) and the secondary
dimensions of the design, so that when the disks change the bracket and the
baffles follow. Nothing is adjusted to make a part fit: a seed baffle that is
too thick for a small phi is laid out all the same, and the design rules report
it.

All outlines of plates in the plane of symmetry are given as (x, z) polygons in
mm; the plate spans y in [-thickness/2, +thickness/2].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .design import MIN_WALL_MM, Design
from .errors import ParameterError
from .frame import OpenerFrame, opener_frame
from .units import format_quantity


@dataclass(frozen=True)
class Layout:
    """Closed-form placement of every part (mm)."""

    frame: OpenerFrame
    # disks
    front_x: float  # foremost x of the disk solids
    # bracket
    boss_centre_xz: tuple[float, float]  # the axle point (both axes cross y = 0 there)
    boss_radius: float
    bracket_rear_x: float
    bracket_front_x: float
    flange_bottom_z: float
    flange_top_z: float
    flange_x: tuple[float, float]  # (rear, front)
    bolt_holes_xy: tuple[tuple[float, float], ...]
    axle_length: float  # from the axle point along each normal to the axle's outer end
    # seed baffle
    seed_baffle_outline: tuple[tuple[float, float], ...]  # (x, z) polygon, counter-clockwise
    seed_outlet_z: float
    # soil baffle
    soil_baffle_box: tuple[float, float, float, float]  # x0, x1, z0, z1 before the rim cut-outs
    soil_cut_radius: float  # radius of the cylinders about each disk axis that are cut away

    @property
    def design(self) -> Design:
        return self.frame.design


def disk_front_x(frame: OpenerFrame) -> float:
    """Foremost x of the disk solids (max over the outline circles)."""
    n = frame.normal_left
    cos_n = np.sqrt(max(1.0 - n[0] ** 2, 0.0))
    return float(frame.centre_left[0] + max(c.a * n[0] + c.r * cos_n for c in frame.disk_circles()))


def opener_layout(design: Design, frame: OpenerFrame | None = None) -> Layout:
    """Lay out the bracket, axles, flange and both baffles for ``design``."""
    f = frame or opener_frame(design)
    d = design
    ax, _, az = f.axle_point
    rb = d.bracket_boss_diameter / 2
    rear_x = ax - rb
    front_x_bracket = ax + rb
    flange_bottom = f.top_z + d.flange_clearance
    flange_top = flange_bottom + d.flange_thickness

    # seed baffle: behind the bracket, from the flange down to its outlet
    outlet_z = -d.depth + d.seed_baffle_outlet_height
    if outlet_z >= flange_bottom - MIN_WALL_MM:
        raise ParameterError("seed_baffle_outlet_height", format_quantity(d.seed_baffle_outlet_height, "length"),
                             f"the outlet must lie below the flange: under "
                             f"{format_quantity(flange_bottom - MIN_WALL_MM + d.depth, 'length')} for this design",
                             d.sources.get("seed_baffle_outlet_height"))
    seed = ((rear_x, outlet_z), (rear_x, flange_bottom),
            (rear_x - d.seed_baffle_top_length, flange_bottom),
            (rear_x - d.seed_baffle_outlet_length, outlet_z))

    # soil baffle: ahead of the rims, from just above m up to the flange
    fx = disk_front_x(f)
    soil_x1 = fx + d.soil_baffle_clearance + d.soil_baffle_width
    soil_box = (front_x_bracket, soil_x1, float(f.m[2]) + d.soil_baffle_lift, flange_bottom)
    if soil_box[2] >= flange_bottom - MIN_WALL_MM:
        raise ParameterError("soil_baffle_lift", format_quantity(d.soil_baffle_lift, "length"),
                             f"the soil baffle's lower edge must lie below the flange: under "
                             f"{format_quantity(flange_bottom - MIN_WALL_MM - float(f.m[2]), 'length')} for this design",
                             d.sources.get("soil_baffle_lift"))

    # flange: covers both baffles and the bracket, at least as long as the bolt pattern needs
    margin = 1.5 * d.bolt_hole_diameter
    x0, x1 = rear_x - d.seed_baffle_top_length, soil_x1
    need = d.bolt_spacing_x + 2 * margin
    if x1 - x0 < need:
        mid = (x0 + x1) / 2
        x0, x1 = mid - need / 2, mid + need / 2
    mid = (x0 + x1) / 2
    holes = tuple((mid + sx * d.bolt_spacing_x / 2, sy * d.bolt_spacing_y / 2)
                  for sx in (-1, 1) for sy in (-1, 1))

    # axle: from the axle point through the disk and its hub, 5 mm proud of the hub
    axle_len = float(np.linalg.norm(f.centre_left - f.axle_point)) + d.disk_thickness + d.hub_length + 5.0
    return Layout(
        frame=f, front_x=fx,
        boss_centre_xz=(float(ax), float(az)), boss_radius=rb,
        bracket_rear_x=float(rear_x), bracket_front_x=float(front_x_bracket),
        flange_bottom_z=float(flange_bottom), flange_top_z=float(flange_top),
        flange_x=(float(x0), float(x1)), bolt_holes_xy=holes, axle_length=axle_len,
        seed_baffle_outline=tuple((float(x), float(z)) for x, z in seed), seed_outlet_z=float(outlet_z),
        soil_baffle_box=tuple(float(v) for v in soil_box),
        soil_cut_radius=d.radius + d.soil_baffle_clearance,
    )
