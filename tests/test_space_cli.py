"""The map, sweep and forces commands: outputs, bad input (one line, exit 2, nothing written), no CadQuery."""

from __future__ import annotations

import csv
import json
import subprocess
import sys

import numpy as np
import pytest
from typer.testing import CliRunner

from opener_cad.cli import app

runner = CliRunner()


def run(*args):
    return runner.invoke(app, [str(a) for a in args])


def test_map_writes_every_figure_and_the_grid(tmp_path):
    out = tmp_path / "map"
    r = run("map", "--x", "disk_angle", "--y", "disk_diameter", "--at", "convergence_angle=58.4 deg",
            "--seed-baffle-thickness", "16,20,24", "--resolution", "20", "--out", out)
    assert r.exit_code == 0, r.output
    names = {p.name for p in out.iterdir()}
    assert {"clearance.png", "eq20_width.png", "surface_width.png", "m_above_surface.png", "y1_analytic.png",
            "grid.csv", "grid.json"} <= names
    rows = list(csv.DictReader(open(out / "grid.csv")))
    assert len(rows) == 3 * 20 * 20
    assert {"disk_angle", "disk_diameter", "seed_baffle_thickness", "clearance.seed_baffle.disk",
            "furrow.eq20_width", "furrow.surface_width", "analytic.Y1_resistance_N", "feasible"} <= set(rows[0])
    data = json.loads((out / "grid.json").read_text())
    assert data["clearance_limits_mm"][0] == 1.6 and len(data["feasible_fraction"]) == 3
    # thicker baffles fit in less of the map
    assert data["feasible_fraction"][0] >= data["feasible_fraction"][1] >= data["feasible_fraction"][2]
    # the JSON's arrays: 2-D where a figure is the same for every thickness (b), 3-D where it is not
    figs = data["figures"]
    assert len(data["x_values"]) == len(data["y_values"]) == 20
    assert np.shape(figs["furrow.eq20_width"]) == (20, 20) and np.shape(figs["feasible"]) == (3, 20, 20)
    assert np.shape(figs["clearance.seed_baffle.disk"]) == (3, 20, 20)
    # a row of the CSV is the closed form of its design, and the JSON says the same
    from opener_cad.frame import eq20_width

    row = rows[3 * 20 * 20 - 1]  # the last thickness, the last y, the last x
    assert [float(row[k]) for k in ("seed_baffle_thickness", "disk_diameter", "disk_angle")] == [24, 400, 20]
    assert float(row["furrow.eq20_width"]) == pytest.approx(float(eq20_width(400, 20, 58.4)), rel=1e-5)
    assert float(row["clearance.seed_baffle.disk"]) == pytest.approx(figs["clearance.seed_baffle.disk"][2][19][19],
                                                                     rel=1e-5)
    assert int(row["feasible"]) == figs["feasible"][2][19][19] == 1


def test_map_over_the_thickness_itself(tmp_path):
    """With seed_baffle_thickness on an axis there is no list: one boundary, 2-D arrays."""
    out = tmp_path / "t"
    r = run("map", "--x", "seed_baffle_thickness", "--y", "disk_angle", "--resolution", "12", "--out", out)
    assert r.exit_code == 0, r.output
    rows = list(csv.DictReader(open(out / "grid.csv")))
    assert len(rows) == 144 and list(rows[0])[:2] == ["disk_angle", "seed_baffle_thickness"]
    data = json.loads((out / "grid.json").read_text())
    assert data["list"]["values"] == [] and np.shape(data["figures"]["feasible"]) == (12, 12)
    assert 0 < data["feasible_fraction"][0] < 1  # the boundary crosses the map
    r = run("map", "--x", "seed_baffle_thickness", "--y", "disk_angle", "--seed-baffle-thickness", "16",
            "--out", tmp_path / "u")
    assert r.exit_code == 2 and "on an axis" in r.output and not (tmp_path / "u").exists()


def test_sweep_csv_rows_can_be_checked(tmp_path):
    out = tmp_path / "s.csv"
    r = run("sweep", "--samples", "50", "--seed", "7", "--out", out)
    assert r.exit_code == 0, r.output
    rows = list(csv.DictReader(open(out)))
    assert len(rows) == 50 and "clearance.seed_baffle.disk" in rows[0] and "disk_thickness" in rows[0]
    from opener_cad.design import Design, PARAMETERS

    d = Design(**{p.key: float(rows[0][p.key]) for p in PARAMETERS})  # a row is a design
    assert d.disk_diameter == pytest.approx(float(rows[0]["disk_diameter"]))
    r2 = run("sweep", "--samples", "50", "--seed", "7", "--format", "json")
    data = json.loads(r2.output)
    assert data["rules"]["seed_baffle.disk_clearance"]["pass"] + data["rules"]["seed_baffle.disk_clearance"]["fail"] \
        + data["rules"]["seed_baffle.disk_clearance"]["undetermined"] == 50
    assert "errors" in data["overall"] and "furrow.surface_width" in data["extremes"]
    # the same seed draws the same designs
    assert json.loads(run("sweep", "--samples", "50", "--seed", "7", "--format", "json").output) == data


