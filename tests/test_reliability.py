"""Every design inside the allowed ranges builds, or is refused up front with the one-line error.

The whole allowed box is sampled with a seeded sampler: every parameter at both ends of its
range (the others at their defaults), and designs drawn across all the parameters at once, each
parameter at an end of the range that the relations between parameters leave it (one time in
three) or inside it. A design is either refused when it is made (a ParameterError: one line and
exit code 2 on the command line) or it builds, with closed and outward meshes; some go through
the whole `opener-cad check`.
"""

from __future__ import annotations

import random

import pytest
from typer.testing import CliRunner

from opener_cad.cli import app
from opener_cad.design import MIN_WALL_MM, PARAMETER_BY_KEY, PARAMETERS, Design
from opener_cad.errors import ParameterError

SEED = 20261215


def ends(p) -> tuple[float, float]:
    """The lowest and highest allowed value of a parameter (an open end moved in by a hair)."""
    span = p.high - p.low
    return (p.low + 1e-9 * span if p.low_open else p.low, p.high - 1e-9 * span if p.high_open else p.high)


def draw(rng: random.Random, low: float, high: float) -> float:
    r = rng.random()
    return low if r < 1 / 6 else high if r < 1 / 3 else low + (high - low) * rng.random()


def across_the_box(rng: random.Random) -> dict[str, float]:
    """One design drawn across every parameter; each one in the range the relations leave it."""
    v: dict[str, float] = {}

    def get(key, high=None):
        low, top = ends(PARAMETER_BY_KEY[key])
        v[key] = draw(rng, low, top if high is None else max(low, min(top, high)))
        return v[key]

    radius = get("disk_diameter") / 2
    get("disk_angle")
    get("convergence_angle")
    get("depth", radius * (1 - 1e-9))
    get("disk_edge_thickness", get("disk_thickness"))
    bevel = get("disk_bevel_width", radius - 10 - MIN_WALL_MM - 1e-6)  # room for the smallest hub
    hub = get("hub_diameter", 2 * (radius - bevel - MIN_WALL_MM))
    bore = get("bore_diameter", hub - 2 * MIN_WALL_MM)
    get("axle_diameter", bore * (1 - 1e-9))
    width = get("flange_width")
    spacing_y = get("bolt_spacing_y", width - 3 - 2 * MIN_WALL_MM)
    spacing_x = get("bolt_spacing_x")
    get("bolt_hole_diameter", min(spacing_x, spacing_y, width - spacing_y - 2 * MIN_WALL_MM) - MIN_WALL_MM)
    for p in PARAMETERS:
        if p.key not in v:
            get(p.key)
    return v


ONE_AT_A_TIME = [{p.key: end} for p in PARAMETERS for end in ends(p)]
ACROSS = [across_the_box(random.Random(SEED + i)) for i in range(16)]


def builds_or_is_refused(values: dict[str, float]) -> str:
    """'refused' (up front, with a ParameterError) or 'built' (closed, outward meshes); anything else fails."""
    from opener_cad.build import build_design

    try:
        design = Design(**values)
        result = build_design(design)
    except ParameterError as exc:
        assert "\n" not in str(exc) and exc.parameter in str(exc)
        return "refused"
    for name, q in result.quality.items():
        assert q.watertight and q.outward, (name, q.problems, values)
    return "built"


def test_the_sampler_reaches_both_ends_and_the_inside():
    """Both ends of every range come up, and the designs drawn across the box mostly build."""
    assert len(ONE_AT_A_TIME) == 2 * len(PARAMETERS)
    for p in PARAMETERS:
        lo, hi = ends(p)
        assert p.contains(lo) and p.contains(hi)
    valid = 0
    for values in ACROSS:
        try:
            Design(**values)
            valid += 1
        except ParameterError:
            pass
    assert valid >= 12, valid


@pytest.mark.parametrize("values", ONE_AT_A_TIME, ids=lambda v: "{}={:.6g}".format(*next(iter(v.items()))))
def test_each_parameter_at_each_end(values):
    builds_or_is_refused(values)


@pytest.mark.parametrize("index", range(len(ACROSS)))
def test_designs_across_the_whole_box(index):
    builds_or_is_refused(ACROSS[index])


def laid_out(values: dict[str, float]) -> bool:
    """Whether the design and its layout are accepted (the checks made before the CAD kernel runs)."""
    from opener_cad.layout import opener_layout

    try:
        opener_layout(Design(**values))
    except ParameterError:
        return False
    return True


CHECKED = {"across the box, a": next(v for v in ACROSS if laid_out(v)),
           "across the box, b": [v for v in ACROSS if laid_out(v)][1],
           "across the box, refused": next(v for v in ACROSS if not laid_out(v)),
           "the smallest phi": {"disk_angle": ends(PARAMETER_BY_KEY["disk_angle"])[0]},
           "phi 0.06 deg": {"disk_angle": 0.06, "seed_baffle_thickness": 1.0}}


@pytest.mark.parametrize("name", list(CHECKED))
def test_check_runs_on_the_command_line(name):
    """`opener-cad check` on such designs: a verdict (exit 0 or 1), or one line and exit 2."""
    values = CHECKED[name]
    args = ["check", "--no-fixes"]
    for key, value in values.items():
        args += ["--" + key.replace("_", "-"), f"{value!r} {PARAMETER_BY_KEY[key].unit}"]
    result = CliRunner().invoke(app, args)
    assert "Traceback" not in result.output
    if not laid_out(values):
        assert result.exit_code == 2 and len(result.stderr.strip().splitlines()) == 1, result.output
        return
    assert result.exit_code in (0, 1), result.output
    assert "rules:" in result.stdout
