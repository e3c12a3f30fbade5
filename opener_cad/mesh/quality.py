"""Whether a triangle mesh is valid: the one definition, used by the report, the rules and the DEM checks.

A mesh is valid when it has no problem in :attr:`MeshQuality.problems`:

- it is closed (watertight: every edge in exactly two triangles), wound
  consistently (every directed edge once) and outward (positive volume): EDEM
  takes a closed geometry as a volume, and the mass properties need one;
- no triangle is degenerate (area below ``Tolerances.degenerate_area`` or two
  corners at one node) and none is a duplicate of another (all three nodes shared);
- no triangle has an angle below ``Tolerances.min_triangle_angle`` (LIGGGHTS-PUBLIC
  3.8 warns below 0.5 deg when ``fix mesh/surface`` loads a mesh, surface_mesh_I.h,
  and stops below its ``curvature``, ``Tolerances.curvature``);
- no triangle has more than ``Tolerances.max_edge_neighbours`` neighbours (triangles
  that share an edge with it; LIGGGHTS stops above 5, a closed manifold mesh has 3);
- no two neighbours fold onto each other (their normals within the curvature of opposite).

The checks run on the coordinates as the binary STL stores them (float32, in the
file's units), so two vertices that single precision would merge are caught;
:func:`mesh_quality` takes such triangles, :func:`stored_quality` a mesh in mm and
the file's units.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..tolerances import DEFAULT_TOLERANCES, Tolerances
from ..units import FILE_UNITS


@dataclass(frozen=True)
class MeshQuality:
    """Figures of one triangle mesh and what is wrong with it (lengths in mm, angles in deg)."""

    triangles: int
    vertices: int
    min_angle_deg: float
    below_warn_angle: int  # triangles with an angle below Tolerances.min_triangle_angle
    below_curvature: int  # triangles with an angle below Tolerances.curvature (LIGGGHTS stops)
    zero_area: int  # degenerate triangles
    duplicates: int
    max_neighbours: int
    folds: int
    watertight: bool
    winding_consistent: bool
    outward: bool
    volume_mm3: float  # meaningful only if watertight and consistently wound
    min_edge_mm: float
    max_edge_mm: float
    problems: tuple[str, ...]  # what LIGGGHTS or EDEM would warn about or refuse, in words

    @property
    def valid(self) -> bool:
        return not self.problems

    def to_report(self) -> dict:
        return {**asdict(self), "problems": list(self.problems), "valid": self.valid}


def triangle_angles(tri: np.ndarray) -> np.ndarray:
    """Angles (deg) of triangles ``tri`` (k, 3, d), d = 2 or 3, shape (k, 3); angle i at corner i.

    From the cosine of the two edges that meet at the corner; a zero-length edge
    gives the angle 0 (LIGGGHTS computes them the same way, from unit edge vectors).
    """
    tri = np.asarray(tri, dtype=np.float64)
    out = np.empty(tri.shape[:2])
    for i in range(3):
        u = tri[:, (i + 1) % 3] - tri[:, i]
        w = tri[:, (i + 2) % 3] - tri[:, i]
        with np.errstate(invalid="ignore", divide="ignore"):
            c = np.einsum("ij,ij->i", u, w) / (np.linalg.norm(u, axis=1) * np.linalg.norm(w, axis=1))
        out[:, i] = np.degrees(np.arccos(np.clip(np.where(np.isfinite(c), c, 1.0), -1.0, 1.0)))
    return out


def _problems(q: dict, limits: Tolerances) -> tuple[str, ...]:
    out = []
    if q["below_warn_angle"]:
        out.append(f"{q['below_warn_angle']} triangles with an angle below {limits.min_triangle_angle:g} deg "
                   f"(smallest {q['min_angle_deg']:.3g} deg)")
    if q["zero_area"]:
        out.append(f"{q['zero_area']} zero-area triangles")
    if q["duplicates"]:
        out.append(f"{q['duplicates']} duplicate triangles")
    if q["max_neighbours"] > limits.max_edge_neighbours:
        out.append(f"a triangle with {q['max_neighbours']} neighbours (at most {limits.max_edge_neighbours})")
    if q["folds"]:
        out.append(f"{q['folds']} folded edges (coplanar neighbours that overlap)")
    if not q["watertight"]:
        out.append("not watertight")
    if not q["winding_consistent"]:
        out.append("inconsistent winding")
    if not q["outward"]:
        out.append("normals point inward")
    return tuple(out)


def mesh_quality(triangles: np.ndarray, tolerances: Tolerances = DEFAULT_TOLERANCES,
                 mm_per_unit: float = 1.0) -> MeshQuality:
    """The quality of a triangle soup (k, 3, 3) in units of ``mm_per_unit`` mm.

    Corners with identical coordinates are one node (as LIGGGHTS and EDEM read an STL).
    """
    tri = np.asarray(triangles, dtype=np.float64)
    k = len(tri)
    if k == 0:
        empty = dict(triangles=0, vertices=0, min_angle_deg=0.0, below_warn_angle=0, below_curvature=0,
                     zero_area=0, duplicates=0, max_neighbours=0, folds=0, watertight=False,
                     winding_consistent=False, outward=False, volume_mm3=0.0, min_edge_mm=0.0, max_edge_mm=0.0)
        return MeshQuality(**empty, problems=("no triangles",))
    faces, n_nodes = _distinct_rows(tri.reshape(-1, 3))
    faces = faces.reshape(k, 3)
    min_angle = triangle_angles(tri).min(axis=1)
    length = np.linalg.norm(np.roll(tri, -1, axis=1) - tri, axis=2) * mm_per_unit
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    area2 = np.linalg.norm(normal, axis=1)
    area_mm2 = 0.5 * area2 * mm_per_unit**2
    repeated = (faces[:, 0] == faces[:, 1]) | (faces[:, 1] == faces[:, 2]) | (faces[:, 2] == faces[:, 0])
    degenerate = repeated | (area_mm2 < tolerances.degenerate_area)
    duplicates = k - _distinct_rows(np.sort(faces, axis=1))[1]
    # edges, each a pair of node labels coded as one integer (lower * n_nodes + upper)
    directed = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    owner = np.tile(np.arange(k), 3)
    undirected = np.sort(directed, axis=1)
    _, edge_id, edge_count = np.unique(undirected[:, 0] * n_nodes + undirected[:, 1], return_inverse=True,
                                       return_counts=True)
    edge_id = edge_id.reshape(-1)
    watertight = bool((edge_count == 2).all())
    winding = len(np.unique(directed[:, 0] * n_nodes + directed[:, 1])) == len(directed)
    neighbours = np.zeros(k, dtype=np.int64)
    np.add.at(neighbours, owner, edge_count[edge_id] - 1)
    folds = 0
    if watertight:  # the two triangles of an edge facing (nearly) opposite ways
        pairs = owner[np.argsort(edge_id, kind="stable")].reshape(-1, 2)
        with np.errstate(invalid="ignore", divide="ignore"):
            un = normal / area2[:, None]
        dot = np.einsum("ij,ij->i", un[pairs[:, 0]], un[pairs[:, 1]])
        folds = int(np.sum(dot < -np.cos(np.radians(tolerances.curvature))))
    volume = float(np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6.0) * mm_per_unit**3
    q = dict(
        triangles=k,
        vertices=n_nodes,
        min_angle_deg=float(min_angle.min()),
        below_warn_angle=int(np.sum(min_angle < tolerances.min_triangle_angle)),
        below_curvature=int(np.sum(min_angle < tolerances.curvature)),
        zero_area=int(degenerate.sum()),
        duplicates=int(duplicates),
        max_neighbours=int(neighbours.max()),
        folds=folds,
        watertight=watertight,
        winding_consistent=bool(winding),
        outward=bool(watertight and winding and volume > 0),
        volume_mm3=volume,
        min_edge_mm=float(length.min()),
        max_edge_mm=float(length.max()),
    )
    return MeshQuality(**q, problems=_problems(q, tolerances))


def _distinct_rows(rows: np.ndarray) -> tuple[np.ndarray, int]:
    """(a label per row (n,), how many distinct rows): equal rows share a label, numbered in the rows'
    lexicographic order as ``np.unique(rows, axis=0, return_inverse=True)`` numbers them (-0.0 equals
    0.0, NaN equals nothing), by one lexicographic sort (np.unique's structured sort is many times slower)."""
    n = len(rows)
    order = np.lexsort(rows.T[::-1])
    s = rows[order]
    new = np.empty(n, dtype=bool)
    new[:1] = True
    new[1:] = (s[1:] != s[:-1]).any(axis=1)
    labels = np.empty(n, dtype=np.int64)
    labels[order] = np.cumsum(new) - 1
    return labels, int(new.sum())


def stored_triangles(mesh, units: str = "mm") -> np.ndarray:
    """The triangles (k, 3, 3) of a mesh in mm as a binary STL in ``units`` stores them (float32)."""
    return (np.asarray(mesh.triangles) * FILE_UNITS[units]).astype(np.float32)


def stored_quality(mesh, tolerances: Tolerances = DEFAULT_TOLERANCES, units: str = "mm") -> MeshQuality:
    """:func:`mesh_quality` of a mesh in mm as its binary STL in ``units`` will hold it."""
    return mesh_quality(stored_triangles(mesh, units), tolerances, 1.0 / FILE_UNITS[units])
