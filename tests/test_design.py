import math

import pytest

from opener_cad.design import (FACTORS, PARAMETER_BY_KEY, PARAMETERS, Design, design_from_mapping,
                               load_design_file)
from opener_cad.errors import DesignFileError, ParameterError


def test_defaults_are_the_papers_optimum():
    d = Design()
    assert (d.disk_diameter, d.disk_angle, d.convergence_angle, d.depth) == (344.0, 12.9, 58.4, 40.0)
    assert FACTORS == ("disk_diameter", "disk_angle", "convergence_angle")


def test_every_parameter_has_unit_default_range_and_description():
    for p in PARAMETERS:
        assert p.unit in ("mm", "deg")
        assert p.description
        assert p.contains(p.default), p.key
        assert getattr(Design(), p.key) == p.default


def test_allowed_ranges_are_wider_than_the_papers():
    D, phi, beta = (PARAMETER_BY_KEY[k] for k in FACTORS)
    assert D.contains(320) and D.contains(400)
    assert phi.contains(10) and phi.contains(20) and not phi.contains(0) and not phi.contains(60)
    assert beta.contains(55) and beta.contains(75)


@pytest.mark.parametrize("key, value", [
    ("disk_diameter", -344), ("disk_diameter", 0), ("disk_angle", 0), ("disk_angle", 60),
    ("disk_angle", math.nan), ("convergence_angle", 90), ("depth", 0), ("disk_thickness", math.inf),
    ("disk_diameter", "344"),
])
def test_out_of_range_values_are_refused_on_creation(key, value):
    with pytest.raises(ParameterError) as info:
        Design(**{key: value})
    assert info.value.parameter == key


@pytest.mark.parametrize("changes, offender", [
    ({"disk_edge_thickness": 5, "disk_thickness": 4}, "disk_edge_thickness"),
    ({"axle_diameter": 40, "bore_diameter": 30}, "axle_diameter"),
    ({"hub_diameter": 340}, "hub_diameter"),
    ({"depth": 180}, "depth"),
])
def test_relations_between_parameters_are_checked(changes, offender):
    with pytest.raises(ParameterError) as info:
        Design(**changes)
    assert info.value.parameter == offender


def test_values_with_units_from_a_mapping():
    d = design_from_mapping({"disk_diameter": "15 in", "disk_angle": "0.25 rad", "depth": 50})
    assert d.disk_diameter == pytest.approx(381.0)
    assert d.disk_angle == pytest.approx(math.degrees(0.25))
    assert d.depth == 50.0


def test_unknown_key_suggests_the_nearest():
    with pytest.raises(ParameterError) as info:
        design_from_mapping({"disk_diamter": "344 mm"})
    assert "disk_diameter" in str(info.value)


def test_design_file_round_trip(tmp_path):
    d = Design(name="wide", disk_diameter=381.0, disk_angle=15.5, seed_baffle_thickness=20.0)
    path = tmp_path / "wide.toml"
    path.write_text(d.to_toml())
    back = load_design_file(str(path))
    assert back == d


def test_design_file_tables_and_units(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text('[factors]\ndisk_diameter = "13.5 in"\ndisk_angle = "14 deg"\n[disk]\ndisk_thickness = 3\n')
    d = load_design_file(str(path))
    assert d.name == "mine"
    assert d.disk_diameter == pytest.approx(342.9)
    assert d.disk_thickness == 3.0


@pytest.mark.parametrize("text, line, word", [
    ('disk_diameter = "344 mm"\nbogus = "3 mm"\n', 2, "bogus"),
    ('disk_diameter = "344 kg"\n', 1, "disk_diameter"),
    ('disk_angle = "70 deg"\n', 1, "disk_angle"),
    ('disk_diameter = = 3\n', None, "TOML"),
])
def test_bad_design_files_name_file_line_and_reason(tmp_path, text, line, word):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(DesignFileError) as info:
        load_design_file(str(path))
    assert info.value.path == str(path)
    assert word in str(info.value)
    if line is not None:
        assert info.value.line == line
        assert f"{path}:{line}:" in str(info.value)


def test_unreadable_design_file(tmp_path):
    with pytest.raises(DesignFileError) as info:
        load_design_file(str(tmp_path / "missing.toml"))
    assert "cannot read" in str(info.value)


def test_bad_names_are_refused():
    with pytest.raises(ParameterError):
        Design(name="../escape")
    with pytest.raises(ParameterError):
        Design(name="")


def test_the_design_has_a_field_for_every_parameter_with_its_default():
    """Design's fields are written out (for readers and type checkers); they must match the table."""
    import dataclasses

    fields = {f.name: f.default for f in dataclasses.fields(Design) if f.name not in ("name", "sources")}
    assert list(fields) == [p.key for p in PARAMETERS]
    assert all(fields[p.key] == p.default for p in PARAMETERS)
