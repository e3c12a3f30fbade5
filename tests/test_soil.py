"""The soil-file loader: the shipped default, each reader's schema, units, file:line errors."""

from __future__ import annotations

import hashlib

import pytest

from opener_cad.forces.model import MECHANICS_KEYS, mechanics
from opener_cad.soil import TABLE, SoilFileError, SoilKey, load_soil

MECHANICS = {"mechanics": MECHANICS_KEYS}


def test_default_soil_has_every_mechanics_key_with_source_and_flags():
    soil = load_soil(sections=MECHANICS)
    mech = soil.section("mechanics")
    assert set(mech) == {k.name for k in MECHANICS_KEYS}
    for c in mech.values():
        assert c.source and c.line and c.judgement  # the paper prints none of them as a measurement
    assert mech["cohesion"].magnitude == pytest.approx(15e3) and mech["cohesion"].unit == "Pa"
    assert mech["bulk_density"].unit == "kg/m^3" and mech["internal_friction_angle"].unit == "deg"
    assert soil.sha256 == hashlib.sha256(open(soil.path, "rb").read()).hexdigest()
    k = mechanics()
    assert k.rho == 1450.0 and k.mu == 0.5 and k.c == 15e3


def write(tmp_path, body, head="format = 1\n[mechanics]\n"):
    p = tmp_path / "s.toml"
    p.write_text(head + body)
    return p


GOOD = "\n".join(f'{k.name} = {{ value = "{v}", source = "x" }}' for k, v in zip(
    MECHANICS_KEYS, ["1.4 g/cm^3", "15 kPa", "30 deg", "0.5", "2 kPa", "1", "30 deg"]))


@pytest.mark.parametrize("body, line, words", [
    (GOOD.replace("15 kPa", "15 mm"), 4, "wrong unit"),
    (GOOD.replace("cohesion", "cohesoin"), 4, "did you mean cohesion"),
    (GOOD.replace('"30 deg", source = "x"', '"30", source = "x"', 1), 5, "bare number"),
    (GOOD.replace('source = "x"', 'source = ""', 1), 3, "needs a source"),
    (GOOD.replace('value = "0.5"', 'valeu = "0.5"'), 6, "unknown field 'valeu' (did you mean value?)"),
    (GOOD.replace('value = "0.5"', 'value = "0.5 m"'), 6, "a ratio is a plain number"),
    (GOOD + "\nbroken = [\nx = 1\n", 11, "TOML syntax error"),
    ("\n".join(GOOD.splitlines()[1:]), 2, "missing required key 'bulk_density'"),
])
def test_malformed_soil_files_name_the_line(tmp_path, body, line, words):
    with pytest.raises(SoilFileError) as exc:
        load_soil(write(tmp_path, body), sections=MECHANICS)
    assert exc.value.line == line and words in exc.value.reason, str(exc.value)
    assert str(exc.value).startswith(f"{exc.value.path}:{line}: ") and "\n" not in str(exc.value)


def test_good_file_and_converted_units(tmp_path):
    s = load_soil(write(tmp_path, GOOD), sections=MECHANICS)
    assert s.value("mechanics", "bulk_density") == pytest.approx(1400.0)
    assert s.value("mechanics", "cohesion") == pytest.approx(15000.0)


def test_a_missing_section_and_bad_top_level_keys(tmp_path):
    with pytest.raises(SoilFileError, match=r"no \[mechanics\] section: it needs bulk_density, cohesion"):
        load_soil(write(tmp_path, "", head="format = 1\n"), sections=MECHANICS)
    with pytest.raises(SoilFileError, match="unknown top-level key 'nmae' \\(did you mean name\\?\\)") as exc:
        load_soil(write(tmp_path, GOOD, head='format = 1\nnmae = "x"\n[mechanics]\n'), sections=MECHANICS)
    assert exc.value.line == 2
    with pytest.raises(SoilFileError, match="format = 2: this program reads format = 1"):
        load_soil(write(tmp_path, GOOD, head="format = 2\n[mechanics]\n"), sections=MECHANICS)
    with pytest.raises(SoilFileError, match="no such soil file or shipped soil \\(did you mean default\\?\\)"):
        load_soil("defualt", sections=MECHANICS)


DEM = {"demtest": (SoilKey("particle_density", "density", True, "rho_p"),
                   SoilKey("calibration", TABLE, False, "provenance of the calibration"))}


def test_each_reader_checks_only_the_sections_it_asks_for(tmp_path):
    """Whether a file is valid for a reader depends on the file and that reader's schema alone: another
    reader's section is kept as read, whatever it holds, and checked only by its own reader."""
    p = tmp_path / "d.toml"
    dem_section = ('\n[demtest]\nparticle_density = { value = "2.29 g/cm^3", source = "Table 1", calibrated = false }\n'
                   '[demtest.calibration]\ntargets = ["repose"]\n')
    p.write_text("format = 1\n[mechanics]\n" + GOOD + dem_section)
    dem = load_soil(p, sections=DEM)
    assert dem.value("demtest", "particle_density") == pytest.approx(2290.0)
    assert dem.tables["demtest.calibration"] == {"targets": ["repose"]}
    assert "mechanics" in dem.other and "mechanics" not in dem.sections  # kept as read, not checked
    mech = load_soil(p, sections=MECHANICS)
    assert "demtest" in mech.other and mech.value("mechanics", "cohesion") == pytest.approx(15e3)
    both = load_soil(p, sections={**MECHANICS, **DEM})
    assert set(both.sections) == {"mechanics", "demtest"} and not both.other
    # a typo in one reader's section fails that reader only
    p.write_text(p.read_text().replace("particle_density =", "particle_densty ="))
    with pytest.raises(SoilFileError, match="did you mean particle_density"):
        load_soil(p, sections=DEM)
    assert load_soil(p, sections=MECHANICS).value("mechanics", "adhesion") == pytest.approx(2e3)
