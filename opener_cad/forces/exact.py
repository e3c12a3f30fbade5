"""The contact area from the mesh (``opener-cad forces --exact``): builds the left disk with CadQuery."""

from __future__ import annotations

import numpy as np


def mesh_contact_area_m2(design, tolerances=None) -> float:
    """Area (m^2) of the left disk's inner-face triangles below z = 0 in its DEM-quality mesh (the mesh every
    export uses), the triangles clipped at z = 0."""
    from ..layout import opener_layout
    from ..mesh.remesh import dem_mesh
    from ..parts import build_part
    from ..tolerances import DEFAULT_TOLERANCES

    layout = opener_layout(design)
    mesh = dem_mesh(build_part("disk_left", layout), tolerances or DEFAULT_TOLERANCES)
    tri = mesh.triangles[mesh.face_normals @ (-layout.frame.normal_left) > 1 - 1e-6]  # inner face
    return clipped_area_below(tri, 0.0) * 1e-6


def clipped_area_below(triangles: np.ndarray, z0: float) -> float:
    """Area (mm^2) of the parts of ``triangles`` (n, 3, 3) below the plane z = z0."""
    z = triangles[:, :, 2]
    full = (z <= z0).all(axis=1)
    area = 0.5 * np.linalg.norm(np.cross(triangles[full, 1] - triangles[full, 0],
                                         triangles[full, 2] - triangles[full, 0]), axis=1).sum()
    for t in triangles[~full & (z <= z0).any(axis=1)]:  # clip the straddling ones (Sutherland-Hodgman)
        poly = []
        for i in range(3):
            p, q = t[i], t[(i + 1) % 3]
            if p[2] <= z0:
                poly.append(p)
            if (p[2] - z0) * (q[2] - z0) < 0:
                poly.append(p + (q - p) * (z0 - p[2]) / (q[2] - p[2]))
        for j in range(1, len(poly) - 1):
            area += 0.5 * np.linalg.norm(np.cross(poly[j] - poly[0], poly[j + 1] - poly[0]))
    return float(area)
