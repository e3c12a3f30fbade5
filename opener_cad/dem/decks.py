"""LIGGGHTS-PUBLIC 3.8 decks of a soil bed (pure text): settling it, consolidating it, and the lines every deck shares.

A bed is made in two decks and kept (:mod:`opener_cad.dem.run`, "bed cache"):

1. :func:`settle_deck`: monodisperse spheres on a simple cubic lattice (spacing 1.12 d, each
   displaced at random by up to 0.05 d with the run's seed), filled to 1.45 x (H + 2 d) above the
   bottom, settled under gravity for 0.35 s between the bin's frictional walls, without cohesion
   and at 0.2 of the Rayleigh time (no cohesion: nothing can stick or explode while it falls);
2. :func:`consolidate_deck`: that bed read back, the soil's cohesion ramped in over 0.02 s in 8
   equal steps and the bed relaxed for 0.06 s at the soil's own time step; then Python deletes every
   sphere whose centre lies above the cut that puts the mean probe height at z = 0
   (:func:`opener_cad.dem.particles.trim_to_surface`).

Settling a cohesive bed directly loses it (particles clump as they fall; docs/dem.md), hence the
two steps. The pair style is the soil's contact model in every deck (with k = 0 while settling),
so the contact histories of one deck carry over to the next.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .soilbin import SoilBin
from .soilmodel import DemSoil

#: The bed recipe (measured in the prototype runs of docs/dem.md); part of every bed's key.
SETTLE_TIME_S = 0.35
SETTLE_TIMESTEP_FRACTION = 0.2
LATTICE_SPACING = 1.12  # x d
LATTICE_JITTER = 0.05  # x d
OVERFILL = 1.45  # fill height / (H + 2 d)
RAMP_TIME_S = 0.02
RAMP_LEVELS = 8
RELAX_TIME_S = 0.06
TIMESTEP_CHECK = 0.2  # fix check/timestep/gran warns above this fraction of the Rayleigh / Hertz time
SETTLED_DUMP = "settled.dump"
CONSOLIDATED_DUMP = "consolidated.dump"


def g(x: float) -> str:
    """A number as the decks write it."""
    return f"{x:.9g}"


def preamble(procs: str | None) -> list[str]:
    """The first lines of every deck (SI, granular atoms, processor grid)."""
    out = ["atom_style granular", "atom_modify map array", "boundary f f f", "newton off",
           "communicate single vel yes", "units si",
           "# the soil's E is below LIGGGHTS' SI sanity range and steel's above it",
           "soft_particles yes", "hard_particles yes"]
    return out + ([f"processors {procs}"] if procs else [])


def contact_lines(soil: DemSoil, cohesion_scale: float = 1.0) -> list[str]:
    """The materials and the pair style (cohesion at ``cohesion_scale`` x k)."""
    return soil.property_lines(cohesion_scale) + [f"pair_style gran {wall_models(soil)}", "pair_coeff * *"]


def wall_models(soil: DemSoil) -> str:
    return f"model {soil.contact_model}"


def bin_walls(soil: DemSoil, b: SoilBin, rear: bool = True) -> list[str]:
    """The bin's bottom, sides and ends as frictional primitive walls of steel (type 2)."""
    length, width, depth = b.size_m
    m = wall_models(soil)
    out = [f"fix w_bottom all wall/gran {m} primitive type 2 zplane {g(-depth)}",
           f"fix w_right all wall/gran {m} primitive type 2 yplane {g(-width / 2)}",
           f"fix w_left all wall/gran {m} primitive type 2 yplane {g(width / 2)}",
           f"fix w_front all wall/gran {m} primitive type 2 xplane {g(length)}"]
    return out + ([f"fix w_rear all wall/gran {m} primitive type 2 xplane 0.0"] if rear else [])


def monitor_lines(every: int) -> list[str]:
    """Thermo output every ``every`` steps (step, atoms, kinetic energy); lost atoms are counted by
    :mod:`opener_cad.dem.engine` from the atoms column."""
    return ["compute ke_all all ke", "thermo_style custom step atoms c_ke_all", f"thermo {every}",
            "thermo_modify lost ignore norm no"]


@dataclass(frozen=True)
class BedSteps:
    """The step counts of the two bed decks."""

    settle_dt: float
    settle: int
    dt: float
    ramp_each: int
    relax: int

    @property
    def settle_total(self) -> int:
        return self.settle

    @property
    def consolidate_total(self) -> int:
        return RAMP_LEVELS * self.ramp_each + self.relax


def bed_steps(soil: DemSoil) -> BedSteps:
    dt = soil.timestep()
    sdt = soil.timestep(SETTLE_TIMESTEP_FRACTION)
    return BedSteps(sdt, int(math.ceil(SETTLE_TIME_S / sdt)), dt, max(1, int(math.ceil(RAMP_TIME_S / dt / RAMP_LEVELS))),
                    int(math.ceil(RELAX_TIME_S / dt)))


