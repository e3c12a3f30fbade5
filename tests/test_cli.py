"""The command line: options with units, the build and furrow commands, one-line errors with exit 2."""

import json
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from opener_cad.cli import app
from opener_cad.design import PARAMETERS, load_design_file

runner = CliRunner()


def run(*args):
    return runner.invoke(app, [str(a) for a in args])


def test_params_lists_every_parameter():
    result = run("params")
    assert result.exit_code == 0
    for p in PARAMETERS:
        assert p.key in result.stdout
    rows = json.loads(run("params", "--format", "json").stdout)
    assert [r["key"] for r in rows] == [p.key for p in PARAMETERS]


def test_params_toml_is_a_design_file(tmp_path):
    path = tmp_path / "template.toml"
    path.write_text(run("params", "--format", "toml").stdout)
    from opener_cad.design import Design

    assert load_design_file(str(path)) == Design(name="template")  # named after the file


def test_build_with_units_on_the_command_line(tmp_path):
    out = tmp_path / "inch"
    result = run("build", "--out", out, "-D", "13.5 in", "--disk-angle", "0.22 rad", "--convergence-angle",
                 "60 deg", "--seed-baffle-thickness", "0.5 in", "--depth", "4 cm")
    assert result.exit_code == 0, result.output
    report = json.loads((out / "report.json").read_text())
    assert report["params"]["disk_diameter"]["value"] == pytest.approx(342.9)
    assert report["params"]["disk_angle"]["value"] == pytest.approx(12.605071492878)
    assert report["params"]["seed_baffle_thickness"]["value"] == pytest.approx(12.7)
    assert report["params"]["depth"]["value"] == pytest.approx(40.0)
    assert "eq. 20 b =" in result.stdout


def test_build_from_a_design_file_with_option_override(tmp_path):
    design = tmp_path / "trial.toml"
    design.write_text('disk_diameter = "380 mm"\ndisk_angle = "15 deg"\n')
    result = run("build", design, "--disk-angle", "16", "--out", tmp_path / "o")
    assert result.exit_code == 0, result.output
    report = json.loads((tmp_path / "o" / "report.json").read_text())
    assert report["design"] == "trial"
    assert report["params"]["disk_diameter"]["value"] == 380.0
    assert report["params"]["disk_angle"]["value"] == 16.0


def test_build_default_folder_is_outputs_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = run("build", "--name", "trial1", "--tolerance", "0.2 mm")
    assert result.exit_code == 0, result.output
    assert (tmp_path / "outputs" / "trial1" / "report.json").exists()
    report = json.loads((tmp_path / "outputs" / "trial1" / "report.json").read_text())
    assert report["tolerances"]["mesh_deflection_mm"] == 0.2


BAD = [
    (["-D", "344 kg"], "disk_diameter"),
    (["-D", "-344"], "disk_diameter"),
    (["-D", "0"], "disk_diameter"),
    (["-D", "nan"], "disk_diameter"),
    (["-D", "abc"], "disk_diameter"),
    (["--disk-angle", "70 deg"], "disk_angle"),
    (["--disk-angle", "0"], "disk_angle"),
    (["--convergence-angle", "3 mm"], "convergence_angle"),
    (["--seed-baffle-thickness", "-1"], "seed_baffle_thickness"),
    (["--tolerance", "0"], "tolerance"),
    (["--tolerance", "0.05 deg"], "tolerance"),
    (["--units", "cm"], "units"),
    (["--name", "../x"], "name"),
]


@pytest.mark.parametrize("args, word", BAD)
def test_bad_input_one_line_exit_2_nothing_written(tmp_path, args, word):
    out = tmp_path / "out"
    result = run("build", "--out", out, *args)
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert word in lines[0]
    assert "Traceback" not in result.output
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("text, word", [
    ('disk_diameter = "344 mm"\nspoke_count = 5\n', "spoke_count"),
    ('disk_diameter = "344 kg"\n', "disk_diameter"),
    ("disk_diameter = [\n", "TOML"),
])
def test_bad_design_file(tmp_path, text, word):
    design = tmp_path / "bad.toml"
    design.write_text(text)
    result = run("build", design, "--out", tmp_path / "out")
    assert result.exit_code == 2
    assert len(result.stderr.strip().splitlines()) == 1
    assert word in result.stderr and str(design) in result.stderr
    assert not (tmp_path / "out").exists()


