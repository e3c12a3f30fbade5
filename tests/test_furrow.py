"""The furrow's slicing and profile (opener_cad/furrow.py) on meshes whose slices are known by hand.

Boxes (a slice is their y-extent at every height they span) and a box turned 45 degrees about x (its
section is a square standing on a corner: the width at height z is 2 (h - |z - z_c|)), placed as the
parts of an opener would be; the profile heights written out by hand. No CAD kernel.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from opener_cad.design import Design
from opener_cad.furrow import FurrowResult, furrow_figures, profile_heights, slice_widths
from opener_cad.tolerances import Tolerances


def box(y0, y1, z0, z1, x0=-50.0, x1=50.0):
    return trimesh.creation.box(bounds=[[x0, y0, z0], [x1, y1, z1]])


def diamond(h, zc, yc=0.0):
    """A long square bar turned 45 deg about x: its section is a square with corners h above and below zc."""
    side = h * math.sqrt(2)
    bar = trimesh.creation.box(extents=[100.0, side, side])
    bar.apply_transform(trimesh.transformations.rotation_matrix(math.pi / 4, [1, 0, 0]))
    bar.apply_translation([0.0, yc, zc])
    return bar


@pytest.mark.parametrize("depth, step, offset, expected", [
    (40.0, 10.0, 0.0, [-40, -30, -20, -10, 0]),
    (40.0, 15.0, 0.0, [-40, -25, -10, 0]),  # the surface is added when the steps do not reach it
    (40.0, 10.0, 0.05, [-39.95, -30, -20, -10, 0]),  # the bottom raised by the offset
    (40.0, 10.0, 7.0, [-35, -30, -20, -10, 0]),  # ... but never past half the first step
    (0.3, 1.0, 0.05, [-0.25, 0]),
    (0.3, 1.0, 0.5, [-0.15, 0]),
])
def test_profile_heights_by_hand(depth, step, offset, expected):
    z = profile_heights(depth, step, offset)
    assert z == pytest.approx(expected, abs=1e-12)
    assert z[-1] == 0.0  # exactly the soil surface


def test_profile_heights_end_exactly_at_the_surface_despite_round_off():
    z = profile_heights(4.2, 0.7, 0.0)  # 4.2 / 0.7 is 6 less a hair in floating point
    assert len(z) == 7 and z[-1] == 0.0
    assert z[0] == -4.2 and z[1] == pytest.approx(-3.5, abs=1e-12)


def test_profile_heights_without_an_offset_start_at_the_bottom():
    assert profile_heights(3.0, 1.0) == pytest.approx([-3.0, -2.0, -1.0, 0.0], abs=1e-12)


@pytest.mark.parametrize("depth", [40.0 - 5e-9, 40.0 + 5e-9])
def test_steps_that_reach_the_surface_to_round_off_end_on_it_once(depth):
    # with 10 mm steps a depth 5e-9 mm off 40 mm is four steps: heights -h, about -30, -20, -10 and 0
    z = profile_heights(depth, 10.0)
    assert len(z) == 5 and z[-1] == 0.0 and z[0] == -depth
    assert z[1:-1] == pytest.approx([-30.0, -20.0, -10.0], abs=1e-8)


def test_a_depth_below_round_off_is_one_height_at_the_surface():
    assert list(profile_heights(1e-10, 1.0, 0.05)) == [0.0]


def test_slice_widths_of_boxes_side_by_side():
    meshes = {"left": box(2.0, 6.0, -40.0, 10.0), "right": box(-9.0, -1.0, -20.0, 10.0),
              "above": box(-100.0, 100.0, 20.0, 30.0)}  # wholly above the heights: not sliced
    z = np.array([-45.0, -30.0, -20.5, -10.0, 0.0])
    w = slice_widths(meshes, z)
    assert w == pytest.approx([0.0, 4.0, 4.0, 15.0, 15.0], abs=1e-9)


def test_a_part_above_the_heights_does_not_end_the_slicing():
    # the same boxes with the one above the heights first: the others are still sliced
    meshes = {"above": box(-100.0, 100.0, 20.0, 30.0), "left": box(2.0, 6.0, -40.0, 10.0),
              "right": box(-9.0, -1.0, -20.0, 10.0)}
    w = slice_widths(meshes, np.array([-45.0, -30.0, -20.5, -10.0, 0.0]))
    assert w == pytest.approx([0.0, 4.0, 4.0, 15.0, 15.0], abs=1e-9)


def test_a_part_resting_on_the_surface_is_in_the_surface_slice():
    # a plate whose bottom face lies in z = 0, beside a bar that goes down to -20: at the surface the
    # slice spans both (y from -3 to 4); below it only the bar (y from -1 to 1)
    meshes = {"plate": box(-3.0, 4.0, 0.0, 10.0), "bar": box(-1.0, 1.0, -20.0, 5.0)}
    assert slice_widths(meshes, np.array([-10.0, 0.0])) == pytest.approx([2.0, 7.0], abs=1e-9)


def test_slice_widths_of_a_turned_bar():
    z = np.linspace(-39.0, -1.0, 20)
    w = slice_widths({"bar": diamond(20.0, -20.0, yc=3.0)}, z)
    assert w == pytest.approx(2 * (20.0 - np.abs(z + 20.0)), abs=1e-9)


def test_furrow_figures_of_a_bar_and_a_plate():
    d = Design(depth=40.0)
    tol = Tolerances(profile_step=1.0, mesh_deflection=0.2)
    meshes = {"bar": diamond(20.0, -20.25), "plate": box(-3.0, 5.0, -10.5, 15.0)}
    fr = furrow_figures(d, meshes, tol)
    z, w = fr.profile_mm[:, 0], fr.profile_mm[:, 1]
    assert z[0] == pytest.approx(-39.8) and z[1] == pytest.approx(-39.0) and z[-1] == 0.0 and len(z) == 41

    def width(h):  # by hand: the bar's diamond, and from z = -10.5 up the plate's 8 mm beside it
        half = 20.0 - abs(h + 20.25)
        spans = ([(-half, half)] if half > 0 else []) + ([(-3.0, 5.0)] if h >= -10.5 else [])
        return max(b for _, b in spans) - min(a for a, _ in spans) if spans else 0.0

    assert w == pytest.approx([width(h) for h in z], abs=1e-9)
    assert fr.surface_width_mm == pytest.approx(8.0, abs=1e-9)
    assert fr.bottom_width_mm == pytest.approx(width(-39.0), abs=1e-9)  # one step above the bottom
    # the integral of the profile by the trapezoid rule on its heights
    area = sum((width(a) + width(b)) / 2 * (b - a) for a, b in zip(z[:-1], z[1:]))
    assert fr.area_mm2 == pytest.approx(area, rel=1e-12)
    b = math.radians(d.convergence_angle)
    half = math.radians(d.disk_angle) / 2
    assert fr.eq20_width_mm == pytest.approx(d.disk_diameter * (1 - math.cos(b)) * math.sin(half),
                                             rel=1e-12)
    assert fr.step_mm == 1.0
    assert fr.ratio == pytest.approx(8.0 / fr.eq20_width_mm)
    report = fr.to_report()
    assert report == {
        "eq20_width_mm": fr.eq20_width_mm, "surface_width_mm": pytest.approx(8.0),
        "bottom_width_mm": fr.bottom_width_mm,
        "surface_to_eq20_ratio": fr.ratio, "area_mm2": fr.area_mm2, "profile_step_mm": 1.0,
        "profile_mm": [[float(a), float(c)] for a, c in zip(z, w)]}
    assert all(type(v) is float for pair in report["profile_mm"] for v in pair)


def test_the_bottom_width_of_short_profiles():
    fr = FurrowResult(eq20_width_mm=18.0, surface_width_mm=40.0, bottom_width_mm=10.0, area_mm2=0.0,
                      profile_mm=np.array([[0.0, 40.0]]), step_mm=1.0)
    assert fr.ratio == pytest.approx(40.0 / 18.0)
    tol = Tolerances(profile_step=1.0, mesh_deflection=0.05)
    plate = {"plate": box(-1.0, 2.0, -1.0, 1.0)}
    two = furrow_figures(Design(depth=0.4), plate, tol)
    assert two.profile_mm[:, 0] == pytest.approx([-0.35, 0.0])
    assert two.bottom_width_mm == pytest.approx(3.0) and two.area_mm2 == pytest.approx(3.0 * 0.35)
    # two heights: the bottom width is the upper one's (one step above the bottom is past the surface)
    step = {"plate": box(-1.0, 2.0, -1.0, 1.0), "foot": box(-6.0, -1.0, -1.0, -0.2)}
    two = furrow_figures(Design(depth=0.4), step, tol)
    assert two.profile_mm[:, 1] == pytest.approx([8.0, 3.0])
    assert two.bottom_width_mm == pytest.approx(3.0) and two.surface_width_mm == pytest.approx(3.0)
    one = furrow_figures(Design(depth=1e-10), plate, tol)  # the bottom is the surface: one height
    assert one.profile_mm[:, 0] == pytest.approx([0.0]) and one.area_mm2 == 0.0
    assert one.bottom_width_mm == pytest.approx(3.0) and one.surface_width_mm == pytest.approx(3.0)
