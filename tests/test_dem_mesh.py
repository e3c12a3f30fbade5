"""DEM-quality meshes: LIGGGHTS' load checks, closure, deflection, the mesh budget, the STL header.

Oracles: the rules LIGGGHTS-PUBLIC 3.8 applies when it loads a mesh (surface_mesh_I.h:
angle < 0.5 deg warns, < curvature 0.256 deg stops, > 5 edge neighbours stops,
duplicates stop), OCCT's exact solid (volume, distance to the surface), and
hand-made meshes that break each rule once.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from opener_cad.exporters.stl import read_binary_stl, stl_header_ok
from opener_cad.mesh.quality import mesh_quality as check_triangles
from opener_cad.tolerances import DEFAULT_TOLERANCES as TOL

LIGGGHTS_WARN_ANGLE_DEG = TOL.min_triangle_angle


def check_stl_file(path):
    """(quality, header ok) of a binary STL in mm, as `opener-cad dem check` judges it."""
    header, tri = read_binary_stl(path)
    return check_triangles(tri), stl_header_ok(header)

TETRA = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
TETRA_FACES = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]])


def _tetra():
    return TETRA[TETRA_FACES]


# ---------------------------------------------------------------------------
# the checker itself can fail


def test_closed_tetrahedron_passes():
    q = check_triangles(_tetra())
    assert q.valid, q.problems
    assert q.max_neighbours == 3
    assert q.volume_mm3 == pytest.approx(1 / 6, rel=1e-12)


def test_inverted_open_duplicate_and_sliver_meshes_are_caught():
    inverted = _tetra()[:, [0, 2, 1]]
    assert not check_triangles(inverted).outward
    assert not check_triangles(_tetra()[:3]).watertight
    dup = check_triangles(np.concatenate([_tetra(), _tetra()[:1]]))
    assert dup.duplicates == 1 and not dup.valid
    sliver = np.array([[[0, 0, 0], [100, 0, 0], [50, 0.1, 0]]], dtype=float)  # angles 0.11 deg
    q = check_triangles(sliver)
    assert q.below_warn_angle == 1 and q.below_curvature == 1
    assert q.min_angle_deg == pytest.approx(np.degrees(np.arctan(0.1 / 50)), rel=1e-6)


def test_more_than_five_edge_neighbours_is_caught():
    # seven triangles fanned about one edge: each has six neighbours (LIGGGHTS allows five)
    fan = [[[0, 0, 0], [0, 0, 1], [np.cos(a), np.sin(a), 0.5]] for a in np.linspace(0, 6, 7)]
    assert check_triangles(np.array(fan)).max_neighbours == 6


def test_header_rule():
    assert not stl_header_ok(b"solid opener".ljust(80))
    assert stl_header_ok(b"binary solid".ljust(80))


# ---------------------------------------------------------------------------
# the default build


def test_occt_default_tessellation_fails_the_rule_that_the_dem_mesh_passes(default_build):
    """The reason for the mesher: OCCT's flat faces have slivers far below 0.5 deg."""
    from opener_cad.mesh.occt import tessellate
    from opener_cad.mesh.quality import stored_quality as check_mesh

    plain = check_mesh(tessellate(default_build.parts["bracket"]))
    assert plain.below_warn_angle > 0
    assert check_mesh(default_build.meshes["bracket"]).valid


def test_every_exported_stl_passes_and_has_a_safe_header(default_output):
    import json

    manifest = json.loads((default_output / "manifest.json").read_text())
    for part in manifest["parts"]:
        path = default_output / part["file"]
        q, header_ok = check_stl_file(path)
        assert header_ok, part["name"]
        assert q.valid, (part["name"], q.problems)
        assert q.min_angle_deg >= 2.0, part["name"]  # "a few degrees", not just LIGGGHTS' 0.5
        header, _ = read_binary_stl(path)
        first_line = header.split(b"\n")[0]
        # LIGGGHTS tokenises the first line: it must end inside the header and hold no quote
        assert b"\n" in header and b'"' not in first_line and b"'" not in first_line
        assert not first_line.strip().lower().startswith(b"solid")


