"""The analytic resistance of a design: the soil constants, the geometry, eqs. 1-19 and their total.

Total resistance (the paper gives no single sum; this is the one used, docs/forces.md says why):

    Y1 = P + 2 F_Y + 2 f1 + f2

P the wedge cutting force over the whole cutting width (eq. 10 times the width), F_Y the
displacement resistance of each disk (eq. 15), f1 the slip along each disk's face (eq. 17), f2 the
slip at the edge under the opener's weight (eq. 18); 2 f1 + f2 is eq. 19 for both disks. Each is
a force along the travel that the soil exerts against the opener; F_X (eq. 16) presses on the
disk across the travel (the two disks' cancel) and enters only through the friction of eq. 17.

Inside, SI floats (m, kg, s, N, Pa, rad); the soil file's values are read with their units at the
boundary (opener_cad/units.py, pint beyond its fast path) and the report gives every component with
its unit.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from ..materials import FORWARD_SPEED_M_S, STEEL_DENSITY_KG_M3
from ..soil import Soil, SoilKey, load_soil
from . import equations as eq

SECTION = "mechanics"

#: The keys of a soil file's [mechanics] section (opener_cad/soil.py), every one required.
MECHANICS_KEYS = (
    SoilKey("bulk_density", "density", True, "bulk density of the soil, rho_soil"),
    SoilKey("cohesion", "pressure", True, "soil cohesion c (eq. 5)"),
    SoilKey("internal_friction_angle", "angle", True, "internal friction angle gamma (eqs. 1, 5)"),
    SoilKey("soil_metal_friction", "ratio", True, "coefficient of kinetic friction soil-disk, mu (eqs. 17, 18)"),
    SoilKey("adhesion", "pressure", True, "adhesive load of the water film F_a (eq. 17)"),
    SoilKey("water_film_area_ratio", "ratio", True, "wetted area A_w over the contact area A (eq. 17)"),
    SoilKey("displacement_angle", "angle", True, "angle eta of the displaced soil with the horizontal "
            "(eqs. 11-16)"),
)


@dataclass(frozen=True)
class MechanicsConstants:
    """The [mechanics] constants in SI (rad for angles)."""

    rho: float
    c: float
    gamma: float
    mu: float
    F_a: float
    wet_ratio: float
    eta: float
    soil: Soil | None = field(default=None, compare=False)

    @classmethod
    def from_soil(cls, soil: Soil) -> "MechanicsConstants":
        """From a soil read with the [mechanics] schema (:func:`mechanics` reads one so)."""
        s = soil.sections[SECTION]
        return cls(rho=s["bulk_density"].magnitude, c=s["cohesion"].magnitude,
                   gamma=np.radians(s["internal_friction_angle"].magnitude), mu=s["soil_metal_friction"].magnitude,
                   F_a=s["adhesion"].magnitude, wet_ratio=s["water_film_area_ratio"].magnitude,
                   eta=np.radians(s["displacement_angle"].magnitude), soil=soil)


def mechanics(soil: str | None = None) -> MechanicsConstants:
    """The [mechanics] constants of a soil file or shipped soil (None: soils/default.toml)."""
    return MechanicsConstants.from_soil(load_soil(soil, sections={SECTION: MECHANICS_KEYS}))


@dataclass(frozen=True)
class ForceGeometry:
    """The geometry the model reads (SI; arrays broadcast), with where each came from."""

    depth_m: object
    cutting_width_m: object
    contact_area_m2: object  # one disk
    inclination_rad: object
    tilt_rad: object
    mass_disks_kg: object  # both disks
    mass_bracket_kg: object
    sources: Mapping[str, str] = field(default_factory=dict)


def geometry_arrays(da, f=None, mass_from: Mapping[str, float] | None = None, surface=None) -> ForceGeometry:
    """The geometry of arrays of designs in closed form (opener_cad/closed_forms.py, forces.geometry);
    ``surface``: their furrow width at the surface where it is computed already (closed_forms.FurrowWidth)."""
    from ..closed_forms import surface_width
    from ..frame import frame_arrays
    from .geometry import bracket_volume, contact_area_below_surface, disk_volume, inclination_and_tilt

    f = f or frame_arrays(da)
    theta, delta = inclination_and_tilt(da)
    sources = {"depth_m": "design: working depth h (the wedge height)",
               "cutting_width_m": "closed form: furrow width at the soil surface (opener_cad/closed_forms.py)",
               "contact_area_m2": "closed form: one disk's inner face below z = 0 (forces.geometry)",
               "inclination_rad": "frame: plan angle atan(sin b tan(phi/2))",
               "tilt_rad": "frame: lean angle asin(cos b sin(phi/2))"}
    if mass_from is not None:
        m_disks, m_bracket = mass_from["disks"], mass_from["bracket"]
        sources["mass_disks_kg"] = sources["mass_bracket_kg"] = mass_from.get("source", "build folder")
    else:
        kg = STEEL_DENSITY_KG_M3 * 1e-9
        m_disks = 2 * disk_volume(da) * kg
        bracket = bracket_volume(da, f)
        m_bracket = bracket.volume * kg
        steel = f"steel {STEEL_DENSITY_KG_M3:g} kg/m^3"
        sources["mass_disks_kg"] = f"closed form: Pappus on the disk's half-section, {steel}"
        sources["mass_bracket_kg"] = (f"closed form: plate, stub axles and flange, {steel}"
                                      + ("" if np.all(bracket.holds) else "; approximate (within 1 %) where the "
                                         "axles' caps stand out of a thin plate"))
    surface = surface if surface is not None else surface_width(da, f)
    return ForceGeometry(depth_m=da.depth * 1e-3, cutting_width_m=surface.width * 1e-3,
                         contact_area_m2=contact_area_below_surface(da, f) * 1e-6,
                         inclination_rad=np.radians(theta), tilt_rad=np.radians(delta),
                         mass_disks_kg=m_disks, mass_bracket_kg=m_bracket, sources=sources)


#: (key, unit, equation, meaning) of every reported component, in order.
COMPONENTS = (
    ("failure_angle", "deg", "eq. 1", "alpha = pi/4 - gamma/2, failure plane to the horizontal"),
    ("wedge_height", "m", "eq. 4", "h, the wedge height: the working depth"),
    ("wedge_section_area", "m^2", "eq. 4", "A_soil = h^2 / (2 tan alpha)"),
    ("wedge_weight_per_width", "N/m", "eq. 3", "dG/db = rho g A_soil"),
    ("failure_area_per_width", "m^2/m", "eq. 7", "dA_contact/db = h / sin alpha"),
    ("cutting_force_per_width", "N/m", "eq. 10 (derived)", "dP/db solved from eqs. 2-9"),
    ("cutting_force_per_width_printed", "N/m", "eq. 10 (as printed)", "for comparison only, not in the total"),
    ("cutting_width", "m", "geometry", "width over which the wedges act: the furrow width at the surface"),
    ("cutting_force", "N", "eq. 10 x width", "P = dP/db x cutting width"),
    ("contact_area", "m^2", "geometry", "A, one disk's face below the soil surface"),
    ("inclination", "deg", "frame", "theta, the plan angle of each disk"),
    ("tilt", "deg", "frame", "delta, the lean angle of each disk"),
    ("contact_area_x", "m^2", "eq. 14", "A_X = A cos theta cos delta"),
    ("mass_flow", "kg/s", "eq. 13", "dm/dt = rho A_X v, per disk"),
    ("displacement_resistance", "N", "eq. 15", "F_Y = F_dx, per disk"),
    ("displacement_normal", "N", "eq. 16", "F_X = N, per disk"),
    ("face_slip", "N", "eq. 17", "f1 = mu N + mu F_a A_w, per disk"),
    ("mass_total", "kg", "eq. 18", "m_disc + m_bracket (both disks and the bracket)"),
    ("edge_slip", "N", "eq. 18", "f2 = mu g m_total"),
    ("slip_total", "N", "eq. 19", "2 f1 + f2, both disks"),
    ("Y1_resistance", "N", "total", "P + 2 F_Y + 2 f1 + f2"),
)
UNIT_OF = {k: u for k, u, _, _ in COMPONENTS}


def force_components(geo: ForceGeometry, k: MechanicsConstants, speed_m_s=FORWARD_SPEED_M_S) -> dict:
    """Every component (SI; arrays where the geometry is), keyed as in :data:`COMPONENTS`."""
    alpha = eq.eq1_failure_angle(k.gamma)
    h = np.asarray(geo.depth_m, dtype=float)
    A_soil = eq.eq4_wedge_section(h, alpha)
    dP = eq.eq10_cutting_force_per_width(k.c, h, k.rho, k.gamma)
    A = np.asarray(geo.contact_area_m2, dtype=float)
    A_X = eq.eq14_area_in_x(A, geo.inclination_rad, geo.tilt_rad)
    F_Y = eq.eq15_displacement_resistance(k.rho, A_X, speed_m_s, k.eta)
    F_X = eq.eq16_displacement_normal(k.rho, A_X, speed_m_s, k.eta)
    f1 = eq.eq17_face_slip(k.mu, F_X, k.F_a, k.wet_ratio * A)
    m_total = np.asarray(geo.mass_disks_kg, dtype=float) + np.asarray(geo.mass_bracket_kg, dtype=float)
    f2 = eq.eq18_edge_slip(k.mu, m_total)
    P = dP * np.asarray(geo.cutting_width_m, dtype=float)
    return {
        "failure_angle": np.degrees(alpha), "wedge_height": h, "wedge_section_area": A_soil,
        "wedge_weight_per_width": eq.eq3_wedge_weight_per_width(k.rho, A_soil),
        "failure_area_per_width": eq.eq7_failure_area_per_width(h, alpha),
        "cutting_force_per_width": dP,
        "cutting_force_per_width_printed": eq.eq10_cutting_force_printed(k.c, h, k.rho, k.gamma),
        "cutting_width": np.asarray(geo.cutting_width_m, dtype=float), "cutting_force": P,
        "contact_area": A, "inclination": np.degrees(geo.inclination_rad), "tilt": np.degrees(geo.tilt_rad),
        "contact_area_x": A_X, "mass_flow": eq.eq13_mass_flow(k.rho, A_X, speed_m_s),
        "displacement_resistance": F_Y, "displacement_normal": F_X, "face_slip": f1, "mass_total": m_total,
        "edge_slip": f2, "slip_total": 2 * f1 + f2, "Y1_resistance": P + 2 * F_Y + 2 * f1 + f2,
    }


def analytic_y1(da, k: MechanicsConstants, f=None, speed_m_s=FORWARD_SPEED_M_S) -> np.ndarray:
    """Y1 (N) of arrays of designs, all in closed form."""
    return force_components(geometry_arrays(da, f), k, speed_m_s)["Y1_resistance"]


@dataclass(frozen=True)
class ForceReport:
    """One design's components (SI floats) with units, equations, the inputs' sources and the soil."""

    design_name: str
    components: Mapping[str, float]
    sources: Mapping[str, str]
    constants: MechanicsConstants
    speed_m_s: float

    @property
    def total_N(self) -> float:
        return self.components["Y1_resistance"]

    def to_dict(self) -> dict:
        soil = self.constants.soil
        return {
            "design": self.design_name,
            "Y1_resistance_N": self.total_N,
            "total": "Y1 = P + 2 F_Y + 2 f1 + f2 (docs/forces.md)",
            "components": [{"key": key, "value": float(self.components[key]), "unit": unit, "equation": e,
                            "meaning": meaning} for key, unit, e, meaning in COMPONENTS],
            "speed": {"value": self.speed_m_s, "unit": "m/s"},
            "geometry_sources": dict(self.sources),
            "soil": ({**soil.provenance(), "mechanics": {k: c.to_dict() for k, c in soil.section(SECTION).items()}}
                     if soil else None),
        }


def force_report(design, k: MechanicsConstants, speed_m_s=FORWARD_SPEED_M_S,
                 mass_from: Mapping[str, float] | None = None, exact_area_m2: float | None = None) -> ForceReport:
    """The components of one :class:`~opener_cad.design.Design` (closed forms; masses and the contact
    area replaced by ``mass_from`` / ``exact_area_m2`` where given)."""
    import dataclasses

    from ..design_arrays import design_arrays

    da = design_arrays(design.values())
    geo = geometry_arrays(da, mass_from=mass_from)
    if exact_area_m2 is not None:
        geo = dataclasses.replace(geo, contact_area_m2=exact_area_m2,
                                  sources={**geo.sources, "contact_area_m2": "mesh: one disk's inner face "
                                           "triangles below z = 0 (--exact)"})
    comps = {key: float(np.asarray(v).reshape(-1)[0]) for key, v in force_components(geo, k, speed_m_s).items()}
    return ForceReport(design.name, comps, geo.sources, k, float(speed_m_s))


#: The parts of a build folder whose masses enter eq. 18, by role.
MASS_PARTS = {"disks": ("disk_left", "disk_right"), "bracket": ("bracket",)}


def folder_masses(folder) -> dict:
    """``{"disks": kg, "bracket": kg, "source": ...}`` from a build folder's manifest.json (OCCT masses of the
    built parts); a :class:`~opener_cad.errors.BuildFolderError` if the folder is not a build output."""
    from ..dem.folder import load_manifest
    from ..dem.manifest import MANIFEST_FILE
    from ..errors import BuildFolderError

    manifest = load_manifest(folder)
    by_name = {p.get("name"): p for p in manifest["parts"]}
    out: dict = {}
    for role, names in MASS_PARTS.items():
        try:
            out[role] = sum(float(by_name[n]["mass_kg"]) for n in names)
        except (KeyError, TypeError, ValueError):
            raise BuildFolderError(f"{folder}/{MANIFEST_FILE}",
                                   f"no mass_kg for the parts {', '.join(names)}") from None
    out["source"] = f"{folder}/{MANIFEST_FILE}: OCCT masses of the built parts"
    return out


def design_forces(design, soil=None, speed=None, mass_from: Mapping[str, float] | None = None, exact: bool = False,
                  tolerances=None) -> ForceReport:
    """The force report of a :class:`~opener_cad.design.Design`: the soil's [mechanics] constants (a soil
    file or shipped soil; None: the default), the travel ``speed`` (text with its unit; None: the paper's
    1.5 m/s), the masses of a build folder where given (:func:`folder_masses`), and with ``exact`` the
    contact area from the disk's mesh (builds the disk with CadQuery)."""
    from ..errors import ParameterError
    from ..units import parse_quantity

    k = mechanics(soil)
    v = FORWARD_SPEED_M_S if speed is None else parse_quantity(speed, "speed", "--speed")
    if not v > 0:
        raise ParameterError("--speed", speed, "must be a speed above 0 m/s")
    area = None
    if exact:
        from .exact import mesh_contact_area_m2

        area = mesh_contact_area_m2(design, tolerances)
    return force_report(design, k, v, mass_from, area)
