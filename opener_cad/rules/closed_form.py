"""Closed form of the seed-baffle clearance (numpy only; no CAD kernel).

docs/frame.md ("The free gap"): at a point of the plane of symmetry whose distance from the hinge
line (through m along u) is s, the free gap between the inner faces is
2 s sin(phi/2), so such a point lies s sin(phi/2) from each inner-face plane.
The seed baffle is a plate of thickness t spanning y in [-t/2, t/2]; its face
y = +t/2 is nearer the left disk by (t/2) n_y = (t/2) cos(phi/2), n being the
left disk's outward normal. So a point of that face above the plate point at
hinge distance s lies

    d(s) = s sin(phi/2) - (t/2) cos(phi/2)

from the left inner-face plane (the right disk is the mirror image). d is linear
in the plate point, so its minimum over the plate is at a corner of the outline.
The disk solid lies wholly beyond its inner-face plane, so every point of the
gap is at least d from it, with equality where the foot of the perpendicular
falls on the inner face (between the bore and the rim). Hence, when the foot
from the minimising corner lies on the inner face, the exact clearance equals

    min over the corners of  s sin(phi/2) - (t/2) cos(phi/2),

and when that is negative, minus it is how far the plate reaches past the
inner face there. ``s`` is signed: positive on the disks' side of the hinge.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SeedBaffleClosedForm:
    value: float  # mm: min over corners of s sin(phi/2) - (t/2) cos(phi/2)
    corner: np.ndarray  # (3,) the minimising corner on the face y = +t/2 (left disk)
    hinge_distance: float  # s of that corner, mm
    foot: np.ndarray  # (3,) foot of the perpendicular from the corner on the left inner-face plane
    valid: bool  # the foot lies on the inner face (bore radius <= r <= R): exact == closed form


def signed_hinge_distance(frame, points_xz) -> np.ndarray:
    """Signed distance (mm) of points (x, z) of the plane y = 0 from the hinge line, + on the disks' side."""
    b = np.radians(frame.design.convergence_angle)
    w = np.array([-np.sin(b), np.cos(b)])  # in-plane perpendicular to u = (cos b, sin b), towards O
    p = np.asarray(points_xz, dtype=float) - np.array([frame.m[0], frame.m[2]])
    return p @ w


def seed_baffle_closed_form(layout) -> SeedBaffleClosedForm:
    """The closed form above for a layout's seed baffle against the left disk."""
    f = layout.frame
    d = layout.design
    th = np.radians(d.disk_angle) / 2
    half = d.seed_baffle_thickness / 2
    outline = np.asarray(layout.seed_baffle_outline, dtype=float)
    s = signed_hinge_distance(f, outline)
    values = s * np.sin(th) - half * np.cos(th)
    i = int(np.argmin(values))
    corner = np.array([outline[i, 0], half, outline[i, 1]])
    foot = corner + values[i] * f.normal_left
    r = np.linalg.norm(foot - f.centre_left)
    valid = bool(d.bore_diameter / 2 - 1e-9 <= r <= f.radius + 1e-9)
    return SeedBaffleClosedForm(float(values[i]), corner, float(s[i]), foot, valid)
