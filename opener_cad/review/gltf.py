"""``opener.glb``: the placed assembly as binary glTF 2.0, one named and coloured node per part (pure: bytes).

glTF fixes its own frame and unit (metres, +Y up, the asset's front towards +Z),
so the opener's frame (mm, +x travel, +y left, +z up) is mapped onto it:
glTF X = our y, glTF Y = our z, glTF Z = our x, all times 0.001. It is a cyclic
permutation of the axes (a rotation, no mirror), so the parts keep their
handedness and outward normals. The scene's ``extras`` state the unit and the mapping.
"""

from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

#: Rows: glTF (X, Y, Z) from the opener's (x, y, z).
FRAME_TO_GLTF = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
MM_TO_M = 1e-3
#: Metal look of each part in a PBR viewer (the disks are bare steel, the rest painted).
METALLIC = {"disk_left": 0.8, "disk_right": 0.8}


def to_gltf_frame(points) -> np.ndarray:
    """glTF coordinates (m) of frame points (n, 3) mm."""
    return np.asarray(points, dtype=float) @ FRAME_TO_GLTF.T * MM_TO_M


def glb_bytes(meshes: Mapping[str, object], colours: Mapping[str, Sequence[float]], name: str = "opener") -> bytes:
    """Binary glTF of ``meshes`` ({part: trimesh in mm}); each part a node and a mesh of its name,
    with a PBR material of its STEP colour."""
    import trimesh
    from trimesh.visual.material import PBRMaterial
    from trimesh.visual.texture import TextureVisuals

    scene = trimesh.Scene()
    scene.metadata.update({"name": name, "generator": "opener-cad", "units": "m",
                           "frame": "glTF X = opener +y (left), Y = +z (up), Z = +x (travel); "
                                    "z = 0 is the soil surface"})
    for part, mesh in meshes.items():
        m = trimesh.Trimesh(vertices=to_gltf_frame(mesh.vertices), faces=np.asarray(mesh.faces), process=False)
        r, g, b = (float(c) for c in colours[part])
        material = PBRMaterial(name=part, baseColorFactor=[r, g, b, 1.0], metallicFactor=METALLIC.get(part, 0.1),
                               roughnessFactor=0.5, doubleSided=False)
        m.visual = TextureVisuals(material=material)
        m.metadata["name"] = part
        scene.add_geometry(m, node_name=part, geom_name=part)
    return trimesh.exchange.gltf.export_glb(scene, include_normals=True)
