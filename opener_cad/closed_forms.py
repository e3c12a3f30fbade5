"""Closed forms of the seed-baffle clearance and of the furrow widths, for one design or arrays of designs
(numpy only; every function broadcasts).

The frame is :func:`opener_cad.frame.frame_arrays`, the layout's numbers are those of
:mod:`opener_cad.layout`; docs/space.md derives each form here. In short:

* **Seed-baffle clearance** (docs/frame.md, "The free gap"). A point of the plane of symmetry at
  signed distance s from the hinge line (through m along u; s > 0 on the disks' side) lies
  s sin(phi/2) from each inner-face plane; the baffle's face y = +T/2 is nearer the left disk by
  (T/2) cos(phi/2). So the face point above the plate point at s lies

      d(s) = s sin(phi/2) - (T/2) cos(phi/2)

  from the left inner-face plane. d is linear in the plate point, so its minimum over the baffle is
  at a corner of the outline (the *corner form*). The disk solid lies wholly beyond its inner-face
  plane, so every point of the gap is at least d from it, with equality where the foot of the
  perpendicular falls on the inner face (between the bore and the rim): there, and where the value
  is not negative, the corner form is the exact (OCCT) clearance (``method == CORNER``). Elsewhere
  the exact value is found another closed way where it can be (``RIM``: the baffle lies wholly on
  the gap's side of the inner-face plane, so the nearest point of the disk is the foot of a baffle
  corner on the face, or a point of the rim circle or of the bore's edge; the distance from the
  baffle to each circle is minimised along the circle), the baffle is known to reach into the disk
  (``INTERFERENCE``: a corner lies past the inner face over the disk's material; the value is an
  upper bound of the exact, negative, clearance), or it is left undetermined (``UNKNOWN``).
* **Furrow width at a height z0**, for the disks: each disk solid is the union of two convex
  bodies of revolution, the plate (hull of its outline circles) and the hub (a cylinder); the
  largest y of a convex body's slice at z0 is, by duality, min over lambda of its support
  function in the direction (0, 1, -lambda) plus lambda z0. For a hull of circles the support
  function is max_i [c_i . d + r_i |d - (d.n) n|]; its minimum over lambda lies at a stationary
  point of one term or where two terms cross, each a root of a quadratic, so the exact width is
  the least of the support function's values at those (at most 12) roots.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .design_arrays import DesignArrays
from .frame import FrameArrays, frame_arrays, plate_circles
from .layout import (axle_length, fits_under_flange, flange_bottom_z, seed_baffle_corners, seed_outlet_z,
                     soil_baffle_bottom_z)

#: ``SeedBaffleClearance.method`` codes.
CORNER, RIM, INTERFERENCE, UNKNOWN = 0, 1, 2, 3
METHOD_NAMES = ("corner", "rim", "interference", "unknown")

#: Slack of the "foot on the inner face" test (mm).
FOOT_SLACK_MM = 1e-9


def hub_circles(da: DesignArrays) -> tuple[tuple, ...]:
    """(radius, axial offset) of the hub cylinder's two end circles."""
    rh = da.hub_diameter / 2
    return ((rh, da.disk_thickness), (rh, da.disk_thickness + da.hub_length))


# ----------------------------------------------------------------------------
# layout

@dataclass(frozen=True)
class SeedBaffleOutline:
    """The seed baffle's (x, z) outline (layout.seed_baffle_corners, in its order), mm."""

    x: tuple  # 4 arrays
    z: tuple
    half_thickness: np.ndarray
    flange_bottom_z: np.ndarray
    outlet_z: np.ndarray


def seed_baffle_outline(da: DesignArrays, f: FrameArrays) -> SeedBaffleOutline:
    flange = flange_bottom_z(da, f.top_z)
    corners = seed_baffle_corners(da, f.axle[0], flange)
    return SeedBaffleOutline(tuple(x for x, _ in corners), tuple(z for _, z in corners),
                             da.seed_baffle_thickness / 2, flange, seed_outlet_z(da))


