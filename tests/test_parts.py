"""The CadQuery solids against the closed forms of geometry.md and independent computations."""

import math

import numpy as np
import pytest
from conftest import PAPER_CORNERS
from hypothesis import given, settings
from hypothesis import strategies as st
from kernel_helpers import distance, highest_z, lowest_z, overlap_volume, vertex
from oracles import disk_volume

from opener_cad.design import Design
from opener_cad.frame import opener_frame
from opener_cad.parts import PART_NAMES, build_parts

#: Exact-kernel distances agree to this (mm): OCCT's BRepExtrema precision on analytic surfaces.
KERNEL = 1e-6


def inner_face_normal(solid, centre):
    """Normal of the planar face of ``solid`` through ``centre`` (the inner face), from the kernel."""
    for face in solid.Faces():
        if face.geomType() == "PLANE":
            n = face.normalAt()
            o = face.Center()
            if abs(np.dot(np.array(centre) - np.array(o.toTuple()), np.array(n.toTuple()))) < 1e-6 \
                    and face.Area() > 0.5 * math.pi * (opener_frame(Design()).radius * 0.5) ** 2:
                return np.array(n.toTuple())
    raise AssertionError("no planar face through the centre")


def check_design(design):
    parts = build_parts(design)
    f = parts.layout.frame
    for name in PART_NAMES:
        assert parts[name].isValid(), name
        assert len(parts[name].Solids()) == 1, name
    left, right = parts["disk_left"], parts["disk_right"]
    # lowest point of the disks at z = -h, exactly, and it is on the disks
    for disk in (left, right):
        z, _ = lowest_z(disk)
        assert z == pytest.approx(-design.depth, abs=KERNEL)
        top, _ = highest_z(disk)
        assert top == pytest.approx(f.top_z, abs=KERNEL)
        assert disk.Volume() == pytest.approx(disk_volume(design), rel=1e-9)
    # the inner faces touch at m, and only there: m is on both solids, the disks do not overlap
    gap, p, q = distance(left, right)
    assert gap == pytest.approx(0, abs=KERNEL)
    for disk in (left, right):
        assert distance(disk, vertex(f.m))[0] == pytest.approx(0, abs=KERNEL)
    assert overlap_volume(left, right) == pytest.approx(0, abs=1e-6)
    # the inner-face centres lie on the axis of the bore: one bore radius from the solids
    assert distance(left, vertex(f.centre_left))[0] == pytest.approx(design.bore_diameter / 2, abs=KERNEL)
    assert distance(right, vertex(f.centre_right))[0] == pytest.approx(design.bore_diameter / 2, abs=KERNEL)
    # the free gap at the eq. 20 rim points, and at hinge distance R (the centres' distance from the
    # hinge; moved along the hinge direction off the bore), measured on the solids
    beside_centre = f.centre_left + f.hinge_direction * (design.bore_diameter + design.hub_diameter) / 4
    for point, expected in ((f.rim_point(design.convergence_angle), f.eq20_width),
                            (beside_centre, design.disk_diameter * math.sin(math.radians(design.disk_angle) / 2))):
        mirror = point * [1, -1, 1]
        assert distance(left, vertex(point))[0] == pytest.approx(0, abs=KERNEL)
        assert distance(right, vertex(mirror))[0] == pytest.approx(0, abs=KERNEL)
        assert np.linalg.norm(point - mirror) == pytest.approx(expected, rel=1e-9)
    # plan and lean angles from the kernel's own face normal (the inner face's normal points inward: -n)
    n = -inner_face_normal(left, f.centre_left)
    assert math.degrees(math.atan2(n[0], n[1])) == pytest.approx(f.plan_angle, abs=1e-6)
    assert math.degrees(math.asin(-n[2])) == pytest.approx(f.lean_angle, abs=1e-6)
    # symmetry: the right disk is the mirror image
    assert right.Volume() == pytest.approx(left.Volume(), rel=1e-12)
    cl, cr = left.Center(), right.Center()
    assert (cl.x, -cl.y, cl.z) == pytest.approx((cr.x, cr.y, cr.z), abs=1e-6)
    # the bracket is symmetric, rises above the disks and carries the flange at the stated height
    top_bracket, _ = highest_z(parts["bracket"])
    assert top_bracket == pytest.approx(parts.layout.flange_top_z, abs=KERNEL)
    # the soil baffle is ahead of m and keeps its clearance from both rims (construction by cut-away)
    for disk in (left, right):
        gap, _, _ = distance(parts["soil_baffle"], disk)
        assert gap >= design.soil_baffle_clearance - KERNEL
    assert parts["soil_baffle"].BoundingBox().xmin >= parts.layout.bracket_front_x - 1e-6
    # the seed baffle is behind the axles and its outlet at the stated height above the bottom
    z_out, _ = lowest_z(parts["seed_baffle"])
    assert z_out == pytest.approx(-design.depth + design.seed_baffle_outlet_height, abs=KERNEL)
    assert parts["seed_baffle"].BoundingBox().xmax <= f.axle_point[0] - design.axle_diameter / 2
    return parts


