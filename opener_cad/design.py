"""The design: every dimension of the opener, with unit, default, range and meaning.

A :class:`Design` is frozen and validated on creation. Its values are plain
floats in millimetres and degrees (the internal units); text with units is
read by :func:`design_from_mapping` (design files, CLI options).

The allowed range of a parameter is where the geometry can be built at all. It
is wider than the paper's recommended ranges (D 320-400 mm, phi 10-20 deg,
beta 55-75 deg), which are design rules for the checker, not input errors.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

from .errors import ParameterError, did_you_mean
from .units import format_quantity, parse_quantity, unit_of


@dataclass(frozen=True)
class Param:
    """One parameter of the design: its key, kind of quantity, default and range."""

    key: str
    kind: str  # 'length' or 'angle'
    default: float
    low: float
    high: float
    group: str
    description: str
    low_open: bool = False  # True: the value must be strictly above ``low``
    high_open: bool = False  # True: the value must be strictly below ``high``
    symbol: str = ""

    @property
    def unit(self) -> str:
        return unit_of(self.kind)

    def allowed(self) -> str:
        lo = "(" if self.low_open else "["
        hi = ")" if self.high_open else "]"
        return f"{lo}{format_quantity(self.low, self.kind)}, {format_quantity(self.high, self.kind)}{hi}"

    def contains(self, value):
        """Whether ``value`` lies in the allowed range (for an array: per element)."""
        above = value > self.low if self.low_open else value >= self.low
        below = value < self.high if self.high_open else value <= self.high
        return above & below


def _p(key, kind, default, low, high, group, description, low_open=False, high_open=False, symbol=""):
    return Param(key, kind, float(default), float(low), float(high), group, description,
                 low_open, high_open, symbol)


#: Every parameter, in the order they are listed. The defaults of the three factors
#: are the paper's optimum; the secondary defaults are starting points taken from
#: commercial openers (see docs/frame.md, "The parts").
PARAMETERS: tuple[Param, ...] = (
    # --- the paper's three factors and the working depth
    _p("disk_diameter", "length", 344, 150, 800, "factors",
       "disk diameter D (paper's range 320-400 mm)", symbol="D"),
    _p("disk_angle", "angle", 12.9, 0, 60, "factors",
       "disk angle phi: dihedral angle between the two inner faces (paper 10-20 deg)",
       low_open=True, high_open=True, symbol="phi"),
    _p("convergence_angle", "angle", 58.4, 20, 85, "factors",
       "convergence angle beta: from the lowest radius to the radius at m (paper 55-75 deg)",
       symbol="beta"),
    _p("depth", "length", 40, 0, 200, "factors",
       "working depth h: the disks' lowest point lies at z = -h", low_open=True, symbol="h"),
    # --- disks
    _p("disk_thickness", "length", 4, 1, 20, "disk", "thickness of each flat disk (commercial 3-4 mm)"),
    _p("disk_bevel_width", "length", 8, 0, 40, "disk",
       "radial width of the cutting-edge bevel ground on the outer face (0: no bevel)"),
    _p("disk_edge_thickness", "length", 1, 0.2, 20, "disk",
       "thickness of the flat land left at the rim by the bevel"),
    _p("hub_diameter", "length", 90, 20, 300, "disk", "outside diameter of the bearing hub on the outer face"),
    _p("hub_length", "length", 30, 2, 150, "disk", "how far the hub stands out from the disk's outer face"),
    _p("bore_diameter", "length", 30, 5, 200, "disk", "diameter of the bore through the disk and hub"),
    # --- bracket (shank)
    _p("bracket_thickness", "length", 10, 2, 60, "bracket",
       "thickness of the bracket plate in the plane of symmetry"),
    _p("bracket_boss_diameter", "length", 60, 10, 300, "bracket",
       "diameter of the plate's rounded lower end around the axle point"),
    _p("axle_diameter", "length", 25, 4, 200, "bracket", "diameter of each stub axle (smaller than the bore)"),
    _p("flange_clearance", "length", 20, 1, 300, "bracket",
       "height of the flange's underside above the disks' highest point"),
    _p("flange_thickness", "length", 12, 2, 60, "bracket", "thickness of the mounting flange"),
    _p("flange_width", "length", 100, 20, 400, "bracket", "width of the mounting flange across the travel (y)"),
    _p("bolt_hole_diameter", "length", 13, 3, 40, "bracket", "diameter of the flange's bolt holes (13 mm for M12)"),
    _p("bolt_spacing_x", "length", 120, 10, 600, "bracket", "bolt-hole spacing along the travel (x)"),
    _p("bolt_spacing_y", "length", 60, 10, 400, "bracket", "bolt-hole spacing across the travel (y)"),
    # --- seed baffle (seed guide)
    _p("seed_baffle_thickness", "length", 16, 1, 80, "seed_baffle",
       "width of the seed baffle across the gap (commercial seed-tube guards 16-24 mm)"),
    _p("seed_baffle_outlet_height", "length", 20, 0, 300, "seed_baffle",
       "height of the seed outlet above the furrow bottom z = -h"),
    _p("seed_baffle_top_length", "length", 60, 5, 400, "seed_baffle",
       "length along the travel of the seed baffle at the flange"),
    _p("seed_baffle_outlet_length", "length", 30, 5, 400, "seed_baffle",
       "length along the travel of the seed baffle at its outlet"),
    # --- soil baffle
    _p("soil_baffle_thickness", "length", 6, 1, 60, "soil_baffle", "thickness of the soil baffle plate"),
    _p("soil_baffle_clearance", "length", 5, 0.5, 100, "soil_baffle",
       "radial gap the soil baffle keeps from both disk rims"),
    _p("soil_baffle_width", "length", 25, 3, 200, "soil_baffle",
       "how far the soil baffle reaches ahead of the disks' foremost point plus its clearance"),
    _p("soil_baffle_lift", "length", 10, 0, 200, "soil_baffle",
       "height of the soil baffle's lower edge above the convergence point m"),
)

PARAMETER_BY_KEY: dict[str, Param] = {p.key: p for p in PARAMETERS}

def unknown_parameter(key: str) -> str:
    """The reason of every error about a parameter key that is not one, with the nearest keys."""
    return f"unknown parameter{did_you_mean(key, PARAMETER_BY_KEY)}; 'opener-cad params' lists them"


def parameter(key: str, option: str | None = None) -> Param:
    """The parameter ``key``; an unknown key is a :class:`ParameterError` naming ``option`` (where the key was
    given as an option's value, as in ``--x disk_angel``) or the key itself."""
    p = PARAMETER_BY_KEY.get(key)
    if p is None:
        raise ParameterError(option or key, key if option else "", unknown_parameter(key))
    return p


#: The thinnest wall or web of material (mm) the relations between parameters may leave
#: (see RELATIONS).
MIN_WALL_MM = 1.0

#: The three factors of the paper's study, in the paper's order.
FACTORS = ("disk_diameter", "disk_angle", "convergence_angle")


@dataclass(frozen=True)
class Relation:
    """A relation between parameters without which the parts cannot be built at all.

    ``holds(d, minimum)`` and ``bound(d, minimum)`` read the values by attribute (a
    :class:`Design`, or arrays of designs: :class:`opener_cad.design_arrays.DesignArrays`
    passes ``numpy.minimum`` and gets one verdict per design), so the one definition serves
    both. ``bound`` is the limit of ``parameter`` that the message names.
    """

    parameter: str
    holds: Callable[[Any, Callable], Any]
    bound: Callable[[Any, Callable], Any]
    message: str  # str.format fields: {bound}, {w} (MIN_WALL_MM) and every parameter key


_W = MIN_WALL_MM

#: Every relation, in the order they are checked. Where a relation leaves a wall or a web of
#: material between two features (the hub's wall round the bore, the ring of flat outer face
#: between the hub and the bevel, the flange between its bolt holes and its edges), that wall must
#: be at least :data:`MIN_WALL_MM` thick: a thinner one makes faces of slivers that the kernel and
#: the mesher cannot treat reliably (docs/frame.md, "The parts").
RELATIONS: tuple[Relation, ...] = (
    Relation("disk_edge_thickness", lambda d, mn: d.disk_edge_thickness <= d.disk_thickness,
             lambda d, mn: d.disk_thickness, "must not exceed disk_thickness ({disk_thickness})"),
    Relation("hub_diameter", lambda d, mn: d.hub_diameter / 2 <= d.disk_diameter / 2 - d.disk_bevel_width - _W,
             lambda d, mn: 2 * (d.disk_diameter / 2 - d.disk_bevel_width - _W),
             "must leave {w} of flat outer face inside the bevel: at most {bound}"),
    Relation("bore_diameter", lambda d, mn: d.bore_diameter <= d.hub_diameter - 2 * _W,
             lambda d, mn: d.hub_diameter - 2 * _W,
             "must leave a hub wall of {w}: at most {bound} (hub_diameter {hub_diameter})"),
    Relation("axle_diameter", lambda d, mn: d.axle_diameter < d.bore_diameter,
             lambda d, mn: d.bore_diameter, "must be below bore_diameter ({bore_diameter})"),
    Relation("depth", lambda d, mn: d.depth < d.disk_diameter / 2,
             lambda d, mn: d.disk_diameter / 2, "must be below the disk radius ({bound})"),
    Relation("bolt_hole_diameter",
             lambda d, mn: d.bolt_hole_diameter <= mn(d.bolt_spacing_x, d.bolt_spacing_y) - _W,
             lambda d, mn: mn(d.bolt_spacing_x, d.bolt_spacing_y) - _W,
             "must leave {w} between the holes: at most {bound}"),
    Relation("bolt_spacing_y", lambda d, mn: d.bolt_spacing_y + d.bolt_hole_diameter <= d.flange_width - 2 * _W,
             lambda d, mn: d.flange_width - d.bolt_hole_diameter - 2 * _W,
             "holes must lie inside the flange, {w} from its edges: at most {bound}"),
)


@dataclass(frozen=True)
class Design:
    """A complete opener design. Lengths in mm, angles in degrees.

    Create it with keyword arguments (floats in mm/deg) or with
    :func:`design_from_mapping` (text with units). Creation validates every
    value against its allowed range and the few relations between parameters
    that the construction needs; a :class:`ParameterError` names the first
    offender.
    """

    name: str = "default"
    disk_diameter: float = PARAMETER_BY_KEY["disk_diameter"].default
    disk_angle: float = PARAMETER_BY_KEY["disk_angle"].default
    convergence_angle: float = PARAMETER_BY_KEY["convergence_angle"].default
    depth: float = PARAMETER_BY_KEY["depth"].default
    disk_thickness: float = PARAMETER_BY_KEY["disk_thickness"].default
    disk_bevel_width: float = PARAMETER_BY_KEY["disk_bevel_width"].default
    disk_edge_thickness: float = PARAMETER_BY_KEY["disk_edge_thickness"].default
    hub_diameter: float = PARAMETER_BY_KEY["hub_diameter"].default
    hub_length: float = PARAMETER_BY_KEY["hub_length"].default
    bore_diameter: float = PARAMETER_BY_KEY["bore_diameter"].default
    bracket_thickness: float = PARAMETER_BY_KEY["bracket_thickness"].default
    bracket_boss_diameter: float = PARAMETER_BY_KEY["bracket_boss_diameter"].default
    axle_diameter: float = PARAMETER_BY_KEY["axle_diameter"].default
    flange_clearance: float = PARAMETER_BY_KEY["flange_clearance"].default
    flange_thickness: float = PARAMETER_BY_KEY["flange_thickness"].default
    flange_width: float = PARAMETER_BY_KEY["flange_width"].default
    bolt_hole_diameter: float = PARAMETER_BY_KEY["bolt_hole_diameter"].default
    bolt_spacing_x: float = PARAMETER_BY_KEY["bolt_spacing_x"].default
    bolt_spacing_y: float = PARAMETER_BY_KEY["bolt_spacing_y"].default
    seed_baffle_thickness: float = PARAMETER_BY_KEY["seed_baffle_thickness"].default
    seed_baffle_outlet_height: float = PARAMETER_BY_KEY["seed_baffle_outlet_height"].default
    seed_baffle_top_length: float = PARAMETER_BY_KEY["seed_baffle_top_length"].default
    seed_baffle_outlet_length: float = PARAMETER_BY_KEY["seed_baffle_outlet_length"].default
    soil_baffle_thickness: float = PARAMETER_BY_KEY["soil_baffle_thickness"].default
    soil_baffle_clearance: float = PARAMETER_BY_KEY["soil_baffle_clearance"].default
    soil_baffle_width: float = PARAMETER_BY_KEY["soil_baffle_width"].default
    soil_baffle_lift: float = PARAMETER_BY_KEY["soil_baffle_lift"].default
    #: Where each value came from ('default', a file path, 'option'), for error messages.
    sources: Mapping[str, str] = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self):
        if not isinstance(self.name, str) or not _valid_name(self.name):
            raise ParameterError("name", self.name,
                                 "a design name of letters, digits, '-', '_' or '.', not starting with '.'")
        for p in PARAMETERS:
            value = getattr(self, p.key)
            src = self.sources.get(p.key)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ParameterError(p.key, value, f"expected a number in {p.unit}", src)
            if math.isnan(value) or math.isinf(value):
                raise ParameterError(p.key, value, f"expected a finite number in {p.allowed()}", src)
            if not p.contains(float(value)):
                raise ParameterError(p.key, format_quantity(value, p.kind),
                                     f"allowed range is {p.allowed()}", src)
            object.__setattr__(self, p.key, float(value))
        self._check_relations()

    def _check_relations(self) -> None:
        """The relations of :data:`RELATIONS`, in order; the first that fails is the error."""
        fmt = lambda v: format_quantity(v, "length")  # noqa: E731
        for rel in RELATIONS:
            if not rel.holds(self, min):
                values = {k: fmt(v) for k, v in self.values().items()}
                raise ParameterError(rel.parameter, values[rel.parameter],
                                     rel.message.format(bound=fmt(rel.bound(self, min)), w=fmt(MIN_WALL_MM),
                                                        **values),
                                     self.sources.get(rel.parameter))

    # --- convenience
    @property
    def radius(self) -> float:
        """R = D/2 in mm."""
        return self.disk_diameter / 2

    def values(self) -> dict[str, float]:
        """Every parameter's value in mm or deg, by key."""
        return {p.key: getattr(self, p.key) for p in PARAMETERS}

    def replace(self, **changes: Any) -> "Design":
        """A copy with some values changed (floats in mm/deg), validated again."""
        return dataclasses.replace(self, **changes)

    def to_report(self) -> dict[str, dict[str, Any]]:
        """``{key: {"value": float, "unit": str}}`` for report.json."""
        return {p.key: {"value": getattr(self, p.key), "unit": p.unit} for p in PARAMETERS}

    def to_toml(self, with_name: bool = True) -> str:
        """The design as a TOML design file, every value with its unit.

        Without the name, a design read from the file takes the file's stem as its name.
        """
        lines = ([f'name = "{self.name}"'] if with_name else
                 ['# name = "..."   (without it, the design takes the file\'s name)']) + [""]
        group = None
        for p in PARAMETERS:
            if p.group != group:
                if group is not None:
                    lines.append("")
                lines.append(f"# {p.group}")
                group = p.group
            lines.append(f'{p.key} = "{getattr(self, p.key):.6g} {p.unit}"')
        return "\n".join(lines) + "\n"


