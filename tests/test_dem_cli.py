"""``opener-cad dem``: export with a mesh budget, check, deck; bad input is one line, exit 2, nothing written."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from opener_cad.cli import app


@pytest.fixture(scope="module")
def runner():
    return CliRunner()


def _one_line_error(result):
    text = (result.stderr if hasattr(result, "stderr") else result.output).strip()
    lines = [line for line in text.splitlines() if line.strip()]
    assert len(lines) == 1, text
    assert lines[0].startswith("opener-cad: error:"), text
    return lines[0]


def test_export_with_budget_and_step_parts(runner, tmp_path):
    import cadquery as cq

    out = tmp_path / "exp"
    result = runner.invoke(app, ["dem", "export", "--out", str(out), "--max-edge", "25 mm", "--step-parts"])
    assert result.exit_code == 0, result.output
    assert "max edge 25 mm" in result.output and "total" in result.output
    manifest = json.loads((out / "manifest.json").read_text())
    for p in manifest["parts"]:
        assert set(p["files"]) == {"stl", "obj", "step"}
        assert manifest["units"]["files"][p["name"]]["step"] == "mm"
        assert f"{p['name']:<12} {p['triangles']:>9}" in result.output
    disk = cq.importers.importStep(str(out / "disk_left.step")).val()
    assert disk.Volume() == pytest.approx(manifest["parts"][0]["volume_mm3"], rel=1e-6)
    checked = runner.invoke(app, ["dem", "check", str(out)])
    assert checked.exit_code == 0, checked.output
    assert checked.output.count("pass") == 5


def test_check_fails_on_a_sliver_mesh(runner, default_output, tmp_path):
    """A build folder whose bracket STL is OCCT's plain tessellation: exit 1, the rule named."""
    import shutil

    from opener_cad.exporters.stl import write_stl
    from opener_cad.mesh.occt import tessellate
    from opener_cad.parts import build_parts
    from opener_cad.design import Design

    folder = tmp_path / "b"
    shutil.copytree(default_output, folder)
    write_stl(folder / "bracket.stl", tessellate(build_parts(Design())["bracket"]), part="bracket")
    result = runner.invoke(app, ["dem", "check", str(folder)])
    assert result.exit_code == 1
    assert "bracket" in result.output and "below 0.5 deg" in result.output


def test_liggghts_deck_written_and_not_overwritten_without_force(runner, default_output, tmp_path):
    deck = tmp_path / "deck"
    result = runner.invoke(app, ["dem", "liggghts", str(default_output), "--out", str(deck), "--scale", "0.3",
                                 "--steps", "50"])
    assert result.exit_code == 0, result.output
    text = (deck / "in.opener").read_text()
    assert "scale 0.001" in text and "run 50" in text
    # linear movers come before the rotations
    assert text.index("linear 1.5 0 0") < text.index("rotate origin")
    before = (deck / "in.opener").read_bytes()
    again = runner.invoke(app, ["dem", "liggghts", str(default_output), "--out", str(deck), "--steps", "7"])
    assert again.exit_code == 2
    assert "exists" in _one_line_error(again)
    assert (deck / "in.opener").read_bytes() == before


@pytest.mark.parametrize("args, word", [
    (["dem", "export", "--tolerance", "0"], "tolerance"),
    (["dem", "export", "--tolerance", "0 mm"], "tolerance"),
    (["dem", "export", "--max-edge", "0 mm"], "max_edge"),
    (["dem", "export", "--units", "inch"], "units"),
    (["dem", "edem", "x"], "unknown engine"),
    (["dem", "yade", "x"], "unknown engine"),
])
def test_bad_input_is_one_line_exit_2_and_nothing_written(runner, tmp_path, args, word):
    out = tmp_path / "out"
    result = runner.invoke(app, args + (["--out", str(out)] if args[1] == "export" else []))
    assert result.exit_code == 2
    assert word in _one_line_error(result)
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []


def test_unwritable_output_folder(runner, tmp_path):
    blocker = tmp_path / "file.txt"
    blocker.write_text("not a folder")
    result = runner.invoke(app, ["dem", "export", "--out", str(blocker / "out")])
    assert result.exit_code == 2
    assert "cannot write" in _one_line_error(result)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file.txt"]


@pytest.mark.parametrize("extra, word", [(["--scale", "0"], "scale"), (["--scale", "2"], "scale"),
                                         (["--steps", "0"], "steps"), (["--particle-diameter", "0.1 mm"],
                                                                       "particle_diameter")])
def test_bad_deck_options(runner, default_output, tmp_path, extra, word):
    deck = tmp_path / "deck"
    result = runner.invoke(app, ["dem", "liggghts", str(default_output), "--out", str(deck)] + extra)
    assert result.exit_code == 2
    assert word in _one_line_error(result)
    assert not deck.exists()


def test_deck_for_a_folder_without_manifest(runner, tmp_path):
    result = runner.invoke(app, ["dem", "liggghts", str(tmp_path)])
    assert result.exit_code == 2
    assert "manifest.json" in _one_line_error(result)
    assert list(tmp_path.iterdir()) == []


def test_a_build_in_metres_gives_metre_files_and_a_deck_without_scaling(runner, tmp_path):
    import numpy as np

    from opener_cad.pipeline import build_to_folder
    from opener_cad.design import Design
    from opener_cad.exporters.obj import read_obj

    out = tmp_path / "m"
    build_to_folder(Design(), out, units="m")
    manifest = json.loads((out / "manifest.json").read_text())
    assert {manifest["units"]["files"][p["name"]]["obj"] for p in manifest["parts"]} == {"m"}
    v, _ = read_obj(out / "disk_left.obj")
    from opener_cad.parts import build_parts

    assert np.ptp(v[:, 0]) == pytest.approx(build_parts(Design())["disk_left"].BoundingBox().xlen * 1e-3, rel=1e-3)
    result = runner.invoke(app, ["dem", "liggghts", str(out), "--scale", "0.3", "--steps", "10"])
    assert result.exit_code == 0, result.output
    text = (out / "liggghts" / "in.opener").read_text()
    assert "disk_left.stl type 2 scale 1 stress on" in text
