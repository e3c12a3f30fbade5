"""A DEM-quality mesher: every face of the solid re-triangulated by Delaunay refinement.

OCCT (BRepMesh) meshes a face from the nodes of its boundary, adding interior
nodes only where the deflection asks for them. A flat annulus or a plate with
holes comes out as long slivers, and a tiny B-rep edge (a boolean's 0.2 mm arc)
leaves needles of 0.05 deg across a whole cylinder; LIGGGHTS warns below 0.5 deg.
This mesher keeps OCCT's discretisation of the B-rep edges (which lies within the
deflection) and re-triangulates every face in its own parameter plane:

1. OCCT meshes the solid within the absolute deflection (as
   :func:`opener_cad.mesh.occt.triangulate`). Coincident vertices of neighbouring faces
   are merged, so each B-rep edge is one chain of mesh edges shared by its faces.
2. Each face is triangulated in its (u, v) parameter plane, scaled so that
   lengths are about true (a cylinder's u times its radius), by a Delaunay
   refinement in the manner of Ruppert (1995): a boundary segment with another
   boundary vertex inside its diametral circle is split at its midpoint (so every
   segment is a Delaunay edge), then the circumcentre of each triangle with an
   angle below the target, an edge over ``max_edge`` or a chord farther than the
   deflection from a curved surface is inserted; a circumcentre that would
   encroach on a segment splits the segment instead.
3. A boundary segment is split at the midpoint of its 3-D chord, the same point
   for both faces that share it, so the mesh stays closed. Interior points are
   put on the exact surface (OCCT's surface evaluation).

Curved faces are refined to a smaller angle than flat ones (:data:`CURVED_TARGET_DEG`):
a cylinder is long and thin next to its chord length and a high bound would
multiply its triangles. A face of a type without a closed form of the chord
error (not a plane, cylinder or cone), or whose boundary could not be recovered,
keeps OCCT's triangles (cut at the split points). :mod:`.quality` checks
the result; it is watertight, wound outward, and within the deflection.

The work is numpy throughout (boundaries, point-in-face tests, the choice of
new points, the closure check); Qhull (scipy) makes each Delaunay triangulation
and OCCT evaluates the surfaces.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..tolerances import DEFAULT_TOLERANCES, Tolerances
from .quality import triangle_angles

#: Smallest angle (deg) the refinement aims at on flat faces. Ruppert's algorithm
#: terminates for bounds up to about 20.7 deg when the boundary has no acute
#: corner; :data:`MAX_ROUNDS` caps the work otherwise.
TARGET_ANGLE_DEG = 15.0
#: A cylinder or cone keeps OCCT's triangles (cut at the split points) while their
#: smallest angle is at least this (deg, twice the 0.5 deg at which LIGGGHTS warns);
#: otherwise it is refined like a flat face ... (Refining a narrow strip, a 0.2 mm land at
#: a disk's rim, to the flat faces' 15 deg takes tens of thousands of triangles and a
#: minute: its OCCT strip of 1.8 deg is kept instead.)
CURVED_KEEP_DEG = 1.0
#: ... in a plane where lengths along the generators count 1/CURVED_STRETCH, so the
#: triangles come out CURVED_STRETCH times longer along the generator than across
#: (the chord error only limits the width across), to the same angle bound in that plane.
CURVED_STRETCH = 4.0
#: Refinement rounds per face (each a fresh Delaunay triangulation).
MAX_ROUNDS = 40
#: Vertices of neighbouring faces closer than 10**-MERGE_DIGITS mm are one vertex.
MERGE_DIGITS = 6


@dataclass
class _Face:
    """One B-rep face as OCCT meshed it."""

    kind: str  # "plane", "cylinder", "cone" or "other"
    reversed: bool
    adaptor: object  # BRepAdaptor_Surface (world coordinates)
    uv: np.ndarray  # (n, 2) parameters of OCCT's nodes
    gid: np.ndarray  # (n,) global vertex id of each node
    tris: np.ndarray  # (k, 3) local node ids, wound outward
    scale: tuple = (1.0, 1.0)  # (u, v) -> lengths
    params: dict = field(default_factory=dict)

    def global_tris(self) -> np.ndarray:
        return self.gid[self.tris]


def _key(a: int, b: int) -> tuple[int, int]:
    return (a, b) if a < b else (b, a)


class _Mesh:
    """Global vertices (a growing numpy array) and the midpoint splits of edges (keyed by vertex pairs)."""

    def __init__(self, vertices: np.ndarray):
        self._v = np.array(vertices, dtype=float).reshape(-1, 3)
        self.n = len(self._v)
        self.splits: dict[tuple[int, int], int] = {}
        self._root: dict[tuple[int, int], tuple[int, int]] = {}  # a piece of an edge -> the edge it came from
        self._chains: dict[tuple[int, int], tuple[np.ndarray, np.ndarray]] = {}
        self._edge_index: dict[tuple[int, int], int] = {}  # registered edges (faces' boundaries) ...
        self.splits_of_edge = np.zeros(0, dtype=np.int64)  # ... and how often each was split

    def register_edges(self, pairs) -> np.ndarray:
        """Indices into :attr:`splits_of_edge` of the edges ``pairs`` (global vertex ids)."""
        out = [self._edge_index.setdefault(_key(int(a), int(b)), len(self._edge_index)) for a, b in pairs]
        grow = len(self._edge_index) - len(self.splits_of_edge)
        if grow > 0:
            self.splits_of_edge = np.concatenate([self.splits_of_edge, np.zeros(grow, dtype=np.int64)])
        return np.array(out, dtype=np.int64)

    @property
    def v(self) -> np.ndarray:
        """(n, 3) vertices, mm."""
        return self._v[:self.n]

    def add_vertex(self, p) -> int:
        if self.n == len(self._v):
            self._v = np.vstack([self._v, np.empty((max(len(self._v), 64), 3))])
        self._v[self.n] = p
        self.n += 1
        return self.n - 1

    def add_vertices(self, points: np.ndarray) -> np.ndarray:
        """Append ``points`` (k, 3); their vertex ids."""
        k = len(points)
        if self.n + k > len(self._v):
            self._v = np.vstack([self._v, np.empty((max(len(self._v), 64, k), 3))])
        self._v[self.n:self.n + k] = points
        self.n += k
        return np.arange(self.n - k, self.n, dtype=np.int64)

    def split(self, a: int, b: int) -> int:
        """Split edge (a, b) at the midpoint of its chord (once); the new vertex id."""
        key = _key(a, b)
        m = self.splits.get(key)
        if m is None:
            m = self.add_vertex(0.5 * (self._v[a] + self._v[b]))
            self.splits[key] = m
            root = self._root.get(key, key)
            self._root[_key(a, m)] = self._root[_key(m, b)] = root
            self._chains.pop(root, None)
            self._chains.pop(root[::-1], None)
            index = self._edge_index.get(root)
            if index is not None:
                self.splits_of_edge[index] += 1
        return m

    def expand(self, a: int, b: int) -> tuple[np.ndarray, np.ndarray]:
        """(vertex ids, t) from a (t = 0) to b (t = 1) after every split; t is the dyadic position."""
        chain = self._chains.get((a, b))
        if chain is None:
            ids, ts = [a], [0.0]
            stack = [(a, b, 0.0, 1.0)]
            while stack:
                u, w, tu, tw = stack.pop()
                m = self.splits.get(_key(u, w))
                if m is None:
                    ids.append(w)
                    ts.append(tw)
                else:
                    tm = 0.5 * (tu + tw)
                    stack.append((m, w, tm, tw))
                    stack.append((u, m, tu, tm))
            chain = (np.array(ids, dtype=np.int64), np.array(ts))
            if _key(a, b) not in self._root:  # cached for whole edges only: a split drops their chains
                self._chains[(a, b)] = chain
        return chain


# ---------------------------------------------------------------------------
# OCCT


def occt_faces(solid, tolerances: Tolerances) -> tuple[np.ndarray, list[_Face]]:
    """OCCT's mesh of ``solid``: merged vertices (n, 3) mm and one :class:`_Face` per B-rep face."""
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.GeomAbs import GeomAbs_Cone, GeomAbs_Cylinder, GeomAbs_Plane

    from .occt import occt_face_meshes

    raw = []
    for fm in occt_face_meshes(solid, tolerances):
        adaptor = BRepAdaptor_Surface(fm.face.wrapped)
        kind = {GeomAbs_Plane: "plane", GeomAbs_Cylinder: "cylinder", GeomAbs_Cone: "cone"}.get(
            adaptor.GetType(), "other")
        if fm.uv is None:
            kind = "other"
        raw.append((fm.nodes, fm.uv, fm.triangles, fm.reversed, adaptor, kind))
    allnodes = np.vstack([r[0] for r in raw])
    key = np.round(allnodes, MERGE_DIGITS) + 0.0  # + 0.0 turns -0.0 into 0.0
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.reshape(-1)
    vertices = allnodes[first]
    faces, offset = [], 0
    for pts, uv, t, rev, adaptor, kind in raw:
        gid = inverse[offset:offset + len(pts)]
        offset += len(pts)
        g = gid[t]
        t = t[(g[:, 0] != g[:, 1]) & (g[:, 1] != g[:, 2]) & (g[:, 2] != g[:, 0])]
        face = _Face(kind, rev, adaptor, uv if uv is not None else np.zeros((len(pts), 2)), gid, t)
        if kind == "cylinder":
            face.params = {"r0": adaptor.Cylinder().Radius(), "slope": 0.0}
        elif kind == "cone":
            cone = adaptor.Cone()
            face.params = {"r0": cone.RefRadius(), "slope": float(np.sin(cone.SemiAngle()))}
        if kind in ("cylinder", "cone"):
            r = face.params["r0"] + face.params["slope"] * face.uv[:, 1]
            face.scale = (float(np.mean(np.abs(r))), 1.0)
        faces.append(face)
    return vertices, faces


