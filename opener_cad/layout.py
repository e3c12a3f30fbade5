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

import functools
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


#: How far each stub axle stands out beyond its hub, mm.
AXLE_PROUD_MM = 5.0

# --- the numbers of the layout, for one design or arrays of designs ----------------------------------
# ``d`` is a Design or arrays of designs (the parameters as attributes), the frame's figures floats or
# arrays; the closed forms over many designs (opener_cad/closed_forms.py) use the same functions.


def flange_bottom_z(d, top_z):
    """The flange's underside: ``flange_clearance`` above the disks' highest point ``top_z``."""
    return top_z + d.flange_clearance


def seed_outlet_z(d):
    """The seed baffle's outlet: ``seed_baffle_outlet_height`` above the furrow bottom z = -h."""
    return -d.depth + d.seed_baffle_outlet_height


def soil_baffle_bottom_z(d, m_z):
    """The soil baffle's lower edge: ``soil_baffle_lift`` above the convergence point."""
    return m_z + d.soil_baffle_lift


def seed_baffle_corners(d, axle_x, flange_bottom) -> tuple:
    """The seed baffle's (x, z) outline, counter-clockwise: behind the bracket's round end about the axle
    point, from the flange down to the outlet."""
    rear = axle_x - d.bracket_boss_diameter / 2
    outlet = seed_outlet_z(d)
    return ((rear, outlet), (rear, flange_bottom), (rear - d.seed_baffle_top_length, flange_bottom),
            (rear - d.seed_baffle_outlet_length, outlet))


def fits_under_flange(d, top_z, m_z) -> tuple:
    """(outlet, soil baffle): whether the seed outlet and the soil baffle's lower edge lie at least
    MIN_WALL_MM below the flange (the two checks of :func:`opener_layout`)."""
    limit = flange_bottom_z(d, top_z) - MIN_WALL_MM
    return seed_outlet_z(d) < limit, soil_baffle_bottom_z(d, m_z) < limit


def front_x(centre_x, n_x, circles):
    """Foremost x of a disk solid: its centre's x plus the most any outline circle reaches along +x."""
    cos_n = np.sqrt(np.maximum(1.0 - n_x * n_x, 0.0))
    return centre_x + functools.reduce(np.maximum, [a * n_x + r * cos_n for r, a in circles])


def flange_span(d, x0, x1) -> tuple:
    """(rear, front) x of the flange: over both baffles and the bracket (``x0`` to ``x1``), lengthened
    about its middle where the bolt pattern needs more."""
    need = d.bolt_spacing_x + 2 * 1.5 * d.bolt_hole_diameter
    grow = np.maximum(need - (x1 - x0), 0.0) / 2
    return x0 - grow, x1 + grow


def axle_length(d, centre, axle_point):
    """From the axle point along the disk's normal to the axle's outer end: through the disk and its hub,
    AXLE_PROUD_MM proud of the hub."""
    dist = np.sqrt(sum((c - a) ** 2 for c, a in zip(centre, axle_point)))
    return dist + d.disk_thickness + d.hub_length + AXLE_PROUD_MM


def disk_front_x(frame: OpenerFrame) -> float:
    """Foremost x of the disk solids (max over the outline circles)."""
    return float(front_x(frame.centre_left[0], frame.normal_left[0],
                         [(c.r, c.a) for c in frame.disk_circles()]))


def opener_layout(design: Design, frame: OpenerFrame | None = None) -> Layout:
    """Lay out the bracket, axles, flange and both baffles for ``design``."""
    f = frame or opener_frame(design)
    d = design
    ax, _, az = f.axle_point
    rb = d.bracket_boss_diameter / 2
    rear_x = ax - rb
    front_x_bracket = ax + rb
    flange_bottom = flange_bottom_z(d, f.top_z)
    flange_top = flange_bottom + d.flange_thickness
    outlet_fits, soil_fits = fits_under_flange(d, f.top_z, float(f.m[2]))

    # seed baffle: behind the bracket, from the flange down to its outlet
    outlet_z = seed_outlet_z(d)
    if not outlet_fits:
        raise ParameterError("seed_baffle_outlet_height", format_quantity(d.seed_baffle_outlet_height, "length"),
                             f"the outlet must lie below the flange: under "
                             f"{format_quantity(flange_bottom - MIN_WALL_MM + d.depth, 'length')} for this design",
                             d.sources.get("seed_baffle_outlet_height"))
    seed = seed_baffle_corners(d, ax, flange_bottom)

    # soil baffle: ahead of the rims, from just above m up to the flange
    fx = disk_front_x(f)
    soil_x1 = fx + d.soil_baffle_clearance + d.soil_baffle_width
    soil_box = (front_x_bracket, soil_x1, soil_baffle_bottom_z(d, float(f.m[2])), flange_bottom)
    if not soil_fits:
        raise ParameterError("soil_baffle_lift", format_quantity(d.soil_baffle_lift, "length"),
                             f"the soil baffle's lower edge must lie below the flange: under "
                             f"{format_quantity(flange_bottom - MIN_WALL_MM - float(f.m[2]), 'length')} "
                             "for this design",
                             d.sources.get("soil_baffle_lift"))

    # flange: covers both baffles and the bracket, at least as long as the bolt pattern needs
    x0, x1 = flange_span(d, rear_x - d.seed_baffle_top_length, soil_x1)
    mid = (x0 + x1) / 2
    holes = tuple((mid + sx * d.bolt_spacing_x / 2, sy * d.bolt_spacing_y / 2)
                  for sx in (-1, 1) for sy in (-1, 1))

    axle_len = float(axle_length(d, f.centre_left, f.axle_point))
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
