"""``opener-cad dem run`` end to end in the real engine (Debian's LIGGGHTS-PUBLIC 3.8), on the tiny bin.

The default design (built at a 1 mm deflection: cheap meshes) runs through the tiny bin
(550 x 150 x 80 mm) with 15 mm spheres: about 2 000 particles and 12 000 steps of pass. Checked:
result.json (Y1 positive and finite with its window and standard error, 5 station depths near the
working depth, Y2 in (0, 100], the bookkeeping keys), the pictures are PNG images, a bad soil file
is exit 2 with file:line and nothing written, a LIGGGHTS failure (a real mesh error, and a fake
engine) is exit 1 with one line naming the run and the log and no result.json, and a run killed
with SIGKILL mid-pass leaves no result.json and runs again to the end.

Without a ``liggghts`` binary the engine tests skip, unless OPENER_CAD_REQUIRE_LIGGGHTS=1 (set by
.ci/run), when they fail.
"""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import signal
import struct
import subprocess
import sys
import time

import pytest
from engines import require_liggghts
from typer.testing import CliRunner

from opener_cad.cli import app

TINY = ["--bin", "tiny", "--particle-diameter", "15 mm", "--np", "2"]


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    """A build of the default design at a 1 mm deflection, and a bed cache shared by the tests here."""
    require_liggghts()
    root = tmp_path_factory.mktemp("demrun")
    r = CliRunner().invoke(app, ["build", "--tolerance", "1 mm", "--out", str(root / "default")])
    assert r.exit_code == 0, r.output
    return root


@pytest.fixture(scope="module")
def first_run(work):
    t = time.perf_counter()
    r = CliRunner().invoke(app, ["dem", "run", str(work / "default"), *TINY, "--beds", str(work / "beds"),
                                 "--run-id", "first"])
    assert r.exit_code == 0, r.output
    return work / "default" / "dem" / "first", r.output, time.perf_counter() - t


#: One xdist worker runs this module (`make test` distributes by group): its tests share one bed and one run.
pytestmark = [pytest.mark.liggghts, pytest.mark.xdist_group("dem_run")]


def _error_lines(output: str) -> list[str]:
    """The lines of a failed command's output that are not progress lines (the one-line error)."""
    return [ln for ln in output.strip().splitlines() if not re.match(r"^(bed: \w+|pass): \d+ %", ln)]


