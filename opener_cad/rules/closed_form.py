"""The closed form of the seed-baffle clearance for one laid-out design (numpy only; no CAD kernel).

The form and its derivation are those of :mod:`opener_cad.closed_forms` (docs/frame.md, "The free
gap"): min over the baffle outline's corners of s sin(phi/2) - (t/2) cos(phi/2), s the corner's
signed distance from the hinge line. It equals the exact clearance where the foot of the
perpendicular from the minimising corner falls on the inner face (between the bore and the rim);
when it is negative, minus it is how far the plate reaches past the inner face there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..closed_forms import corner_form, foot_on_inner_face, hinge_distance
from ..frame import frame_arrays


@dataclass(frozen=True)
class SeedBaffleClosedForm:
    value: float  # mm: min over corners of s sin(phi/2) - (t/2) cos(phi/2)
    corner: np.ndarray  # (3,) the minimising corner on the face y = +t/2 (left disk)
    hinge_distance: float  # s of that corner, mm
    foot: np.ndarray  # (3,) foot of the perpendicular from the corner on the left inner-face plane
    valid: bool  # the foot lies on the inner face (bore radius <= r <= R): exact == closed form


def seed_baffle_closed_form(layout) -> SeedBaffleClosedForm:
    """The closed form for a layout's seed baffle against the left disk."""
    d = layout.design
    f = frame_arrays(d)
    half = d.seed_baffle_thickness / 2
    outline = np.asarray(layout.seed_baffle_outline, dtype=float)
    s = hinge_distance(f, outline[:, 0], outline[:, 1])
    values = corner_form(f, s, half)
    i = int(np.argmin(values))
    corner = np.array([outline[i, 0], half, outline[i, 1]])
    foot = corner + values[i] * np.array([float(c) for c in f.normal])
    return SeedBaffleClosedForm(float(values[i]), corner, float(s[i]), foot, bool(foot_on_inner_face(d, f, foot)))
