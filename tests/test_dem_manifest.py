"""manifest.json: mass properties against OCCT, trimesh and a closed form; the disk axle; motion; files.

Oracles: cadquery's own Volume()/centerOfMass(); trimesh's surface integrals on the
watertight mesh (an independent computation, within the mesh deflection); the
moment of inertia of a solid of revolution integrated over its half-section
(disk_profile) by Green's theorem; rigid rotation of the mesh about the stated axis.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from opener_cad.materials import FORWARD_SPEED_M_S, SOIL_BIN_MM, STEEL_DENSITY_KG_M3, TABLE_1


@pytest.fixture(scope="module")
def manifest(default_output):
    return json.loads((default_output / "manifest.json").read_text())


def _part(manifest, name):
    return next(p for p in manifest["parts"] if p["name"] == name)


def test_manifest_states_units_frame_bin_speed_and_table_1(manifest, default_output, default_design):
    assert manifest["forward_speed_m_s"] == FORWARD_SPEED_M_S == 1.5
    assert manifest["soil_bin"]["size_mm"] == list(SOIL_BIN_MM) == [1500.0, 500.0, 200.0]
    assert manifest["frame"]["working_depth_mm"] == default_design.depth
    assert manifest["frame"]["soil_surface_z_mm"] == 0.0
    table = manifest["materials"]["table_1"]
    assert {k: (v["value"], v["unit"], v["description"]) for k, v in table.items()} == TABLE_1
    derived = manifest["materials"]["derived"]
    assert derived["steel_youngs_modulus_pa"] == pytest.approx(2 * 7.9e10 * 1.3)
    assert derived["soil_youngs_modulus_pa"] == pytest.approx(2 * 1e6 * 1.32)
    bin_x = manifest["soil_bin"]["x_range_mm"]
    assert bin_x[1] - bin_x[0] == pytest.approx(1500.0)
    rear, front = manifest["soil_bin"]["opener_below_surface_x_range_mm"]
    assert bin_x[0] < rear < front < manifest["soil_bin"]["soil_x_range_mm"][0]
    for p in manifest["parts"]:
        for fmt, name in p["files"].items():
            assert (default_output / name).is_file(), name
            assert manifest["units"]["files"][p["name"]][fmt] in ("mm", "m")
        assert p["units"] == "mm"


def test_mass_and_centre_of_mass_agree_with_cadquery(manifest, default_build):
    import cadquery as cq

    for name, solid in default_build.parts.items():
        p = _part(manifest, name)
        assert p["mass_kg"] == pytest.approx(solid.Volume() * 1e-9 * STEEL_DENSITY_KG_M3, rel=1e-9)
        com = cq.Shape.centerOfMass(solid)
        assert np.allclose(p["centre_of_mass_mm"], [com.x, com.y, com.z], atol=1e-6)


def test_mass_properties_agree_with_trimesh_on_the_mesh(manifest, default_build):
    """Independent: surface integrals over the closed mesh, which lies within 0.05 mm of the solid."""
    for name, mesh in default_build.meshes.items():
        p = _part(manifest, name)
        mp = mesh.mass_properties
        mass = mp["volume"] * 1e-9 * STEEL_DENSITY_KG_M3
        assert mass == pytest.approx(p["mass_kg"], rel=3e-3), name
        assert np.allclose(mp["center_mass"], p["centre_of_mass_mm"], atol=0.2), name
        tensor = np.asarray(mp["inertia"]) * 1e-15 * STEEL_DENSITY_KG_M3
        ref = np.asarray(p["inertia_about_centre_of_mass_kg_m2"])
        assert np.allclose(tensor, ref, atol=3e-3 * np.abs(ref).max()), name


def _revolved_integral(profile, k):
    """Integral of r**k over the (r, a) polygon, exactly (Green: r^(k+1)/(k+1) da; Gauss on each edge)."""
    x, w = np.polynomial.legendre.leggauss(8)
    t, w = (x + 1) / 2, w / 2
    total = 0.0
    pts = np.asarray(profile, dtype=float)
    for (r0, a0), (r1, a1) in zip(pts, np.roll(pts, -1, axis=0)):
        r = r0 + t * (r1 - r0)
        total += np.sum(w * r ** (k + 1) / (k + 1)) * (a1 - a0)
    return abs(total)


def test_disk_mass_and_axial_moment_match_the_solid_of_revolution(manifest, default_design):
    """Closed form: m = 2 pi rho int r dA, I_axis = 2 pi rho int r^3 dA over the half-section."""
    from opener_cad.parts.disk import disk_profile

    prof = disk_profile(default_design)
    rho = STEEL_DENSITY_KG_M3
    mass = 2 * np.pi * rho * _revolved_integral(prof, 1) * 1e-9
    moment = 2 * np.pi * rho * _revolved_integral(prof, 3) * 1e-15
    for name in ("disk_left", "disk_right"):
        p = _part(manifest, name)
        assert p["mass_kg"] == pytest.approx(mass, rel=1e-7)
        assert p["moment_of_inertia_about_axle_kg_m2"] == pytest.approx(moment, rel=1e-7)
        n = np.asarray(p["motion"]["axis_direction"])
        ia = np.asarray(p["inertia_about_axle_point_kg_m2"])
        assert n @ ia @ n == pytest.approx(moment, rel=1e-7)


def test_axle_passes_through_the_centre_of_mass_along_the_normal(manifest, default_build):
    f = default_build.parts.layout.frame
    normals = {"disk_left": f.normal_left, "disk_right": f.normal_right}
    for name, normal in normals.items():
        p = _part(manifest, name)
        a = np.asarray(p["motion"]["axis_point_mm"])
        n = np.asarray(p["motion"]["axis_direction"])
        assert np.linalg.norm(n) == pytest.approx(1.0, abs=1e-12)
        assert abs(n @ normal) == pytest.approx(1.0, abs=1e-12)
        c = np.asarray(p["centre_of_mass_mm"]) - a
        assert np.linalg.norm(c - (c @ n) * n) < 1e-6  # mm off the axis
        # the axis is the principal axis with the distinct (largest) moment
        w, v = np.linalg.eigh(np.asarray(p["inertia_about_centre_of_mass_kg_m2"]))
        assert abs(v[:, 2] @ n) == pytest.approx(1.0, abs=1e-9)
        assert w[0] == pytest.approx(w[1], rel=1e-6)


def _rotate(points, a, n, angle):
    n = n / np.linalg.norm(n)
    p = points - a
    c, s = np.cos(angle), np.sin(angle)
    return a + p * c + np.cross(n, p) * s + np.outer(p @ n, n) * (1 - c)


def test_a_disk_turned_about_its_manifest_axle_does_not_wobble(manifest, default_build):
    """Mesh vertices turned about the stated axle stay on the exact disk surface; about a 1 deg tilted axis not."""
    import cadquery as cq
    from kernel_helpers import distance

    p = _part(manifest, "disk_left")
    mesh = default_build.meshes["disk_left"]
    shell = default_build.parts["disk_left"].Shells()[0]
    a = np.asarray(p["motion"]["axis_point_mm"])
    n = np.asarray(p["motion"]["axis_direction"])
    rng = np.random.default_rng(1)
    sample = mesh.vertices[rng.choice(len(mesh.vertices), 40, replace=False)]

    def off_surface(points):
        return max(distance(shell, cq.Vertex.makeVertex(*map(float, q)))[0] for q in points)

    assert off_surface(_rotate(sample, a, n, np.radians(37.0))) <= 0.05 + 1e-6  # the deflection
    tilt = _rotate(n[None, :], np.zeros(3), np.cross(n, [0, 0, 1.0]), np.radians(1.0))[0]
    assert off_surface(_rotate(sample, a, tilt, np.radians(37.0))) > 1.0


def test_rolling_sense_and_speed(manifest, default_build, default_design):
    """omega n x (lowest point - axis) is -v along x for rolling forward without slip."""
    for name in ("disk_left", "disk_right"):
        p = _part(manifest, name)
        m = p["motion"]
        assert m["rolling_radius_mm"] == pytest.approx(default_design.disk_diameter / 2)
        assert m["angular_velocity_rad_s"] == pytest.approx(FORWARD_SPEED_M_S / (default_design.disk_diameter / 2e3))
        assert m["translation_velocity_m_s"] == [FORWARD_SPEED_M_S, 0.0, 0.0]
        mesh = default_build.meshes[name]
        low = mesh.vertices[np.argmin(mesh.vertices[:, 2])]
        a, n = np.asarray(m["axis_point_mm"]), np.asarray(m["axis_direction"])
        v_rel = m["angular_velocity_rad_s"] * np.cross(n, (low - a) * 1e-3)
        assert v_rel[0] < 0
        assert v_rel[0] == pytest.approx(-FORWARD_SPEED_M_S, rel=0.02)  # the rim is tilted a little


def test_obj_and_stl_hold_the_same_triangles(manifest, default_output):
    from opener_cad.exporters.stl import read_binary_stl
    from opener_cad.exporters.obj import read_obj

    for p in manifest["parts"]:
        v, f = read_obj(default_output / p["files"]["obj"])
        _, tri = read_binary_stl(default_output / p["files"]["stl"])
        assert len(f) == len(tri) == p["triangles"]
        assert np.allclose(v[f], tri, atol=1e-4)


def test_manifest_reports_each_mesh_and_its_verdict(manifest, default_build):
    from opener_cad.mesh.quality import stored_quality as check_mesh

    for name, mesh in default_build.meshes.items():
        m = _part(manifest, name)["mesh"]
        q = check_mesh(mesh)
        assert m["triangles"] == len(mesh.faces) == q.triangles
        assert m["smallest_angle_deg"] == pytest.approx(q.min_angle_deg)
        assert m["liggghts_checks"] == "pass" and m["watertight"] and m["outward"]
