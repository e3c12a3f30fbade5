"""Every closed-form figure of arrays of designs, named by its catalogue measure, and the deck's verdicts.

:func:`figures_of` returns ``{measure key: array}`` for the measures the closed forms give
(:data:`CLOSED_FORM_MEASURES`), plus the clearance's bounds and method and the analytic Y1.
:func:`rule_verdicts` applies a rule deck to them: per rule and per design 1 (pass), 0 (fail) or
-1 (undetermined: the clearance's bounds straddle a limit); the rules whose measure has no closed
form here are listed apart, never guessed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import closed_forms as cf
from ..design_arrays import DesignArrays
from ..frame import eq20_width, frame_arrays
from ..layout import seed_outlet_z

#: Catalogue measures given by the closed forms (the others need the built solids or meshes).
CLOSED_FORM_MEASURES = (
    "factor.disk_diameter", "factor.disk_angle", "factor.convergence_angle", "factor.depth",
    "seed_baffle.thickness", "clearance.seed_baffle.disk", "clearance.seed_baffle.disk_left",
    "clearance.seed_baffle.disk_right", "clearance.seed_baffle.closed_form", "height.m_above_surface",
    "height.m_above_bottom", "height.seed_outlet_above_bottom", "furrow.eq20_width", "furrow.surface_width",
    "furrow.bottom_width", "furrow.surface_to_eq20_ratio",
)
CLEARANCE = "clearance.seed_baffle.disk"
Y1_KEY = "analytic.Y1_resistance_N"


def figures_of(da: DesignArrays, mechanics=None, profile_step: float = 1.0, refine: bool = True) -> dict:
    """``{key: array}``: the closed-form measures, ``clearance_lower/upper/method``, validity flags,
    ``buildable`` and, with ``mechanics`` (forces.model.MechanicsConstants), the analytic Y1."""
    f = frame_arrays(da)
    clear = cf.seed_baffle_clearance(da, f, refine=refine)
    b = eq20_width(da.disk_diameter, da.disk_angle, da.convergence_angle)
    surf = cf.surface_width(da, f)
    bottom = cf.bottom_width(da, f, profile_step)
    out = {
        "factor.disk_diameter": da.disk_diameter, "factor.disk_angle": da.disk_angle,
        "factor.convergence_angle": da.convergence_angle, "factor.depth": da.depth,
        "seed_baffle.thickness": da.seed_baffle_thickness,
        CLEARANCE: clear.value, "clearance.seed_baffle.disk_left": clear.value,
        "clearance.seed_baffle.disk_right": clear.value, "clearance.seed_baffle.closed_form": clear.corner_form,
        "height.m_above_surface": f.m[2], "height.m_above_bottom": f.m[2] + da.depth,
        "height.seed_outlet_above_bottom": seed_outlet_z(da) + da.depth, "furrow.eq20_width": b,
        "furrow.surface_width": surf.width, "furrow.bottom_width": bottom.width,
        "furrow.surface_to_eq20_ratio": surf.width / b,
        "clearance_lower": clear.lower, "clearance_upper": clear.upper, "clearance_method": clear.method,
        "surface_width_holds": surf.holds, "bottom_width_holds": bottom.holds,
        "buildable": cf.buildable(da, f),
    }
    if mechanics is not None:
        from ..forces.model import force_components, geometry_arrays

        out[Y1_KEY] = force_components(geometry_arrays(da, f, surface=surf), mechanics)["Y1_resistance"]
    shape = da.shape
    return {k: np.broadcast_to(v, shape) for k, v in out.items()}


@dataclass(frozen=True)
class RuleVerdicts:
    """Per evaluated rule: (rule, verdict array 1/0/-1); the rules not evaluated, with the reason."""

    evaluated: tuple
    skipped: tuple  # (rule id, reason)

    def overall(self, severities=("error",)) -> np.ndarray:
        """Per design: 1 every evaluated rule of these severities passes, 0 one fails, -1 undetermined."""
        rows = [v for r, v in self.evaluated if r.severity in severities and (r.min is not None or r.max is not None)]
        if not rows:
            return np.ones((), dtype=np.int8)
        stack = np.stack(rows)
        out = np.where((stack == 0).any(axis=0), 0, np.where((stack == -1).any(axis=0), -1, 1))
        return out.astype(np.int8)


def rule_verdicts(deck, figures: dict) -> RuleVerdicts:
    """Apply every enabled rule of ``deck`` whose measure the closed forms give."""
    evaluated, skipped = [], []
    for rule in deck.rules:
        if not rule.enabled:
            skipped.append((rule.id, "switched off by the deck"))
        elif rule.measure not in CLOSED_FORM_MEASURES:
            skipped.append((rule.id, f"{rule.measure} needs the built solids (opener-cad check)"))
        else:
            evaluated.append((rule, verdict(rule.min, rule.max, figures, rule.measure)))
    return RuleVerdicts(tuple(evaluated), tuple(skipped))


#: The measures the checker takes on the mesh, and the flag saying where their closed form is exact.
MESH_WIDTHS = {"furrow.surface_width": "surface_width_holds", "furrow.bottom_width": "bottom_width_holds"}


def bounds(figures: dict, measure: str) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) of the value the checker finds for ``measure``, per design.

    The seed-baffle clearance has its own bounds (equal where it is exact). The furrow widths are
    measured by the checker on the mesh, which lies inside the exact solid by at most a deflection on
    each side: between the closed form less two deflections and the closed form itself, and unbounded
    above where the closed form leaves parts out (``holds`` false). Everything else is exact."""
    if measure.startswith("clearance.seed_baffle.disk"):
        return figures["clearance_lower"], figures["clearance_upper"]
    value = np.asarray(figures[measure], dtype=float)
    if measure in MESH_WIDTHS:
        from ..tolerances import DEFAULT_TOLERANCES

        return value - 2 * DEFAULT_TOLERANCES.mesh_deflection, np.where(figures[MESH_WIDTHS[measure]], value, np.inf)
    return value, value


def verdict(low, high, figures: dict, measure: str) -> np.ndarray:
    """1 pass, 0 fail, -1 undetermined, per design, for limits ``low`` / ``high`` (None: none)."""
    lower, upper = bounds(figures, measure)
    with np.errstate(invalid="ignore"):
        ok = np.ones(lower.shape, bool)
        bad = np.zeros(lower.shape, bool)
        if low is not None:
            ok &= lower >= low
            bad |= upper < low
        if high is not None:
            ok &= upper <= high
            bad |= lower > high
    out = np.full(lower.shape, -1, dtype=np.int8)
    out[ok] = 1
    out[bad] = 0
    return out
