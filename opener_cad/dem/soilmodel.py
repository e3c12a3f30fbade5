"""The ``[dem]`` section of a soil file: the contact model and its constants, as a LIGGGHTS deck states them.

:data:`DEM_KEYS` is the section's schema (read by :func:`opener_cad.soil.load_soil`);
:func:`load_dem_soil` gives a :class:`DemSoil` (SI floats) with the soil file's name,
path and sha256. Soil is atom type 1, steel (the bin's walls and the opener's meshes)
type 2. The soil-soil cohesion energy density k of ``cohesion sjkr`` (the force
k A over the contact's lens area A) is the one constant ``dem calibrate`` fits
(docs/dem.md, "Calibration").
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

from ..materials import youngs_modulus
from ..soil import TABLE, TEXT, Soil, SoilFileError, SoilKey, load_soil

SECTION = "dem"
#: The constant ``dem calibrate`` fits.
CALIBRATED_KEY = "soil_soil_cohesion_energy_density"

DEM_KEYS = (
    SoilKey("contact_model", TEXT, True, "LIGGGHTS 'pair_style gran' model keywords"),
    SoilKey("particle_diameter", "length", True, "soil sphere diameter"),
    SoilKey("particle_density", "density", True, "soil particle density"),
    SoilKey("soil_poisson_ratio", "ratio", True, "Poisson's ratio of the soil"),
    SoilKey("soil_shear_modulus", "pressure", True, "shear modulus of the soil particles"),
    SoilKey("steel_poisson_ratio", "ratio", True, "Poisson's ratio of steel"),
    SoilKey("steel_shear_modulus", "pressure", True, "shear modulus of steel"),
    SoilKey("soil_soil_friction", "ratio", True, "soil-soil sliding friction coefficient"),
    SoilKey("soil_steel_friction", "ratio", True, "soil-steel sliding friction coefficient"),
    SoilKey("soil_soil_rolling_friction", "ratio", True, "soil-soil rolling friction coefficient"),
    SoilKey("soil_steel_rolling_friction", "ratio", True, "soil-steel rolling friction coefficient"),
    SoilKey("soil_soil_restitution", "ratio", True, "soil-soil coefficient of restitution"),
    SoilKey("soil_steel_restitution", "ratio", True, "soil-steel coefficient of restitution"),
    SoilKey("soil_soil_cohesion_energy_density", "energy_density", True, "sjkr cohesion energy density k, soil-soil"),
    SoilKey("soil_steel_cohesion_energy_density", "energy_density", True, "sjkr cohesion energy density, soil-steel"),
    SoilKey("timestep_fraction", "ratio", True, "time step as a fraction of the Rayleigh time"),
    SoilKey("calibration", TABLE, False, "provenance of the calibrated constants"),
)

#: The contact models this program writes decks for: the model's name, then keyword groups in LIGGGHTS'
#: order, each with its allowed words ('pair_style gran model <contact_model>').
MODELS = ("hertz",)
MODEL_GROUPS = (("tangential", ("history",)), ("cohesion", ("sjkr", "sjkr2")),
                ("rolling_friction", ("epsd2", "cdt", "epsd")))
#: Groups that may be left out of contact_model.
OPTIONAL_GROUPS = ("cohesion", "rolling_friction")

#: (lower, upper) limits that keep a constant physical, by key (SI); outside them the file is refused.
LIMITS = {
    "particle_diameter": (1.0, 50.0),  # mm
    "particle_density": (100.0, 20000.0),
    "soil_poisson_ratio": (0.0, 0.5), "steel_poisson_ratio": (0.0, 0.5),
    "soil_shear_modulus": (1e3, 1e12), "steel_shear_modulus": (1e6, 1e13),
    "soil_soil_friction": (0.0, 10.0), "soil_steel_friction": (0.0, 10.0),
    "soil_soil_rolling_friction": (0.0, 10.0), "soil_steel_rolling_friction": (0.0, 10.0),
    "soil_soil_restitution": (0.01, 1.0), "soil_steel_restitution": (0.01, 1.0),
    "soil_soil_cohesion_energy_density": (0.0, 1e9), "soil_steel_cohesion_energy_density": (0.0, 1e9),
    "timestep_fraction": (0.005, 0.5),
}


@dataclass(frozen=True)
class DemSoil:
    """One soil's DEM constants (SI, lengths in m), and where they came from."""

    name: str
    path: str
    sha256: str
    contact_model: str  # the pair_style gran keywords, checked by check_contact_model
    particle_diameter_m: float
    particle_density: float
    soil_poisson_ratio: float
    soil_shear_modulus: float
    steel_poisson_ratio: float
    steel_shear_modulus: float
    soil_soil_friction: float
    soil_steel_friction: float
    soil_soil_rolling_friction: float
    soil_steel_rolling_friction: float
    soil_soil_restitution: float
    soil_steel_restitution: float
    soil_soil_cohesion_energy_density: float
    soil_steel_cohesion_energy_density: float
    timestep_fraction: float

    def with_cohesion(self, k: float) -> "DemSoil":
        """The same soil with the soil-soil cohesion energy density ``k`` (J/m^3), for calibration."""
        return replace(self, soil_soil_cohesion_energy_density=float(k))

    def with_diameter(self, diameter_m: float) -> "DemSoil":
        return replace(self, particle_diameter_m=float(diameter_m))

    @property
    def cohesion(self) -> str | None:
        words = self.contact_model.split()
        return words[words.index("cohesion") + 1] if "cohesion" in words else None

    @property
    def rolling(self) -> str | None:
        words = self.contact_model.split()
        return words[words.index("rolling_friction") + 1] if "rolling_friction" in words else None

    def youngs_moduli(self) -> tuple[float, float]:
        """(soil, steel) Young's moduli (Pa), E = 2 G (1 + nu)."""
        return (youngs_modulus(self.soil_shear_modulus, self.soil_poisson_ratio),
                youngs_modulus(self.steel_shear_modulus, self.steel_poisson_ratio))

    def rayleigh_time(self) -> float:
        """Rayleigh time (s) of a soil sphere: pi r sqrt(rho / G) / (0.1631 nu + 0.8766)."""
        r = self.particle_diameter_m / 2
        return (math.pi * r * math.sqrt(self.particle_density / self.soil_shear_modulus)
                / (0.1631 * self.soil_poisson_ratio + 0.8766))

    def timestep(self, fraction: float | None = None) -> float:
        """The time step (s): ``timestep_fraction`` (or ``fraction``) of the Rayleigh time, to 3 digits."""
        f = self.timestep_fraction if fraction is None else fraction
        return float(f"{f * self.rayleigh_time():.3g}")

    def property_lines(self, cohesion_scale: float = 1.0) -> list[str]:
        """The ``fix property/global`` lines (type 1 soil, type 2 steel); ``cohesion_scale`` scales k."""
        e_soil, e_steel = self.youngs_moduli()

        def pair(soil_soil: float, soil_steel: float) -> str:
            return f"peratomtypepair 2 {soil_soil:.6g} {soil_steel:.6g} {soil_steel:.6g} {soil_steel:.6g}"

        out = [f"fix m1 all property/global youngsModulus peratomtype {e_soil:.6g} {e_steel:.6g}",
               f"fix m2 all property/global poissonsRatio peratomtype {self.soil_poisson_ratio:g} "
               f"{self.steel_poisson_ratio:g}",
               f"fix m3 all property/global coefficientRestitution "
               f"{pair(self.soil_soil_restitution, self.soil_steel_restitution)}",
               f"fix m4 all property/global coefficientFriction {pair(self.soil_soil_friction, self.soil_steel_friction)}"]
        if self.rolling:
            out.append("fix m5 all property/global coefficientRollingFriction "
                       f"{pair(self.soil_soil_rolling_friction, self.soil_steel_rolling_friction)}")
        return out + self.cohesion_lines(cohesion_scale)

    def cohesion_lines(self, scale: float = 1.0) -> list[str]:
        """The cohesion energy density fix at ``scale`` x k (redefined between runs to ramp it in)."""
        if not self.cohesion:
            return []
        k, kw = self.soil_soil_cohesion_energy_density * scale, self.soil_steel_cohesion_energy_density * scale
        return [f"fix m6 all property/global cohesionEnergyDensity peratomtypepair 2 {k:.6g} {kw:.6g} {kw:.6g} "
                f"{kw:.6g}"]

    def constants(self) -> dict:
        """Every constant (SI), for result.json and the bed keys."""
        d = asdict(self)
        for k in ("name", "path", "sha256"):
            d.pop(k)
        return d

    def describe(self) -> str:
        return (f"{self.name}: {self.contact_model}; G {self.soil_shear_modulus:.3g} Pa, "
                f"k {self.soil_soil_cohesion_energy_density:.4g} J/m^3, dt {self.timestep_fraction:g} t_R")


