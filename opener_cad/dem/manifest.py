"""``manifest.json``: what a DEM engine needs to set the simulation up from a build folder.

It states the units of every file, the frame, the soil bin of the paper and where
the opener starts in it, the forward speed, the paper's Table 1, and per part its
file, role, rigid group, mass, centre of mass, inertia tensors, mesh verdict and
motion. Pure: :func:`build_manifest` returns a dict; :mod:`opener_cad.pipeline`
has it written with the OBJ (and, on request, STEP) files of the parts.

Motion, as docs/frame.md ("Motion") states it: every part translates at the forward speed
along +x; each disk also turns about its own axle, the line through the centre of
its inner face along its normal, the axis of the revolved disk solid. The
axis direction is signed so that a positive angular velocity, by the right-hand
rule, is the sense in which the disk turns when it rolls forward without slip
(its lowest point moves backwards relative to its centre); ``angular_velocity_rad_s``
is v / R for that rolling. The real disks turn freely on their bearings, driven
by the soil (``"rotation": "free"``); an engine without a free-rotation model
imposes the rolling speed (the LIGGGHTS deck does).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..materials import FORWARD_SPEED_M_S, SOIL_BIN_MM, STEEL_DENSITY_KG_M3, TABLE_1, table_1_youngs_moduli

if TYPE_CHECKING:
    from ..build import BuildResult

SCHEMA = "opener-cad/dem-manifest/1"
MANIFEST_FILE = "manifest.json"
#: Gap (mm) between the opener's parts below the soil surface and the bin's end wall behind / the soil ahead.
START_CLEARANCE_MM = 20.0

ROLES = {
    "disk_left": ("disk", "disk_left"),
    "disk_right": ("disk", "disk_right"),
    "bracket": ("shank carrying the stub axles and the mounting flange", "opener_frame"),
    "seed_baffle": ("seed guide between the disks", "opener_frame"),
    "soil_baffle": ("soil guard ahead of the disks", "opener_frame"),
}

FRAME = {
    "x": "direction of travel",
    "y": "to the left of the opener, seen from behind",
    "z": "up",
    "origin": "x = 0 through the inner-face centres of the disks, y = 0 the plane of symmetry, "
              "z = 0 the undisturbed soil surface",
    "soil_surface_z_mm": 0.0,
    "handedness": "right-handed",
}

ROTATION_SIGN = ("axis_direction is a unit vector; a positive angular velocity turns the disk about it by the "
                 "right-hand rule, and that is the sense in which the disk turns when rolling forward without slip")

MOTION_ORDER = ("apply the translation first and the disk rotation second, about the axis through axis_point_mm "
                "carried along by the translation (in LIGGGHTS: fix move/mesh linear before fix move/mesh rotate; "
                "in EDEM: a linear translation and a rotational kinematic on the same geometry, the rotation's "
                "axis moving with the translation)")


def materials_section() -> dict:
    table = {k: {"value": v, "unit": u, "description": d} for k, (v, u, d) in TABLE_1.items()}
    e = table_1_youngs_moduli()
    return {
        "source": "the paper's Table 1 (DEM parameters of saline-alkali soil and steel)",
        "table_1": table,
        "derived": {
            "steel_youngs_modulus_pa": e["steel"],
            "soil_youngs_modulus_pa": e["soil"],
            "formula": "E = 2 G (1 + nu)",
        },
        "parts_material": "steel",
        "parts_density_kg_m3": STEEL_DENSITY_KG_M3,
    }


def disk_axis(frame, side: str) -> tuple[np.ndarray, np.ndarray]:
    """(axis point (3,) mm, signed unit axis direction (3,)) of one disk's axle."""
    centre = np.asarray(frame.centre_left if side == "left" else frame.centre_right, dtype=float)
    n = np.asarray(frame.normal_left if side == "left" else frame.normal_right, dtype=float)
    n = n / np.linalg.norm(n)
    # the lowest point of the rim moves backwards (-x) when the disk rolls forward
    low = centre.copy()
    low[2] -= frame.radius
    r = low - centre
    r -= (r @ n) * n
    if np.cross(n, r)[0] > 0:
        n = -n
    return centre, n


def soil_bin_section(design, meshes: dict) -> dict:
    """The paper's bin (mm) in the opener frame at the start: the opener stands in it, soil ahead of it."""
    length, width, depth = SOIL_BIN_MM
    below = [m.vertices[m.vertices[:, 2] <= 0.0] for m in meshes.values()]
    below = np.vstack([b for b in below if len(b)]) if any(len(b) for b in below) else np.zeros((1, 3))
    front, rear = float(below[:, 0].max()), float(below[:, 0].min())
    x0 = rear - START_CLEARANCE_MM
    fill0 = front + START_CLEARANCE_MM
    return {
        "size_mm": [length, width, depth],
        "source": "the paper's soil bin, length (x) x width (y) x depth (z)",
        "x_range_mm": [x0, x0 + length],
        "y_range_mm": [-width / 2, width / 2],
        "z_range_mm": [-depth, 0.0],
        "soil_x_range_mm": [fill0, x0 + length],
        "opener_start": (f"the files give the opener's position at t = 0: it stands at the start of the bin, in an "
                         f"empty trench; its parts below the soil surface reach from x = {rear:.1f} mm to "
                         f"{front:.1f} mm; the bin begins {START_CLEARANCE_MM:g} mm behind them and the soil "
                         f"{START_CLEARANCE_MM:g} mm ahead of them (soil_x_range_mm)"),
        "opener_start_offset_mm": [0.0, 0.0, 0.0],
        "opener_below_surface_x_range_mm": [rear, front],
    }


