"""Meshes and the furrow width against the exact solids and an independent convex-hull computation."""

import numpy as np
import pytest
from conftest import PAPER_CORNERS
from hypothesis import given, settings
from hypothesis import strategies as st
from oracles import max_y_of_hull_at_height, placed_left_disk

from opener_cad.build import build_design
from opener_cad.design import Design
from opener_cad.frame import eq20_width
from opener_cad.furrow import profile_heights
from opener_cad.tolerances import Tolerances


def mesh_volume_tolerance(mesh, deflection):
    """A closed mesh within ``deflection`` of the surface differs in volume by at most area x deflection."""
    return mesh.area * deflection


def check_meshes(result):
    dfl = result.tolerances.mesh_deflection
    for name, mesh in result.meshes.items():
        q = result.quality[name]
        assert q.valid, (name, q.problems)
        # trimesh's own closure and winding tests agree (an independent computation)
        assert mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0, name
        exact = result.parts[name].Volume()
        assert abs(mesh.volume - exact) <= mesh_volume_tolerance(mesh, dfl), name
        # every vertex lies on the exact surface: inside the exact bounding box grown by a hair
        bb = result.parts[name].BoundingBox()
        lo, hi = np.array([bb.xmin, bb.ymin, bb.zmin]), np.array([bb.xmax, bb.ymax, bb.zmax])
        assert (mesh.vertices >= lo - 1e-3).all() and (mesh.vertices <= hi + 1e-3).all(), name
        # no degenerate triangles
        assert (mesh.area_faces > 0).all(), name


def check_furrow(result):
    """Mesh widths agree with the exact width of the hull of the disk circles (plus the seed baffle)."""
    d = result.design
    dfl = result.tolerances.mesh_deflection
    n = 720
    _, _, _, pts = placed_left_disk(d, n=n)
    sampling = d.radius * (1 - np.cos(np.pi / n))  # the sampled polygons lie this far inside the circles
    lay = result.parts.layout
    fr = result.furrow
    z = fr.profile_mm[:, 0]
    w = fr.profile_mm[:, 1]
    assert np.allclose(z, profile_heights(d.depth, 1.0, dfl))
    for zi, wi in zip(z[1:], w[1:]):
        y = max_y_of_hull_at_height(pts, zi)
        exact = 0.0 if y is None else 2 * y
        if zi >= lay.seed_outlet_z:
            exact = max(exact, d.seed_baffle_thickness)
        # chords of the mesh lie inside the convex disk, at most one deflection from its surface on each side
        assert exact - 2 * dfl - 1e-6 <= wi <= exact + 2 * sampling + 1e-6, (zi, wi, exact)
    # the bottom slice, one deflection above z = -h, cuts the disks near their lowest points
    y0 = max_y_of_hull_at_height(pts, z[0])
    assert 0 < w[0] <= 2 * y0 + 2 * sampling + 1e-6
    assert fr.surface_width_mm == w[-1] and z[-1] == 0.0
    assert fr.bottom_width_mm == w[1] and z[1] == pytest.approx(-d.depth + 1)
    # the area is the integral of the profile (trapezoids on the 1 mm steps)
    assert fr.area_mm2 == pytest.approx(np.trapezoid(w, z), rel=1e-12)
    assert fr.eq20_width_mm == pytest.approx(float(eq20_width(d.disk_diameter, d.disk_angle, d.convergence_angle)))


def test_default_meshes_and_furrow(default_build):
    check_meshes(default_build)
    check_furrow(default_build)
    fr = default_build.furrow
    assert len(fr.profile_mm) == 41  # h = 40 mm at 1 mm steps
    # geometry.md: expect the surface width to be two to three times b
    assert 2.0 <= fr.ratio <= 3.0


@pytest.mark.parametrize("D, phi, beta", PAPER_CORNERS[:4])
def test_furrow_at_the_corners(D, phi, beta):
    result = build_design(Design(disk_diameter=D, disk_angle=phi, convergence_angle=beta))
    check_meshes(result)
    check_furrow(result)


@settings(max_examples=5, derandomize=True, deadline=None)
@given(st.floats(320, 400), st.floats(10, 20), st.floats(55, 75), st.floats(25, 60),
       st.sampled_from([0.05, 0.1, 0.2]))
def test_furrow_over_the_papers_ranges(D, phi, beta, h, tol):
    result = build_design(Design(disk_diameter=D, disk_angle=phi, convergence_angle=beta, depth=h),
                          Tolerances(mesh_deflection=tol))
    check_meshes(result)
    check_furrow(result)


def test_finer_tolerance_gives_more_triangles_and_closer_volume(default_design):
    coarse = build_design(default_design, Tolerances(mesh_deflection=0.5))
    fine = build_design(default_design, Tolerances(mesh_deflection=0.02))
    for name in ("disk_left", "bracket"):
        exact = fine.parts[name].Volume()
        assert len(fine.meshes[name].faces) > len(coarse.meshes[name].faces)
        assert abs(fine.meshes[name].volume - exact) < abs(coarse.meshes[name].volume - exact)
