import math

import pytest

from opener_cad.errors import ParameterError
from opener_cad.units import parse_quantity


@pytest.mark.parametrize("text, kind, expected", [
    ("344 mm", "length", 344.0),
    ("13.5 in", "length", 13.5 * 25.4),
    ("0.344 m", "length", 344.0),
    ("34.4cm", "length", 344.0),
    ("12.9 deg", "angle", 12.9),
    ("12.9°", "angle", 12.9),
    ("0.22 rad", "angle", math.degrees(0.22)),
    ("344", "length", 344.0),
    (12.9, "angle", 12.9),
    ("  40 mm ", "length", 40.0),
])
def test_quantities_are_read_in_internal_units(text, kind, expected):
    assert parse_quantity(text, kind, "x") == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("text, kind", [
    ("344 kg", "length"), ("3 mm", "angle"), ("5 percent", "angle"), ("abc", "length"), ("", "length"),
    ("nan", "length"), ("inf", "angle"), ("mm", "length"), ("12 deg deg", "angle"), (True, "length"),
    ("1e999", "length"), ("3 m/s", "length"),
])
def test_bad_quantities_name_the_parameter(text, kind):
    with pytest.raises(ParameterError) as info:
        parse_quantity(text, kind, "disk_diameter")
    assert info.value.parameter == "disk_diameter"
    assert str(info.value).startswith("disk_diameter")
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("text, kind", [("1.6 mm", "length"), ("-3e2 mm", "length"), (".5 deg", "angle"),
                                        ("20deg", "angle"), ("0 mm", "length"), ("1.25E-3 mm", "length")])
def test_fast_path_for_internal_units_agrees_with_pint(text, kind):
    from opener_cad.units import in_internal_unit, registry, unit_of

    fast = in_internal_unit(text, unit_of(kind))
    assert fast is not None
    slow = registry().Quantity(text).to(unit_of(kind)).magnitude
    assert fast == pytest.approx(slow, rel=1e-15)
    assert parse_quantity(text, kind, "x") == fast


def test_fast_path_leaves_other_units_to_pint():
    from opener_cad.units import in_internal_unit

    assert in_internal_unit("1.6 in", "mm") is None
    assert in_internal_unit("1.6 mm mm", "mm") is None
    assert in_internal_unit("mm", "mm") is None


@pytest.mark.parametrize("kind", ["pressure", "density", "speed", "energy_density", "force", "time"])
def test_fast_path_for_the_soil_units_agrees_with_pint(kind):
    """Each spelling of FAST_UNITS (and the internal unit itself) reads as pint reads it."""
    from opener_cad.units import FAST_UNITS, KINDS, registry, to_internal

    for unit in [KINDS[kind].unit, *FAST_UNITS[kind]]:
        text = f"12.5 {unit}"
        slow = registry().Quantity(text.replace("^", "**")).to(KINDS[kind].pint_unit).magnitude
        assert to_internal(text, kind) == pytest.approx(slow, rel=1e-15), text
    with pytest.raises(Exception):
        to_internal("12.5 kg", kind)
