"""A runnable LIGGGHTS-PUBLIC 3.8 input deck for a build folder (pure text), and reading its results.

:func:`plan_deck` works out the numbers, :func:`deck_text` writes the deck and
:func:`deck_readme` the README beside it (both text; :func:`opener_cad.pipeline.write_liggghts_deck`
has them written into the deck folder). The deck, from ``manifest.json``:

- SI units; a soil bed of monodisperse spheres (atom type 1) on a simple cubic
  lattice in the paper's bin, optionally shrunk by ``scale``, with frictional
  primitive walls (type 2, steel) for the bottom, the sides and the ends; the
  opener stands in the bin behind the soil, as the manifest says;
- every part loaded with ``fix mesh/surface/stress`` (type 2), scaled from the
  file's units to metres, all of them one ``fix wall/gran``;
- Hertz contacts with tangential history and constant directional torque
  rolling friction (``cdt``), the paper's Table 1 where LIGGGHTS has the
  parameter: Young's modulus E = 2 G (1 + nu) from Table 1's shear modulus,
  Poisson's ratios, restitution, sliding and rolling friction. The paper's
  bonded-particle model (bond stiffness, critical stresses, bond radius) is not
  in LIGGGHTS-PUBLIC; the bed is cohesionless.
- a settling run, then the motion: every part ``fix move/mesh linear`` at the
  forward speed first, then each disk ``fix move/mesh rotate`` about its axle
  at the rolling speed (LIGGGHTS superposes movers in the order given, so the
  rotation's origin travels with the disk);
- the force (N), the torque about the mesh's moving reference point (N m) and
  that point (m) of each part every ``output_every`` steps into ``forces.txt``
  (LIGGGHTS' stress module: the force the particles exert on the mesh).

Nothing in the deck depends on the number of processes: ``mpirun -np N
liggghts -in in.opener`` runs it unchanged.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import numpy as np

from ..errors import ParameterError
from ..materials import TABLE_1, table_1_youngs_moduli
from ..units import FILE_UNITS

DECK_FILE = "in.opener"
README_FILE = "README.md"
FORCES_FILE = "forces.txt"
LOG_FILE = "log.liggghts"
#: Fraction of the Rayleigh time used as the time step (LIGGGHTS' check warns above DT_CHECK_FRACTION).
DT_FRACTION = 0.1
DT_CHECK_FRACTION = 0.2
#: Lattice spacing / particle diameter (a small gap, no initial overlap).
LATTICE_GAP = 1.01


@dataclass(frozen=True)
class DeckOptions:
    """Choices of a LIGGGHTS deck (lengths in mm, times in s)."""

    scale: float = 1.0  # shrinks the paper's bin (length, width, depth), within the limits below
    particle_diameter_mm: float = 10.0
    steps: int | None = None  # motion steps; None: until the disks have crossed the soil
    settle_time_s: float = 0.05
    output_every: int = 20  # steps between two lines of forces.txt (at most the motion's steps)

    def __post_init__(self):
        if not (0 < self.scale <= 1.0):
            raise ParameterError("scale", self.scale, "must lie in (0, 1] (1 is the paper's 1500 x 500 x 200 mm bin)")
        if not (1.0 <= self.particle_diameter_mm <= 50.0):
            raise ParameterError("particle_diameter", f"{self.particle_diameter_mm} mm", "must lie in [1 mm, 50 mm]")
        if self.steps is not None and not (self.steps >= 1):
            raise ParameterError("steps", self.steps, "must be a whole number of at least 1")
        if not (self.settle_time_s >= 0):
            raise ParameterError("settle_time", self.settle_time_s, "must be at least 0 s")
        if not (self.output_every >= 1):
            raise ParameterError("output_every", self.output_every, "must be a whole number of at least 1")


def rayleigh_time(radius_m: float, density: float, shear_modulus: float, poisson: float) -> float:
    """Rayleigh time step (s) of a sphere: pi r sqrt(rho / G) / (0.1631 nu + 0.8766)."""
    return math.pi * radius_m * math.sqrt(density / shear_modulus) / (0.1631 * poisson + 0.8766)


@dataclass(frozen=True)
class DeckPlan:
    """The numbers of a deck (SI), worked out from the manifest and the options."""

    bin_m: tuple  # (x0, x1, y0, y1, z0, z1)
    soil_m: tuple  # (x0, x1, y0, y1, z0, z1)
    box_m: tuple
    diameter_m: float
    timestep_s: float
    settle_steps: int
    motion_steps: int
    particles: int
    speed_m_s: float
    output_every: int  # steps between two lines of forces.txt
    notes: tuple


def plan_deck(manifest: dict, points_mm: Mapping[str, np.ndarray], options: DeckOptions) -> DeckPlan:
    """Sizes, time step and step counts. ``points_mm``: {part: corners (n, 3) in mm} at t = 0, as the
    mesh files hold them (:func:`opener_cad.dem.folder.part_points`)."""
    pts = np.vstack(list(points_mm.values()))
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    below = pts[pts[:, 2] <= 0]
    # the half-width of what reaches below the surface sets the narrowest bin (60 mm when nothing does)
    below_y = float(np.abs(below[:, 1]).max()) if len(below) else 60.0
    sb = manifest["soil_bin"]
    length, width, depth = (float(v) for v in sb["size_mm"])
    d = options.particle_diameter_mm
    depth_h = float(manifest["frame"]["working_depth_mm"])
    rear, front = (float(v) for v in sb["opener_below_surface_x_range_mm"])
    notes = []
    s = options.scale
    L, W, H = s * length, s * width, s * depth
    # limits that keep the shrunk bin meaningful
    min_l = (front - rear) + 2 * 20.0 + 8 * d
    min_w = 2 * below_y + 4 * d
    min_h = depth_h + 2 * d
    for name, val, low in (("length", L, min_l), ("width", W, min_w), ("depth", H, min_h)):
        if val < low:
            notes.append(f"bin {name} {val:.0f} mm raised to {low:.0f} mm (the opener's footprint and depth)")
    L, W, H = max(L, min_l), max(W, min_w), max(H, min_h)
    x0 = float(sb["x_range_mm"][0])
    fill0 = float(sb["soil_x_range_mm"][0])
    bin_mm = (x0, x0 + L, -W / 2, W / 2, -H, 0.0)
    soil_mm = (fill0, x0 + L, -W / 2, W / 2, -H, 0.0)
    a = d * LATTICE_GAP
    # LIGGGHTS puts the sites at (i + 1/2) a (lattice origin 0.5 0.5 0.5), in [lo, hi)
    n = [max(math.ceil(soil_mm[2 * i + 1] / a - 0.5) - math.ceil(soil_mm[2 * i] / a - 0.5), 0) for i in range(3)]
    particles = n[0] * n[1] * n[2]
    r = d * 1e-3 / 2
    t_r = rayleigh_time(r, TABLE_1["soil_particle_density"][0], TABLE_1["soil_shear_modulus"][0],
                        TABLE_1["soil_poisson_ratio"][0])
    dt = float(f"{DT_FRACTION * t_r:.2g}")
    v = float(manifest["forward_speed_m_s"])
    settle = int(math.ceil(options.settle_time_s / dt))
    if options.steps is not None:
        motion = int(options.steps)
    else:  # until the rear of the disks has left the soil's far end
        travel_mm = (x0 + L) - rear
        motion = int(math.ceil(travel_mm * 1e-3 / v / dt))
    travel = v * dt * motion * 1e3  # mm
    margin = 2 * d + 10.0
    box_mm = (min(lo[0], bin_mm[0]) - margin, max(hi[0] + travel, bin_mm[1]) + margin,
              min(lo[1], bin_mm[2]) - margin, max(hi[1], bin_mm[3]) + margin,
              min(lo[2], bin_mm[4]) - margin, max(hi[2], 0.0) + margin)
    mm = 1e-3
    return DeckPlan(tuple(x * mm for x in bin_mm), tuple(x * mm for x in soil_mm), tuple(x * mm for x in box_mm),
                    d * mm, dt, settle, motion, particles, v, max(1, min(options.output_every, motion)),
                    tuple(notes))


def _g(x: float) -> str:
    return f"{x:.9g}"


def deck_text(manifest: dict, plan: DeckPlan, mesh_dir: str = "..") -> str:
    """The LIGGGHTS input script (text)."""
    e = table_1_youngs_moduli()
    e_soil, e_steel = e["soil"], e["steel"]
    t1 = {k: v[0] for k, v in TABLE_1.items()}
    models = "model hertz tangential history rolling_friction cdt"
    bx0, bx1, by0, by1, bz0, bz1 = plan.bin_m
    sx0, sx1, sy0, sy1, sz0, sz1 = plan.soil_m
    X0, X1, Y0, Y1, Z0, Z1 = plan.box_m
    parts = manifest["parts"]
    names = [p["name"] for p in parts]
    out = []
    w = out.append
    w(f"# LIGGGHTS-PUBLIC 3.8 deck for opener design '{manifest['design']}', written by opener-cad")
    w("# Run: liggghts -in in.opener    or, on N processes: mpirun -np N liggghts -in in.opener")
    w("# SI units. Frame: +x travel, +y left, +z up, z = 0 the soil surface (as in manifest.json).")
    w(f"# Soil bin {1e3 * (bx1 - bx0):.0f} x {1e3 * (by1 - by0):.0f} x {1e3 * (bz1 - bz0):.0f} mm; soil from "
      f"x = {1e3 * sx0:.0f} mm; {plan.particles} spheres of {1e3 * plan.diameter_m:g} mm.")
    for note in plan.notes:
        w(f"# Note: {note}.")
    w("# Contact: Hertz, tangential history, rolling friction cdt; paper's Table 1. Young's modulus")
    w(f"# E = 2 G (1 + nu): soil {e_soil:.4g} Pa, steel {e_steel:.4g} Pa. The paper's bonded-particle model")
    w("# is not in LIGGGHTS-PUBLIC: this bed is cohesionless.")
    w(f"# Time step {plan.timestep_s:g} s = {DT_FRACTION:g} x the Rayleigh time; settling {plan.settle_steps} steps, "
      f"motion {plan.motion_steps} steps.")
    w("")
    w("atom_style granular")
    w("atom_modify map array")
    w("boundary f f f")
    w("newton off")
    w("communicate single vel yes")
    w("units si")
    w("# the soil's E is below and steel's above LIGGGHTS' SI sanity range")
    w("soft_particles yes")
    w("hard_particles yes")
    w(f"region domain block {_g(X0)} {_g(X1)} {_g(Y0)} {_g(Y1)} {_g(Z0)} {_g(Z1)} units box")
    w("create_box 2 domain")
    w(f"neighbor {_g(0.5 * plan.diameter_m)} bin")
    w("neigh_modify delay 0")
    w("")
    w("# materials: type 1 soil, type 2 steel (Table 1)")
    w(f"fix m1 all property/global youngsModulus peratomtype {e_soil:.6g} {e_steel:.6g}")
    w(f"fix m2 all property/global poissonsRatio peratomtype {t1['soil_poisson_ratio']:g} {t1['steel_poisson_ratio']:g}")
    w("fix m3 all property/global coefficientRestitution peratomtypepair 2 "
      f"{t1['soil_soil_restitution']:g} {t1['soil_steel_restitution']:g} "
      f"{t1['soil_steel_restitution']:g} {t1['soil_steel_restitution']:g}")
    w("fix m4 all property/global coefficientFriction peratomtypepair 2 "
      f"{t1['soil_soil_static_friction']:g} {t1['soil_steel_static_friction']:g} "
      f"{t1['soil_steel_static_friction']:g} {t1['soil_steel_static_friction']:g}")
    w("fix m5 all property/global coefficientRollingFriction peratomtypepair 2 "
      f"{t1['soil_soil_rolling_friction']:g} {t1['soil_steel_rolling_friction']:g} "
      f"{t1['soil_steel_rolling_friction']:g} {t1['soil_steel_rolling_friction']:g}")
    w(f"pair_style gran {models}")
    w("pair_coeff * *")
    w(f"timestep {plan.timestep_s:g}")
    w("fix gravity all gravity 9.81 vector 0.0 0.0 -1.0")
    w("")
    w("# soil bed: spheres on a simple cubic lattice, then settled under gravity")
    w(f"region soil block {_g(sx0)} {_g(sx1)} {_g(sy0)} {_g(sy1)} {_g(sz0)} {_g(sz1)} units box")
    w(f"lattice sc {_g(plan.diameter_m * LATTICE_GAP)} origin 0.5 0.5 0.5")
    w("create_atoms 1 region soil")
    w(f"set type 1 diameter {_g(plan.diameter_m)}")
    w(f"set type 1 density {t1['soil_particle_density']:g}")
    w(f"fix bin_bottom all wall/gran {models} primitive type 2 zplane {_g(bz0)}")
    w(f"fix bin_rear all wall/gran {models} primitive type 2 xplane {_g(bx0)}")
    w(f"fix bin_front all wall/gran {models} primitive type 2 xplane {_g(bx1)}")
    w(f"fix bin_right all wall/gran {models} primitive type 2 yplane {_g(by0)}")
    w(f"fix bin_left all wall/gran {models} primitive type 2 yplane {_g(by1)}")
    w("")
    w("# the opener: one mesh per part, in the file's units scaled to metres")
    for p in parts:
        scale = 1e-3 / FILE_UNITS[p["units"]]  # file units -> m
        w(f"fix {p['name']} all mesh/surface/stress file {mesh_dir}/{p['file']} type 2 scale {scale:g} stress on")
    w(f"fix opener all wall/gran {models} mesh n_meshes {len(names)} meshes {' '.join(names)}")
    w("")
    w("fix integrate all nve/sphere")
    w(f"fix dtcheck all check/timestep/gran 1000 {DT_CHECK_FRACTION:g} {DT_CHECK_FRACTION:g}")
    disk = next((p["name"] for p in parts if p["name"].startswith("disk")), names[0])
    w(f"thermo_style custom step atoms ke f_{disk}[1] f_{disk}[3]")
    w("thermo 500")
    w("thermo_modify lost ignore norm no")
    w("")
    w(f"run {plan.settle_steps}")
    w("")
    w("# motion: the translation first, then each disk's rotation about its axle (carried along)")
    for p in parts:
        vx, vy, vz = p["motion"]["translation_velocity_m_s"]
        w(f"fix move_{p['name']} all move/mesh mesh {p['name']} linear {_g(vx)} {_g(vy)} {_g(vz)}")
    for p in parts:
        m = p["motion"]
        if "axis_point_mm" not in m:
            continue
        px, py, pz = (c * 1e-3 for c in m["axis_point_mm"])
        ax, ay, az = m["axis_direction"]
        period = 2 * math.pi / m["angular_velocity_rad_s"]
        w(f"fix spin_{p['name']} all move/mesh mesh {p['name']} rotate origin {_g(px)} {_g(py)} {_g(pz)} "
          f"axis {_g(ax)} {_g(ay)} {_g(az)} period {_g(period)}")
    w("")
    w("# force (N), torque about the moving reference point (N m) and that point (m) of every part")
    w("variable t equal time")
    cols = " ".join(f"f_{n}[{i}]" for n in names for i in range(1, 10))
    k = plan.output_every
    w(f"fix forces all ave/time {k} 1 {k} v_t {cols} file {FORCES_FILE}")
    w(f"run {plan.motion_steps}")
    w("")
    return "\n".join(out)


def deck_readme(manifest: dict, plan: DeckPlan, mesh_dir: str = "..") -> str:
    """README.md of a deck folder: what the deck is, how to run it, what it writes and what it leaves out."""
    bx0, bx1, by0, by1, bz0, bz1 = plan.bin_m
    parts = ", ".join(f"`{mesh_dir}/{p['file']}`" for p in manifest["parts"])
    lines = [
        f"# LIGGGHTS deck for opener design `{manifest['design']}`",
        "",
        f"Written by opener-cad from `{mesh_dir}/manifest.json`. Run it from this folder:",
        "",
        f"    liggghts -in {DECK_FILE}",
        f"    mpirun -np N liggghts -in {DECK_FILE}     # the same deck on N processes",
        "",
        f"- Soil bin {1e3 * (bx1 - bx0):.0f} x {1e3 * (by1 - by0):.0f} x {1e3 * (bz1 - bz0):.0f} mm, "
        f"{plan.particles} spheres of {1e3 * plan.diameter_m:g} mm on a simple cubic lattice, settled "
        f"for {plan.settle_steps} steps, then {plan.motion_steps} steps of motion at "
        f"{plan.speed_m_s:g} m/s (time step {plan.timestep_s:g} s).",
        f"- The meshes: {parts}, scaled from the units the manifest states to metres.",
        f"- `{FORCES_FILE}`: every {plan.output_every} steps, the time and per part the force on it (N), "
        "the torque about the mesh's moving reference point (N m) and that point (m).",
        f"- `{LOG_FILE}`: LIGGGHTS' log.",
        "- Contacts: Hertz with tangential history and cdt rolling friction, the paper's Table 1 where "
        "LIGGGHTS has the parameter. The paper's bonded-particle model is not in LIGGGHTS-PUBLIC: the bed is "
        "cohesionless, and the disks turn at the rolling speed instead of freely.",
    ]
    lines += [f"- Note: {note}." for note in plan.notes]
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------
# reading the results


def read_forces(path: Path) -> dict:
    """``{"step": (n,), "time": (n,), part: {"force": (n, 3), "torque": (n, 3), "point": (n, 3)}}`` of forces.txt."""
    lines = Path(path).read_text().splitlines()
    header = next(line for line in lines if line.startswith("# TimeStep"))
    cols = header[2:].split()
    data = np.array([[float(x) for x in line.split()] for line in lines if line and not line.startswith("#")])
    data = data.reshape(-1, len(cols))
    out = {"step": data[:, 0], "time": data[:, cols.index("v_t")]}
    for i, c in enumerate(cols):
        m = re.fullmatch(r"f_(\w+)\[(\d)\]", c)
        if m:
            part = out.setdefault(m.group(1), {"force": np.zeros((len(data), 3)), "torque": np.zeros((len(data), 3)),
                                                "point": np.zeros((len(data), 3))})
            k = int(m.group(2)) - 1
            key = ("force", "torque", "point")[k // 3]
            part[key][:, k % 3] = data[:, i]
    return out


def log_problems(text: str) -> list[str]:
    """Lines of a LIGGGHTS screen output or log that are warnings, errors, or mesh-quality complaints."""
    pat = re.compile(r"WARNING|ERROR|high aspect ratio|neighs, but only|are duplicate|overlap|lower than the specified",
                     re.IGNORECASE)
    return [line for line in text.splitlines() if pat.search(line)]


def axle_torque(forces: dict, manifest: dict, plan: DeckPlan, part: str) -> np.ndarray:
    """Torque (n, 3) N m about a disk's moving axle point from ``read_forces`` output.

    The stress module gives the torque T about its reference point p(t) (moved with the
    mesh); about the axle point a(t) = a0 + v (t - t_settle) it is T + (p - a) x F.
    """
    entry = next(p for p in manifest["parts"] if p["name"] == part)
    m = entry["motion"]
    t = forces["time"] - plan.settle_steps * plan.timestep_s
    a = np.asarray(m["axis_point_mm"]) * 1e-3 + np.outer(t, m["translation_velocity_m_s"])
    f = forces[part]
    return f["torque"] + np.cross(f["point"] - a, f["force"])