def settle_box(soil: DemSoil, b: SoilBin) -> tuple:
    length, width, depth = b.size_m
    d = soil.particle_diameter_m
    top = OVERFILL * (depth + 2 * d)
    return (-0.01, length + 0.01, -width / 2 - 0.01, width / 2 + 0.01, -depth - 0.01, -depth + top + 0.02)


def settle_deck(soil: DemSoil, b: SoilBin, seed: int, procs: str | None = None, thermo_every: int = 500) -> str:
    """Deck 1: the lattice filled, jittered with ``seed``, settled without cohesion; dumps SETTLED_DUMP."""
    length, width, depth = b.size_m
    d = soil.particle_diameter_m
    steps = bed_steps(soil)
    x0, x1, y0, y1, z0, z1 = settle_box(soil, b)
    a = LATTICE_SPACING * d
    fx, fy, fz = 0.5 * a, -width / 2 + 0.5 * a, -depth + 0.5 * a  # first lattice site
    top = OVERFILL * (depth + 2 * d)
    w = [f"# opener-cad bed deck 1/2: settle. Bin {b.text}, {d * 1e3:g} mm spheres, seed {seed}; soil "
         f"{soil.describe()}; cohesion off, dt {steps.settle_dt:g} s"]
    w += preamble(procs)
    w += [f"region domain block {g(x0)} {g(x1)} {g(y0)} {g(y1)} {g(z0)} {g(z1)} units box", "create_box 2 domain",
          f"neighbor {g(0.2 * d)} bin", "neigh_modify delay 0"]
    w += contact_lines(soil, cohesion_scale=0.0)
    w += [f"timestep {steps.settle_dt:g}", "fix gravity all gravity 9.81 vector 0.0 0.0 -1.0"]
    w += bin_walls(soil, b)
    w += [f"region fill block {g(fx - 0.4 * a)} {g(length - 0.5 * a)} {g(fy - 0.4 * a)} {g(width / 2 - 0.5 * a)} "
          f"{g(fz - 0.4 * a)} {g(-depth + top)} units box",
          f"lattice sc {g(a)} origin {(fx / a) % 1.0:.6f} {(fy / a) % 1.0:.6f} {(fz / a) % 1.0:.6f}",
          "create_atoms 1 region fill", f"set type 1 diameter {g(d)}", f"set type 1 density {soil.particle_density:g}",
          f"displace_atoms all random {g(LATTICE_JITTER * d)} {g(LATTICE_JITTER * d)} {g(LATTICE_JITTER * d)} {seed}",
          "fix integrate all nve/sphere"]
    w += monitor_lines(thermo_every)
    w += [f"run {steps.settle}", f"write_dump all custom {SETTLED_DUMP} id x y z radius vx vy vz"]
    return "\n".join(w) + "\n"


def consolidate_box(b: SoilBin) -> tuple:
    length, width, depth = b.size_m
    return (-0.01, length + 0.01, -width / 2 - 0.01, width / 2 + 0.01, -depth - 0.01, 0.1)


def consolidate_deck(soil: DemSoil, b: SoilBin, data_file: str, procs: str | None = None,
                     thermo_every: int = 500) -> str:
    """Deck 2: the settled bed read from ``data_file``, the cohesion ramped in, relaxed; dumps CONSOLIDATED_DUMP."""
    steps = bed_steps(soil)
    d = soil.particle_diameter_m
    w = [f"# opener-cad bed deck 2/2: consolidate. Bin {b.text}; soil {soil.describe()}; dt {steps.dt:g} s; "
         f"cohesion ramped in {RAMP_LEVELS} steps over {RAMP_TIME_S:g} s, relaxed {RELAX_TIME_S:g} s"]
    w += preamble(procs)
    w += [f"read_data {data_file}", f"neighbor {g(0.5 * d)} bin", "neigh_modify delay 0"]
    w += contact_lines(soil, cohesion_scale=0.0)
    w += [f"timestep {steps.dt:g}", "fix gravity all gravity 9.81 vector 0.0 0.0 -1.0"]
    w += bin_walls(soil, b)
    w += ["fix integrate all nve/sphere",
          f"fix dtcheck all check/timestep/gran 1000 {TIMESTEP_CHECK:g} {TIMESTEP_CHECK:g}"]
    w += monitor_lines(thermo_every)
    for i in range(1, RAMP_LEVELS + 1):
        w += soil.cohesion_lines(i / RAMP_LEVELS)
        w.append(f"run {steps.ramp_each}")
    w += [f"run {steps.relax}", f"write_dump all custom {CONSOLIDATED_DUMP} id x y z radius vx vy vz"]
    return "\n".join(w) + "\n"