def buildable(da: DesignArrays, f: FrameArrays | None = None) -> np.ndarray:
    """Per design: Design() and opener_layout() both accept it (the same definitions)."""
    f = f or frame_arrays(da)
    with np.errstate(invalid="ignore"):
        outlet_fits, soil_fits = fits_under_flange(da, f.top_z, f.m[2])
        return da.in_allowed_ranges() & da.relations_hold() & outlet_fits & soil_fits


# ----------------------------------------------------------------------------
# the seed-baffle clearance

def hinge_distance(f: FrameArrays, x, z):
    """Signed distance (mm) of points (x, z) of the plane y = 0 from the hinge line, + on the disks' side."""
    return -f.sin_beta * (x - f.m[0]) + f.cos_beta * (z - f.m[2])


def corner_form(f: FrameArrays, s, half_thickness):
    """s sin(phi/2) - (T/2) cos(phi/2): the distance of the baffle's face point above hinge distance s
    from the left inner-face plane (module docstring)."""
    return s * f.sin_half - half_thickness * f.cos_half


def foot_on_inner_face(da, f: FrameArrays, point) -> np.ndarray:
    """Whether the point (x, y, z) of the left inner-face plane lies on the inner face (bore to rim)."""
    r = np.sqrt(sum((p - c) ** 2 for p, c in zip(point, f.centre)))
    return (r >= da.bore_diameter / 2 - FOOT_SLACK_MM) & (r <= da.disk_diameter / 2 + FOOT_SLACK_MM)


@dataclass(frozen=True)
class SeedBaffleClearance:
    """The seed-baffle-to-disk clearance of many designs (mm).

    ``lower`` <= exact clearance <= ``upper`` always; they are equal (and equal ``value``) where
    the exact value is known (CORNER, RIM). For INTERFERENCE, ``upper`` is negative and ``lower``
    is -inf; for UNKNOWN both are bounds, ``value`` is NaN.
    """

    corner_form: np.ndarray  # min over the corners of s sin(phi/2) - (T/2) cos(phi/2)
    value: np.ndarray  # the exact clearance where known, else NaN
    lower: np.ndarray
    upper: np.ndarray
    method: np.ndarray  # int8 codes CORNER, RIM, INTERFERENCE, UNKNOWN
    hinge_distance: np.ndarray  # s of the minimising corner
    corner: tuple  # (x, y, z) of the minimising corner, on the face y = +T/2
    foot: tuple  # its foot on the left inner-face plane

    @property
    def corner_form_holds(self) -> np.ndarray:
        """Per design: the corner form is the exact clearance."""
        return self.method == CORNER

    @property
    def exact_known(self) -> np.ndarray:
        return (self.method == CORNER) | (self.method == RIM)


def seed_baffle_clearance(da: DesignArrays, f: FrameArrays | None = None,
                          outline: SeedBaffleOutline | None = None, refine: bool = True) -> SeedBaffleClearance:
    """The clearance of every design (module docstring); ``refine`` False skips the search along the
    circles (those designs are then UNKNOWN with trivial bounds), which is what the speed benchmark
    times for the closed form alone."""
    f = f or frame_arrays(da)
    outline = outline or seed_baffle_outline(da, f)
    s = [hinge_distance(f, x, z) for x, z in zip(outline.x, outline.z)]
    vals = [corner_form(f, si, outline.half_thickness) for si in s]
    best = vals[0]
    idx = np.zeros(np.shape(best), dtype=np.int8)
    for i in (1, 2, 3):
        better = vals[i] < best
        best = np.where(better, vals[i], best)
        idx = np.where(better, np.int8(i), idx)
    corner = (np.choose(idx, outline.x), np.broadcast_to(outline.half_thickness, idx.shape),
              np.choose(idx, outline.z))
    foot = tuple(c + best * n for c, n in zip(corner, f.normal))
    holds = foot_on_inner_face(da, f, foot) & (best >= 0)
    method = np.where(holds, np.int8(CORNER), np.int8(UNKNOWN))
    out = SeedBaffleClearance(corner_form=best, value=np.where(holds, best, np.nan),
                              lower=np.where(holds, best, -np.inf), upper=np.where(holds, best, np.inf),
                              method=method, hinge_distance=np.choose(idx, s), corner=corner, foot=foot)
    if refine and not holds.all():
        out = _resolve_others(da, f, outline, out)
    return out


