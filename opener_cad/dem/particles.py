"""Particle sets of a soil bed (SI): LIGGGHTS text dumps read, data files written as text, the surface probed.

A particle set is a dict of equal-length arrays ``id, x, y, z, radius, vx, vy, vz`` (m, m/s).
The decks dump them with ``write_dump all custom FILE id x y z radius vx vy vz``
(:data:`DUMP_COLUMNS`); a bed is handed to the next deck as a ``read_data`` file
(:func:`data_text`, atom style granular).

**The surface probe** (:func:`probe_heights`): the height of the bed at a point (x, y) is where
a sphere of the particles' radius, lowered vertically at (x, y), first touches a particle: the
height of the probe's lowest point then. It is what a round-tipped depth gauge of a particle's
size reads; it is defined everywhere on a bed of spheres and smooth across them. Both the trimmed
bed's surface (mean probe height = 0) and the furrow depths (docs/dem.md) are measured with it.
"""

from __future__ import annotations

import numpy as np

DUMP_COLUMNS = ("id", "x", "y", "z", "radius", "vx", "vy", "vz")


def read_dump_text(text: str) -> dict:
    """A particle set from the text of a LIGGGHTS custom dump (one snapshot)."""
    lines = text.splitlines()
    i = next(k for k, line in enumerate(lines) if line.startswith("ITEM: ATOMS"))
    cols = lines[i].split()[2:]
    n = int(lines[lines.index("ITEM: NUMBER OF ATOMS") + 1])
    rows = lines[i + 1:i + 1 + n]
    data = np.array([r.split() for r in rows], dtype=float).reshape(n, len(cols))
    out = {c: data[:, j] for j, c in enumerate(cols)}
    if "id" in out:
        out["id"] = out["id"].astype(np.int64)
    return out


def dump_text(p: dict, step: int = 0) -> str:
    """A particle set as a LIGGGHTS custom dump (the columns of :data:`DUMP_COLUMNS`), readable by
    :func:`read_dump_text` and by ParaView's LIGGGHTS reader."""
    n = count(p)
    head = ["ITEM: TIMESTEP", str(step), "ITEM: NUMBER OF ATOMS", str(n), "ITEM: BOX BOUNDS ff ff ff"]
    for c in ("x", "y", "z"):
        lo, hi = (float(p[c].min()), float(p[c].max())) if n else (0.0, 0.0)
        head.append(f"{lo:.9g} {hi:.9g}")
    head.append("ITEM: ATOMS " + " ".join(DUMP_COLUMNS))
    ids = p["id"] if "id" in p else np.arange(1, n + 1)
    rows = [f"{int(ids[i])} " + " ".join(f"{p[c][i]:.9g}" for c in DUMP_COLUMNS[1:]) for i in range(n)]
    return "\n".join(head + rows) + "\n"


def count(p: dict) -> int:
    return int(len(p["x"]))


def select(p: dict, keep: np.ndarray) -> dict:
    return {k: v[keep] for k, v in p.items()}


def data_text(p: dict, box: tuple, density: float, title: str = "soil bed (opener-cad)") -> str:
    """A LIGGGHTS ``read_data`` file (atom style granular: id type diameter density x y z) of the
    particles, all of type 1, numbered 1..n in the order of their ids, in the simulation ``box``
    (x0, x1, y0, y1, z0, z1), m."""
    x0, x1, y0, y1, z0, z1 = box
    order = np.argsort(p["id"], kind="stable") if "id" in p else np.arange(count(p))
    head = [f"LIGGGHTS data file: {title}", "", f"{count(p)} atoms", "2 atom types", "",
            f"{x0:.9g} {x1:.9g} xlo xhi", f"{y0:.9g} {y1:.9g} ylo yhi", f"{z0:.9g} {z1:.9g} zlo zhi", "",
            "Atoms", ""]
    rows = [f"{k} 1 {2 * p['radius'][i]:.9g} {density:g} {p['x'][i]:.9g} {p['y'][i]:.9g} {p['z'][i]:.9g}"
            for k, i in enumerate(order, start=1)]
    return "\n".join(head + rows) + "\n"


