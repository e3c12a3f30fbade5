"""Wavefront OBJ of a triangle mesh (Chrono DEM-Engine reads meshes only in this format).

One object per file: ``v x y z`` lines in the stated units, then ``f i j k``
lines (1-based), each triangle wound counter-clockwise seen from outside (the
right-hand rule gives the outward normal). Comment lines state the part, the
units and the frame.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from ..units import FILE_UNITS
from .atomic import write_text_atomic


def obj_text(vertices: np.ndarray, faces: np.ndarray, name: str, comments: tuple[str, ...] = ()) -> str:
    """OBJ text of ``vertices`` (n, 3) and ``faces`` (k, 3, 0-based)."""
    out = io.StringIO()
    for line in comments:
        out.write(f"# {line}\n")
    out.write(f"o {name}\n")
    v = np.asarray(vertices, dtype=float).reshape(-1, 3)
    f = np.asarray(faces, dtype=np.int64).reshape(-1, 3) + 1
    # one formatting of all the rows at once: the text np.savetxt would write, in a tenth of the time
    out.write(("v %.9g %.9g %.9g\n" * len(v)) % tuple(v.ravel().tolist()))
    out.write(("f %d %d %d\n" * len(f)) % tuple(f.ravel().tolist()))
    return out.getvalue()


def write_obj(path: Path, mesh, units: str = "mm", part: str = "") -> None:
    """Write ``mesh`` (a trimesh in mm) as OBJ in ``units`` ('mm' or 'm')."""
    scale = FILE_UNITS[units]
    comments = (f"opener-cad part {part}", f"units {units}",
                "frame: +x travel, +y left, +z up, z = 0 soil surface", "faces wound outward (right-hand rule)")
    write_text_atomic(Path(path), obj_text(np.asarray(mesh.vertices) * scale, mesh.faces, part or "part", comments))


def read_obj(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (n, 3), faces (k, 3) 0-based) of an OBJ written by :func:`write_obj`."""
    verts, faces = [], []
    for line in Path(path).read_text().splitlines():
        if line.startswith("v "):
            verts.append([float(x) for x in line.split()[1:4]])
        elif line.startswith("f "):
            faces.append([int(x.split("/")[0]) - 1 for x in line.split()[1:4]])
    return np.array(verts), np.array(faces, dtype=np.int64)
