"""Quantities at the boundary: the kinds of quantity, one pint registry, one parser, one formatter.

Inside the program every length is a float in millimetres and every angle a
float in degrees (areas in mm^2, volumes in mm^3); the soil's constants and the
force model's speeds are in SI (Pa, kg/m^3, m/s). Text from a person ("344 mm",
"13.5 in", "0.22 rad", "1 cm^3") is read here, once, by :func:`to_internal`;
:func:`parse_quantity` is the same with the error naming a parameter. Values go
back to people through :func:`format_quantity`. The units of the files the
program writes (mm or m) are :data:`FILE_UNITS`.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from functools import lru_cache


@dataclass(frozen=True)
class Kind:
    """A kind of quantity: its internal unit, the pint unit and dimensionality behind it, an example."""

    unit: str  # the internal unit as people write it ('' for a plain number)
    pint_unit: str  # the same for pint
    dimensionality: str  # '[length]', ... ; 'angle' for angles (pint has no angle dimension); '' for plain
    example: str  # for messages: "a length such as '344 mm' or '13.5 in'"


#: Every kind of quantity the program reads or prints.
KINDS: dict[str, Kind] = {
    "length": Kind("mm", "millimeter", "[length]", "a length such as '344 mm' or '13.5 in'"),
    "angle": Kind("deg", "degree", "angle", "an angle such as '12.9 deg' or '0.22 rad'"),
    "area": Kind("mm^2", "millimeter ** 2", "[length] ** 2", "an area such as '900 mm^2'"),
    "volume": Kind("mm^3", "millimeter ** 3", "[length] ** 3", "a volume such as '0 mm^3'"),
    "count": Kind("", "", "", "a whole number such as '0' or '200000'"),
    "ratio": Kind("", "", "", "a plain number such as '2.5'"),
    "pressure": Kind("Pa", "pascal", "[mass] / [length] / [time] ** 2", "a pressure such as '15 kPa'"),
    "density": Kind("kg/m^3", "kilogram / meter ** 3", "[mass] / [length] ** 3",
                    "a density such as '1450 kg/m^3' or '1.45 g/cm^3'"),
    "speed": Kind("m/s", "meter / second", "[length] / [time]", "a speed such as '1.5 m/s' or '5.4 km/h'"),
    "energy_density": Kind("J/m^3", "joule / meter ** 3", "[mass] / [length] / [time] ** 2",
                           "an energy density such as '1.5e6 J/m^3' or '1.5 MJ/m^3'"),
    "force": Kind("N", "newton", "[mass] * [length] / [time] ** 2", "a force such as '391.2 N' or '0.4 kN'"),
    "time": Kind("s", "second", "[time]", "a time such as '0.35 s' or '20 ms'"),
}

#: The units pint treats as dimensionless that are angles (pint has no angle dimension).
ANGLE_UNITS = frozenset({"radian", "degree", "arcminute", "arcsecond", "turn", "gradian", "milliradian"})

#: Units the mesh files (STL, OBJ) can be written in, and the factor from millimetres to each.
FILE_UNITS: dict[str, float] = {"mm": 1.0, "m": 1e-3}


class QuantityError(ValueError):
    """Text that is not a quantity of the kind asked for; ``reason`` says why, in words."""

    def __init__(self, reason: str):
        self.reason = reason
        super().__init__(reason)


def check_file_units(units: str) -> None:
    """Refuse units that mesh files cannot be written in (one-line :class:`ParameterError`)."""
    if units not in FILE_UNITS:
        from .errors import ParameterError

        raise ParameterError("units", units, f"allowed are {', '.join(FILE_UNITS)}")


def unit_of(kind: str) -> str:
    """The internal unit of ``kind``: 'mm', 'deg', 'mm^2', 'mm^3', or '' for a plain number."""
    return KINDS[kind].unit


@lru_cache(maxsize=1)
def registry():
    """The program's single pint registry (built on first use: pint is slow to load)."""
    import pint

    return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


_NUMBER_FIRST = re.compile(r"^\s*[+-]?(\d|\.\d)")
_IN_UNIT = re.compile(r"^\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*([A-Za-z^0-9/]+)\s*$")

#: Other spellings the fast path reads, by kind: the unit and its exact factor to the internal unit
#: (decimal prefixes of the soil files' units; pint reads every other unit).
FAST_UNITS: dict[str, dict[str, float]] = {
    "pressure": {"kPa": 1e3, "MPa": 1e6, "GPa": 1e9},
    "energy_density": {"MJ/m^3": 1e6, "kJ/m^3": 1e3},
    "force": {"kN": 1e3},
    "time": {"ms": 1e-3},
    "density": {"g/cm^3": 1e3},
    "speed": {"km/h": 1 / 3.6},
}