def test_header_of_a_solid_named_part_is_still_binary():
    from opener_cad.exporters.stl import stl_bytes

    data = stl_bytes(_tetra(), 'solid "quoted" name\nwith a newline')
    assert stl_header_ok(data[:80])
    assert data[:80].count(b"\n") == 1 and b'"' not in data[:80]
    assert check_triangles(np.frombuffer(data[84:], dtype=[("n", "<f4", (3,)), ("v", "<f4", (3, 3)),
                                                           ("a", "<u2")])["v"]).valid


# ---------------------------------------------------------------------------
# across the paper's ranges


def _mesh_and_check(design, max_edge=None):
    """{part: (solid, mesh, quality of the binary STL as written)}."""
    from opener_cad.mesh.remesh import dem_mesh
    from opener_cad.exporters.stl import stl_bytes
    from opener_cad.parts import build_parts
    from opener_cad.tolerances import DEFAULT_TOLERANCES

    parts = build_parts(design)
    out = {}
    for name, solid in parts.items():
        mesh = dem_mesh(solid, DEFAULT_TOLERANCES, max_edge)
        data = stl_bytes(mesh.triangles, f"opener-cad part {name}")
        assert stl_header_ok(data[:80])
        rec = np.frombuffer(data[84:], dtype=[("n", "<f4", (3,)), ("v", "<f4", (3, 3)), ("a", "<u2")])
        out[name] = (solid, mesh, check_triangles(rec["v"]))
    return out


@settings(derandomize=True, max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(D=st.floats(320, 400), phi=st.floats(10, 20), beta=st.floats(55, 75))
def test_dem_meshes_pass_over_the_paper_ranges(D, phi, beta):
    from opener_cad.design import Design

    design = Design(disk_diameter=D, disk_angle=phi, convergence_angle=beta)
    for name, (solid, mesh, q) in _mesh_and_check(design).items():
        assert q.valid, (name, D, phi, beta, q.problems)
        assert q.min_angle_deg > LIGGGHTS_WARN_ANGLE_DEG
        # within the deflection: the volume differs by at most deflection x area
        area = solid.Area()
        assert abs(q.volume_mm3 - solid.Volume()) <= 0.05 * area, name


@pytest.mark.parametrize("corner", [(320, 10, 55), (400, 20, 75)])
def test_dem_meshes_pass_at_the_corners(corner):
    from opener_cad.design import Design

    D, phi, beta = corner
    design = Design(disk_diameter=D, disk_angle=phi, convergence_angle=beta)
    for name, (_, _, q) in _mesh_and_check(design).items():
        assert q.valid, (name, corner, q.problems)


def test_vertices_lie_within_the_deflection_of_the_exact_surface(default_build):
    """Mesh vertices, triangle centroids and edge midpoints (sampled) lie within the deflection of the surface."""
    import cadquery as cq
    from kernel_helpers import distance

    rng = np.random.default_rng(4)
    for name in ("disk_left", "bracket"):
        solid, mesh = default_build.parts[name], default_build.meshes[name]
        shell = solid.Shells()[0]
        tri = mesh.triangles[rng.choice(len(mesh.faces), 30, replace=False)]
        points = np.vstack([mesh.vertices[rng.choice(len(mesh.vertices), 30, replace=False)],
                            tri.mean(axis=1), 0.5 * (tri[:, 0] + tri[:, 1])])
        for p in points:
            d, _, _ = distance(shell, cq.Vertex.makeVertex(*map(float, p)))
            assert d <= 0.05 + 1e-6, (name, p, d)


def test_max_edge_budget_is_respected_and_costs_triangles(default_build):
    from opener_cad.mesh.quality import stored_quality as check_mesh
    from opener_cad.mesh.remesh import dem_mesh

    solid = default_build.parts["disk_left"]
    free = check_mesh(default_build.meshes["disk_left"])
    capped = check_mesh(dem_mesh(solid, default_build.tolerances, max_edge=12.0))
    assert free.max_edge_mm > 12.0
    assert capped.max_edge_mm <= 12.0 * (1 + 1e-6)
    assert capped.triangles > free.triangles
    assert capped.valid, capped.problems


def test_max_edge_of_zero_is_refused():
    from opener_cad.mesh.remesh import dem_mesh
    from opener_cad.errors import ParameterError

    with pytest.raises(ParameterError):
        dem_mesh(None, max_edge=0.0)
