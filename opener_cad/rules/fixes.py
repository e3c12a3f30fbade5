"""What would make a failing clearance rule pass: computed, then verified on the exact solids (pure).

For a failing seed-baffle clearance (to a disk or a hub) with limit c:

- the largest seed-baffle thickness that fits: from the closed form
  s sin(phi/2) - (t/2) cos(phi/2) >= c at the binding corner (the outline does
  not depend on t), t <= 2 (s sin(phi/2) - c) / cos(phi/2);
- the lowest outlet height that fits: the outlet corners move up, s grows by
  cos(beta) per mm, so the corner nearest the hinge needs
  s >= (c + (t/2) cos(phi/2)) / sin(phi/2);
- the smallest disk angle phi at which the current baffle fits: root of the
  closed form in phi (the whole layout follows phi), by Brent's method.

For the bracket: the largest axle diameter (bore - 2c, the axle is coaxial with
the bore) and, by bisection on the exact measure, the largest bracket thickness.
For the soil baffle: the smallest soil_baffle_clearance parameter.

Every suggested value is rounded to 0.01 (mm or deg) towards the safe side and
then checked by rebuilding the parts concerned and measuring them exactly; if
that check fails the value is stepped further (0.01, 0.02, 0.04, 0.08) until it
passes, or the fix is dropped. Each fix changes one parameter and keeps the others.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..design import PARAMETER_BY_KEY
from ..errors import ParameterError
from .clearance import measure_pair
from .closed_form import seed_baffle_closed_form

STEP = 0.01  # resolution of suggested values (mm or deg)


@dataclass(frozen=True)
class Fix:
    """One computed change that makes a failing rule pass."""

    rule_id: str
    parameter: str
    value: float  # suggested value, in the parameter's unit
    unit: str
    current: float
    text: str
    verified_value: float  # the rule's measure after the change (exact), in the measure's unit

    def to_dict(self) -> dict:
        return {"parameter": self.parameter, "value": self.value, "unit": self.unit, "current": self.current,
                "text": self.text, "verified_value": self.verified_value}


# ----------------------------------------------------------------------------
# exact clearance of one part against the disks' plates or hubs, for a changed design

def exact_clearance(design, part: str, piece: str, contact: float = 1e-6, sides=("left", "right")) -> float:
    """Smallest signed clearance (mm) from ``part`` to the disks' ``piece`` ('plate' or 'hub'),
    building only the parts concerned."""
    from ..layout import opener_layout
    from ..parts import build_part
    from .solids import disk_pieces, piece_face

    layout = opener_layout(design)
    f = layout.frame
    solid = build_part(part, layout)
    pieces = disk_pieces(f)
    values = []
    for side in sides:
        target = pieces.plate(side) if piece == "plate" else pieces.hub(side)
        pc = measure_pair(part, solid, piece, target, contact, inner_face=piece_face(f, side, piece))
        values.append(pc.clearance)
    return min(values)


# ----------------------------------------------------------------------------

_TARGETS = {
    "clearance.seed_baffle.disk": ("seed_baffle", "plate"),
    "clearance.seed_baffle.hub": ("seed_baffle", "hub"),
    "clearance.bracket.disk": ("bracket", "plate"),
    "clearance.bracket.hub": ("bracket", "hub"),
    "clearance.soil_baffle.rim": ("soil_baffle", "plate"),
}


def fixes_for(rule, design, measures, tolerances=None) -> list[Fix]:
    """Computed fixes for a failing rule on a clearance measure (a min limit); [] for other rules."""
    key = rule.measure
    for suffix in ("_left", "_right"):
        if key.endswith(suffix):
            key = key[: -len(suffix)]
    if key not in _TARGETS or rule.min is None:
        return []
    part, piece = _TARGETS[key]
    c = rule.min
    contact = tolerances.contact if tolerances is not None else 1e-6

    def ok(d, sides=("left", "right")) -> tuple[bool, float]:
        value = exact_clearance(d, part, piece, contact, sides)
        return value >= c, value

    out: list[Fix] = []
    if part == "seed_baffle":
        out += _seed_baffle_fixes(rule, design, c, ok)
    elif part == "bracket":
        out += _bracket_fixes(rule, design, c, ok)
    else:
        need = design.soil_baffle_clearance + (c - measures[key].value)
        out.append(_try(rule, design, "soil_baffle_clearance", _ceil(need), +1, ok,
                        "smallest soil_baffle_clearance that fits"))
    return [f for f in out if f is not None]


def _seed_baffle_fixes(rule, design, c, ok) -> list:
    from ..layout import opener_layout

    layout = opener_layout(design)
    f = layout.frame
    th = math.radians(design.disk_angle) / 2
    b = math.radians(design.convergence_angle)
    cf = seed_baffle_closed_form(layout)
    fixes = []
    # (a) the largest thickness: the outline does not depend on it
    t_max = 2 * (cf.hinge_distance * math.sin(th) - c) / math.cos(th)
    fixes.append(_try(rule, design, "seed_baffle_thickness", _floor(t_max), -1, ok,
                      "largest seed-baffle thickness that fits"))
    # (b) the lowest outlet height: the outlet corner nearest the hinge (largest x) binds
    s_req = (c + design.seed_baffle_thickness / 2 * math.cos(th)) / math.sin(th)
    x_out = layout.bracket_rear_x  # front outlet corner; the rear one is further from the hinge
    z_req = f.m[2] + (s_req + (x_out - f.m[0]) * math.sin(b)) / math.cos(b)
    note = "; the outlet would then be above the soil surface" if z_req > 0 else ""
    fixes.append(_try(rule, design, "seed_baffle_outlet_height", _ceil(z_req + design.depth), +1, ok,
                      "lowest outlet height that fits", note=note))
    # (c) the smallest disk angle: root of the closed form in phi
    phi = _smallest_phi(design, c)
    if phi is not None:
        fixes.append(_try(rule, design, "disk_angle", _ceil(phi), +1, ok,
                          "smallest disk angle at which the current baffle fits"))
    return fixes


def _smallest_phi(design, c) -> float | None:
    from scipy.optimize import brentq

    from ..layout import opener_layout

    def g(phi):
        try:
            return seed_baffle_closed_form(opener_layout(design.replace(disk_angle=phi))).value - c
        except ParameterError:
            return math.nan

    lo = design.disk_angle
    if g(lo) >= 0:
        return lo
    for hi in np.arange(lo + 0.5, PARAMETER_BY_KEY["disk_angle"].high, 0.5):
        if g(hi) >= 0:
            return float(brentq(g, lo, hi, xtol=1e-6))
        lo = hi
    return None


def _bracket_fixes(rule, design, c, ok) -> list:
    fixes = [_try(rule, design, "axle_diameter", _floor(design.bore_diameter - 2 * c), -1, ok,
                  "largest axle diameter that fits the bore")]
    # the bracket plate and boss against the inner faces: bisection on the exact measure
    lo_t = PARAMETER_BY_KEY["bracket_thickness"].low
    best = _bisect_largest(design, "bracket_thickness", lo_t, design.bracket_thickness, ok)
    if best is not None:
        fixes.append(_try(rule, design, "bracket_thickness", best, -1, ok, "largest bracket thickness that fits"))
    return fixes


def _bisect_largest(design, key, lo, hi, ok) -> float | None:
    """Largest value in [lo, hi] (to STEP) at which ``ok`` holds, assuming it holds below a threshold."""
    # the parts are mirror images in y = 0, so the search measures the left side; _try checks both
    try:
        if not ok(design.replace(**{key: lo}), ("left",))[0]:
            return None
    except ParameterError:
        return None
    while hi - lo > STEP:
        mid = (lo + hi) / 2
        try:
            good = ok(design.replace(**{key: mid}), ("left",))[0]
        except ParameterError:
            good = False
        lo, hi = (mid, hi) if good else (lo, mid)
    return _floor(lo)


def _try(rule, design, key, value, direction, ok, what, tries: int = 4, note: str = ""):
    """Check ``value`` for parameter ``key`` exactly; step it further (0.01, 0.02, 0.04, ...) if needed."""
    param = PARAMETER_BY_KEY[key]
    current = getattr(design, key)
    step = STEP
    for _ in range(tries):
        if not param.contains(value):
            return None
        try:
            changed = design.replace(**{key: value})
            good, measured = ok(changed)  # the layout may refuse it too (e.g. an outlet above the flange)
        except ParameterError:
            return None
        if good:
            verb = "at most" if direction < 0 else "at least"
            text = (f"{what}: {key} = {value:.2f} {param.unit} (now {current:g} {param.unit}; "
                    f"{verb} this, others unchanged){note}")
            return Fix(rule.id, key, round(value, 2), param.unit, current, text, measured)
        value = round(value + direction * step, 2)
        step *= 2
    return None


def _floor(v: float) -> float:
    return math.floor(v / STEP + 1e-9) * STEP


def _ceil(v: float) -> float:
    return math.ceil(v / STEP - 1e-9) * STEP
