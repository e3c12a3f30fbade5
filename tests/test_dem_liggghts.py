"""The LIGGGHTS deck, run in the real engine (Debian's liggghts, LIGGGHTS-PUBLIC 3.8).

The default design is built, the deck written for a small bin (scale 0.3: 450 x 150
x 60 mm, about 1600 spheres of 10 mm) and run until the disks are well inside the
soil. Asserted: every mesh loads (with its triangle count) and the run has no
LIGGGHTS warning or error; the force on each disk is non-zero and points against
the travel; the translation moves the meshes at the forward speed and each disk's
rotation origin travels with it (linear mover first). The same deck runs under
``mpirun -np 2``.

Without a ``liggghts`` binary the tests skip, unless OPENER_CAD_REQUIRE_LIGGGHTS=1
(set by .ci/run), when they fail.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess

import numpy as np
import pytest
from engines import require_liggghts

pytestmark = pytest.mark.liggghts

SCALE = 0.3
#: how far (mm) the lowest point of the disks goes past the start of the soil
INTO_SOIL_MM = 40.0


def _steps_into_soil(manifest, dt):
    disk = next(p for p in manifest["parts"] if p["name"] == "disk_left")
    lowest_x = disk["motion"]["axis_point_mm"][0]
    soil_x0 = manifest["soil_bin"]["soil_x_range_mm"][0]
    travel = soil_x0 - lowest_x + INTO_SOIL_MM
    return int(math.ceil(travel * 1e-3 / manifest["forward_speed_m_s"] / dt))


@pytest.fixture(scope="module")
def run(default_output, tmp_path_factory):
    from opener_cad.dem.liggghts import DeckOptions
    from opener_cad.pipeline import write_liggghts_deck

    exe = require_liggghts()
    manifest = json.loads((default_output / "manifest.json").read_text())
    _, probe = write_liggghts_deck(default_output, tmp_path_factory.mktemp("probe") / "deck",
                                   DeckOptions(scale=SCALE, steps=1))
    steps = _steps_into_soil(manifest, probe.timestep_s)
    deck, plan = write_liggghts_deck(default_output, tmp_path_factory.mktemp("lig") / "deck",
                                     DeckOptions(scale=SCALE, steps=steps))
    done = subprocess.run([exe, "-in", "in.opener", "-log", "log.liggghts"], cwd=deck,
                          capture_output=True, text=True, timeout=900)
    return {"deck": deck, "plan": plan, "manifest": manifest, "done": done,
            "text": done.stdout + done.stderr}


def test_the_deck_runs_and_every_mesh_loads_without_warning(run):
    from opener_cad.dem.liggghts import log_problems

    assert run["done"].returncode == 0, run["text"][-3000:]
    assert log_problems(run["text"]) == []
    assert log_problems((run["deck"] / "log.liggghts").read_text()) == []
    for p in run["manifest"]["parts"]:
        line = f"Import and parallelization of mesh {p['name']} containing {p['triangles']} triangle(s) successful"
        assert line in run["text"], p["name"]
    assert f"Created {run['plan'].particles} atoms" in run["text"]


def test_the_force_on_each_disk_points_against_the_travel(run):
    from opener_cad.dem.liggghts import FORCES_FILE, read_forces

    forces = read_forces(run["deck"] / FORCES_FILE)
    n = len(forces["time"])
    assert n >= 20
    last = slice(3 * n // 4, n)  # the disks are in the soil
    for name in ("disk_left", "disk_right"):
        fx = forces[name]["force"][last, 0]
        assert np.abs(forces[name]["force"][last]).max() > 0.05, name  # N, non-zero
        assert fx.mean() < -0.05, (name, fx.mean())
        assert np.mean(fx < 0) >= 0.8, name


def test_translation_first_so_the_rotation_origin_travels_with_the_disk(run):
    from opener_cad.dem.liggghts import FORCES_FILE, read_forces

    forces = read_forces(run["deck"] / FORCES_FILE)
    plan, manifest = run["plan"], run["manifest"]
    t_move = forces["time"] - plan.settle_steps * plan.timestep_s
    v = manifest["forward_speed_m_s"]
    # the bracket only translates: its reference point (the frame origin) moves at v along x
    ref = forces["bracket"]["point"]
    assert np.allclose(ref[:, 0], v * t_move, atol=1e-9 + 1e-6 * v * t_move.max())
    assert np.allclose(ref[:, 1:], 0.0, atol=1e-9)
    # a disk's reference point turns about the translated axle: its distance from it is constant
    for name in ("disk_left", "disk_right"):
        m = next(p for p in manifest["parts"] if p["name"] == name)["motion"]
        axle = np.asarray(m["axis_point_mm"]) * 1e-3 + np.outer(t_move, [v, 0.0, 0.0])
        n = np.asarray(m["axis_direction"])
        rel = forces[name]["point"] - axle
        radial = rel - np.outer(rel @ n, n)
        r0 = np.linalg.norm((np.zeros(3) - np.asarray(m["axis_point_mm"]) * 1e-3)
                            - ((np.zeros(3) - np.asarray(m["axis_point_mm"]) * 1e-3) @ n) * n)
        assert np.allclose(np.linalg.norm(radial, axis=1), r0, rtol=1e-6)
        # and it has turned by omega t, in the right-hand sense about axis_direction (the rolling sense)
        assert np.cross(radial[0], radial[-1]) @ n > 0
        angle = np.arctan2(np.linalg.norm(np.cross(radial[0], radial[-1])), radial[0] @ radial[-1])
        assert angle == pytest.approx(m["angular_velocity_rad_s"] * (t_move[-1] - t_move[0]), rel=1e-3)


def test_the_deck_runs_unchanged_under_mpi(default_output, tmp_path):
    from opener_cad.dem.liggghts import DeckOptions, log_problems
    from opener_cad.pipeline import write_liggghts_deck

    exe = require_liggghts()
    mpirun = shutil.which("mpirun")
    if mpirun is None:
        pytest.skip("no mpirun")
    deck, _ = write_liggghts_deck(default_output, tmp_path / "deck", DeckOptions(scale=SCALE, steps=100))
    env = {**os.environ, "OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
           "OMPI_MCA_rmaps_base_oversubscribe": "1"}
    done = subprocess.run([mpirun, "-np", "2", exe, "-in", "in.opener", "-log", "log.liggghts"], cwd=deck,
                          capture_output=True, text=True, timeout=600, env=env)
    text = done.stdout + done.stderr
    assert done.returncode == 0, text[-3000:]
    assert "2 by 1 by 1 MPI processor grid" in text
    assert log_problems(text) == []
    assert (deck / "forces.txt").is_file()


def test_the_log_check_catches_a_sliver_mesh(default_output, tmp_path):
    """The same deck with OCCT's plain bracket tessellation (0.016 deg slivers): LIGGGHTS complains."""
    import shutil as sh

    from opener_cad.dem.liggghts import DeckOptions, log_problems
    from opener_cad.pipeline import write_liggghts_deck
    from opener_cad.design import Design
    from opener_cad.exporters.stl import write_stl
    from opener_cad.mesh.occt import tessellate
    from opener_cad.parts import build_parts

    exe = require_liggghts()
    folder = tmp_path / "b"
    sh.copytree(default_output, folder)
    write_stl(folder / "bracket.stl", tessellate(build_parts(Design())["bracket"]), part="bracket")
    deck, _ = write_liggghts_deck(folder, tmp_path / "deck", DeckOptions(scale=SCALE, steps=1, settle_time_s=0.0))
    done = subprocess.run([exe, "-in", "in.opener"], cwd=deck, capture_output=True, text=True, timeout=300)
    text = done.stdout + done.stderr
    # LIGGGHTS stops at the bracket (an angle below its curvature: MPI_Abort, whose message
    # may not be flushed) or at least warns; either way the bracket does not load cleanly
    assert done.returncode != 0 or log_problems(text), text[-2000:]
    assert log_problems(text)
    assert "Import and parallelization of mesh bracket" not in text or "WARNING" in text
    assert "Import and parallelization of mesh disk_left containing" in text  # the good meshes did load


