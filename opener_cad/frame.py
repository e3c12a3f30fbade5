"""Closed-form geometry of the opener in the frame of docs/frame.md (numpy only).

Frame: +x travel, +y to the left seen from behind, +z up; z = 0 the soil
surface; y = 0 the plane of symmetry; x = 0 through the disk centres.
Millimetres and degrees in, millimetres out.

Construction (docs/frame.md, "The construction"): lay the left disk with its inner face in y = 0,
centre O, body on +y. The convergence point is m = O + R(sin b, 0, -cos b) and
the rim tangent there u = (cos b, 0, sin b). Turn the disk by phi/2 about the
line (m, u) so that its body stays on +y; mirror for the right disk; then move
both so that the lowest point of the disk *solids* lies at z = -h and the
inner-face centres lie at x = 0.

"Lowest point of the disks" is read as the lowest point of the solid disks,
bevel and thickness included (that is the point that sets the working depth);
the inner-face rim is higher than that by t*cos(beta)*sin(phi/2) at most.

The scalar functions accept numpy arrays and broadcast, so a sweep over many
designs is one call.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from .design import Design


# ----------------------------------------------------------------------------
# vectorised closed forms (D in mm, phi and beta in degrees)

def eq20_width(D, phi, beta):
    """Seed-furrow width b = D (1 - cos beta) sin(phi/2), the paper's eq. 20, in mm."""
    D, phi, beta = (np.asarray(v, dtype=float) for v in (D, phi, beta))
    return D * (1 - np.cos(np.radians(beta))) * np.sin(np.radians(phi) / 2)


def gap_at_distance(s, phi):
    """Free gap between the inner faces at distance s (mm) from the hinge line: 2 s sin(phi/2)."""
    return 2 * np.asarray(s, dtype=float) * np.sin(np.radians(np.asarray(phi, dtype=float)) / 2)


def centre_gap(D, phi):
    """Gap between the inner faces at the disk centres: D sin(phi/2), in mm."""
    return gap_at_distance(np.asarray(D, dtype=float) / 2, phi)


def plan_angle(phi, beta):
    """Angle (deg) by which each disk plane is turned towards the travel in plan view."""
    t = np.radians(np.asarray(phi, dtype=float)) / 2
    b = np.radians(np.asarray(beta, dtype=float))
    return np.degrees(np.arctan(np.sin(b) * np.tan(t)))


def lean_angle(phi, beta):
    """Angle (deg) by which each disk plane leans out at the top from the vertical."""
    t = np.radians(np.asarray(phi, dtype=float)) / 2
    b = np.radians(np.asarray(beta, dtype=float))
    return np.degrees(np.arcsin(np.cos(b) * np.sin(t)))


def left_normal(phi, beta):
    """Outward unit normal of the left disk (pointing from its inner face into its body, +y side).

    Shape ``broadcast(phi, beta).shape + (3,)``.
    """
    t = np.radians(np.asarray(phi, dtype=float)) / 2
    b = np.radians(np.asarray(beta, dtype=float))
    return np.stack(np.broadcast_arrays(np.sin(b) * np.sin(t), np.cos(t), -np.cos(b) * np.sin(t)), axis=-1)


def m_height_above_inner_rim_bottom(D, phi, beta):
    """Height of m above the lowest point of the inner-face rim, mm.

    R (sqrt(1 - cos^2 b sin^2 (phi/2)) - cos b cos(phi/2)); about R (1 - cos b).
    """
    R = np.asarray(D, dtype=float) / 2
    t = np.radians(np.asarray(phi, dtype=float)) / 2
    b = np.radians(np.asarray(beta, dtype=float))
    return R * (np.sqrt(1 - (np.cos(b) * np.sin(t)) ** 2) - np.cos(b) * np.cos(t))


def rotation_about_axis(axis, angle_rad) -> np.ndarray:
    """3x3 rotation matrix about the unit ``axis`` by ``angle_rad`` (right-hand rule)."""
    k = np.asarray(axis, dtype=float)
    k = k / np.linalg.norm(k)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle_rad) * K + (1 - np.cos(angle_rad)) * (K @ K)


MIRROR_Y = np.diag([1.0, -1.0, 1.0])


# ----------------------------------------------------------------------------
# the frame of one design

@dataclass(frozen=True)
class DiskCircle:
    """A circle of the disk solid's outline: radius ``r`` at axial offset ``a`` from the inner face (mm)."""

    r: float
    a: float


