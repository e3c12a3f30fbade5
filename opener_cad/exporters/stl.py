"""Binary STL, written and read back with numpy: the one definition of its record layout.

An 80-byte header, a little-endian uint32 triangle count, then per triangle a
50-byte record (:data:`STL_RECORD`): the unit normal and the three corners as
float32, and a uint16 attribute (0).

The header never begins with ``solid``: readers such as LIGGGHTS take a file that
does for ASCII STL and fail (:func:`stl_header_ok`). It states the part, the units
and the program instead, and ends its text with a newline and no quote character,
because LIGGGHTS reads the first line of any STL with its (quote-aware) tokeniser.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..units import FILE_UNITS
from .atomic import write_bytes_atomic

#: One triangle of a binary STL.
STL_RECORD = np.dtype([("normal", "<f4", (3,)), ("vertices", "<f4", (3, 3)), ("attr", "<u2")])


def stl_bytes(triangles: np.ndarray, header: str) -> bytes:
    """Binary STL of ``triangles`` (k, 3, 3) with unit facet normals from the right-hand winding."""
    tri = np.asarray(triangles, dtype=np.float64)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(n, axis=1, keepdims=True)
    n = np.divide(n, length, out=np.zeros_like(n), where=length > 0)
    head = header.encode("ascii", "replace").replace(b"\n", b" ").replace(b'"', b" ").replace(b"'", b" ")
    if not stl_header_ok(head):
        head = b"binary " + head
    # LIGGGHTS tokenises the first line (up to the first newline byte) to look for
    # 'solid': without a newline in the header that line runs into the binary
    # records, and a quote byte there stops it ("Unbalanced quotes in input line").
    head = (head[:79] + b"\n").ljust(80, b" ")
    records = np.zeros(len(tri), dtype=STL_RECORD)
    records["normal"] = n
    records["vertices"] = tri
    return head + np.uint32(len(tri)).tobytes() + records.tobytes()


def write_stl(path: Path, mesh, units: str = "mm", part: str = "") -> None:
    """Write ``mesh`` (a trimesh in mm) as binary STL in ``units`` ('mm' or 'm')."""
    header = f"opener-cad part {part} units {units} frame +x travel +z up z=0 soil surface"
    write_bytes_atomic(Path(path), stl_bytes(np.asarray(mesh.triangles) * FILE_UNITS[units], header))


def read_binary_stl(path: Path) -> tuple[bytes, np.ndarray]:
    """(80-byte header, triangles (k, 3, 3) float32) of a binary STL file; ValueError if it is not one."""
    data = Path(path).read_bytes()
    if len(data) < 84:
        raise ValueError(f"{path}: too short for a binary STL")
    count = int(np.frombuffer(data[80:84], dtype="<u4")[0])
    if len(data) != 84 + STL_RECORD.itemsize * count:
        raise ValueError(f"{path}: {len(data)} bytes, a binary STL of {count} triangles has "
                         f"{84 + STL_RECORD.itemsize * count}")
    return data[:80], np.frombuffer(data[84:], dtype=STL_RECORD, count=count)["vertices"]


def stl_header_ok(header: bytes) -> bool:
    """Whether a binary STL header will not be taken for ASCII (it must not begin with 'solid')."""
    return not header.lstrip().lower().startswith(b"solid")
