"""The pass deck (pure text): the opener drawn once through a consolidated bed, its forces recorded.

Frame: the bin of :mod:`opener_cad.dem.soilbin` (soil in x in [0, L], surface z = 0). The
build folder's mesh files hold the opener at t = 0 in the frame of docs/frame.md; the deck
shifts them along x (the ``move`` keyword of ``fix mesh/surface/stress``) so that the front of
the parts below the surface stands ``GAP_M`` behind the soil's start. Then:

1. the bed is read (a data file in the run folder) at full cohesion and relaxed ``RELAX_S``;
   its particles are dumped (``before.dump``: the undisturbed surface);
2. every part moves at the forward speed (``fix move/mesh linear``) and each disk turns about its
   carried axle at the rolling speed (``fix move/mesh rotate``, after the translation) until the
   front of the parts below the surface is ``END_MARGIN_M`` from the bin's far wall; per part the
   force, the torque about the mesh's reference point and that point, averaged over
   ``OUT_S``, go to ``forces.txt``;
3. the opener stops, the bed settles ``STOP_S`` and the particles are dumped (``after.dump``).

Only the triangles of the non-rotating parts (bracket, baffles) that lie wholly below
``KEEP_BELOW_MM`` are loaded: soil never rises that high, and a moving mesh costs time per
triangle. The disks are loaded whole (they turn).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .decks import TIMESTEP_CHECK, bin_walls, contact_lines, g, preamble, wall_models
from .soilbin import SoilBin
from .soilmodel import DemSoil

GAP_M = 0.01
END_MARGIN_M = 0.06
RELAX_S = 0.01
STOP_S = 0.03
OUT_S = 5e-4
KEEP_BELOW_MM = 150.0
SKIN_FRACTION = 0.5  # neighbour skin / d: cohesive soil moves fast near the disks
FORCES_FILE = "forces.txt"
BEFORE_DUMP = "before.dump"
AFTER_DUMP = "after.dump"
BED_FILE = "bed.data"


@dataclass(frozen=True)
class OpenerParts:
    """The parts of one build as the pass deck needs them (from manifest.json; lengths in mm, file frame)."""

    parts: tuple  # ({"name", "file", "scale", "motion"}, ...): file relative to the build folder
    below_x_mm: tuple  # (rear, front) of the parts below the surface
    below_half_width_mm: float  # largest |y| of the parts below the surface
    bounds_mm: tuple  # ((xmin, ymin, zmin), (xmax, ymax, zmax)) of all parts
    speed_m_s: float
    depth_mm: float  # working depth
    design: str


def opener_parts(manifest: dict, points_mm: dict) -> OpenerParts:
    """From a manifest and the corners of its meshes (:func:`opener_cad.dem.folder.part_points`)."""
    from ..units import FILE_UNITS

    parts = tuple({"name": p["name"], "file": p["file"], "scale": 1e-3 / FILE_UNITS[p["units"]],
                   "motion": p["motion"]} for p in manifest["parts"])
    pts = np.vstack(list(points_mm.values()))
    below = pts[pts[:, 2] <= 0]
    half = float(np.abs(below[:, 1]).max()) if len(below) else 0.0
    return OpenerParts(parts, tuple(float(v) for v in manifest["soil_bin"]["opener_below_surface_x_range_mm"]),
                       half, (tuple(pts.min(axis=0)), tuple(pts.max(axis=0))), float(manifest["forward_speed_m_s"]),
                       float(manifest["frame"]["working_depth_mm"]), str(manifest["design"]))


@dataclass(frozen=True)
class PassPlan:
    """The numbers of a pass (SI): where the opener starts, the steps of each stage, the box."""

    shift_m: float  # added to the files' x
    front0_m: float  # x of the front of the parts below the surface when the motion starts
    rear0_m: float
    travel_m: float
    dt: float
    relax_steps: int
    motion_steps: int
    stop_steps: int
    out_every: int
    box: tuple

    @property
    def motion_start_s(self) -> float:
        return self.relax_steps * self.dt

    @property
    def total_steps(self) -> int:
        return self.relax_steps + self.motion_steps + self.stop_steps


def plan_pass(b: SoilBin, op: OpenerParts, soil: DemSoil, steps: int | None = None) -> PassPlan:
    """The plan of a pass; ``steps`` caps the motion's steps (default: until the front is END_MARGIN_M from
    the far wall)."""
    mm = 1e-3
    length, width, depth = b.size_m
    rear_f, front_f = (v * mm for v in op.below_x_mm)
    shift = -GAP_M - front_f
    front0, rear0 = front_f + shift, rear_f + shift
    dt = soil.timestep()
    full = max(1, int(math.ceil(((length - END_MARGIN_M) - front0) / op.speed_m_s / dt)))
    motion = full if steps is None else min(int(steps), full)
    travel = motion * dt * op.speed_m_s
    (lx, ly, lz), (hx, hy, hz) = op.bounds_mm
    m = 0.03
    box = (min(lx * mm + shift, 0.0) - m, max(hx * mm + shift + travel, length) + m,
           min(ly * mm, -width / 2) - m, max(hy * mm, width / 2) + m,
           -depth - m, max(hz * mm, 0.0) + m + 0.3)
    return PassPlan(shift, front0, rear0, travel, dt, int(math.ceil(RELAX_S / dt)), motion,
                    int(math.ceil(STOP_S / dt)), max(1, int(round(OUT_S / dt))), box)


def _turns(part: dict) -> bool:
    return "axis_point_mm" in part["motion"]


def pass_deck(b: SoilBin, op: OpenerParts, soil: DemSoil, plan: PassPlan, mesh_dir: str, procs: str | None = None,
              thermo_every: int = 200, dump_every: int = 0) -> str:
    """The pass deck; meshes read from ``mesh_dir`` (relative to the run folder); ``dump_every`` > 0 adds VTK
    dumps of the particles (``post/particles_*.vtk``) and STL snapshots of the moving meshes
    (``post/opener_*.stl``) every that many steps, for ParaView."""
    d = soil.particle_diameter_m
    w = [f"# opener-cad pass deck: design '{op.design}', bin {b.text}, {d * 1e3:g} mm spheres; soil {soil.describe()}",
         f"# dt {plan.dt:g} s; relax {plan.relax_steps}, motion {plan.motion_steps}, stop {plan.stop_steps} steps"]
    w += preamble(procs)
    w += [f"read_data {BED_FILE}", f"neighbor {g(SKIN_FRACTION * d)} bin", "neigh_modify delay 0"]
    w += contact_lines(soil)
    w += [f"timestep {plan.dt:g}", "fix gravity all gravity 9.81 vector 0.0 0.0 -1.0"]
    w += bin_walls(soil, b, rear=False)
    # no rear wall at x = 0 (the opener enters there); a catch wall at the box's rear keeps spilled soil in it
    w.append(f"fix w_catch all wall/gran {wall_models(soil)} primitive type 2 xplane {g(plan.box[0] + 0.005)}")
    w.append("# the opener: one mesh per part, metres, shifted along x to stand behind the soil")
    # the region filters the triangles as the file holds them (before 'scale'): its height is in file units
    file_scale = op.parts[0]["scale"]
    w.append(f"region lowparts block INF INF INF INF INF {g(KEEP_BELOW_MM * 1e-3 / file_scale)} units box")
    names = [p["name"] for p in op.parts]
    for p in op.parts:
        filt = "" if _turns(p) else " region lowparts"
        w.append(f"fix {p['name']} all mesh/surface/stress file {mesh_dir}/{p['file']} type 2{filt} "
                 f"scale {p['scale']:g} move {g(plan.shift_m)} 0 0 stress on")
    w.append(f"fix opener all wall/gran {wall_models(soil)} mesh n_meshes {len(names)} meshes {' '.join(names)}")
    w += ["fix integrate all nve/sphere",
          f"fix dtcheck all check/timestep/gran {thermo_every} {TIMESTEP_CHECK:g} {TIMESTEP_CHECK:g}",
          "compute ke_all all ke", "thermo_style custom step atoms c_ke_all", f"thermo {thermo_every}",
          "thermo_modify lost ignore norm no"]
    w += [f"run {plan.relax_steps}", f"write_dump all custom {BEFORE_DUMP} id x y z radius vx vy vz"]
    w.append("# motion: the translation first, then each disk's rotation about its carried axle")
    for p in op.parts:
        vx, vy, vz = p["motion"]["translation_velocity_m_s"]
        w.append(f"fix mv_{p['name']} all move/mesh mesh {p['name']} linear {g(vx)} {g(vy)} {g(vz)}")
    for p in op.parts:
        if not _turns(p):
            continue
        mo = p["motion"]
        px, py, pz = (c * 1e-3 for c in mo["axis_point_mm"])
        ax, ay, az = mo["axis_direction"]
        w.append(f"fix rot_{p['name']} all move/mesh mesh {p['name']} rotate origin {g(px + plan.shift_m)} {g(py)} "
                 f"{g(pz)} axis {g(ax)} {g(ay)} {g(az)} period {g(2 * math.pi / mo['angular_velocity_rad_s'])}")
    w.append("variable t equal time")
    cols = " ".join(f"f_{n}[{i}]" for n in names for i in range(1, 10))
    k = plan.out_every
    w.append(f"fix forces all ave/time 1 {k} {k} v_t {cols} file {FORCES_FILE}")
    if dump_every:
        w.append(f"dump vtk all custom/vtk {dump_every} post/particles_*.vtk id type x y z vx vy vz radius")
        w.append(f"dump meshes all mesh/stl {dump_every} post/opener_*.stl {' '.join(names)}")
    w.append(f"run {plan.motion_steps}")
    w.append("# stop: the opener stands still, the bed settles, the particles are dumped")
    for p in op.parts:  # superposed movers are removed in the reverse order of their creation
        if _turns(p):
            w.append(f"unfix rot_{p['name']}")
    for p in op.parts:
        w.append(f"unfix mv_{p['name']}")
    w += [f"run {plan.stop_steps}", f"write_dump all custom {AFTER_DUMP} id x y z radius vx vy vz"]
    return "\n".join(w) + "\n"