def test_axle_torque_matches_liggghts_own_torque_about_the_axle(run, tmp_path):
    """The same run with the stress module's reference point on the axle: its torque is the axle torque."""
    from opener_cad.dem.liggghts import FORCES_FILE, axle_torque, read_forces

    m = next(p for p in run["manifest"]["parts"] if p["name"] == "disk_left")["motion"]
    point = " ".join(f"{c * 1e-3:.9g}" for c in m["axis_point_mm"])
    text = (run["deck"] / "in.opener").read_text()
    line = next(x for x in text.splitlines() if x.startswith("fix disk_left all mesh/surface/stress"))
    deck2 = run["deck"].parent / "deck_axle"
    deck2.mkdir()
    (deck2 / "in.opener").write_text(text.replace(line, line + f" reference_point {point}"))
    done = subprocess.run([require_liggghts(), "-in", "in.opener"], cwd=deck2, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, (done.stdout + done.stderr)[-2000:]
    direct = read_forces(deck2 / FORCES_FILE)["disk_left"]["torque"]
    ours = axle_torque(read_forces(run["deck"] / FORCES_FILE), run["manifest"], run["plan"], "disk_left")
    scale = np.abs(direct).max()
    assert scale > 0.01  # N m: the disk is in the soil
    # forces.txt holds 6 significant digits; (p - a) x F loses about one more
    assert np.allclose(ours, direct, atol=1e-4 * scale)
    assert np.abs(ours - direct).max() < 0.01 * np.abs(read_forces(run["deck"] / FORCES_FILE)["disk_left"]["torque"]
                                                      - direct).max()  # and the correction mattered