def test_missing_design_file(tmp_path):
    result = run("furrow", tmp_path / "nope.toml")
    assert result.exit_code == 2
    assert "nope.toml" in result.stderr and len(result.stderr.strip().splitlines()) == 1


def test_existing_output_needs_force(tmp_path):
    out = tmp_path / "o"
    assert run("build", "--out", out).exit_code == 0
    before = (out / "report.json").read_bytes()
    result = run("build", "--out", out, "--disk-angle", "14")
    assert result.exit_code == 2
    assert "--force" in result.stderr
    assert (out / "report.json").read_bytes() == before
    assert run("build", "--out", out, "--disk-angle", "14", "--force").exit_code == 0
    assert json.loads((out / "report.json").read_text())["params"]["disk_angle"]["value"] == 14.0


def test_unwritable_output_folder(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    result = run("build", "--out", blocker / "sub")
    assert result.exit_code == 2
    assert len(result.stderr.strip().splitlines()) == 1
    assert blocker.read_text() == "not a folder"


def test_furrow_table_and_json_agree_with_the_build(default_build):
    text = run("furrow")
    assert text.exit_code == 0
    fr = default_build.furrow
    assert f"{fr.eq20_width_mm:.2f} mm" in text.stdout
    assert f"{fr.surface_width_mm:.2f} mm" in text.stdout
    data = json.loads(run("furrow", "--format", "json").stdout)
    assert data["eq20_width_mm"] == pytest.approx(fr.eq20_width_mm)
    assert data["surface_width_mm"] == pytest.approx(fr.surface_width_mm)
    assert data["area_mm2"] == pytest.approx(fr.area_mm2)
    assert len(data["profile_mm"]) == 41


def test_help_does_not_import_the_cad_kernel():
    code = ("import sys, opener_cad.cli; "
            "heavy = [m for m in ('cadquery', 'OCP', 'trimesh', 'matplotlib', 'scipy') if m in sys.modules]; "
            "print(heavy); sys.exit(1 if heavy else 0)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    helped = subprocess.run([sys.executable, "-m", "opener_cad.cli", "--help"], capture_output=True, text=True)
    assert helped.returncode == 0 and "build" in helped.stdout


def test_build_writes_the_verdicts_of_the_named_deck(tmp_path):
    deck = tmp_path / "tight.toml"
    deck.write_text('format = 1\nname = "tight"\nextends = "default"\n\n'
                    '[override."seed_baffle.disk_clearance"]\nmin = "8 mm"\n')
    result = run("build", "--out", tmp_path / "o", "--rules", deck)
    assert result.exit_code == 0, result.output  # failed rules do not fail the build
    rules = json.loads((tmp_path / "o" / "report.json").read_text())["rules"]
    failed = {r["id"] for r in rules if r["status"] == "fail"}
    assert "seed_baffle.disk_clearance" in failed
    assert "failed" in result.stdout and "seed_baffle.disk_clearance" in result.stdout
    bad = run("build", "--out", tmp_path / "p", "--rules", tmp_path / "missing.toml")
    assert bad.exit_code == 2 and not (tmp_path / "p").exists()


def test_the_console_entry_point_flushes_its_output_and_keeps_the_exit_code(tmp_path):
    """main() ends the process with os._exit (no teardown of the CAD kernel): all output is out first."""
    done = subprocess.run([sys.executable, "-m", "opener_cad.cli", "check", "--no-fixes", "--format", "json",
                           "--disk-angle", "9 deg"], capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 1, done.stderr
    verdicts = json.loads(done.stdout)
    assert verdicts["summary"]["error_failures"] >= 1
    bad = subprocess.run([sys.executable, "-m", "opener_cad.cli", "build", "-D", "1"], capture_output=True,
                         text=True, cwd=tmp_path)
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1 and "disk_diameter" in bad.stderr
    assert list(tmp_path.iterdir()) == []