def build_manifest(result: BuildResult, files: dict) -> dict:
    """The manifest of a :class:`~opener_cad.build.BuildResult`. ``files``: {part: {format: file name}}."""
    design, units = result.design, result.units
    frame = result.parts.layout.frame
    v = FORWARD_SPEED_M_S
    parts = []
    for name in result.parts:
        mp = result.mass[name]
        role, group = ROLES[name]
        entry = {
            "name": name,
            "file": files[name]["stl"],
            "files": files[name],
            "units": units,
            "role": role,
            "rigid_group": group,
            "material": "steel",
            "volume_mm3": mp.volume_mm3,
            "mass_kg": mp.mass_kg,
            "centre_of_mass_mm": mp.centre_of_mass_mm.tolist(),
            "inertia_about_centre_of_mass_kg_m2": mp.inertia_com_kg_m2.tolist(),
            "triangles": int(len(result.meshes[name].faces)),
        }
        q = result.quality[name]  # the mesh as its binary STL stores it (float32)
        entry["mesh"] = {"triangles": q.triangles, "smallest_angle_deg": q.min_angle_deg,
                         "longest_edge_mm": q.max_edge_mm, "max_edge_neighbours": q.max_neighbours,
                         "watertight": q.watertight, "outward": q.outward, "valid": q.valid,
                         "liggghts_checks": "pass" if q.valid else "; ".join(q.problems)}
        motion = {"translation_velocity_m_s": [v, 0.0, 0.0]}
        if name.startswith("disk_"):
            point, axis = disk_axis(frame, name.split("_")[1])
            radius = frame.radius
            entry["inertia_about_axle_point_kg_m2"] = mp.inertia_about_point_kg_m2(point).tolist()
            entry["moment_of_inertia_about_axle_kg_m2"] = mp.moment_about_axis_kg_m2(point, axis)
            motion.update({
                "axis_point_mm": point.tolist(),
                "axis_direction": axis.tolist(),
                "rolling_radius_mm": radius,
                "angular_velocity_rad_s": v / (radius * 1e-3),
                "rotation": "free",
                "rotation_note": "turns freely on its bearing, driven by the soil; decks impose the rolling speed",
                "order": "translation, then rotation about the translated axis",
            })
        else:
            point = np.asarray(frame.axle_point, dtype=float)
            entry["inertia_about_axle_point_kg_m2"] = mp.inertia_about_point_kg_m2(point).tolist()
            entry["axle_point_mm"] = point.tolist()
            motion.update({"rotation": "none", "note": "rigidly fixed to the planter frame"})
        entry["motion"] = motion
        parts.append(entry)
    unit_of = {"stl": units, "obj": units, "step": "mm"}
    return {
        "schema": SCHEMA,
        "design": design.name,
        "units": {
            "files": {f: {fmt: unit_of[fmt] for fmt in names} for f, names in files.items()},
            "lengths_in_manifest": "mm (keys ending _mm)",
            "mass": "kg", "inertia": "kg m^2", "velocity": "m/s", "angular_velocity": "rad/s",
        },
        "frame": {**FRAME, "working_depth_mm": design.depth,
                  "lowest_point_z_mm": -design.depth},
        "forward_speed_m_s": v,
        "soil_bin": soil_bin_section(design, result.meshes),
        "rotation_sign_convention": ROTATION_SIGN,
        "motion_order": MOTION_ORDER,
        "inertia_note": ("tensors are full (products of inertia with their minus sign, I = integral rho (r.r E - r r^T) "
                         "dV), frame axes; 'about the axle point' is about the disk's axis point for a disk and "
                         "about the point where both disk axes cross y = 0 (frame.axle_point) for the other parts; "
                         "from OCCT's volume integrals times the steel density"),
        "materials": materials_section(),
        "parts": parts,
    }


def part_files(names, step_parts: bool = False) -> dict:
    """``{part: {format: file name}}`` of the mesh files (and, with ``step_parts``, the STEP files) of a build."""
    files = {}
    for name in names:
        files[name] = {"stl": f"{name}.stl", "obj": f"{name}.obj"}
        if step_parts:
            files[name]["step"] = f"{name}.step"
    return files
