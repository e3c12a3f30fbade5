"""What the force model reads from the geometry, in closed form for arrays of designs (mm, deg, mm^2, mm^3).

- the contact area of one disk below the soil surface: its inner face (the annulus from the bore
  to the rim, in the disk's plane) below z = 0, a circular segment of the rim circle less the
  bore's segment: R^2 acos(d/R) - d sqrt(R^2 - d^2), d = z_c / sqrt(1 - n_z^2) the distance in
  the disk's plane from the centre to the line where the plane meets z = 0;
- the inclination theta (the plan angle: the disk plane turned towards the travel) and the tilt
  delta (the lean from the vertical), from the frame;
- the volumes of a disk (Pappus' theorem on its half-section) and of the bracket (plate with its
  round end, two stub axles less the part inside the plate, flange less its bolt holes).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..design_arrays import DesignArrays
from ..frame import FrameArrays, disk_profile, lean_angle, plan_angle, plate_circles
from ..layout import axle_length, flange_bottom_z, flange_span, front_x


def _segment_area(r, d):
    """Area of the part of a disk of radius r beyond a chord at signed distance d from its centre."""
    x = np.clip(d / np.maximum(r, 1e-300), -1.0, 1.0)
    return r * r * (np.arccos(x) - x * np.sqrt(1 - x * x))


def contact_area_below_surface(da: DesignArrays, f: FrameArrays) -> np.ndarray:
    """Area (mm^2) of one disk's inner face below z = 0."""
    nz = f.normal[2]
    tilt = np.sqrt(np.maximum(1 - nz * nz, 1e-300))
    d = f.centre[2] / tilt  # in-plane distance from the centre to the surface line (+: centre above)
    return _segment_area(da.disk_diameter / 2, d) - _segment_area(da.bore_diameter / 2, d)


def inclination_and_tilt(da: DesignArrays) -> tuple[np.ndarray, np.ndarray]:
    """(theta, delta) in deg: the plan angle and the lean angle of each disk plane (docs/frame.md)."""
    return plan_angle(da.disk_angle, da.convergence_angle), lean_angle(da.disk_angle, da.convergence_angle)


def disk_volume(da: DesignArrays) -> np.ndarray:
    """Volume (mm^3) of one disk with hub, bore and bevel: 2 pi times the first moment about the axis of
    its half-section (frame.disk_profile; Pappus), the moment by the shoelace formula."""
    pts = disk_profile(da)
    moment = 0.0
    for (r0, a0), (r1, a1) in zip(pts, pts[1:] + pts[:1]):
        moment = moment + (r0 + r1) * (r0 * a1 - r1 * a0)
    return 2 * np.pi * np.abs(moment) / 6


@dataclass(frozen=True)
class BracketVolume:
    volume: np.ndarray  # mm^3
    holds: np.ndarray  # the axles' caps lie inside the plate (the overlap is then exactly pi r^2 T/(2 n_y))


def bracket_volume(da: DesignArrays, f: FrameArrays) -> BracketVolume:
    """Volume of the bracket as parts/bracket.py builds it from layout.opener_layout's numbers: the plate
    with its round end about the axle point, two stub axles less the part inside the plate, the flange
    less its bolt holes."""
    nx, ny, nz = f.normal
    ax, az = f.axle[0], f.axle[2]
    rb = da.bracket_boss_diameter / 2
    T = da.bracket_thickness
    plate = (2 * rb * (flange_bottom_z(da, f.top_z) - az) + np.pi * rb * rb / 2) * T
    ra = da.axle_diameter / 2
    axles = 2 * np.pi * ra * ra * (axle_length(da, f.centre, f.axle) - T / (2 * ny))
    soil_front = front_x(f.centre[0], nx, plate_circles(da)) + da.soil_baffle_clearance + da.soil_baffle_width
    x0, x1 = flange_span(da, ax - rb - da.seed_baffle_top_length, soil_front)
    flange = ((x1 - x0) * da.flange_width - 4 * np.pi * (da.bolt_hole_diameter / 2) ** 2) * da.flange_thickness
    tilt = np.sqrt(np.maximum(1 - ny * ny, 0.0))
    # the caps (discs normal to n at the axle point) stay inside the plate's slab and its round end
    holds = (ra * tilt <= T / 2) & ((ra + (T / 2) * tilt) / ny <= rb)
    return BracketVolume(plate + axles + flange, holds)