# ---------------------------------------------------------------------------
# geometry helpers


def _circumcentres(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Circumcentres (k, 2) and radii (k,) of 2-D triangles ``p`` (k, 3, 2)."""
    a, b, c = p[:, 0], p[:, 1], p[:, 2]
    bx, by = b[:, 0] - a[:, 0], b[:, 1] - a[:, 1]
    cx, cy = c[:, 0] - a[:, 0], c[:, 1] - a[:, 1]
    d = 2.0 * (bx * cy - by * cx)
    with np.errstate(invalid="ignore", divide="ignore"):
        ux = (cy * (bx * bx + by * by) - by * (cx * cx + cy * cy)) / d
        uy = (bx * (cx * cx + cy * cy) - cx * (bx * bx + by * by)) / d
    centre = np.stack([ux + a[:, 0], uy + a[:, 1]], axis=1)
    return centre, np.hypot(ux, uy)


def _boundary_loops(tris: np.ndarray) -> list[list[int]]:
    """Closed boundary loops (node ids, in the winding of the triangles) of a set of triangles."""
    directed = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    present = {(int(a), int(b)) for a, b in directed}
    nxt: dict[int, int] = {}
    for a, b in present:
        if (b, a) not in present:
            if a in nxt:
                raise ValueError("face boundary touches itself at a vertex")
            nxt[a] = b
    loops = []
    while nxt:
        start = next(iter(nxt))
        loop, a = [start], nxt.pop(start)
        while a != start:
            loop.append(a)
            a = nxt.pop(a)
        loops.append(loop)
    return loops


class _Domain:
    """Point-in-face test in the scaled parameter plane: inside the outer loop, outside the holes.

    The even-odd rule over the edges of every loop at once (the holes lie inside the
    outer loop): a point is inside when a ray from it towards +u crosses an odd number
    of edges. Only the pairs of an edge and a point within the edge's v-span are
    tested (the points sorted by v, each edge's span found by bisection).
    """

    def __init__(self, pts: np.ndarray, loops_idx: list[np.ndarray]):
        a = np.concatenate([pts[lp] for lp in loops_idx])
        b = np.concatenate([pts[np.roll(lp, -1)] for lp in loops_idx])
        keep = a[:, 1] != b[:, 1]  # a horizontal edge is never crossed
        self.a, self.b = a[keep], b[keep]
        self.low = np.minimum(self.a[:, 1], self.b[:, 1])
        self.high = np.maximum(self.a[:, 1], self.b[:, 1])

    def contains(self, q: np.ndarray) -> np.ndarray:
        q = np.asarray(q, dtype=float).reshape(-1, 2)
        order = np.argsort(q[:, 1], kind="stable")
        qy = q[order, 1]
        # edge e straddles the ray of point p when low_e <= p_v < high_e
        lo = np.searchsorted(qy, self.low, side="left")
        counts = np.searchsorted(qy, self.high, side="left") - lo
        edge = np.repeat(np.arange(len(counts)), counts)
        starts = np.cumsum(counts) - counts
        point = order[lo[edge] + np.arange(len(edge)) - starts[edge]]
        a, b = self.a[edge], self.b[edge]
        py = q[point, 1]
        x_cross = a[:, 0] + (py - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
        crossings = np.bincount(point[q[point, 0] < x_cross], minlength=len(q))
        return crossings % 2 == 1


# ---------------------------------------------------------------------------
# one face


class _FaceRemesher:
    """Delaunay refinement of one face in its scaled (u, v) plane."""

    def __init__(self, mesh: _Mesh, face: _Face, tolerances: Tolerances, max_edge: float | None):
        self.mesh = mesh
        self.face = face
        self.deflection = tolerances.mesh_deflection
        self.max_edge = max_edge
        self.target = TARGET_ANGLE_DEG
        self.loops = _boundary_loops(face.tris)  # local node ids
        su, sv = face.scale
        if face.kind != "plane":
            # across the generators the chord error allows about 2 sqrt(2 r d); with an edge
            # budget, stretch no further than the budget along them needs
            across = 2.0 * np.sqrt(2.0 * su * self.deflection)
            stretch = CURVED_STRETCH if max_edge is None else float(np.clip(max_edge / across, 1.0, CURVED_STRETCH))
            sv = sv / stretch
        self.qscale = (su, sv)
        self.q = face.uv * np.array([su, sv])  # scaled parameters of OCCT's nodes
        ends = np.array([(face.gid[a], face.gid[lp[(i + 1) % len(lp)]])
                         for lp in self.loops for i, a in enumerate(lp)])
        v = mesh.v[ends.reshape(-1)].reshape(-1, 2, 3)
        self.edges = mesh.register_edges(ends)  # the B-rep boundary as OCCT meshed it
        # segments are not split below this: keeps shell-splitting at acute corners finite
        self.min_split = 0.05 * float(np.linalg.norm(v[:, 1] - v[:, 0], axis=1).min())
        self.interior = np.empty((0, 2))
        self.key = None
        self.refining = False
        self._boundary = None
        t = self.q[face.tris]
        signed = ((t[:, 1, 0] - t[:, 0, 0]) * (t[:, 2, 1] - t[:, 0, 1])
                  - (t[:, 1, 1] - t[:, 0, 1]) * (t[:, 2, 0] - t[:, 0, 0]))
        #: +1 if the outward winding is counter-clockwise in (u, v), -1 if clockwise (mirrored faces)
        self.winding = 1.0 if signed.sum() > 0 else -1.0

    # -- boundary ----------------------------------------------------------

    def boundary(self):
        """(global ids, scaled 2-D points, segments (m, 2) as indices, loops as index lists)."""
        key = self.boundary_key()
        if self._boundary is not None and self._boundary[0] == key:
            return self._boundary[1]
        g = self.face.gid
        ids, ts, first, second, segs, loops_idx = [], [], [], [], [], []
        start = 0
        for lp in self.loops:
            chains = [self.mesh.expand(int(g[a]), int(g[b])) for a, b in zip(lp, lp[1:] + lp[:1])]
            counts = [len(cid) - 1 for cid, _ in chains]
            ids += [cid[:-1] for cid, _ in chains]
            ts += [ct[:-1] for _, ct in chains]
            first.append(np.repeat(lp, counts))
            second.append(np.repeat(lp[1:] + lp[:1], counts))
            idx = np.arange(start, start + sum(counts))
            loops_idx.append(idx)
            segs.append(np.column_stack([idx, np.roll(idx, -1)]))
            start += len(idx)
        gid = np.concatenate(ids)
        t = np.concatenate(ts)[:, None]
        qa, qb = self.q[np.concatenate(first)], self.q[np.concatenate(second)]
        out = gid, qa + t * (qb - qa), np.concatenate(segs).astype(np.int64), loops_idx
        self._boundary = (key, out)
        return out

    def _stamp(self) -> None:
        """Remember the boundary this face was triangulated with."""
        self.key = self.boundary_key()

    def boundary_key(self) -> int:
        """How often the face's boundary edges have been split: it changes exactly when the boundary does."""
        return int(self.mesh.splits_of_edge[self.edges].sum())

    def split_segments(self, gid, segs, which) -> bool:
        """Split the chosen boundary segments (for every face, at chord midpoints); whether any was."""
        which = np.asarray(which, dtype=np.int64)
        if len(which) == 0:
            return False
        a, b = gid[segs[which, 0]], gid[segs[which, 1]]
        d = self.mesh.v[a] - self.mesh.v[b]
        long_enough = np.einsum("ij,ij->i", d, d) > 4 * self.min_split * self.min_split
        for u, w in zip(a[long_enough].tolist(), b[long_enough].tolist()):
            self.mesh.split(u, w)
        return bool(long_enough.any())

    def condition_boundary(self) -> None:
        """Split segments that are too long or have another boundary vertex in their diametral circle."""
        from scipy.spatial import cKDTree

        for _ in range(200):
            gid, p, segs, _ = self.boundary()
            a, b = p[segs[:, 0]], p[segs[:, 1]]
            mid, half = 0.5 * (a + b), 0.5 * np.linalg.norm(b - a, axis=1)
            # the end points lie on the diametral circle, so an encroaching vertex is
            # among the three nearest to the midpoint
            d, idx = cKDTree(p).query(mid, k=min(3, len(p)))
            other = (idx != segs[:, [0]]) & (idx != segs[:, [1]])
            bad = (other & (d < half[:, None] * (1 - 1e-9))).any(axis=1)
            if self.max_edge is not None:
                v = self.mesh.v[gid]
                bad |= np.linalg.norm(v[segs[:, 1]] - v[segs[:, 0]], axis=1) > self.max_edge
            if not bad.any() or not self.split_segments(gid, segs, np.nonzero(bad)[0]):
                return

    # -- surface -------------------------------------------------------------

    def chord_error(self, tri: np.ndarray) -> np.ndarray:
        """Largest distance (mm) of flat triangles (k, 3, 2 scaled params) from the surface (estimate)."""
        if self.face.kind == "plane":
            return np.zeros(len(tri))
        su, sv = self.qscale
        u = tri[:, :, 0] / su
        v = tri[:, :, 1] / sv
        du = u.max(axis=1) - u.min(axis=1)
        r = np.abs(self.face.params["r0"] + self.face.params["slope"] * v).max(axis=1)
        return r * (1.0 - np.cos(np.minimum(du, np.pi) / 2.0))

    def to3d(self, q: np.ndarray) -> np.ndarray:
        su, sv = self.qscale
        value = self.face.adaptor.Value
        return np.array([value(x, y).Coord() for x, y in zip((q[:, 0] / su).tolist(), (q[:, 1] / sv).tolist())],
                        dtype=float).reshape(-1, 3)

    # -- refinement ------------------------------------------------------------

    def _delaunay(self, bp, loops_idx, interior):
        from scipy.spatial import Delaunay

        dom = _Domain(bp, loops_idx)
        pts = np.vstack([bp, interior])
        # four far corners keep the boundary off the convex hull, where Qhull may skip
        # collinear points (a cylinder's boundary circles are straight lines in (u, v))
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        c, r = 0.5 * (lo + hi), (hi - lo).max() + 1.0
        far = c + r * np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
        simp = Delaunay(np.vstack([pts, far])).simplices
        simp = simp[(simp < len(pts)).all(axis=1)]
        simp = simp[dom.contains(pts[simp].mean(axis=1))]
        return dom, pts, simp

    def keep_occt(self):
        """A curved face's OCCT triangles cut at the split points, if they are good enough, else None."""
        if self.face.kind == "plane" or self.refining:
            return None
        tris = _apply_splits(self.mesh, self.face.global_tris())
        p = self.mesh.v[tris]
        if triangle_angles(p).min() < CURVED_KEEP_DEG:
            return None
        if self.max_edge is not None and np.linalg.norm(p - np.roll(p, 1, axis=1), axis=2).max() > self.max_edge:
            return None
        return tris

    def triangulate(self):
        """Refine; (global triangles (k, 3), True), or (None, False) when a segment went missing."""
        from scipy.spatial import cKDTree

        kept = self.keep_occt()
        if kept is not None:
            self._stamp()
            return kept, True
        self.refining = True  # once refined, always refined (its boundary may have been split)
        for _ in range(MAX_ROUNDS):
            self.condition_boundary()
            gid, bp, segs, loops_idx = self.boundary()
            dom, pts, simp = self._delaunay(bp, loops_idx, self.interior)
            tri = pts[simp]
            ang = triangle_angles(tri).min(axis=1)
            bad = (ang < self.target) | (self.chord_error(tri) > self.deflection)
            if self.max_edge is not None:  # in true lengths, not in the stretched plane
                true = tri * (np.array(self.face.scale) / np.array(self.qscale))
                bad |= np.linalg.norm(true - np.roll(true, 1, axis=1), axis=2).max(axis=1) > self.max_edge
            if not bad.any():
                break
            cc, rad = _circumcentres(tri[bad])
            order = np.argsort(ang[bad])
            cc, rad = cc[order], rad[order]
            finite = np.isfinite(cc).all(axis=1)
            cc, rad = cc[finite], rad[finite]
            if len(cc) == 0:
                break
            a, b = bp[segs[:, 0]], bp[segs[:, 1]]
            mid, half = 0.5 * (a + b), 0.5 * np.linalg.norm(b - a, axis=1)
            # encroachment on the nearest few segments (the final pass checks all of them)
            k = min(6, len(segs))
            dd, ii = cKDTree(mid).query(cc, k=k)
            dd, ii = dd.reshape(len(cc), k), ii.reshape(len(cc), k)
            enc = dd < half[ii]
            split = self.split_segments(gid, segs, np.unique(ii[enc]))
            cand, crad = cc[~enc.any(axis=1)], rad[~enc.any(axis=1)]
            if len(cand):
                keep = dom.contains(cand)
                cand, crad = cand[keep], crad[keep]
            chosen = _spread_out(cand, crad, pts) if len(cand) else cand
            if len(chosen):
                self.interior = np.vstack([self.interior, chosen])
            if not split and not len(chosen):
                break
        self.condition_boundary()
        gid, bp, segs, loops_idx = self.boundary()
        interior = self.interior
        if len(interior):  # a later boundary split may have put a point inside a diametral circle
            a, b = bp[segs[:, 0]], bp[segs[:, 1]]
            mid, half = 0.5 * (a + b), 0.5 * np.linalg.norm(b - a, axis=1)
            interior = interior[~_in_diametral_circles(interior, mid, half * (1 + 1e-9))]
        _, pts, simp = self._delaunay(bp, loops_idx, interior)
        q = pts[simp]
        cross = ((q[:, 1, 0] - q[:, 0, 0]) * (q[:, 2, 1] - q[:, 0, 1])
                 - (q[:, 1, 1] - q[:, 0, 1]) * (q[:, 2, 0] - q[:, 0, 0]))
        # wind as OCCT's outward triangles are wound in (u, v)
        simp = np.where(((cross < 0) == (self.winding > 0))[:, None], simp[:, [0, 2, 1]], simp)
        if not _free_edges_are(simp, segs):
            return None, False
        new = self.mesh.add_vertices(self.to3d(interior))
        self._stamp()
        return np.concatenate([gid, new])[simp], True


def _in_diametral_circles(points: np.ndarray, centres: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """Which ``points`` (n, 2) lie strictly inside at least one circle (``centres`` (m, 2), ``radii`` (m,)).

    The pairs to test come from a k-d tree (a dense n x m table of a large face would take gigabytes).
    """
    from scipy.spatial import cKDTree

    near = cKDTree(points).query_ball_point(centres, radii * (1 + 1e-12) + 1e-300)
    seg = np.repeat(np.arange(len(centres)), [len(n) for n in near])
    pt = np.fromiter((i for n in near for i in n), dtype=np.int64, count=len(seg))
    inside = np.linalg.norm(points[pt] - centres[seg], axis=1) < radii[seg]
    out = np.zeros(len(points), dtype=bool)
    out[pt[inside]] = True
    return out


def _spread_out(cand: np.ndarray, crad: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """The candidate points (in order) kept for insertion: none nearer than a quarter of its circumradius
    ``crad`` to a point of ``pts``, none nearer than half its circumradius to a candidate kept before it.

    Greedy in order; each candidate tests only the earlier ones a k-d tree finds within its
    radius (the work grows with the candidates, not with their square).
    """
    from scipy.spatial import cKDTree

    dmin, _ = cKDTree(pts).query(cand)
    ok = dmin >= 0.25 * crad
    cand, crad = cand[ok], crad[ok]
    if len(cand) == 0:
        return cand
    near = cKDTree(cand).query_ball_point(cand, 0.5 * crad * (1 + 1e-12) + 1e-300)
    # the pairs (i, j), j < i, of a candidate and an earlier one nearer than half its circumradius ...
    i = np.repeat(np.arange(len(cand)), [len(n) for n in near])
    j = np.fromiter((k for n in near for k in n), dtype=np.int64, count=len(i))
    i, j = i[j < i], j[j < i]
    close = np.linalg.norm(cand[j] - cand[i], axis=1) < 0.5 * crad[i]
    i, j = i[close], j[close]
    # ... and, in order, each candidate with such pairs is kept when none of its earlier ones was
    kept = np.ones(len(cand), dtype=bool)
    if len(i):
        order = np.lexsort((j, i))
        i, j = i[order], j[order]
        first, last = np.searchsorted(i, np.arange(len(cand))), np.searchsorted(i, np.arange(len(cand)), side="right")
        for k in np.unique(i).tolist():
            kept[k] = not kept[j[first[k]:last[k]]].any()
    return cand[kept]


def _free_edges_are(simp: np.ndarray, segs: np.ndarray) -> bool:
    """Whether the triangles' free edges are exactly the boundary segments, in their direction."""
    directed = np.concatenate([simp[:, [0, 1]], simp[:, [1, 2]], simp[:, [2, 0]]]).astype(np.int64)
    n = int(max(directed.max(initial=0), segs.max(initial=0))) + 1
    code = directed[:, 0] * n + directed[:, 1]
    if len(np.unique(code)) != len(code):
        return False
    free = np.sort(code[~np.isin(directed[:, 1] * n + directed[:, 0], code)])
    return np.array_equal(free, np.unique(segs[:, 0].astype(np.int64) * n + segs[:, 1]))


# ---------------------------------------------------------------------------
# faces that keep OCCT's triangles


def _ear_clip(poly: list[int], v: list[np.ndarray]) -> list[tuple[int, int, int]]:
    """Triangles of a convex polygon (a triangle with extra points on its edges), best-angle ear first."""
    poly = list(poly)
    out = []

    def area2(a, b, c):
        return float(np.linalg.norm(np.cross(v[b] - v[a], v[c] - v[a])))

    scale = max(float(np.linalg.norm(v[poly[i]] - v[poly[i - 1]])) for i in range(len(poly)))
    eps = 1e-12 * scale * scale

    def corners(p):
        return sum(area2(p[i - 1], p[i], p[(i + 1) % len(p)]) > eps for i in range(len(p)))

    while len(poly) > 3:
        best = None
        for i in range(len(poly)):
            a, b, c = poly[i - 1], poly[i], poly[(i + 1) % len(poly)]
            if area2(a, b, c) <= eps or corners(poly[:i] + poly[i + 1:]) < 3:
                continue
            q = triangle_angles(np.array([[v[a], v[b], v[c]]])).min()
            if best is None or q > best[0]:
                best = (q, i)
        if best is None:
            raise RuntimeError("cannot cut a split triangle into triangles")
        i = best[1]
        out.append((poly[i - 1], poly[i], poly[(i + 1) % len(poly)]))
        poly.pop(i)
    out.append(tuple(poly))
    return out


def _apply_splits(mesh: _Mesh, tris: np.ndarray) -> np.ndarray:
    """Global triangles cut at the split points of their edges."""
    out = []
    split = mesh.splits
    for a, b, c in tris.tolist():
        if _key(a, b) not in split and _key(b, c) not in split and _key(c, a) not in split:
            out.append((a, b, c))
            continue
        poly = (mesh.expand(a, b)[0][:-1].tolist() + mesh.expand(b, c)[0][:-1].tolist()
                + mesh.expand(c, a)[0][:-1].tolist())
        out.extend(_ear_clip(poly, mesh.v))
    return np.array(out, dtype=np.int64).reshape(-1, 3)


# ---------------------------------------------------------------------------
# public


@dataclass(frozen=True)
class RemeshStats:
    """What the mesher did to one solid."""

    faces: int
    refined: int  # faces re-triangulated by Delaunay refinement
    kept: int  # faces that kept OCCT's triangles (good enough, another surface type, or recovery failed)


def dem_mesh(solid, tolerances: Tolerances = DEFAULT_TOLERANCES, max_edge: float | None = None,
             return_stats: bool = False):
    """A DEM-quality ``trimesh.Trimesh`` (mm) of one CadQuery solid.

    ``tolerances.mesh_deflection`` bounds the distance to the exact surface (as for
    :func:`opener_cad.mesh.occt.tessellate`); ``max_edge`` (mm, or None for no limit)
    bounds every triangle edge. See the module text for the method and
    :func:`opener_cad.mesh.quality.mesh_quality` for the checks.
    """
    from ..errors import ParameterError

    if max_edge is not None and not (max_edge > 0):
        raise ParameterError("max_edge", f"{max_edge} mm", "must be a length above 0 mm")
    try:
        result, stats = _remesh(solid, tolerances, max_edge)
    except (ValueError, RuntimeError, ArithmeticError):
        # last resort, never expected: OCCT's own mesh (mesh_quality will say what is wrong with it)
        from .occt import tessellate

        result = tessellate(solid, tolerances)
        stats = RemeshStats(len(solid.Faces()), 0, len(solid.Faces()))
    return (result, stats) if return_stats else result


def mesh_arrays(mesh) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (n, 3) mm, faces (k, 3)) of a mesh of :func:`dem_mesh`, as plain arrays (what a
    helper process sends back; :func:`mesh_from_arrays` makes the mesh again)."""
    return np.array(mesh.vertices, dtype=np.float64), np.array(mesh.faces, dtype=np.int64)


def mesh_from_arrays(vertices: np.ndarray, faces: np.ndarray):
    """The ``trimesh.Trimesh`` of ``vertices`` and ``faces`` as they are (not merged, not checked)."""
    import trimesh

    return trimesh.Trimesh(vertices=vertices, faces=faces, process=False, validate=False)


def _remesh(solid, tolerances: Tolerances, max_edge: float | None):
    vertices, faces = occt_faces(solid, tolerances)
    mesh = _Mesh(vertices)
    work = []
    for face in faces:
        if face.kind == "other":
            continue
        try:
            work.append(_FaceRemesher(mesh, face, tolerances, max_edge))
        except ValueError:  # boundary touches itself: keep OCCT's triangles
            continue
    for fr in work:
        if fr.face.kind == "plane":
            fr.condition_boundary()
    results: dict[int, np.ndarray | None] = {}
    # a face's boundary can be split again by a neighbour refined after it: redo until stable
    for _ in range(8):
        changed = False
        for i, fr in enumerate(work):
            if i in results and fr.key == fr.boundary_key():
                continue
            try:
                tris, ok = fr.triangulate()
            except (ValueError, RuntimeError, ArithmeticError):  # Qhull on a degenerate face, and the like
                tris, ok = None, False
            results[i] = tris if ok else None
            if not ok:
                fr._stamp()
            changed = True
        if not changed:
            break
    done = {id(fr.face): results[i] for i, fr in enumerate(work) if results.get(i) is not None}
    refined = sum(1 for i, fr in enumerate(work) if fr.refining and results.get(i) is not None)
    out = []
    for face in faces:
        tris = done.get(id(face))
        out.append(tris if tris is not None else _apply_splits(mesh, face.global_tris()))
    tris = np.vstack(out)
    verts = mesh.v
    used = np.unique(tris)
    remap = np.full(len(verts), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    result = mesh_from_arrays(verts[used], remap[tris])
    if not (result.is_watertight and result.is_winding_consistent):
        raise RuntimeError("the re-triangulated faces do not close")
    return result, RemeshStats(len(faces), refined, len(faces) - refined)
