"""OCCT's tessellation of the exact solids into triangle meshes (trimesh).

OCCT meshes each face on its own but discretises every shared edge once, so
merging coincident vertices gives a closed (watertight) mesh. The mesh lies
within ``Tolerances.mesh_deflection`` (mm) of the exact surface.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..tolerances import DEFAULT_TOLERANCES, Tolerances


@dataclass(frozen=True)
class FaceMesh:
    """OCCT's triangulation of one B-rep face, in world mm, triangles wound outward."""

    face: object  # the CadQuery Face
    nodes: np.ndarray  # (n, 3) mm
    uv: np.ndarray | None  # (n, 2) parameters of the nodes on the face's surface, where OCCT gives them
    triangles: np.ndarray  # (k, 3) indices into ``nodes``
    reversed: bool  # the face is reversed in the solid (its triangles were flipped for that)


def occt_face_meshes(solid, tolerances: Tolerances = DEFAULT_TOLERANCES) -> list[FaceMesh]:
    """Mesh ``solid`` with BRepMesh at an absolute deflection (mm) and return each face's triangulation.

    The deflection is absolute. CadQuery's own ``tessellate`` asks OCCT for a
    deflection relative to each edge's size, which on a 344 mm disk is far
    coarser than the tolerance says; so this calls BRepMesh directly.
    """
    from OCP.BRep import BRep_Tool
    from OCP.BRepMesh import BRepMesh_IncrementalMesh
    from OCP.BRepTools import BRepTools
    from OCP.TopAbs import TopAbs_REVERSED
    from OCP.TopLoc import TopLoc_Location

    shape = solid.wrapped
    BRepTools.Clean_s(shape)
    BRepMesh_IncrementalMesh(shape, tolerances.mesh_deflection, False, tolerances.angular_deflection, True)
    out = []
    for face in solid.Faces():
        loc = TopLoc_Location()
        poly = BRep_Tool.Triangulation_s(face.wrapped, loc)
        if poly is None:
            raise RuntimeError("OCCT left a face without triangulation")
        trsf = loc.Transformation()
        n = poly.NbNodes()
        nodes = np.array([poly.Node(i).Transformed(trsf).Coord() for i in range(1, n + 1)])
        uv = np.array([poly.UVNode(i).Coord() for i in range(1, n + 1)]) if poly.HasUVNodes() else None
        t = np.array([poly.Triangle(i).Get() for i in range(1, poly.NbTriangles() + 1)], dtype=np.int64) - 1
        rev = face.wrapped.Orientation() == TopAbs_REVERSED
        if rev:
            t = t[:, [0, 2, 1]]
        out.append(FaceMesh(face, nodes, uv, t, rev))
    return out


def triangulate(solid, tolerances: Tolerances = DEFAULT_TOLERANCES) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (n, 3) mm, triangles (k, 3) int) of one solid, faces outward, vertices not yet merged."""
    verts, tris, offset = [], [], 0
    for fm in occt_face_meshes(solid, tolerances):
        verts.append(fm.nodes)
        tris.append(fm.triangles + offset)
        offset += len(fm.nodes)
    return np.vstack(verts), np.vstack(tris)


def tessellate(solid, tolerances: Tolerances = DEFAULT_TOLERANCES):
    """A watertight ``trimesh.Trimesh`` (mm) of one CadQuery solid.

    Vertices are merged where OCCT shares them; nothing is healed. Check
    ``mesh.is_watertight`` and ``mesh.is_winding_consistent`` before trusting
    ``mesh.volume``.
    """
    import trimesh

    v, f = triangulate(solid, tolerances)
    mesh = trimesh.Trimesh(vertices=v, faces=f, process=False, validate=False)
    mesh.merge_vertices(digits_vertex=6)
    # drop triangles whose corners merged into fewer (whether the rest is a valid mesh is
    # opener_cad.mesh.quality's verdict)
    f = mesh.faces
    mesh.update_faces((f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 2] != f[:, 0]))
    mesh.remove_unreferenced_vertices()
    return mesh