def _png_size(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    return struct.unpack(">II", data[16:24])


def test_result_json(first_run):
    folder, output, _ = first_run
    r = json.loads((folder / "result.json").read_text())
    assert math.isfinite(r["Y1_resistance_N"]) and r["Y1_resistance_N"] > 0
    assert math.isfinite(r["Y1_se_N"]) and 0 < r["Y1_se_N"] < r["Y1_resistance_N"]
    t0, t1 = r["Y1_window_s"]
    assert 0 < t0 < t1 <= r["simulated_time_s"]
    assert len(r["furrow_depths_mm"]) == 5
    d = r["particle_diameter_mm"]
    for h in r["furrow_depths_mm"]:  # a station's depth is resolved to about a particle
        assert abs(h - r["working_depth_mm"]) < d, r["furrow_depths_mm"]
    assert 0 < r["Y2_stability_pct"] <= 100
    mean = sum(r["furrow_depths_mm"]) / 5
    s = math.sqrt(sum((h - mean) ** 2 for h in r["furrow_depths_mm"]) / 4)
    assert r["Y2_stability_pct"] == pytest.approx(100 * (1 - s / mean))  # eqs. 21-23 from the depths it reports
    for key in ("Fz_N", "axle_torques", "particles", "timestep_s", "steps", "wall_time_s", "particle_steps_per_s",
                "engine", "soil", "seed"):
        assert key in r, key
    assert set(r["axle_torques"]) == {"disk_left", "disk_right"}
    assert r["engine"]["version"].startswith("LIGGGHTS-PUBLIC 3.8")
    assert len(r["soil"]["sha256"]) == 64 and r["seed"] == 10007 and r["np"] == 2
    assert r["steps"]["total"] == r["steps"]["relax"] + r["steps"]["motion"] + r["steps"]["stop"]
    assert r["particles"] > 1000 and r["particles_lost"] <= r["particles"] * 1e-3
    assert f"Y1 = {r['Y1_resistance_N']:.1f}" in output
    for name in ("in.pass", "log.liggghts", "forces.txt", "bed.data", "before.dump", "after.dump"):
        assert (folder / name).is_file(), name


def test_pictures_are_images(first_run):
    folder, _, _ = first_run
    for name in ("forces.png", "furrow.png"):
        w, h = _png_size(folder / name)
        assert w >= 600 and h >= 400, name


def test_the_bed_is_reused(work, first_run):
    """A second run with another run id reuses the bed (same soil, bin, diameter, seed) and gives the same Y1."""
    r = CliRunner().invoke(app, ["dem", "run", str(work / "default"), *TINY, "--beds", str(work / "beds"),
                                 "--run-id", "again"])
    assert r.exit_code == 0, r.output
    a = json.loads((first_run[0] / "result.json").read_text())
    b = json.loads((work / "default" / "dem" / "again" / "result.json").read_text())
    assert b["bed"]["reused"] and not a["bed"]["reused"] and a["bed"]["key"] == b["bed"]["key"]
    assert b["Y1_resistance_N"] == pytest.approx(a["Y1_resistance_N"], rel=0.02)  # same deck: same numbers
    # an existing run is not replaced without --force
    r = CliRunner().invoke(app, ["dem", "run", str(work / "default"), *TINY, "--beds", str(work / "beds"),
                                 "--run-id", "again"])
    assert r.exit_code == 2 and "exists" in r.output


def test_a_bad_soil_file_is_exit_2_with_file_and_line(work, tmp_path):
    from opener_cad.soil import resolve_soil_path

    text = resolve_soil_path(None).read_text().replace('value = "15 MPa"', 'value = "15 MPa/s"')
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    line = next(i for i, ln in enumerate(text.splitlines(), 1) if "15 MPa/s" in ln)
    r = CliRunner().invoke(app, ["dem", "run", str(work / "default"), *TINY, "--soil", str(bad), "--run-id", "bad"])
    assert r.exit_code == 2
    assert f"{bad}:{line}:" in r.output and "soil_shear_modulus" in r.output and len(r.output.splitlines()) == 1
    assert not (work / "default" / "dem" / "bad").exists()


def test_a_liggghts_mesh_error_is_exit_1_and_no_result(work, first_run):
    """A real engine failure: a build folder whose bracket is one triangle far above the bin (LIGGGHTS loads
    no triangle of it below 150 mm and stops: 'Mesh error ... mesh empty')."""
    from opener_cad.exporters.stl import read_binary_stl

    broken = work / "broken"
    shutil.copytree(work / "default", broken, ignore=shutil.ignore_patterns("dem"))
    header, _ = read_binary_stl(broken / "bracket.stl")
    tri = struct.pack("<12fH", 0, 0, 1, 0, 0, 500, 10, 0, 500, 0, 10, 500, 0)
    (broken / "bracket.stl").write_bytes(header[:80] + struct.pack("<I", 1) + tri)
    r = CliRunner().invoke(app, ["dem", "run", str(broken), *TINY, "--beds", str(work / "beds"), "--run-id", "mesh"])
    assert r.exit_code == 1, r.output
    lines = _error_lines(r.output)
    assert len(lines) == 1 and "dem run mesh" in lines[0] and "Mesh error" in lines[0]
    log = lines[0].rsplit("see ", 1)[1]
    assert os.path.isfile(log) and "Mesh error" in open(log, errors="replace").read()
    assert not (broken / "dem" / "mesh").exists()


@pytest.mark.parametrize("script", [
    "#!/bin/sh\necho 'ERROR: fake failure (./src/fake.cpp:1)'\nexit 1\n",
    "#!/bin/sh\necho 'LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0, fake)'\nexit 0\n",  # exits 0 having run no step
])
def test_a_failing_engine_is_exit_1_and_no_result(work, tmp_path, monkeypatch, script):
    fake = tmp_path / "liggghts"
    fake.write_text(script)
    fake.chmod(0o755)
    monkeypatch.setenv("OPENER_CAD_LIGGGHTS", str(fake))
    monkeypatch.setattr("opener_cad.dem.run._VERSION_CACHE", None)
    r = CliRunner().invoke(app, ["dem", "run", str(work / "default"), *TINY, "--np", "1", "--beds",
                                 str(tmp_path / "beds"), "--run-id", "fake"])
    assert r.exit_code == 1, r.output
    lines = _error_lines(r.output)
    assert len(lines) == 1 and lines[0].startswith("opener-cad: error: dem run fake") and "see " in lines[0]
    assert not (work / "default" / "dem" / "fake").exists()
    assert not list((tmp_path / "beds").glob("consolidated-*")) and not list((tmp_path / "beds").glob("settled-*"))


def test_a_killed_run_leaves_no_result_and_runs_again(work, first_run):
    cmd = [sys.executable, "-m", "opener_cad.cli", "dem", "run", str(work / "default"), *TINY, "--beds",
           str(work / "beds"), "--run-id", "killed"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    dem = work / "default" / "dem"
    deadline = time.time() + 300
    try:  # kill it once the pass has written forces for a while
        while time.time() < deadline:
            forces = list(dem.glob(".killed.*.partial/forces.txt"))
            if forces and forces[0].stat().st_size > 20000:
                break
            assert proc.poll() is None, "the run ended before it could be killed"
            time.sleep(0.5)
        else:
            pytest.fail("the pass did not start within 300 s")
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    assert not (dem / "killed").exists() and (dem / "first" / "result.json").is_file()
    r = CliRunner().invoke(app, ["dem", "run", str(work / "default"), *TINY, "--beds", str(work / "beds"),
                                 "--run-id", "killed"])
    assert r.exit_code == 0, r.output
    assert json.loads((dem / "killed" / "result.json").read_text())["Y1_resistance_N"] > 0
    assert not list(dem.glob(".killed.*.partial"))  # the killed run's stage was cleared away
