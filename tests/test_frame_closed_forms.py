"""Every closed form of opener_cad/frame.py against an independent computation.

The oracles are tests/oracles.py's construction of the left disk (Rodrigues' formula written out
by hand, the lowest and highest points by sampling the outline circles), rotations whose result is
known by hand, and points built on the hinge line by construction. Numpy only: these run in well
under a second and are what benchmarks/mutation.toml runs first against a mutant of the frame.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from oracles import circle_points, construct_left_disk, disk_hull_points, placed_left_disk

from opener_cad.design import Design
from opener_cad.frame import (centre_gap, eq20_width, gap_at_distance, lean_angle, left_normal,
                              m_height_above_inner_rim_bottom, opener_frame, plan_angle, rotation_about_axis)

#: (D mm, phi deg, beta deg) inside and at the ends of the paper's ranges, and beyond them.
CASES = [(320, 10, 55), (400, 20, 75), (344, 12.9, 58.4), (360, 15, 65), (600, 40, 30)]
SAMPLES = 4000  # points per sampled circle: the polygon lies within R (1 - cos(pi / n)) of the circle


def sag(radius, n=SAMPLES):
    return radius * (1 - math.cos(math.pi / n))


# ----------------------------------------------------------------------------
# the vectorised closed forms

def test_closed_forms_compute_in_double_precision_for_single_precision_input():
    # a sweep grid held in float32 (values exactly representable) must give the float64 figures
    D, phi, beta = np.float32(344.0), np.float32(12.5), np.float32(58.25)
    t, b = math.radians(12.5) / 2, math.radians(58.25)
    _, n, _, _ = construct_left_disk(344.0, 12.5, 58.25)
    assert float(eq20_width(D, phi, beta)) == pytest.approx(344 * (1 - math.cos(b)) * math.sin(t), rel=1e-14)
    assert float(centre_gap(D, phi)) == pytest.approx(344 * math.sin(t), rel=1e-14)
    assert float(gap_at_distance(np.float32(100.25), phi)) == pytest.approx(200.5 * math.sin(t), rel=1e-14)
    assert float(plan_angle(phi, beta)) == pytest.approx(math.degrees(math.atan2(n[0], n[1])), rel=1e-13)
    assert float(lean_angle(phi, beta)) == pytest.approx(math.degrees(math.asin(-n[2])), rel=1e-13)
    assert np.allclose(left_normal(phi, beta), n, rtol=0, atol=1e-14)
    # R (sqrt(1 - cos^2 b sin^2 t) - cos b cos t), in double precision from the same float32 numbers
    expected_m = 172 * (math.sqrt(1 - (math.cos(b) * math.sin(t)) ** 2) - math.cos(b) * math.cos(t))
    assert float(m_height_above_inner_rim_bottom(D, phi, beta)) == pytest.approx(expected_m, rel=1e-13)


@pytest.mark.parametrize("D, phi, beta", CASES)
def test_left_normal_plan_and_lean_against_the_construction(D, phi, beta):
    _, n, _, _ = construct_left_disk(D, phi, beta)
    assert np.allclose(left_normal(phi, beta), n, rtol=0, atol=1e-14)
    assert float(plan_angle(phi, beta)) == pytest.approx(math.degrees(math.atan2(n[0], n[1])), abs=1e-12)
    assert float(lean_angle(phi, beta)) == pytest.approx(math.degrees(math.asin(-n[2])), abs=1e-12)


def test_left_normal_broadcasts_over_a_grid():
    phi = np.array([[10.0], [20.0], [40.0]])
    beta = np.array([55.0, 65.0, 75.0, 30.0])
    grid = left_normal(phi, beta)
    assert grid.shape == (3, 4, 3)
    for i, p in enumerate(phi[:, 0]):
        for j, b in enumerate(beta):
            assert np.allclose(grid[i, j], construct_left_disk(360, p, b)[1], rtol=0, atol=1e-14)


@pytest.mark.parametrize("D, phi, beta", CASES)
def test_height_of_m_above_the_inner_rim_bottom_against_the_sampled_rim(D, phi, beta):
    c, n, m, _ = construct_left_disk(D, phi, beta)
    rim = circle_points(c, n, D / 2, SAMPLES)
    expected = m[2] - rim[:, 2].min()
    assert float(m_height_above_inner_rim_bottom(D, phi, beta)) == pytest.approx(expected, abs=sag(D / 2) + 1e-9)


def test_height_of_m_broadcasts_and_nears_r_one_minus_cos_beta():
    D = np.array([320.0, 400.0])
    heights = m_height_above_inner_rim_bottom(D, np.array([[10.0], [20.0]]), 65.0)
    assert heights.shape == (2, 2)
    for i, phi in enumerate((10.0, 20.0)):
        for j, d in enumerate(D):
            c, n, m, _ = construct_left_disk(d, phi, 65.0)
            low = circle_points(c, n, d / 2, SAMPLES)[:, 2].min()
            assert heights[i, j] == pytest.approx(m[2] - low, abs=sag(d / 2) + 1e-9)
    # docs/frame.md: about R (1 - cos beta); exactly that when phi -> 0
    assert float(m_height_above_inner_rim_bottom(360.0, 1e-9, 65.0)) == pytest.approx(
        180 * (1 - math.cos(math.radians(65))), rel=1e-12)


# ----------------------------------------------------------------------------
# rotations whose result is known by hand

def test_rotation_about_a_coordinate_axis_not_of_unit_length():
    R = rotation_about_axis([0.0, 0.0, 2.0], math.pi / 2)  # a quarter turn about +z: x -> y, y -> -x
    assert np.allclose(R @ [1.0, 0, 0], [0, 1.0, 0], atol=1e-15)
    assert np.allclose(R @ [0, 1.0, 0], [-1.0, 0, 0], atol=1e-15)
    assert np.allclose(R @ [0, 0, 1.0], [0, 0, 1.0], atol=1e-15)


def test_rotation_about_the_body_diagonal_cycles_the_axes():
    R = rotation_about_axis([3.0, 3.0, 3.0], 2 * math.pi / 3)  # 120 deg about (1, 1, 1): x -> y -> z -> x
    assert np.allclose(R, [[0, 0, 1.0], [1.0, 0, 0], [0, 1.0, 0]], atol=1e-15)


def test_rotation_about_a_general_axis_in_single_precision():
    axis = np.array([1.0, -2.0, 3.0], dtype=np.float32)
    k = np.array([1.0, -2.0, 3.0]) / math.sqrt(14)
    R = rotation_about_axis(axis, 0.7)
    assert np.allclose(R @ R.T, np.eye(3), rtol=0, atol=1e-14)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-14)
    assert np.allclose(R @ k, k, rtol=0, atol=1e-14)  # the axis stays
    assert np.trace(R) == pytest.approx(1 + 2 * math.cos(0.7), abs=1e-14)  # by 0.7 rad
    v = np.cross(k, [0.0, 0.0, 1.0])
    assert np.dot(np.cross(v, R @ v), k) > 0  # right-hand sense


# ----------------------------------------------------------------------------
# the placed frame of one design

DESIGNS = [Design(), Design(disk_bevel_width=0), Design(disk_bevel_width=0.5, disk_edge_thickness=0.5),
           Design(disk_diameter=400, disk_angle=20, convergence_angle=75, depth=25, disk_thickness=8,
                  disk_bevel_width=20, disk_edge_thickness=2),
           Design(disk_diameter=320, disk_angle=10, convergence_angle=55, depth=60, disk_bevel_width=0,
                  disk_thickness=12)]


def _ids(d):
    return f"D{d.disk_diameter:g}-phi{d.disk_angle:g}-t{d.disk_thickness:g}-bevel{d.disk_bevel_width:g}"


@pytest.mark.parametrize("design", DESIGNS, ids=_ids)
def test_lowest_and_highest_points_of_the_disk_solid_against_its_sampled_outline(design):
    f = opener_frame(design)
    _, _, _, pts = placed_left_disk(design, SAMPLES)
    assert f.lowest_z == pytest.approx(-design.depth, abs=1e-9)
    assert pts[:, 2].min() == pytest.approx(-design.depth, abs=sag(design.radius) + 1e-9)
    assert f.top_z == pytest.approx(pts[:, 2].max(), abs=sag(design.radius) + 1e-9)


@pytest.mark.parametrize("design", DESIGNS, ids=_ids)
def test_disk_circles_span_the_construction_outline(design):
    # each circle of the frame's outline is a circle of the oracle's outline (same radius and offset), and
    # the highest point over them (about the inner-face centre, frame axes) is the sampled one
    f = opener_frame(design)
    c, n, _, _ = construct_left_disk(design.disk_diameter, design.disk_angle, design.convergence_angle)
    pts = disk_hull_points(design, np.zeros(3), n, SAMPLES)
    mine = np.vstack([circle_points(k.a * n, n, k.r, SAMPLES) for k in f.disk_circles()])
    assert mine[:, 2].max() == pytest.approx(pts[:, 2].max(), abs=1e-9)
    assert mine[:, 2].min() == pytest.approx(pts[:, 2].min(), abs=1e-9)
    assert mine[:, 0].max() == pytest.approx(pts[:, 0].max(), abs=1e-9)


@pytest.mark.parametrize("design", DESIGNS, ids=_ids)
def test_disk_local_axes_against_the_construction(design):
    """x' forward along the disk, z' the outward normal, y' = z' x x' (docs: x' forward, y' down)."""
    f = opener_frame(design)
    c, n, m, u = construct_left_disk(design.disk_diameter, design.disk_angle, design.convergence_angle)
    half = math.radians(design.disk_angle) / 2
    # the oracle's turn of the travel direction about the hinge (the sense that keeps the body on +y)
    x_turned = None
    for angle in (half, -half):
        v = np.array([1.0, 0, 0])
        turned = v * math.cos(angle) + np.cross(u, v) * math.sin(angle) + u * np.dot(u, v) * (1 - math.cos(angle))
        normal = np.array([0, math.cos(angle), 0.0]) + np.cross(u, [0, 1.0, 0]) * math.sin(angle)
        if np.allclose(normal, n, atol=1e-12):
            x_turned = turned
    R = f.rotation_left
    assert np.allclose(R[:, 0], x_turned, atol=1e-12)
    assert np.allclose(R[:, 2], n, atol=1e-12)
    assert np.allclose(R[:, 1], np.cross(n, x_turned), atol=1e-12)
    T = f.transform_left()
    assert T.shape == (4, 4)
    assert np.allclose(T[3], [0, 0, 0, 1.0])
    assert np.allclose(T[:3, :3], R) and np.allclose(T[:3, 3], f.centre_left)