def _resolve_others(da, f, outline, res: SeedBaffleClearance) -> SeedBaffleClearance:
    """RIM, INTERFERENCE or bounds for the designs where the corner form does not hold.

    Upper bounds are distances to points of the disk: the feet of the prism's corners that lie on
    the inner face, and the nearest points of the rim circle and the bore's edge. The lower bound
    is the gap between the prism and the convex hull of the plate along the direction joining the
    best upper bound's two points (a separating plane); where the whole prism lies on the gap's
    side of the inner-face plane the best upper bound is exact (docs/space.md)."""
    shape = res.method.shape
    todo = np.nonzero((res.method != CORNER).reshape(-1))[0]
    flat = lambda a: np.broadcast_to(a, shape).reshape(-1)[todo]  # noqa: E731
    R = flat(da.disk_diameter / 2)
    rb = flat(da.bore_diameter / 2)
    e, t, w = flat(da.disk_edge_thickness), flat(da.disk_thickness), flat(da.disk_bevel_width)
    n = np.stack([flat(c) for c in f.normal], axis=-1)
    c = np.stack([flat(v) for v in f.centre], axis=-1)
    half = flat(outline.half_thickness)
    qx = np.stack([flat(x) for x in outline.x], axis=-1)  # (k, 4)
    qz = np.stack([flat(z) for z in outline.z], axis=-1)
    # the 8 corners of the prism and their signed distance from the inner-face plane (+: gap side)
    corners = np.concatenate([np.stack([qx, np.broadcast_to(sy * half[:, None], qx.shape), qz], axis=-1)
                              for sy in (1.0, -1.0)], axis=1)  # (k, 8, 3)

    def plane_and_radius(points):
        rel = points - c[:, None, :]
        delta = -(rel @ n[..., None])[..., 0]
        radial = rel + delta[..., None] * n[:, None, :]
        return delta, np.linalg.norm(radial, axis=-1)

    def local_thickness(rho):  # of the plate at radius rho: flat to R - w, then the bevel to the land e
        return np.where(rho <= (R - w)[:, None], t[:, None],
                        e[:, None] + (t - e)[:, None] * (R[:, None] - rho) / np.maximum(w[:, None], 1e-300))

    delta, rho = plane_and_radius(corners)
    over_face = (rho >= rb[:, None]) & (rho <= R[:, None])
    gap_side = (delta >= 0).all(axis=1)
    # interference: a point of the prism inside the plate. Walk each face corner (y = +T/2) towards
    # y = 0 to where it is eps inside the inner face (eps: half the thinnest part of the plate).
    eps = np.minimum(e, t) / 2
    top = corners[:, :4]
    dy = np.clip((-eps[:, None] - delta[:, :4]) / n[:, None, 1], 0.0, 2 * half[:, None])
    walked = top - dy[..., None] * np.array([0.0, 1.0, 0.0])
    dw, rw = plane_and_radius(walked)
    inside = (dw <= 0) & (-dw <= local_thickness(rw)) & (rw >= rb[:, None]) & (rw <= R[:, None])
    hit = ~gap_side & inside.any(axis=1)
    into_tube = over_face & (delta < 0)
    k = len(todo)
    # interference: the exact clearance is minus a depth, at most the deepest corner over the face
    upper = np.where(hit, np.minimum(np.where(into_tube, delta, np.inf).min(axis=1), 0.0), np.inf)
    lower = np.full(k, -np.inf)
    # the others: upper bounds from the corner feet on the face, the rim circle and the bore's edge
    g = np.nonzero(~hit)[0]
    if len(g):
        face_d = np.where(over_face[g] & (delta[g] >= 0), delta[g], np.inf)
        kf = np.argmin(face_d, axis=1)
        ar = np.arange(len(g))
        best_face = face_d[ar, kf]
        p_face = corners[g][ar, kf]
        q_face = p_face + best_face[:, None] * n[g]
        rim, p_rim, q_rim = _prism_circle_distance(qx[g], qz[g], half[g], c[g], n[g], R[g])
        bore, p_bore, q_bore = _prism_circle_distance(qx[g], qz[g], half[g], c[g], n[g], rb[g])
        cand = np.stack([best_face, rim, bore], axis=1)
        which = np.argmin(cand, axis=1)
        up = cand[ar, which]
        P = np.stack([p_face, p_rim, p_bore], axis=1)[ar, which]
        Q = np.stack([q_face, q_rim, q_bore], axis=1)[ar, which]
        # lower bound: the gap between the prism and the plate's convex hull across the plane normal
        # to P - Q (a separating plane when P, Q are the nearest points)
        d = P - Q
        norm = np.linalg.norm(d, axis=1)
        d = np.where(norm[:, None] > 1e-12, d / np.maximum(norm, 1e-300)[:, None], -n[g])
        hB = (corners[g] @ d[..., None])[..., 0].min(axis=1)
        dn = np.sum(d * n[g], axis=1)
        perp = np.sqrt(np.maximum(1 - dn * dn, 0.0))
        hK = None
        for r_i, a_i in ((R[g], 0.0), (R[g], e[g]), (R[g] - w[g], t[g])):
            hi = np.sum((c[g] + np.asarray(a_i)[..., None] * n[g]) * d, axis=1) + r_i * perp
            hK = hi if hK is None else np.maximum(hK, hi)
        upper[g] = up
        # where the projections overlap (hB < hK) the prism may reach into the plate: no lower bound
        lower[g] = np.where(gap_side[g], up, np.where(hB >= hK, np.minimum(hB - hK, up), -np.inf))
    method = np.where(gap_side, np.int8(RIM), np.where(hit, np.int8(INTERFERENCE), np.int8(UNKNOWN)))
    lo, up = lower, upper
    val = np.where(gap_side, upper, np.nan)

    def put(full, part):
        out = np.array(np.broadcast_to(full, shape), dtype=full.dtype).reshape(-1)
        out[todo] = part
        return out.reshape(shape)

    return dataclasses.replace(res, value=put(res.value, val), lower=put(res.lower, lo), upper=put(res.upper, up),
                               method=put(res.method, method))


