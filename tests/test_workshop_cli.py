"""``opener-cad workshop`` and ``build --workshop``: the folder, bad input (one line, exit 2, nothing written),
and a failure half-way leaves nothing behind."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from opener_cad.cli import app

FILES = {"parts.pdf", "disk.svg", "bracket.svg", "seed_baffle.svg", "soil_baffle.svg", "disk_blank.dxf",
         "bracket_plate.dxf", "flange.dxf", "seed_baffle.dxf", "soil_baffle.dxf", "bom.csv"}


def run(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


@pytest.fixture(scope="module")
def build_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("ws") / "b"
    result = run("build", "--out", out)
    assert result.exit_code == 0, result.output
    return out


def one_line_error(result, *words):
    assert result.exit_code == 2, result.output
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("opener-cad: error: "), result.output
    for w in words:
        assert w in lines[0], (w, lines[0])


def test_workshop_of_a_build_folder(build_dir):
    result = run("workshop", build_dir)
    assert result.exit_code == 0, result.output
    assert "4 part drawings" in result.output and "5 DXF cutting files" in result.output
    assert {p.name for p in (build_dir / "workshop").iterdir()} == FILES
    before = (build_dir / "workshop" / "bom.csv").stat().st_mtime_ns
    again = run("workshop", build_dir)  # exists: refused, untouched
    one_line_error(again, "exists already", "--force")
    assert (build_dir / "workshop" / "bom.csv").stat().st_mtime_ns == before
    assert run("workshop", build_dir, "--force").exit_code == 0
    one_line_error(run("workshop", build_dir, "--disk-angle", "10", "--force"), "--disk-angle", "build folder")


def test_bad_input_writes_nothing(tmp_path):
    out = tmp_path / "o"
    one_line_error(run("workshop", "--disk-diameter", "10 mm", "--out", out), "disk_diameter", "allowed")
    one_line_error(run("workshop", "--disk-diameter", "344 kg", "--out", out), "disk_diameter")
    one_line_error(run("workshop", tmp_path / "missing.toml", "--out", out), "missing.toml")
    deck = tmp_path / "deck.toml"
    deck.write_text('format = 1\ngeneral_tolerance = "coarse"\n')
    one_line_error(run("workshop", "--rules", deck, "--out", out), "deck.toml:2", "ISO 2768")
    not_a_build = tmp_path / "empty"
    not_a_build.mkdir()
    one_line_error(run("workshop", not_a_build), "report.json")
    assert not out.exists() and list(not_a_build.iterdir()) == []
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []


def test_build_with_workshop_and_a_deck(tmp_path):
    deck = tmp_path / "fine.toml"
    deck.write_text('format = 1\nextends = "default"\ngeneral_tolerance = "ISO 2768-f"\n')
    out = tmp_path / "b"
    result = run("build", "--out", out, "--workshop", "--rules", deck)
    assert result.exit_code == 0, result.output
    assert f"wrote {out / 'workshop'}/" in result.output
    assert {p.name for p in (out / "workshop").iterdir()} == FILES
    assert 'data-field="general_tolerance">ISO 2768-f<' in (out / "workshop" / "disk.svg").read_text()
    assert "## Bill of materials" in (out / "report.md").read_text()


def test_a_failure_half_way_leaves_no_folder(build_dir, monkeypatch):
    import opener_cad.exporters.atomic as atomic
    from opener_cad.pipeline import workshop_build_folder

    target = build_dir / "workshop"
    if not target.exists():  # the tests of this file may run in other processes
        workshop_build_folder(build_dir)
    real = atomic.write_bytes_atomic
    written = []

    def failing(path, data):
        if len(written) == 3:
            raise OSError(28, "No space left on device")
        written.append(path)
        real(path, data)

    monkeypatch.setattr(atomic, "write_bytes_atomic", failing)
    before = sorted(p.name for p in build_dir.iterdir())
    with pytest.raises(OSError):
        workshop_build_folder(build_dir, force=True)
    assert len(written) == 3
    assert sorted(p.name for p in build_dir.iterdir()) == before  # the old workshop/ stands, no partial folder
    assert {p.name for p in target.iterdir()} == FILES
