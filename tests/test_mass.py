"""Mass properties (opener_cad/mesh/mass.py) of solids whose figures are known by hand.

A box and a cylinder, placed off the origin and turned, against the textbook formulas: mass = rho V,
the centroid, I = m (b^2 + c^2) / 12 about the centroid of a box, m r^2 / 2 and m (3 r^2 + h^2) / 12
for a cylinder, the tensor of a turned body R I R^T, and about a box's corner m (b^2 + c^2) / 3 with
the products of inertia -m a b / 4 (the full tensor's sign). mm in, kg and kg m^2 out.
"""

from __future__ import annotations

import math

import cadquery as cq
import numpy as np
import pytest

from opener_cad.mesh.mass import mass_properties

RHO = 7865.0  # kg/m^3, steel (the paper's Table 1)
A, B, C = 0.040, 0.100, 0.025  # box edges along x, y, z in metres
CORNER = (15.0, -30.0, 120.0)  # mm


def box():
    return cq.Solid.makeBox(A * 1e3, B * 1e3, C * 1e3, cq.Vector(*CORNER))


def test_box_mass_centroid_and_tensor_about_the_centroid():
    mp = mass_properties(box(), RHO)
    m = RHO * A * B * C
    assert mp.volume_mm3 == pytest.approx(A * B * C * 1e9, rel=1e-12)
    assert mp.mass_kg == pytest.approx(m, rel=1e-12)
    centre = np.array(CORNER) + np.array([A, B, C]) * 1e3 / 2
    assert np.allclose(mp.centre_of_mass_mm, centre, rtol=0, atol=1e-9)
    expected = m / 12 * np.diag([B**2 + C**2, A**2 + C**2, A**2 + B**2])
    assert np.allclose(mp.inertia_com_kg_m2, expected, rtol=1e-10, atol=1e-15)


def test_the_default_density_is_table_1_steel():
    assert mass_properties(box()).mass_kg == pytest.approx(RHO * A * B * C, rel=1e-12)


def test_a_turned_box_has_products_of_inertia():
    angle = math.radians(30)
    turned = box().rotate(cq.Vector(0, 0, 0), cq.Vector(0, 0, 1), 30)
    mp = mass_properties(turned, RHO)
    m = RHO * A * B * C
    Rz = np.array([[math.cos(angle), -math.sin(angle), 0], [math.sin(angle), math.cos(angle), 0], [0, 0, 1.0]])
    expected = Rz @ (m / 12 * np.diag([B**2 + C**2, A**2 + C**2, A**2 + B**2])) @ Rz.T
    assert abs(expected[0, 1]) > 1e-4  # a real product of inertia
    assert np.allclose(mp.inertia_com_kg_m2, expected, rtol=1e-10, atol=1e-15)


def test_inertia_about_a_corner_of_the_box():
    mp = mass_properties(box(), RHO)
    m = RHO * A * B * C
    expected = m * np.array([[(B**2 + C**2) / 3, -A * B / 4, -A * C / 4],
                             [-A * B / 4, (A**2 + C**2) / 3, -B * C / 4],
                             [-A * C / 4, -B * C / 4, (A**2 + B**2) / 3]])
    assert np.allclose(mp.inertia_about_point_kg_m2(CORNER), expected, rtol=1e-10, atol=1e-15)
    # about the centroid the parallel-axis term vanishes
    assert np.allclose(mp.inertia_about_point_kg_m2(mp.centre_of_mass_mm), mp.inertia_com_kg_m2, atol=1e-15)


def test_moment_about_an_edge_and_about_a_cylinder_axis():
    mp = mass_properties(box(), RHO)
    m = RHO * A * B * C
    # the edge of the box along z through its corner; the direction need not be a unit vector
    assert mp.moment_about_axis_kg_m2(CORNER, (0, 0, 5.0)) == pytest.approx(m * (A**2 + B**2) / 3, rel=1e-10)
    assert mp.moment_about_axis_kg_m2(CORNER, (0, -2.0, 0)) == pytest.approx(m * (A**2 + C**2) / 3, rel=1e-10)
    r, h = 0.172, 0.004  # a disk of the default design, without hub or bevel
    direction = np.array([1.0, 2.0, 2.0]) / 3
    base = (10.0, 20.0, -30.0)
    disk = cq.Solid.makeCylinder(r * 1e3, h * 1e3, cq.Vector(*base), cq.Vector(*direction))
    dp = mass_properties(disk, RHO)
    md = RHO * math.pi * r**2 * h
    assert dp.mass_kg == pytest.approx(md, rel=1e-9)
    assert np.allclose(dp.centre_of_mass_mm, np.array(base) + direction * h * 1e3 / 2, atol=1e-6)
    assert dp.moment_about_axis_kg_m2(base, 3 * direction) == pytest.approx(md * r**2 / 2, rel=1e-9)
    across = np.cross(direction, [0.0, 0.0, 1.0])
    assert dp.moment_about_axis_kg_m2(dp.centre_of_mass_mm, across) == pytest.approx(
        md * (3 * r**2 + h**2) / 12, rel=1e-9)


def test_a_single_precision_axis_is_normalised_in_double_precision():
    # the box's body diagonal from its corner, given as float32 (as a mesh library hands it over): the
    # axis is the float32 numbers themselves, normalised without a further loss, so the moment matches
    # the hand formula n^T I_corner n (I_corner of the test above) to the OCCT integration's 1e-10
    mp = mass_properties(box(), RHO)
    m = RHO * A * B * C
    axis = np.array([A, B, C], dtype=np.float32) * np.float32(7.3)
    n = axis.astype(float) / np.linalg.norm(axis.astype(float))
    corner_tensor = m * np.array([[(B**2 + C**2) / 3, -A * B / 4, -A * C / 4],
                                  [-A * B / 4, (A**2 + C**2) / 3, -B * C / 4],
                                  [-A * C / 4, -B * C / 4, (A**2 + B**2) / 3]])
    assert mp.moment_about_axis_kg_m2(CORNER, axis) == pytest.approx(n @ corner_tensor @ n, rel=1e-10)