@pytest.mark.parametrize("design", DESIGNS[:2], ids=_ids)
def test_disk_local_points_go_onto_the_placed_disks(design):
    f = opener_frame(design)
    c, n, m, _ = placed_left_disk(design, SAMPLES)
    R = design.radius
    for a in np.linspace(0, 2 * math.pi, 7):
        local = np.array([R * math.cos(a), R * math.sin(a), 0.0])
        left = f.to_world_left(local)
        assert np.linalg.norm(left - c) == pytest.approx(R, abs=sag(R) + 1e-9)
        assert np.dot(left - c, n) == pytest.approx(0, abs=1e-9)
        right = f.to_world_right(local)
        c_r, n_r = c * [1, -1, 1], n * [1, -1, 1]
        assert np.linalg.norm(right - c_r) == pytest.approx(R, abs=sag(R) + 1e-9)
        assert np.dot(right - c_r, n_r) == pytest.approx(0, abs=1e-9)
    assert np.allclose(f.to_world_left([0, 0, 2.0]), c + 2 * n, atol=sag(R) + 1e-9)
    assert np.allclose(f.to_world_right([0, 0, 2.0]), (c + 2 * n) * [1, -1, 1], atol=sag(R) + 1e-9)
    stacked = f.to_world_left(np.zeros((2, 5, 3)))
    assert stacked.shape == (2, 5, 3)