def in_internal_unit(text: str, unit: str) -> float | None:
    """The number of ``text`` if it is written as "<number> <unit>" in exactly ``unit``, else None.

    A fast path that spares building pint's registry (about 0.4 s) for the common
    case of a value already in the internal unit ("1.6 mm", "20 deg", "0 mm^3").
    """
    match = _IN_UNIT.match(text)
    if match and match.group(2) == unit:
        return float(match.group(1))
    return None


def _in_fast_unit(text: str, kind: str) -> float | None:
    """The value of ``text`` in the internal unit of ``kind`` where it is written in one of
    :data:`FAST_UNITS`, else None."""
    match = _IN_UNIT.match(text)
    factor = FAST_UNITS.get(kind, {}).get(match.group(2)) if match else None
    return float(match.group(1)) * factor if factor is not None else None


def to_internal(text: object, kind: str, bare_number: bool = True) -> float:
    """``text`` as a quantity of ``kind``, in the kind's internal unit.

    A bare number (``344``, ``"344"``) is read in the internal unit when
    ``bare_number``; otherwise it is refused for a kind with a unit (rule decks
    ask for the unit inline). Raises :class:`QuantityError` for anything else that
    is not a finite quantity of the kind.
    """
    spec = KINDS[kind]
    if isinstance(text, bool) or not isinstance(text, (int, float, str)):
        raise QuantityError(f"{text!r} is not a quantity; expected {spec.example}")
    if isinstance(text, str):
        s = text.strip()
        if not s:
            raise QuantityError(f"{text!r} is not a quantity; expected {spec.example}")
        try:
            number: float | None = float(s)
        except ValueError:
            number = None
    else:
        s, number = repr(text), float(text)
    if number is not None:
        if spec.unit and not bare_number:
            raise QuantityError(f"bare number {s}: write the unit inline, e.g. {spec.example}")
        return _finite(number, spec)
    if not spec.unit:
        raise QuantityError(f"'{s}': a {kind} is a plain number, expected {spec.example}")
    fast = in_internal_unit(s, spec.unit)
    if fast is None:
        fast = _in_fast_unit(s, kind)
    if fast is not None:
        return _finite(fast, spec)
    if not _NUMBER_FIRST.match(s):
        raise QuantityError(f"'{s}' is not a number with a unit; expected {spec.example}")
    return _finite(_with_pint(s, kind, spec), spec)


def _with_pint(s: str, kind: str, spec: Kind) -> float:
    ureg = registry()
    try:
        q = ureg.Quantity(s.replace("^", "**"))
    except Exception as exc:  # pint's parser raises a zoo of types on junk
        detail = str(exc).strip().splitlines()[0][:80] if str(exc).strip() else type(exc).__name__
        raise QuantityError(f"bad unit or number in '{s}' ({detail}); expected {spec.example}") from None
    if not isinstance(q, ureg.Quantity) or not isinstance(q.magnitude, (int, float)):
        raise QuantityError(f"'{s}' is not a single quantity; expected {spec.example}")
    is_angle = str(q.units) in ANGLE_UNITS
    if spec.dimensionality == "angle":
        ok = is_angle
    else:
        ok = not q.dimensionless and q.check(spec.dimensionality)
    if not ok:
        found = "an angle" if is_angle else f"in '{q.units:~}'"
        raise QuantityError(f"wrong unit: '{s}' is {found}, not {'an' if kind[0] in 'aeiou' else 'a'} {kind}; "
                            f"expected {spec.example}")
    return float(q.to(spec.pint_unit).magnitude)


def _finite(value: float, spec: Kind) -> float:
    if math.isnan(value) or math.isinf(value):
        raise QuantityError(f"{value} is not a finite number; expected {spec.example}")
    return value


def parse_quantity(text: object, kind: str, parameter: str = "value") -> float:
    """:func:`to_internal` for a named parameter (bare numbers in the internal unit).

    Raises :class:`~opener_cad.errors.ParameterError` naming ``parameter``.
    """
    try:
        return to_internal(text, kind)
    except QuantityError as exc:
        from .errors import ParameterError

        raise ParameterError(parameter, text if str(text).strip() else repr(text), exc.reason) from None


def format_quantity(value: float | None, kind: str, digits: int = 4) -> str:
    """'344 mm', '12.9 deg', '0 mm^3', '3' (a count), 'n/a' (None or NaN): a value for people."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "n/a"
    unit = unit_of(kind)
    text = f"{int(round(value))}" if kind == "count" else f"{value:.{digits}g}"
    return f"{text} {unit}" if unit else text
