"""'opener-cad review DIR|DESIGN.toml', 'build --review' and 'doe report': files, refusals, one-line errors."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from opener_cad.cli import app

runner = CliRunner()
REVIEW_FILES = {"index.html", "iso.png", "front.png", "side.png", "top.png", "section.png", "section.json",
                "views.json", "drawing.svg", "drawing.pdf", "opener.glb", "furrow.png"}


def run(*args):
    return runner.invoke(app, [str(a) for a in args])


def one_line_error(result, *words):
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("opener-cad: error:"), result.stderr
    for w in words:
        assert w in lines[0], (w, lines[0])


def test_review_of_a_build_folder(default_output, tmp_path):
    folder = tmp_path / "default"
    shutil.copytree(default_output, folder)
    result = run("review", folder)
    assert result.exit_code == 0, result.output
    review = folder / "review"
    assert {p.name for p in review.iterdir()} == REVIEW_FILES
    assert str(review / "index.html") in result.stdout
    # it reviews what the build wrote: the checker's clearance from report.json
    rules = {r["id"]: r for r in json.loads((folder / "report.json").read_text())["rules"]}
    record = json.loads((review / "section.json").read_text())
    assert record["value_mm"] == rules[record["rule"]]["value"]
    # an existing review is kept unless --force
    before = (review / "index.html").stat().st_mtime_ns
    one_line_error(run("review", folder), "exists", "--force")
    assert (review / "index.html").stat().st_mtime_ns == before
    again = run("review", folder, "--force")
    assert again.exit_code == 0, again.output
    assert {p.name for p in review.iterdir()} == REVIEW_FILES


def test_review_of_a_design_file_builds_it_first(tmp_path):
    design = tmp_path / "narrow.toml"
    design.write_text('seed_baffle_thickness = "24 mm"\n')
    out = tmp_path / "built"
    result = run("review", design, "--out", out)
    assert result.exit_code == 0, result.output
    assert (out / "report.json").is_file() and (out / "opener.step").is_file()
    assert {p.name for p in (out / "review").iterdir()} == REVIEW_FILES
    record = json.loads((out / "review" / "section.json").read_text())
    assert record["status"] == "fail" and record["rule"] == "seed_baffle.disk_clearance"
    assert "narrow" in (out / "review" / "index.html").read_text()


def test_build_with_review_writes_both(tmp_path):
    out = tmp_path / "b"
    result = run("build", "--out", out, "--disk-angle", "14 deg", "--review")
    assert result.exit_code == 0, result.output
    assert (out / "manifest.json").is_file()
    assert {p.name for p in (out / "review").iterdir()} == REVIEW_FILES
    assert "review/" in result.stdout


def test_build_without_review_loads_nothing_of_the_review(tmp_path):
    """(CadQuery itself loads VTK's core modules; the review's renderer, drawing and pages stay out.)"""
    code = ("import sys; from typer.testing import CliRunner; from opener_cad.cli import app; "
            f"r = CliRunner().invoke(app, ['build', '--out', {str(tmp_path / 'o')!r}]); "
            "assert r.exit_code == 0, r.output; "
            "extra = [m for m in sys.modules if m.startswith(('opener_cad.review', 'pypdf', 'playwright'))]; "
            "print(extra); sys.exit(1 if extra else 0)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    assert not (tmp_path / "o" / "review").exists()


@pytest.mark.parametrize("make, words", [
    (lambda p: p / "absent", ["absent", "no such build folder or design file"]),
    (lambda p: (p / "empty").mkdir() or p / "empty", ["empty", "report.json", "not a complete build folder"]),
])
def test_review_refuses_what_is_not_a_build(tmp_path, make, words):
    target = make(tmp_path)
    one_line_error(run("review", target), *words)
    assert not (target / "review").exists()


@pytest.mark.parametrize("option", [("--disk-angle", "15 deg"), ("-D", "360"), ("--name", "x"), ("--out", "elsewhere"),
                                    ("--tolerance", "0.1 mm"), ("--rules", "default"), ("--units", "m")])
def test_review_of_a_folder_refuses_design_options(default_output, tmp_path, option):
    folder = tmp_path / "d"
    shutil.copytree(default_output, folder)
    flag = "--disk-diameter" if option[0] == "-D" else option[0]
    one_line_error(run("review", folder, *option), flag, "design options")
    assert not (folder / "review").exists() and not (tmp_path / "elsewhere").exists()


def test_review_of_a_bad_design_value_is_one_line(tmp_path):
    one_line_error(run("review", "--out", tmp_path / "x", "--disk-angle", "90 deg"), "disk_angle")
    assert not (tmp_path / "x").exists()


def test_doe_report_refuses_a_folder_that_is_no_study(tmp_path):
    (tmp_path / "s").mkdir()
    one_line_error(run("doe", "report", tmp_path / "s"), "not a study folder", "doe.json")
    assert not (tmp_path / "s" / "review").exists()


def test_review_without_egl_is_one_line_naming_the_packages(default_output, tmp_path):
    """With no EGL vendor library for GLVND to load (as on a machine without libegl-mesa0), the review stops
    with one line and exit 2, and writes nothing."""
    import os

    folder = tmp_path / "d"
    shutil.copytree(default_output, folder)
    env = dict(os.environ, __EGL_VENDOR_LIBRARY_FILENAMES=str(tmp_path / "no-vendor.json"))
    done = subprocess.run([sys.executable, "-m", "opener_cad.cli", "review", str(folder)], capture_output=True,
                          text=True, env=env)
    assert done.returncode == 2, done.stdout + done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "libegl-mesa0" in lines[0] and "cannot render off-screen" in lines[0], done.stderr
    assert not (folder / "review").exists()


def test_build_with_review_without_egl_writes_no_build_either(tmp_path):
    """The review is made before the build folder is written: without EGL, 'build --review' leaves nothing."""
    import os

    env = dict(os.environ, __EGL_VENDOR_LIBRARY_FILENAMES=str(tmp_path / "no-vendor.json"))
    done = subprocess.run([sys.executable, "-m", "opener_cad.cli", "build", "--out", str(tmp_path / "b"), "--review"],
                          capture_output=True, text=True, env=env)
    assert done.returncode == 2, done.stdout + done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "libegl-mesa0" in lines[0], done.stderr
    assert list(tmp_path.iterdir()) == []


def test_review_of_a_build_in_metres_reads_its_meshes_in_mm(tmp_path):
    from review_helpers import review_of

    folder = tmp_path / "m"
    assert run("build", "--out", folder, "--units", "m").exit_code == 0
    result = run("review", folder)
    assert result.exit_code == 0, result.output
    cams = json.loads((folder / "review" / "views.json").read_text())
    in_memory = {v.name: v.camera for v in review_of().views}
    for name, view in cams.items():
        assert view["camera"]["mm_per_px"] == pytest.approx(in_memory[name].mm_per_px, rel=1e-3), name