@pytest.mark.parametrize("design", DESIGNS[:2] + DESIGNS[3:4], ids=_ids)
def test_rim_points_lie_on_the_inner_rim_behind_m(design):
    f = opener_frame(design)
    _, n, _, _ = construct_left_disk(design.disk_diameter, design.disk_angle, design.convergence_angle)
    R = design.radius
    assert np.allclose(f.rim_point(0.0), f.m, atol=1e-9)  # angle 0 is m itself
    for angle in (10.0, design.convergence_angle, 90.0, 150.0):
        p = f.rim_point(angle)
        assert np.linalg.norm(p - f.centre_left) == pytest.approx(R, rel=1e-12)
        assert np.dot(p - f.centre_left, n) == pytest.approx(0, abs=1e-9)
        # the chord from m subtends the angle at the centre, and the point lies behind m (towards the rear)
        assert np.linalg.norm(p - f.m) == pytest.approx(2 * R * math.sin(math.radians(angle) / 2), rel=1e-12)
        assert p[0] < f.m[0]
        assert p[1] > 0  # the left disk is on +y
        right = f.rim_point(angle, "right")
        assert np.allclose(right, p * [1, -1, 1], atol=1e-12)
        assert right[1] < 0


def test_hinge_distance_of_points_built_off_the_hinge():
    f = opener_frame(Design(disk_angle=15, convergence_angle=65))
    u = f.hinge_direction
    w = np.cross(u, [0.0, 1.0, 0.0])  # perpendicular to the hinge
    v = np.cross(u, w)
    for along in (-120.0, 0.0, 35.0):
        for s in (0.0, 0.4, 17.0, 200.0):
            for e in (w, v, (w + v) / math.sqrt(2)):
                p = f.m + along * u + s * e
                assert float(f.hinge_distance(p)) == pytest.approx(s, abs=1e-9)
                assert float(f.gap_at(p)) == pytest.approx(2 * s * math.sin(math.radians(7.5)), abs=1e-9)
    grid = f.m + np.array([[[0, 0, 0], [3.0, 0, 0]]] * 3)
    assert f.hinge_distance(grid).shape == (3, 2)


@pytest.mark.parametrize("design", DESIGNS, ids=_ids)
def test_disk_profile_revolves_into_the_disk_volume(design):
    # Pappus: the half-section's first moment about the axis, 2 pi x area x centroid radius, by the
    # shoelace formula over the polygon, against tests/oracles.py's integral of the revolved section
    from oracles import disk_volume

    from opener_cad.frame import disk_profile

    pts = np.array(disk_profile(design), dtype=float)
    r, a = pts[:, 0], pts[:, 1]
    r1, a1 = np.roll(r, -1), np.roll(a, -1)
    cross = r * a1 - r1 * a
    volume = 2 * math.pi * abs(float(np.sum((r + r1) * cross)) / 6)
    assert volume == pytest.approx(disk_volume(design), rel=1e-12)
    # it starts at the bore on the inner face, runs out to the rim along it and closes along the bore
    assert tuple(pts[0]) == (design.bore_diameter / 2, 0.0) and tuple(pts[1]) == (design.radius, 0.0)
    assert pts[-1, 0] == design.bore_diameter / 2
