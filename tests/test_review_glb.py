"""opener.glb loads back in trimesh with the five named parts, their colours, volumes and placement."""

from __future__ import annotations

import io

import numpy as np
import pytest

from review_helpers import build_of, review_of


def loaded():
    import trimesh

    return trimesh.load(io.BytesIO(review_of().files["opener.glb"]), file_type="glb")


def test_glb_has_the_five_named_parts_with_their_colours():
    from opener_cad.parts import PART_COLOURS, PART_NAMES

    scene = loaded()
    assert sorted(scene.geometry) == sorted(PART_NAMES)
    assert sorted(scene.graph.nodes_geometry) == sorted(PART_NAMES)
    for name, mesh in scene.geometry.items():
        rgba = np.asarray(mesh.visual.material.baseColorFactor, dtype=float)
        assert np.allclose(rgba[:3], np.asarray(PART_COLOURS[name]) * 255, atol=1.0), name
        assert rgba[3] == 255


def test_glb_volumes_are_the_exact_volumes_within_the_mesh_deflection():
    """glTF is in metres: volume (m^3) x 1e9 is mm^3. A mesh within the deflection d of the surface
    encloses the volume to within area x d."""
    result = build_of({})
    d = result.tolerances.mesh_deflection
    for name, mesh in loaded().geometry.items():
        assert mesh.is_watertight and mesh.is_winding_consistent, name
        exact = result.mass[name].volume_mm3
        area = result.parts[name].Area()
        assert mesh.volume * 1e9 == pytest.approx(exact, abs=area * d), name
        assert mesh.volume > 0  # outward normals: the frame change is a rotation, not a mirror


def test_glb_frame_is_y_up_metres_with_the_travel_along_z():
    """glTF X = our y (left), Y = our z (up), Z = our x (travel), in metres."""
    result = build_of({})
    scene = loaded()
    for name, mesh in scene.geometry.items():
        ours = result.meshes[name].bounds  # (2, 3) mm, our x, y, z
        expect = ours[:, [1, 2, 0]] / 1000.0
        world = scene.graph[name][0]  # the node's transform
        assert np.allclose(world, np.eye(4))
        assert np.allclose(mesh.bounds, expect, atol=1e-9), name
    assert scene.metadata.get("units") == "m"