def probe_pairs(p: dict, xs: np.ndarray, ys: np.ndarray, probe_r: float):
    """For the grid xs x ys (m): (number of points, point index, particle index, probe height) of every
    (point, particle) pair where the lowered probe can touch the particle, the probe's lowest point's
    height at touch (m)."""
    from scipy.spatial import cKDTree

    gx, gy = np.meshgrid(np.asarray(xs, float), np.asarray(ys, float), indexing="ij")
    pts = np.column_stack([gx.ravel(), gy.ravel()])
    rr = p["radius"] + probe_r
    if count(p) == 0:
        return len(pts), np.zeros(0, int), np.zeros(0, int), np.zeros(0)
    tree = cKDTree(np.column_stack([p["x"], p["y"]]))
    lists = tree.query_ball_point(pts, float(rr.max()))
    gi = np.repeat(np.arange(len(pts)), [len(ix) for ix in lists])
    pj = np.concatenate([np.asarray(ix, dtype=int) for ix in lists]) if len(gi) else np.zeros(0, int)
    rho2 = (p["x"][pj] - pts[gi, 0]) ** 2 + (p["y"][pj] - pts[gi, 1]) ** 2
    ok = rho2 < rr[pj] ** 2
    gi, pj, rho2 = gi[ok], pj[ok], rho2[ok]
    h = p["z"][pj] + np.sqrt(rr[pj] ** 2 - rho2) - probe_r
    return len(pts), gi, pj, h


def probe_heights(p: dict, xs, ys, probe_r: float) -> np.ndarray:
    """Probe heights (len(xs), len(ys)) m on the grid xs x ys; NaN where the probe touches nothing."""
    xs, ys = np.atleast_1d(xs), np.atleast_1d(ys)
    n, gi, _, h = probe_pairs(p, xs, ys, probe_r)
    top = np.full(n, -np.inf)
    np.maximum.at(top, gi, h)
    top[~np.isfinite(top)] = np.nan
    return top.reshape(len(xs), len(ys))


def trim_to_surface(p: dict, length: float, width: float, target: float = 0.0, grid: float = 0.005,
                    edge: float = 0.02, iterations: int = 40) -> tuple[dict, dict]:
    """(trimmed set, figures): every sphere whose centre lies above a cut height z_c is deleted, z_c found
    by bisection so that the mean probe height over a ``grid`` (m) inside the bin (``edge`` from the
    walls) is ``target``. Figures: cut_m, surface_mean_mm, surface_sd_mm, removed."""
    r = float(np.median(p["radius"]))
    xs = np.arange(edge, length - edge + 1e-12, grid)
    ys = np.arange(-width / 2 + edge, width / 2 - edge + 1e-12, grid)
    n, gi, pj, h = probe_pairs(p, xs, ys, r)
    zc = p["z"][pj]

    def surface(cut: float) -> np.ndarray:
        m = zc <= cut
        top = np.full(n, -np.inf)
        np.maximum.at(top, gi[m], h[m])
        return top[np.isfinite(top)]

    lo, hi = target - 4 * r, target + 2 * r
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        top = surface(mid)
        if len(top) and float(np.mean(top)) > target:
            hi = mid
        else:
            lo = mid
    cut = 0.5 * (lo + hi)
    top = surface(cut)
    keep = p["z"] <= cut
    return select(p, keep), {"cut_m": cut, "surface_mean_mm": float(np.mean(top) * 1e3),
                             "surface_sd_mm": float(np.std(top) * 1e3), "removed": int((~keep).sum())}


def overlaps(p: dict) -> dict:
    """Contact statistics: overlap delta / R (mean, 99th percentile, max, %), coordination number."""
    from scipy.spatial import cKDTree

    pos = np.column_stack([p["x"], p["y"], p["z"]])
    r = p["radius"]
    if count(p) < 2:
        return {"contacts": 0}
    pairs = cKDTree(pos).query_pairs(2 * float(r.max()), output_type="ndarray")
    if len(pairs) == 0:
        return {"contacts": 0}
    delta = r[pairs[:, 0]] + r[pairs[:, 1]] - np.linalg.norm(pos[pairs[:, 0]] - pos[pairs[:, 1]], axis=1)
    c = delta > 0
    rel = delta[c] / r[pairs[c, 0]]
    if not c.any():
        return {"contacts": 0}
    return {"contacts": int(c.sum()), "coordination": float(2 * c.sum() / count(p)),
            "overlap_mean_pct": float(100 * rel.mean()), "overlap_p99_pct": float(100 * np.percentile(rel, 99)),
            "overlap_max_pct": float(100 * rel.max())}