def _prism_circle_distance(qx, qz, half, c, n, r, samples: int = 360, iterations: int = 45):
    """(distance, point on the prism, point on the circle) from the prism {(x, z) in the quad
    (qx, qz), |y| <= half} to the circle of radius ``r`` about ``c`` in the plane with unit normal
    ``n``; shapes (k, 4), (k,), (k, 3), (k,) -> (k,), (k, 3), (k, 3).

    The distance from a point of the circle to the prism is closed form (clamp y; the nearest point
    of a convex quad in the (x, z) plane); it is minimised along the circle by sampling, then by
    golden-section search in the bracket of the best sample."""
    e1 = np.stack([np.zeros_like(n[:, 0]), n[:, 2], -n[:, 1]], axis=-1)
    e1 /= np.linalg.norm(e1, axis=-1, keepdims=True)
    e2 = np.cross(n, e1)

    def point(psi):  # (k, m) -> (k, m, 3)
        return (c[:, None, :] + r[:, None, None] * (np.cos(psi)[..., None] * e1[:, None, :]
                                                     + np.sin(psi)[..., None] * e2[:, None, :]))

    def nearest(q):  # nearest points of the prism to q (k, m, 3)
        y = np.clip(q[..., 1], -half[:, None], half[:, None])
        x, z = _quad_nearest(q[..., 0], q[..., 2], qx, qz)
        return np.stack([x, y, z], axis=-1)

    def dist(psi):
        q = point(psi)
        return np.linalg.norm(q - nearest(q), axis=-1)

    k = len(r)
    psi = np.broadcast_to(np.linspace(0, 2 * np.pi, samples, endpoint=False), (k, samples))
    i = np.argmin(dist(psi), axis=1)
    step = 2 * np.pi / samples
    lo = psi[np.arange(k), i] - step
    hi = lo + 2 * step
    g = (np.sqrt(5) - 1) / 2
    for _ in range(iterations):  # both interior points each round: simple, and cheap on a subset
        a, b = hi - g * (hi - lo), lo + g * (hi - lo)
        left = dist(a[:, None])[:, 0] < dist(b[:, None])[:, 0]
        hi = np.where(left, b, hi)
        lo = np.where(left, lo, a)
    best = ((lo + hi) / 2)[:, None]
    q = point(best)[:, 0]
    p = nearest(point(best))[:, 0]
    return np.linalg.norm(q - p, axis=1), p, q