@dataclass(frozen=True)
class OpenerFrame:
    """Every closed-form point, direction and figure of one placed design (mm, unit vectors)."""

    design: Design
    m: np.ndarray  # convergence point (3,)
    hinge_direction: np.ndarray  # u, unit (3,), lies in y = 0
    centre_left: np.ndarray  # inner-face centre of the left disk (3,)
    centre_right: np.ndarray
    normal_left: np.ndarray  # outward unit normal (3,)
    normal_right: np.ndarray
    rotation_left: np.ndarray  # 3x3: disk-local axes -> world, for the left disk
    axle_point: np.ndarray  # where both disk axes cross the plane y = 0 (3,)
    lowest_z: float  # lowest point of the disk solids (= -h)
    top_z: float  # highest point of the disk solids

    # --- derived figures
    @property
    def radius(self) -> float:
        return self.design.radius

    @property
    def half_angle_rad(self) -> float:
        return np.radians(self.design.disk_angle) / 2

    @property
    def eq20_width(self) -> float:
        d = self.design
        return float(eq20_width(d.disk_diameter, d.disk_angle, d.convergence_angle))

    @property
    def centre_gap(self) -> float:
        """Gap between the inner faces at the centres, D sin(phi/2)."""
        return float(centre_gap(self.design.disk_diameter, self.design.disk_angle))

    @property
    def plan_angle(self) -> float:
        return float(plan_angle(self.design.disk_angle, self.design.convergence_angle))

    @property
    def lean_angle(self) -> float:
        return float(lean_angle(self.design.disk_angle, self.design.convergence_angle))

    @property
    def m_height_above_surface(self) -> float:
        return float(self.m[2])

    @property
    def m_height_above_bottom(self) -> float:
        return float(self.m[2] - self.lowest_z)

    @property
    def bottom_z(self) -> float:
        """The furrow bottom, z = -h."""
        return -self.design.depth

    def hinge_distance(self, points) -> np.ndarray:
        """Distance (mm) of each point (..., 3) from the hinge line through m along u."""
        p = np.asarray(points, dtype=float) - self.m
        along = p @ self.hinge_direction
        return np.sqrt(np.maximum(np.einsum("...i,...i->...", p, p) - along**2, 0.0))

    def gap_at(self, points) -> np.ndarray:
        """Free gap 2 s sin(phi/2) between the inner faces at points of an inner face, mm."""
        return 2 * self.hinge_distance(points) * np.sin(self.half_angle_rad)

    def disk_circles(self) -> tuple[DiskCircle, ...]:
        """The circles whose convex hull is the disk plate (hub and bore aside)."""
        return disk_outline_circles(self.design)

    def to_world_left(self, local) -> np.ndarray:
        """Disk-local points (..., 3) of the left disk -> world (mm)."""
        return np.asarray(local, dtype=float) @ self.rotation_left.T + self.centre_left

    def to_world_right(self, local) -> np.ndarray:
        """Disk-local points of the *left* disk, mirrored to the right disk, in world mm."""
        return self.to_world_left(local) @ MIRROR_Y

    def transform_left(self) -> np.ndarray:
        """4x4 homogeneous transform disk-local -> world for the left disk."""
        T = np.eye(4)
        T[:3, :3] = self.rotation_left
        T[:3, 3] = self.centre_left
        return T

    def rim_point(self, angle_from_m_deg: float, side: str = "left") -> np.ndarray:
        """The inner-face rim point at ``angle`` (deg) from m, measured at the centre towards the rear-bottom.

        angle = beta gives the rim point that would be lowest if phi were 0 (eq. 20's points).
        """
        b = np.radians(self.design.convergence_angle)
        a = b - np.radians(angle_from_m_deg)
        # in the disk-local frame: x' forward, y' down, z' outward normal (see _local_axes)
        R = self.radius
        local = np.array([R * np.sin(a), R * np.cos(a), 0.0])
        p = self.to_world_left(local)
        return p if side == "left" else p @ MIRROR_Y


def plate_circles(d) -> tuple[tuple, tuple, tuple]:
    """(radius, axial offset) of the circles whose convex hull is the disk plate: (R, 0), (R, e), (R - w, t).

    ``d`` is a :class:`Design` or arrays of designs (any object with the parameters as attributes).
    Without a bevel (w = 0) the middle circle lies on the rim cylinder between the other two, so the
    same three circles describe both cases.
    """
    R = d.disk_diameter / 2
    return ((R, 0.0), (R, d.disk_edge_thickness), (R - d.disk_bevel_width, d.disk_thickness))


def disk_outline_circles(design: Design) -> tuple[DiskCircle, ...]:
    """The circles of :func:`plate_circles`, without the middle one where there is no bevel."""
    circles = plate_circles(design)
    if design.disk_bevel_width <= 0:
        circles = (circles[0], circles[2])
    return tuple(DiskCircle(float(r), float(a)) for r, a in circles)


