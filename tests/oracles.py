"""Independent computations of the geometry, written from geometry.md without the package's frame code.

Each function re-derives a figure by another route (Rodrigues' rotation written
out by hand, brute-force sampling, convex-hull linear programming), so that a
test comparing it with the package checks the package rather than itself.
"""

from __future__ import annotations

import math

import numpy as np


def construct_left_disk(D, phi_deg, beta_deg):
    """Centre, outward normal and convergence point of the left disk before the final move (step 1-3).

    O at the origin, inner face in y = 0, body on +y; turn by phi/2 about the tangent at m so
    the body stays on +y. Written with a quaternion-free axis-angle formula.
    """
    R = D / 2
    b = math.radians(beta_deg)
    half = math.radians(phi_deg) / 2
    m = np.array([R * math.sin(b), 0.0, -R * math.cos(b)])
    u = np.array([math.cos(b), 0.0, math.sin(b)])

    def turn(v, angle):  # rotate vector v about u by angle (right-hand rule)
        return (v * math.cos(angle) + np.cross(u, v) * math.sin(angle)
                + u * np.dot(u, v) * (1 - math.cos(angle)))

    # pick the sense that keeps the body (+y before turning) on +y: the centre must move to +y
    for angle in (half, -half):
        centre = m + turn(-m, angle)
        if centre[1] > 0:
            normal = turn(np.array([0.0, 1.0, 0.0]), angle)
            return centre, normal, m, u
    raise AssertionError("no sense keeps the body on +y")


def circle_points(centre, normal, radius, n=720):
    """n points of the circle of ``radius`` about ``centre`` in the plane with unit ``normal``."""
    normal = normal / np.linalg.norm(normal)
    a = np.cross(normal, [0.0, 0.0, 1.0])
    a /= np.linalg.norm(a)
    b = np.cross(normal, a)
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return centre + radius * (np.outer(np.cos(t), a) + np.outer(np.sin(t), b))


def disk_hull_points(design, centre, normal, n=720):
    """Points of the circles whose convex hull is the disk plate (inner rim, land, outer face rim)."""
    R, t = design.disk_diameter / 2, design.disk_thickness
    if design.disk_bevel_width > 0:
        circles = [(R, 0.0), (R, design.disk_edge_thickness), (R - design.disk_bevel_width, t)]
    else:
        circles = [(R, 0.0), (R, t)]
    return np.vstack([circle_points(centre + a * normal, normal, r, n) for r, a in circles])


def placed_left_disk(design, n=720):
    """(centre, normal, m, hull points) of the left disk placed so its lowest point is at z = -h, centre at x = 0.

    The lowest point is found by brute-force sampling of the hull circles.
    """
    c, nrm, m, _ = construct_left_disk(design.disk_diameter, design.disk_angle, design.convergence_angle)
    pts = disk_hull_points(design, c, nrm, n)
    shift = np.array([-c[0], 0.0, -design.depth - pts[:, 2].min()])
    return c + shift, nrm, m + shift, pts + shift


def max_y_of_hull_at_height(points, z0):
    """Largest y over the convex hull of ``points`` cut by the plane z = z0 (exact for the hull).

    The maximum of a linear function over (hull ∩ plane) is reached on an edge of
    the hull crossing the plane; every such edge joins two of the points, so the
    maximum over all straddling pairs of the interpolated y is exact.
    """
    below = points[points[:, 2] <= z0]
    above = points[points[:, 2] >= z0]
    if len(below) == 0 or len(above) == 0:
        return None
    zb, za = below[:, 2][:, None], above[:, 2][None, :]
    dz = za - zb
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(dz > 0, (z0 - zb) / dz, 0.0)
    y = below[:, 1][:, None] + s * (above[:, 1][None, :] - below[:, 1][:, None])
    return float(y.max())


def disk_volume(design):
    """Volume (mm^3) of one disk with hub, bore and bevel, by integrating its revolved section."""
    from scipy.integrate import quad

    R, t = design.disk_diameter / 2, design.disk_thickness
    rb, rh, L = design.bore_diameter / 2, design.hub_diameter / 2, design.hub_length
    w, e = design.disk_bevel_width, design.disk_edge_thickness

    def thickness(r):
        if w > 0 and r > R - w:
            return t - (t - e) * (r - (R - w)) / w
        return t

    plate, _ = quad(lambda r: 2 * np.pi * r * thickness(r), rb, R, points=[R - w] if w > 0 else None, limit=200)
    hub = np.pi * (rh**2 - rb**2) * L
    return plate + hub


def placed_exactly(design):
    """(centre, normal, m) of the left disk of :func:`construct_left_disk`, moved so that the lowest of its
    outline circles' lowest points is at z = -h and its centre at x = 0, exactly: a circle's lowest point
    is its centre plus r along the steepest way down in its plane (no sampling)."""
    c, n, m, _ = construct_left_disk(design.disk_diameter, design.disk_angle, design.convergence_angle)
    R, t, w = design.radius, design.disk_thickness, design.disk_bevel_width
    circles = [(R, 0.0), (R, design.disk_edge_thickness), (R - w, t)] if w > 0 else [(R, 0.0), (R, t)]
    down = np.array([0.0, 0.0, -1.0]) - n * (-n[2])
    down /= np.linalg.norm(down)
    low = min((c + a * n + r * down)[2] for r, a in circles)
    shift = np.array([-c[0], 0.0, -design.depth - low])
    return c + shift, n, m + shift


def seed_baffle_oracle(design, outline=None) -> dict:
    """The seed baffle's clearance to the left disk's inner-face plane by direct construction.

    Each corner of the plate's face y = +t/2 is measured straight to the plane of the disk placed by
    :func:`placed_exactly`, (c - P) . n; at the nearest one the perpendicular's foot and its distance r
    from the centre say whether it falls on the face (bore radius <= r <= R). Returns value, corner,
    foot, r, s (the plate point's distance from the hinge line, + on the disks' side) and valid.
    """
    c, n, m = placed_exactly(design)
    b = np.radians(design.convergence_angle)
    u = np.array([np.cos(b), 0.0, np.sin(b)])
    half = design.seed_baffle_thickness / 2
    if outline is None:
        from opener_cad.layout import opener_layout  # the outline's corners are the layout's to give

        outline = opener_layout(design).seed_baffle_outline
    best = None
    for x, z in outline:
        p = np.array([x, half, z])
        d = float((c - p) @ n)  # distance from the inner-face plane, positive in the gap
        if best is None or d < best["value"]:
            foot = p + d * n
            r = float(np.linalg.norm(foot - c))
            q = np.array([x, 0.0, z]) - m
            off = q - (q @ u) * u  # perpendicular from the hinge line
            side = np.sign(off @ ((c - m) - ((c - m) @ u) * u))
            best = dict(value=d, corner=p, foot=foot, r=r, s=float(side * np.linalg.norm(off)),
                        valid=design.bore_diameter / 2 <= r <= design.radius)
    return best

