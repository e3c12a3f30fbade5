"""Where opener_cad/layout.py puts the bracket, the flange and both baffles, derived again by hand.

Each figure is rebuilt from the design's parameters and tests/oracles.py's placed left disk (its
outline sampled for the foremost and highest points; the axle point as the least-squares crossing of
the two disk axes), never from the frame the layout reads. Numpy only.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from oracles import placed_left_disk

from opener_cad.design import MIN_WALL_MM, Design
from opener_cad.errors import ParameterError
from opener_cad.layout import opener_layout

SAMPLES = 4000


def _sag(design):
    return design.radius * (1 - math.cos(math.pi / SAMPLES))


def _axes_crossing(c, n):
    """Least-squares point nearest both disk axes: c + s n and its mirror image in y = 0."""
    cr, nr = c * [1, -1, 1], n * [1, -1, 1]
    A = np.column_stack([n, -nr])
    s, t = np.linalg.lstsq(A, cr - c, rcond=None)[0]
    return (c + s * n + cr + t * nr) / 2


def expected_layout(d: Design) -> dict:
    c, n, m, pts = placed_left_disk(d, SAMPLES)
    axle = _axes_crossing(c, n)
    rb = d.bracket_boss_diameter / 2
    flange_bottom = pts[:, 2].max() + d.flange_clearance
    rear = axle[0] - rb
    front_disk = pts[:, 0].max()
    soil_x1 = front_disk + d.soil_baffle_clearance + d.soil_baffle_width
    x0, x1 = rear - d.seed_baffle_top_length, soil_x1
    need = d.bolt_spacing_x + 3 * d.bolt_hole_diameter
    if x1 - x0 < need:
        mid = (x0 + x1) / 2
        x0, x1 = mid - need / 2, mid + need / 2
    mid = (x0 + x1) / 2
    outlet = -d.depth + d.seed_baffle_outlet_height
    return dict(
        axle=axle, centre=c, m=m, front_x=front_disk, flange_bottom=flange_bottom,
        flange_top=flange_bottom + d.flange_thickness, rear=rear, front=axle[0] + rb, outlet=outlet,
        seed=[(rear, outlet), (rear, flange_bottom), (rear - d.seed_baffle_top_length, flange_bottom),
              (rear - d.seed_baffle_outlet_length, outlet)],
        soil=(axle[0] + rb, soil_x1, m[2] + d.soil_baffle_lift, flange_bottom),
        flange_x=(x0, x1),
        holes=[(mid + sx * d.bolt_spacing_x / 2, sy * d.bolt_spacing_y / 2) for sx in (-1, 1) for sy in (-1, 1)],
        axle_length=np.linalg.norm(c - axle) + d.disk_thickness + d.hub_length + 5.0,
    )


DESIGNS = {
    "default": Design(),
    "paper corner": Design(disk_diameter=400, disk_angle=20, convergence_angle=75, depth=25),
    "other corner": Design(disk_diameter=320, disk_angle=10, convergence_angle=55, depth=60, disk_bevel_width=0),
    "long bolt pattern": Design(bolt_spacing_x=500),
    "thick bevelled disk": Design(disk_thickness=10, disk_bevel_width=30, disk_edge_thickness=3, hub_diameter=150),
}


@pytest.mark.parametrize("label", list(DESIGNS))
def test_layout_against_the_hand_derivation(label):
    d = DESIGNS[label]
    lay = opener_layout(d)
    e = expected_layout(d)
    tol = _sag(d) + 1e-9  # the sampled outline lies inside the exact one by at most this
    assert lay.front_x == pytest.approx(e["front_x"], abs=tol)
    assert lay.boss_centre_xz == pytest.approx((e["axle"][0], e["axle"][2]), abs=1e-9)
    assert lay.boss_radius == d.bracket_boss_diameter / 2
    assert lay.bracket_rear_x == pytest.approx(e["rear"], abs=1e-9)
    assert lay.bracket_front_x == pytest.approx(e["front"], abs=1e-9)
    assert lay.flange_bottom_z == pytest.approx(e["flange_bottom"], abs=tol)
    assert lay.flange_top_z == pytest.approx(e["flange_top"], abs=tol)
    assert lay.seed_outlet_z == pytest.approx(e["outlet"], abs=1e-12)
    assert np.allclose(lay.seed_baffle_outline, e["seed"], atol=tol)
    assert lay.soil_baffle_box == pytest.approx(e["soil"], abs=tol)
    assert lay.flange_x == pytest.approx(e["flange_x"], abs=tol)
    assert np.allclose(sorted(lay.bolt_holes_xy), sorted(e["holes"]), atol=tol)
    assert lay.axle_length == pytest.approx(e["axle_length"], abs=1e-9)
    assert lay.soil_cut_radius == d.radius + d.soil_baffle_clearance
    assert lay.design is d


def test_the_seed_baffle_outline_runs_counter_clockwise_in_x_z():
    x, z = np.array(opener_layout(Design()).seed_baffle_outline).T
    assert 0.5 * np.sum(x * np.roll(z, -1) - np.roll(x, -1) * z) > 0  # shoelace: positive area


def test_the_flange_is_lengthened_about_its_middle_only_when_the_bolts_need_it():
    short, long_ = opener_layout(Design()), opener_layout(Design(bolt_spacing_x=500))
    need = 500 + 3 * 13.0
    assert long_.flange_x[1] - long_.flange_x[0] == pytest.approx(need, abs=1e-9)
    natural = (long_.bracket_rear_x - 60.0, long_.soil_baffle_box[1])
    assert sum(long_.flange_x) / 2 == pytest.approx(sum(natural) / 2, abs=1e-9)
    # the default design's flange spans both baffles and is longer than its bolt pattern needs
    assert short.flange_x == pytest.approx((short.bracket_rear_x - 60.0, short.soil_baffle_box[1]), abs=1e-9)
    assert short.flange_x[1] - short.flange_x[0] > 120 + 3 * 13.0


def _limit(message: str) -> float:
    return float(re.search(r"under (-?[0-9.]+) mm", message).group(1))


def test_an_outlet_at_or_above_the_flange_is_refused_with_the_limit():
    d = Design(disk_diameter=150.0, depth=20)
    e = expected_layout(d)
    limit = e["flange_bottom"] - MIN_WALL_MM + d.depth  # the highest outlet height the flange leaves
    opener_layout(d.replace(seed_baffle_outlet_height=limit - 0.01))
    for height in (limit + 0.01, min(limit + 40, 300.0)):
        bad = d.replace(seed_baffle_outlet_height=height)
        with pytest.raises(ParameterError) as info:
            opener_layout(bad)
        assert info.value.parameter == "seed_baffle_outlet_height"
        assert "below the flange" in str(info.value)
        assert _limit(str(info.value)) == pytest.approx(limit, abs=0.05)
    named = d.replace(seed_baffle_outlet_height=limit + 1, sources={"seed_baffle_outlet_height": "my.toml"})
    with pytest.raises(ParameterError, match=r"\(my\.toml\)"):
        opener_layout(named)


def test_a_soil_baffle_lifted_to_the_flange_is_refused_with_the_limit():
    d = Design(disk_diameter=150.0, convergence_angle=85.0, depth=20)
    e = expected_layout(d)
    limit = e["flange_bottom"] - MIN_WALL_MM - e["m"][2]  # the highest lift the flange leaves
    opener_layout(d.replace(soil_baffle_lift=limit - 0.01))
    for lift in (limit + 0.01, limit + 30):
        with pytest.raises(ParameterError) as info:
            opener_layout(d.replace(soil_baffle_lift=lift))
        assert info.value.parameter == "soil_baffle_lift"
        assert "lower edge must lie below the flange" in str(info.value)
        assert _limit(str(info.value)) == pytest.approx(limit, abs=0.05)
    with pytest.raises(ParameterError, match=r"\(cli\)"):
        opener_layout(d.replace(soil_baffle_lift=limit + 1, sources={"soil_baffle_lift": "cli"}))


def test_the_refusals_word_for_word():
    # what a person reads: the parameter, its value as given and the highest value this design allows
    d = Design(disk_diameter=150.0, depth=20)
    e = expected_layout(d)
    high = e["flange_bottom"] - MIN_WALL_MM + d.depth
    with pytest.raises(ParameterError) as info:
        opener_layout(d.replace(seed_baffle_outlet_height=300.0))
    assert re.fullmatch(r"seed_baffle_outlet_height = 300 mm: the outlet must lie below the flange: under "
                        r"(-?[0-9.]+) mm for this design", str(info.value))
    assert _limit(str(info.value)) == pytest.approx(high, abs=0.05)
    d = Design(disk_diameter=150.0, convergence_angle=85.0, depth=20)
    e = expected_layout(d)
    with pytest.raises(ParameterError) as info:
        opener_layout(d.replace(soil_baffle_lift=190.0))
    assert re.fullmatch(r"soil_baffle_lift = 190 mm: the soil baffle's lower edge must lie below the flange: "
                        r"under (-?[0-9.]+) mm for this design", str(info.value))
    assert _limit(str(info.value)) == pytest.approx(e["flange_bottom"] - MIN_WALL_MM - e["m"][2], abs=0.05)


def _exactly(target, start, make, get):
    """A parameter value v near ``start`` with get(make(v)) == target to the last bit (a few ulps' search)."""
    v = start
    for _ in range(8):
        got = get(make(v))
        if got == target:
            return v
        v = np.nextafter(v, np.inf if got < target else -np.inf)
    raise AssertionError("no value hits the limit exactly")


def test_an_outlet_or_a_soil_baffle_exactly_at_the_limit_is_refused():
    # "at least MIN_WALL_MM below the flange": exactly MIN_WALL_MM below is still refused
    d = Design(disk_diameter=150.0, depth=20)
    limit = opener_layout(d).flange_bottom_z - MIN_WALL_MM
    h = _exactly(limit, limit + d.depth, lambda v: d.replace(seed_baffle_outlet_height=v),
                 lambda x: -x.depth + x.seed_baffle_outlet_height)
    with pytest.raises(ParameterError):
        opener_layout(d.replace(seed_baffle_outlet_height=h))
    opener_layout(d.replace(seed_baffle_outlet_height=h - 1e-9))  # a nanometre lower fits
    d = Design(disk_diameter=150.0, convergence_angle=85.0, depth=20)
    lay = opener_layout(d)
    limit, m_z = lay.flange_bottom_z - MIN_WALL_MM, float(lay.frame.m[2])
    lift = _exactly(limit, limit - m_z, lambda v: d.replace(soil_baffle_lift=v), lambda x: m_z + x.soil_baffle_lift)
    with pytest.raises(ParameterError):
        opener_layout(d.replace(soil_baffle_lift=lift))
    opener_layout(d.replace(soil_baffle_lift=lift - 1e-9))
