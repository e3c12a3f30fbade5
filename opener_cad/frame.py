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


def disk_outline_circles(design: Design) -> tuple[DiskCircle, ...]:
    R, t = design.radius, design.disk_thickness
    if design.disk_bevel_width <= 0:
        return (DiskCircle(R, 0.0), DiskCircle(R, t))
    return (DiskCircle(R, 0.0), DiskCircle(R, design.disk_edge_thickness),
            DiskCircle(R - design.disk_bevel_width, t))


def opener_frame(design: Design) -> OpenerFrame:
    """The closed-form frame of ``design`` (docs/frame.md, construction steps 1-4)."""
    R = design.radius
    th = np.radians(design.disk_angle) / 2
    b = np.radians(design.convergence_angle)
    u = np.array([np.cos(b), 0.0, np.sin(b)])
    # step 1-3 with O at the origin: m and the rotation that keeps the body on +y
    m0 = R * np.array([np.sin(b), 0.0, -np.cos(b)])
    rot = rotation_about_axis(u, -th)
    centre0 = m0 + rot @ (-m0)
    n = rot @ np.array([0.0, 1.0, 0.0])
    # local axes of the flat disk before turning: x' = +x (forward), z' = +y (outward), y' = z' x x' = -z
    local_to_world = rot @ np.column_stack([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])
    # step 4: lowest point of the solid at z = -h, centres at x = 0
    sin_tilt = np.sqrt(max(1.0 - n[2] ** 2, 0.0))
    lowest_rel = min(c.a * n[2] - c.r * sin_tilt for c in disk_outline_circles(design))
    shift = np.array([-centre0[0], 0.0, -design.depth - (centre0[2] + lowest_rel)])
    centre = centre0 + shift
    m = m0 + shift
    top_rel = max(c.a * n[2] + c.r * sin_tilt for c in disk_outline_circles(design))
    # both axes (the lines through the centres along the normals) cross y = 0 at one point
    axle_point = centre - (centre[1] / n[1]) * n
    return OpenerFrame(
        design=design, m=m, hinge_direction=u,
        centre_left=centre, centre_right=centre @ MIRROR_Y,
        normal_left=n, normal_right=n @ MIRROR_Y,
        rotation_left=local_to_world, axle_point=axle_point,
        lowest_z=float(centre[2] + lowest_rel), top_z=float(centre[2] + top_rel),
    )