def test_default_design_parts():
    check_design(Design())


@pytest.mark.parametrize("D, phi, beta", PAPER_CORNERS)
def test_parts_at_the_corners_of_the_papers_ranges(D, phi, beta):
    check_design(Design(disk_diameter=D, disk_angle=phi, convergence_angle=beta))


@settings(max_examples=6, derandomize=True, deadline=None)
@given(st.floats(320, 400), st.floats(10, 20), st.floats(55, 75), st.floats(25, 60),
       st.sampled_from([0.0, 5.0, 10.0]), st.floats(3, 6))
def test_parts_over_the_papers_ranges(D, phi, beta, h, bevel, t):
    check_design(Design(disk_diameter=D, disk_angle=phi, convergence_angle=beta, depth=h,
                        disk_bevel_width=bevel, disk_thickness=t))


def test_axles_run_along_the_disk_axes_through_the_bores():
    d = Design()
    parts = build_parts(d)
    f = parts.layout.frame
    for centre, normal, disk in ((f.centre_left, f.normal_left, parts["disk_left"]),
                                 (f.centre_right, f.normal_right, parts["disk_right"])):
        # a point on the axis beyond the hub is inside the bracket (the axle), and the axle clears the bore
        probe = centre + normal * (d.disk_thickness + d.hub_length + 2)
        assert distance(parts["bracket"], vertex(probe))[0] == pytest.approx(0, abs=KERNEL)
        gap, _, _ = distance(parts["bracket"], disk)
        assert gap == pytest.approx((d.bore_diameter - d.axle_diameter) / 2, abs=1e-5)


def test_too_thick_seed_baffle_is_built_as_asked_not_hidden():
    thin = Design(disk_angle=10, disk_diameter=320, convergence_angle=55)
    fat = thin.replace(seed_baffle_thickness=40)
    p_fat = build_parts(fat)
    bb = p_fat["seed_baffle"].BoundingBox()
    assert bb.ymax - bb.ymin == pytest.approx(40, abs=1e-6)
    # it does not fit: it overlaps the disks (the rules of the checker report this)
    assert overlap_volume(p_fat["seed_baffle"], p_fat["disk_left"]) > 0


@settings(max_examples=8, derandomize=True, deadline=None)
@given(st.floats(150, 800), st.floats(0.5, 59.5), st.floats(20, 85), st.floats(1, 200))
def test_whole_allowed_range_builds_or_is_refused_cleanly(D, phi, beta, h):
    from opener_cad.errors import ParameterError
    from opener_cad.mesh.occt import tessellate

    try:
        design = Design(disk_diameter=D, disk_angle=phi, convergence_angle=beta, depth=h)
    except ParameterError as exc:
        assert exc.parameter == "depth" and h >= D / 2
        return
    for name, solid in build_parts(design).items():
        assert solid.isValid(), name
        mesh = tessellate(solid)
        assert mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0, name


@pytest.mark.parametrize("changes, offender", [
    ({"disk_diameter": 150.0, "seed_baffle_outlet_height": 300.0}, "seed_baffle_outlet_height"),
    ({"disk_diameter": 150.0, "soil_baffle_lift": 200.0, "convergence_angle": 85.0}, "soil_baffle_lift"),
])
def test_layouts_that_cannot_be_built_are_refused(changes, offender):
    from opener_cad.errors import ParameterError

    with pytest.raises(ParameterError) as info:
        build_parts(Design(**changes))
    assert info.value.parameter == offender