def _valid_name(name: str) -> bool:
    import re

    return bool(re.fullmatch(r"[A-Za-z0-9_\-][A-Za-z0-9_.\-]{0,99}", name))


def design_from_mapping(values: Mapping[str, Any], base: Design | None = None,
                        source: str = "option", name: str | None = None) -> Design:
    """A design from ``{key: text or number}``; keys not given keep ``base``'s values.

    Text is read with its unit ("13.5 in"); a bare number is read in the
    parameter's listed unit (mm or deg). An unknown key is a
    :class:`ParameterError` that lists the nearest known keys.
    """
    base = base or Design()
    changes: dict[str, Any] = {}
    sources = dict(base.sources)
    for key, raw in values.items():
        if key == "name":
            name = str(raw)
            continue
        param = PARAMETER_BY_KEY.get(key)
        if param is None:
            raise ParameterError(key, raw, unknown_parameter(key), source)
        changes[key] = parse_quantity(raw, param.kind, key)
        sources[key] = source
    if name is not None:
        changes["name"] = name
    return dataclasses.replace(base, sources=sources, **changes)


def load_design_file(path: str, base: Design | None = None) -> Design:
    """Read a TOML design file: ``key = "value unit"`` pairs and an optional ``name``.

    Tables (``[disk]``) are allowed for grouping and are flattened; an unknown
    key is refused with the file and its line.
    """
    from pathlib import Path

    from .errors import DesignFileError
    from .tomlfile import read_toml

    p = Path(path)
    text, data = read_toml(p, "design file", lambda reason, line: DesignFileError(str(path), reason, line))
    flat: dict[str, Any] = {}
    for key, value in data.items():
        if isinstance(value, dict):
            for sub, v in value.items():
                flat[sub] = v
        else:
            flat[key] = value
    for key, value in flat.items():
        if key != "name" and key not in PARAMETER_BY_KEY:
            raise DesignFileError(str(path), f"unknown parameter '{key}'{did_you_mean(key, PARAMETER_BY_KEY)}",
                                  _line_of(text, key))
        if isinstance(value, (list, dict)):
            raise DesignFileError(str(path), f"{key}: expected a value such as \"4 mm\"", _line_of(text, key))
    name = flat.pop("name", None)
    if name is None:
        name = p.stem
    try:
        return design_from_mapping(flat, base=base, source=str(path), name=str(name))
    except ParameterError as exc:
        line = _line_of(text, exc.parameter)
        raise DesignFileError(str(path), f"{exc.parameter} = {exc.value}: {exc.allowed}", line) from None


def _line_of(text: str, key: str) -> int | None:
    import re

    for i, line in enumerate(text.splitlines(), start=1):
        if re.match(rf"\s*{re.escape(key)}\s*=", line):
            return i
    return None