def disk_profile(d) -> list[tuple]:
    """Half-section of the disk and hub in the disk-local frame: (radius, axial offset) in mm, a closed polygon.

    Axial offset 0 is the inner face (flat out to the rim, radius R); the bevel is ground on the
    outer face, leaving a land of ``disk_edge_thickness`` at the rim; the hub stands ``hub_length``
    proud of the outer face; the bore runs through. Without a bevel the corners (R, e) and (R, t)
    lie on one line with (R, 0). ``d`` as for :func:`plate_circles`.
    """
    R, t = d.disk_diameter / 2, d.disk_thickness
    rb, rh = d.bore_diameter / 2, d.hub_diameter / 2
    top = t + d.hub_length
    return [(rb, 0.0), (R, 0.0), (R, d.disk_edge_thickness), (R - d.disk_bevel_width, t),
            (rh, t), (rh, top), (rb, top)]


@dataclass(frozen=True)
class FrameArrays:
    """The placed frame of one design or of arrays of designs; vectors as tuples (x, y, z) of arrays, mm."""

    normal: tuple  # outward unit normal of the left disk
    centre: tuple  # its inner-face centre
    m: tuple  # the convergence point (y = 0)
    axle: tuple  # where both disk axes cross y = 0
    lowest_z: np.ndarray  # lowest point of the disk solids (= -h)
    top_z: np.ndarray  # highest point of the disk solids
    sin_half: np.ndarray  # sin(phi/2)
    cos_half: np.ndarray
    sin_beta: np.ndarray
    cos_beta: np.ndarray


def frame_arrays(d) -> FrameArrays:
    """The frame of docs/frame.md, steps 1-4, in closed form for one design or arrays of designs.

    With t = phi/2, the left disk's outward normal is n = (sin b sin t, cos t, -cos b sin t) (the
    turn by t about the hinge (m, u) of ``e_y``); before the final move its inner-face centre is
    R((1 - cos t) sin b, sin t, -(1 - cos t) cos b) and m is R(sin b, 0, -cos b); the move puts the
    centres at x = 0 and the lowest point of the disk solid (the lowest of the circles of
    :func:`plate_circles`) at z = -h. Both axes cross y = 0 at the axle point.
    """
    R = d.disk_diameter / 2
    th = np.radians(d.disk_angle) / 2
    b = np.radians(d.convergence_angle)
    st, ct, sb, cb = np.sin(th), np.cos(th), np.sin(b), np.cos(b)
    nx, ny, nz = sb * st, ct, -cb * st
    tilt = np.sqrt(np.maximum(1.0 - nz * nz, 0.0))
    one_c = R * (1 - ct)
    c0x, c0y, c0z = one_c * sb, R * st, -one_c * cb
    circles = plate_circles(d)
    low = functools.reduce(np.minimum, [a * nz - r * tilt for r, a in circles])
    high = functools.reduce(np.maximum, [a * nz + r * tilt for r, a in circles])
    cz = -d.depth - low
    mx, mz = R * sb - c0x, -R * cb + (cz - c0z)
    k = c0y / ny
    zero = np.zeros_like(cz)
    return FrameArrays(normal=(nx, ny, nz), centre=(zero, c0y, cz), m=(mx, zero, mz),
                       axle=(-k * nx, zero, cz - k * nz), lowest_z=cz + low, top_z=cz + high,
                       sin_half=st, cos_half=ct, sin_beta=sb, cos_beta=cb)


def opener_frame(design: Design) -> OpenerFrame:
    """The closed-form frame of ``design`` (docs/frame.md, construction steps 1-4; :func:`frame_arrays`)."""
    f = frame_arrays(design)
    b = np.radians(design.convergence_angle)
    u = np.array([np.cos(b), 0.0, np.sin(b)])
    # the turn by phi/2 about the hinge (m, u) that keeps the body on +y; its image of e_y is f.normal.
    # Local axes of the flat disk before turning: x' = +x (forward), z' = +y (outward), y' = z' x x' = -z
    rot = rotation_about_axis(u, -np.radians(design.disk_angle) / 2)
    local_to_world = rot @ np.column_stack([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])
    vec = lambda v: np.array([float(c) for c in v])  # noqa: E731
    centre, n = vec(f.centre), vec(f.normal)
    return OpenerFrame(
        design=design, m=vec(f.m), hinge_direction=u,
        centre_left=centre, centre_right=centre @ MIRROR_Y,
        normal_left=n, normal_right=n @ MIRROR_Y,
        rotation_left=local_to_world, axle_point=vec(f.axle),
        lowest_z=float(f.lowest_z), top_z=float(f.top_z),
    )