def check_contact_model(text: str, error) -> str:
    """``text`` (e.g. "hertz tangential history cohesion sjkr rolling_friction epsd2") if it names a model of
    :data:`MODELS` followed by the groups of :data:`MODEL_GROUPS` in order; else ``error(reason)`` is raised."""
    grammar = f"{'|'.join(MODELS)} " + " ".join(
        f"{'[' if g in OPTIONAL_GROUPS else ''}{g} {'|'.join(a)}{']' if g in OPTIONAL_GROUPS else ''}"
        for g, a in MODEL_GROUPS)
    words = text.split()
    if not words or words[0] not in MODELS:
        raise error(f"contact_model = \"{text}\": expected {grammar}")
    i = 1
    for group, allowed in MODEL_GROUPS:
        if i < len(words) and words[i] == group:
            if i + 1 >= len(words) or words[i + 1] not in allowed:
                raise error(f"contact_model = \"{text}\": '{group}' takes one of {', '.join(allowed)}")
            i += 2
        elif group not in OPTIONAL_GROUPS:
            raise error(f"contact_model = \"{text}\": expected {grammar}")
    if i != len(words):
        raise error(f"contact_model = \"{text}\": unexpected '{words[i]}'; expected {grammar}")
    return " ".join(words)


def dem_soil(soil: Soil) -> DemSoil:
    """The :class:`DemSoil` of a soil file loaded with ``sections={"dem": DEM_KEYS}``."""
    sec = soil.section(SECTION)

    def error(reason: str, key: str = "contact_model"):
        return SoilFileError(soil.path, f"[dem] {reason}", soil.line(SECTION, key))

    for key, (low, high) in LIMITS.items():
        v = sec[key].magnitude
        if not (low <= v <= high):
            raise error(f"{key} = \"{sec[key].text}\": must lie in [{low:g}, {high:g}] {sec[key].unit}".rstrip(), key)
    model = check_contact_model(soil.text(SECTION, "contact_model"), error)
    return DemSoil(
        name=soil.name, path=soil.path, sha256=soil.sha256, contact_model=model,
        particle_diameter_m=sec["particle_diameter"].magnitude * 1e-3,
        **{k: sec[k].magnitude for k in (
            "particle_density", "soil_poisson_ratio", "soil_shear_modulus", "steel_poisson_ratio",
            "steel_shear_modulus", "soil_soil_friction", "soil_steel_friction", "soil_soil_rolling_friction",
            "soil_steel_rolling_friction", "soil_soil_restitution", "soil_steel_restitution",
            "soil_soil_cohesion_energy_density", "soil_steel_cohesion_energy_density", "timestep_fraction")})


def load_dem_soil(name_or_path=None) -> tuple[DemSoil, Soil]:
    """(DemSoil, the Soil as read) of a soil file (a path, a shipped soil's name, None: the default)."""
    soil = load_soil(name_or_path, sections={SECTION: DEM_KEYS})
    return dem_soil(soil), soil