def _quad_nearest(x, z, qx, qz):
    """Nearest points (x, z) of the convex quads (k, 4) to points (k, m); the point itself inside."""
    k = qx.shape[0]
    ax, az = qx[:, None, :], qz[:, None, :]
    bx, bz = np.roll(ax, -1, axis=-1), np.roll(az, -1, axis=-1)
    px, pz = x[..., None], z[..., None]
    ex, ez = bx - ax, bz - az
    L2 = np.maximum(ex * ex + ez * ez, 1e-300)
    tt = np.clip(((px - ax) * ex + (pz - az) * ez) / L2, 0.0, 1.0)
    nx_, nz_ = ax + tt * ex, az + tt * ez
    d2 = (px - nx_) ** 2 + (pz - nz_) ** 2
    j = np.argmin(d2, axis=-1)[..., None]
    ex_x = np.take_along_axis(nx_, j, axis=-1)[..., 0]
    ex_z = np.take_along_axis(nz_, j, axis=-1)[..., 0]
    cross = ex * (pz - az) - ez * (px - ax)
    area = np.sum(qx * np.roll(qz, -1, axis=-1) - np.roll(qx, -1, axis=-1) * qz, axis=-1).reshape(k, 1, 1)
    inside = np.all(cross * np.sign(area) >= 0, axis=-1)
    return np.where(inside, x, ex_x), np.where(inside, z, ex_z)


# ----------------------------------------------------------------------------
# furrow widths

def hull_slice_max_y(cy, cz, ny, nz, circles, z0):
    """Largest y of the slice z = z0 of the convex hull of coaxial circles, mm (-inf: no slice).

    ``circles``: ((r_i, a_i), ...), circle i of radius r_i about (cy, cz) + a_i n in the plane
    normal to n (n = (nx, ny, nz), unit; the x-components do not enter). See the module docstring.
    """
    k = 1.0 - nz * nz
    tilt = np.sqrt(np.maximum(k, 0.0))
    cyi = [cy + a * ny for _, a in circles]
    czi = [cz + a * nz for _, a in circles]
    ri = [r for r, _ in circles]
    lo = hi = None
    for r, z in zip(ri, czi):
        lo = z - r * tilt if lo is None else np.minimum(lo, z - r * tilt)
        hi = z + r * tilt if hi is None else np.maximum(hi, z + r * tilt)
    q0, q1 = 1.0 - ny * ny, ny * nz  # q(lam) = q0 + 2 q1 lam + k lam^2 = |d - (d.n) n|^2
    roots = []
    for r, z in zip(ri, czi):  # stationary points: B S + r (q1 + k lam) = 0, B = -(z - z0)
        B2 = (z - z0) ** 2
        roots += _quadratic_roots(k * (B2 - r * r * k), 2 * q1 * (B2 - r * r * k), B2 * q0 - r * r * q1 * q1)
    m = len(circles)
    for i in range(m):  # crossings: dA + dB lam + dr S = 0
        for j in range(i + 1, m):
            dA, dB, dr = cyi[i] - cyi[j], -(czi[i] - czi[j]), ri[i] - ri[j]
            dr2 = dr * dr
            roots += _quadratic_roots(dr2 * k - dB * dB, 2 * (dr2 * q1 - dA * dB), dr2 * q0 - dA * dA)
    best = None
    for lam in roots:
        S = np.sqrt(np.maximum(q0 + 2 * q1 * lam + k * lam * lam, 0.0))
        F = None
        for r, y, z in zip(ri, cyi, czi):
            fi = y - lam * (z - z0) + r * S
            F = fi if F is None else np.maximum(F, fi)
        best = F if best is None else np.minimum(best, F)
    return np.where((z0 >= lo) & (z0 <= hi), best, -np.inf)


