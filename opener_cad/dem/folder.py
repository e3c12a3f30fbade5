"""A build folder as a DEM engine reads it: ``manifest.json`` and the part files it lists (reading only).

:func:`load_manifest` refuses a folder that is not a build output with one line
(:class:`~opener_cad.errors.BuildFolderError`); :func:`check_build_folder` judges
every STL as written, with the one mesh-quality function of the program, in the
units the manifest states; :func:`part_points` gives the corners of the stored
meshes in mm.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..errors import BuildFolderError
from ..exporters.stl import read_binary_stl, stl_header_ok
from ..mesh.quality import MeshQuality, mesh_quality
from ..tolerances import DEFAULT_TOLERANCES, Tolerances
from ..units import FILE_UNITS
from .manifest import MANIFEST_FILE


def load_manifest(folder: Path) -> dict:
    """``manifest.json`` of a build folder; a :class:`BuildFolderError` if the folder is not one."""
    folder = Path(folder)
    path = folder / MANIFEST_FILE
    if not folder.is_dir():
        raise BuildFolderError(str(folder), "not a folder (give a build output folder, e.g. outputs/default)")
    if not path.is_file():
        raise BuildFolderError(str(path), "no manifest.json: build the design first with 'opener-cad build'")
    try:
        manifest = json.loads(path.read_text())
        manifest["parts"], manifest["soil_bin"]  # noqa: B018 (presence check)
        for p in manifest["parts"]:
            if p["units"] not in FILE_UNITS:
                raise ValueError(f"units {p['units']!r} of {p['file']}")
    except (ValueError, KeyError, TypeError) as exc:
        raise BuildFolderError(str(path), f"not an opener-cad manifest ({exc})") from None
    for p in manifest["parts"]:
        if not (folder / p["file"]).is_file():
            raise BuildFolderError(str(folder / p["file"]), "missing: the manifest lists it")
    return manifest


def stored_part(folder: Path, part: dict) -> tuple[bytes, np.ndarray]:
    """(STL header, triangles (k, 3, 3) float32 in the file's units) of one manifest part entry."""
    path = Path(folder) / part["file"]
    try:
        return read_binary_stl(path)
    except ValueError as exc:
        raise BuildFolderError(str(path), str(exc).removeprefix(f"{path}: ")) from None


def part_points(folder: Path, manifest: dict) -> dict[str, np.ndarray]:
    """``{part: corners (3k, 3) in mm}`` of every part's STL, as the files hold them."""
    out = {}
    for p in manifest["parts"]:
        _, tri = stored_part(folder, p)
        out[p["name"]] = tri.reshape(-1, 3).astype(float) / FILE_UNITS[p["units"]]
    return out


def check_build_folder(folder: Path, tolerances: Tolerances = DEFAULT_TOLERANCES
                       ) -> dict[str, tuple[MeshQuality, bool]]:
    """``{part: (quality of its STL as written, header ok)}`` for every part of a build folder."""
    manifest = load_manifest(folder)
    out = {}
    for p in manifest["parts"]:
        header, tri = stored_part(folder, p)
        out[p["name"]] = (mesh_quality(tri, tolerances, 1.0 / FILE_UNITS[p["units"]]), stl_header_ok(header))
    return out