def test_forces_json_for_a_design_file_and_a_build_folder(tmp_path, default_output):
    design = tmp_path / "d.toml"
    design.write_text('disk_diameter = "360 mm"\n')
    r = run("forces", design, "--format", "json")
    assert r.exit_code == 0, r.output
    data = json.loads(r.output)
    assert data["Y1_resistance_N"] > 0 and data["design"] == "d"
    units = {c["key"]: c["unit"] for c in data["components"]}
    assert units["cutting_force"] == "N" and units["contact_area"] == "m^2"
    r = run("forces", default_output, "--format", "json")
    folder = json.loads(r.output)
    assert "manifest.json" in folder["geometry_sources"]["mass_disks_kg"]
    manifest = json.loads((default_output / "manifest.json").read_text())
    masses = {p["name"]: p["mass_kg"] for p in manifest["parts"]}
    by_key = {c["key"]: c["value"] for c in folder["components"]}
    assert by_key["mass_total"] == pytest.approx(masses["disk_left"] + masses["disk_right"] + masses["bracket"])
    r_md = run("forces", default_output, "--format", "md")
    assert r_md.exit_code == 0 and "| `cutting_force` |" in r_md.output
    text = run("forces", "--speed", "5.4 km/h")
    assert text.exit_code == 0 and "speed 1.5 m/s" in text.output and "Y1_resistance_N = " in text.output


@pytest.mark.parametrize("args, words", [
    (("map", "--x", "disk_angel", "--y", "disk_diameter"), "did you mean disk_angle"),
    (("map", "--x", "disk_angle", "--y", "disk_diameter", "--x-range", "0 deg,70 deg"), "outside the allowed range"),
    (("map", "--x", "disk_angle", "--y", "disk_diameter", "--resolution", "1"), "empty grid"),
    (("map", "--x", "disk_angle", "--y", "disk_diameter", "--x-range", "15 deg,12 deg"), "empty range"),
    (("map", "--x", "disk_angle", "--y", "disk_diameter", "--at", "convergence_angle=99 deg"), "allowed range"),
    (("map", "--x", "disk_angle", "--y", "disk_diameter", "--soil", "SOIL"), "wrong unit"),
    (("sweep", "--samples", "0"), "empty sweep"),
    (("sweep", "--samples", "5", "--range", "disk_diameter=100 mm,400 mm"), "outside the allowed range"),
    (("forces", "--soil", "SOIL"), "wrong unit"),
    (("forces", "--speed", "3 kg"), "not a speed"),
    (("forces", "--speed", "0 m/s"), "above 0 m/s"),
    (("forces", "--soil", "loam"), "no such soil file or shipped soil"),
    (("forces", "FOLDER"), "no manifest.json"),
    (("sweep", "--samples", "5", "--format", "xml"), "--format = xml"),
    (("map", "--x", "disk_angle", "--y", "disk_angle"), "must differ from --x"),
    (("map", "--x", "disk_angle", "--y", "disk_diameter", "--seed-baffle-thickness", ","), "an empty list"),
])
def test_bad_input_is_one_line_exit_2_nothing_written(tmp_path, args, words):
    bad_soil = tmp_path / "bad.toml"
    bad_soil.write_text('format = 1\n[mechanics]\ncohesion = { value = "15 mm", source = "x" }\n')
    out = tmp_path / "out"
    (tmp_path / "folder").mkdir()
    args = tuple(str(bad_soil) if a == "SOIL" else str(tmp_path / "folder") if a == "FOLDER" else a for a in args)
    extra = ("--out", out) if args[0] in ("map",) else (("--out", tmp_path / "s.csv") if args[0] == "sweep" else ())
    r = run(*args, *extra)
    assert r.exit_code == 2, r.output
    lines = [ln for ln in r.output.strip().splitlines() if ln]
    assert len(lines) == 1 and words in lines[0], r.output
    assert "Traceback" not in r.output
    assert not out.exists() and not (tmp_path / "s.csv").exists()
    if "SOIL" in " ".join(str(a) for a in args) or "bad.toml" in " ".join(args):
        assert "bad.toml:3" in lines[0]


def test_a_build_folder_takes_no_design_options(default_output):
    r = run("forces", default_output, "-D", "360", "--name", "x")
    assert r.exit_code == 2 and "--disk-diameter, --name: design options apply" in r.output
    assert run("forces", default_output, "--tolerance", "0.1 mm").exit_code == 0


def test_sweep_text_and_markdown():
    text = run("sweep", "--samples", "40", "--seed", "3")
    assert text.exit_code == 0 and "seed_baffle.disk_clearance" in text.output and "not evaluated" in text.output
    md = run("sweep", "--samples", "40", "--seed", "3", "--format", "md")
    assert md.exit_code == 0 and "| `seed_baffle.disk_clearance` | error |" in md.output


def test_existing_output_is_not_overwritten(tmp_path):
    out = tmp_path / "s.csv"
    out.write_text("keep")
    r = run("sweep", "--samples", "5", "--out", out)
    assert r.exit_code == 2 and out.read_text() == "keep"


@pytest.mark.parametrize("argv", [["--help"], ["map", "--x", "disk_angle", "--y", "disk_diameter", "--resolution",
                                                "10", "--out", "OUT"], ["sweep", "--samples", "20"],
                                   ["forces", "DESIGN"]])
def test_no_cadquery_import(tmp_path, argv):
    design = tmp_path / "d.toml"
    design.write_text('disk_angle = "14 deg"\n')
    argv = [str(tmp_path / "m") if a == "OUT" else str(design) if a == "DESIGN" else a for a in argv]
    code = ("import sys\nfrom opener_cad.cli import app\n"
            "try:\n    app(%r)\nexcept SystemExit as e:\n    assert e.code in (0, None), e.code\n"
            "bad = [m for m in sys.modules if m.split('.')[0] in ('cadquery', 'OCP')]\n"
            "assert not bad, bad\n" % (argv,))
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