def _quadratic_roots(a2, a1, a0):
    """Both roots of a2 x^2 + a1 x + a0 (real part where complex; 0 where undefined): candidates only,
    so a spurious value costs nothing but an evaluation."""
    disc = np.sqrt(np.maximum(a1 * a1 - 4 * a2 * a0, 0.0))
    q = -0.5 * (a1 + np.where(a1 >= 0, disc, -disc))
    with np.errstate(divide="ignore", invalid="ignore"):
        r1 = q / a2
        r2 = a0 / q
    return [np.where(np.isfinite(r1), r1, 0.0), np.where(np.isfinite(r2), r2, 0.0)]


@dataclass(frozen=True)
class FurrowWidth:
    width: np.ndarray  # mm, outer face to outer face at z0, all parts
    holds: np.ndarray  # per design: the width is exact (no axle end and no cut soil baffle reaches z0)


def furrow_width(da: DesignArrays, f: FrameArrays, z0) -> FurrowWidth:
    """Width at height ``z0`` (mm, broadcast) of all parts' slice: disks (plate and hub, exact),
    plus the plates in the plane of symmetry (seed baffle, bracket, soil baffle: their half
    thicknesses where they reach z0). ``holds`` is False where an axle end or the soil baffle
    (whose rim cut-outs are not modelled) could set the width."""
    cy, cz = f.centre[1], f.centre[2]
    ny, nz = f.normal[1], f.normal[2]
    y = np.maximum(hull_slice_max_y(cy, cz, ny, nz, plate_circles(da), z0),
                   hull_slice_max_y(cy, cz, ny, nz, hub_circles(da), z0))
    outline = seed_baffle_outline(da, f)
    seed = np.where((outline.outlet_z <= z0) & (outline.flange_bottom_z >= z0), outline.half_thickness, -np.inf)
    bracket_low = f.axle[2] - da.bracket_boss_diameter / 2
    bracket = np.where(bracket_low <= z0, da.bracket_thickness / 2, -np.inf)
    y = np.maximum(y, np.maximum(seed, bracket))
    soil_low = soil_baffle_bottom_z(da, f.m[2])
    soil_unsure = (soil_low <= z0) & (da.soil_baffle_thickness / 2 > y)
    # the axle runs from the axle point along n, past the hub (layout.axle_length); its lowest point
    tilt = np.sqrt(np.maximum(1 - nz * nz, 0.0))
    ax_len = axle_length(da, f.centre, f.axle)
    axle_low = np.minimum(f.axle[2], f.axle[2] + ax_len * nz) - da.axle_diameter / 2 * tilt
    holds = ~soil_unsure & (axle_low > z0)
    return FurrowWidth(width=2 * np.maximum(y, 0.0), holds=holds)


def surface_width(da: DesignArrays, f: FrameArrays) -> FurrowWidth:
    """Width at the soil surface z = 0 (the measure furrow.surface_width)."""
    return furrow_width(da, f, 0.0)


def bottom_width(da: DesignArrays, f: FrameArrays, step: float = 1.0) -> FurrowWidth:
    """Width one profile step above the bottom, z = -h + step (the measure furrow.bottom_width)."""
    return furrow_width(da, f, -da.depth + step)
