"""The Box-Behnken design, levels files, the study folder and the batch builder."""

from __future__ import annotations

import csv
import itertools
import json
import os
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from opener_cad.cli import app
from opener_cad.design import Design
from opener_cad.doe import study
from opener_cad.doe.batch import build_runs, is_complete
from opener_cad.doe.bbd import box_behnken, make_runs
from opener_cad.doe.errors import DoeError, LevelsFileError, StudyExistsError
from opener_cad.doe.levels import TABLE2, load_levels
from opener_cad.doe.results import read_results, table3_path

runner = CliRunner()


def table3_points():
    with open(table3_path(), newline="") as fh:
        return [(float(r["D_mm"]), float(r["phi_deg"]), float(r["beta_deg"])) for r in csv.DictReader(fh)]


def test_table2_levels_are_the_papers():
    assert [f.levels for f in TABLE2.factors] == [(320, 360, 400), (10, 15, 20), (55, 65, 75)]
    assert [f.column for f in TABLE2.factors] == ["D_mm", "phi_deg", "beta_deg"]


def test_default_runs_are_table3_run_by_run():
    runs = make_runs(TABLE2)
    assert len(runs) == 17
    assert [r.actual for r in runs] == table3_points()
    # coded levels are Table 2's coding of Table 3's values
    coded = [tuple((a - c) / h for a, c, h in zip(r.actual, (360, 15, 65), (40, 5, 10))) for r in runs]
    assert [r.coded for r in runs] == coded
    assert sorted(r.std_order for r in runs) == list(range(1, 18))


@pytest.mark.parametrize("k", [3, 4, 5])
def test_box_behnken_structure(k):
    X = box_behnken(k, center_points=3)
    pairs = list(itertools.combinations(range(k), 2))
    assert X.shape == (4 * len(pairs) + 3, k)
    for row in X[:-3]:
        nz = tuple(np.flatnonzero(row))
        assert nz in pairs
    for i, j in pairs:  # each pair at the four corners exactly once
        rows = {tuple(r[[i, j]]) for r in X if set(np.flatnonzero(r)) == {i, j}}
        assert rows == {(-1, -1), (1, -1), (-1, 1), (1, 1)}
    assert np.all(X[-3:] == 0)
    assert np.allclose(X.sum(axis=0), 0)


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_randomized_order_is_a_seeded_permutation(seed):
    a = make_runs(TABLE2, randomize=True, seed=seed)
    b = make_runs(TABLE2, randomize=True, seed=seed)
    assert a == b
    assert sorted(r.std_order for r in a) == list(range(1, 18))
    assert sorted(r.actual for r in a) == sorted(table3_points())


def test_bad_factor_counts():
    with pytest.raises(DoeError):
        box_behnken(2)
    with pytest.raises(DoeError):
        box_behnken(3, center_points=0)


LEVELS = """
[factors.disk_diameter]
levels = ["12.5 in", "13.5 in", "14.5 in"]
[factors.disk_angle]
low = "10 deg"
high = "20 deg"
[factors.convergence_angle]
levels = ["55 deg", "65 deg", "75 deg"]
[factors.depth]
levels = ["30 mm", "4 cm", "50 mm"]
[fixed]
disk_thickness = "5 mm"
"""


def test_levels_file_with_units_and_fixed_values(tmp_path):
    p = tmp_path / "levels.toml"
    p.write_text(LEVELS)
    lv = load_levels(p)
    assert lv.keys == ("disk_diameter", "disk_angle", "convergence_angle", "depth")
    assert lv.factors[0].levels == pytest.approx((317.5, 342.9, 368.3))
    assert lv.factors[3].levels == pytest.approx((30, 40, 50))
    runs = make_runs(lv, center_points=3)
    assert len(runs) == 27  # 6 pairs x 4 + 3 centres, standard order
    assert [r.std_order for r in runs] == list(range(1, 28))
    d = lv.design(dict(zip(lv.keys, runs[0].actual)), runs[0].name)
    assert d.disk_thickness == 5 and d.disk_diameter == pytest.approx(317.5) and d.name == "run_01"


@pytest.mark.parametrize("text,needle", [
    ('[factors.disk_diam]\nlow = "1 mm"\nhigh = "2 mm"', "unknown parameter"),
    ('[factors.disk_diameter]\nlevels = ["320 mm", "350 mm", "400 mm"]', "not midway"),
    ('[factors.disk_diameter]\nlevels = ["320 deg", "360 deg", "400 deg"]', "wrong unit"),
    ('[factors.disk_diameter]\nlow = "400 mm"\nhigh = "320 mm"', "below high"),
    ('[factors.disk_diameter]\nlow = "100 mm"\nhigh = "400 mm"', "outside the allowed range"),
    ('[factors.disk_diameter]\nlow = "320 mm"\nhigh = "400 mm"', "1 factors"),
    ("[factors.disk_diameter\n", "TOML syntax error"),
])
def test_bad_levels_files(tmp_path, text, needle):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(LevelsFileError) as info:
        load_levels(p)
    assert needle in str(info.value)
    r = runner.invoke(app, ["doe", "bbd", "--levels", str(p), "--out", str(tmp_path / "s"), "--table-only"])
    assert r.exit_code == 2 and needle in r.output and "Traceback" not in r.output


# ------------------------------------------------------------------ batch with a stand-in builder
def fake_builder(design: Design, folder: Path) -> None:
    """Writes what the real build writes last (report.json) after a pause; fails for one design."""
    if design.disk_diameter == 400 and design.convergence_angle == 75:
        raise ValueError("refused on purpose")
    time.sleep(0.3)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "report.json").write_text(json.dumps({"pid": os.getpid(), "D": design.disk_diameter,
                                                    "phi": design.disk_angle, "beta": design.convergence_angle}))


def ok_builder(design: Design, folder: Path) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "report.json").write_text(json.dumps({"D": design.disk_diameter, "phi": design.disk_angle,
                                                    "beta": design.convergence_angle}))


def designs_of(runs):
    return [(r.name, TABLE2.design(dict(zip(TABLE2.keys, r.actual)), r.name)) for r in runs]


def test_batch_parallel_resumable_and_reports_failures(tmp_path):
    runs = make_runs(TABLE2)
    seen = []
    out = build_runs(designs_of(runs), tmp_path, builder=fake_builder, workers=2,
                     progress=lambda done, total, o: seen.append((done, total, o.status)))
    assert [d for d, _, _ in seen] == list(range(1, 18)) and all(t == 17 for _, t, _ in seen)
    failed = [o for o in out if o.status == "failed"]
    assert [o.name for o in failed] == ["run_15"] and "refused on purpose" in failed[0].error
    pids = {json.loads((tmp_path / o.name / "report.json").read_text())["pid"] for o in out if o.status == "built"}
    assert len(pids) == 2 and os.getpid() not in pids  # both workers did some of the work
    for r in runs:  # each folder holds its own run's factors
        if r.name != "run_15":
            rep = json.loads((tmp_path / r.name / "report.json").read_text())
            assert (rep["D"], rep["phi"], rep["beta"]) == r.actual
    # resume: the 16 complete runs are skipped, the failed one is tried again
    again = build_runs(designs_of(runs), tmp_path, builder=ok_builder, workers=2)
    assert [o.name for o in again if o.status == "built"] == ["run_15"]
    assert sum(o.status == "skipped" for o in again) == 16
    assert all(is_complete(tmp_path / r.name) for r in runs)


def test_batch_rebuilds_an_incomplete_folder(tmp_path):
    runs = make_runs(TABLE2)[:3]
    (tmp_path / "run_02").mkdir()
    (tmp_path / "run_02" / "disk_left.stl").write_text("half written")
    out = build_runs(designs_of(runs), tmp_path, builder=ok_builder, workers=1)
    assert [o.status for o in out] == ["built", "built", "built"]


# ------------------------------------------------------------------ the study folder
def test_study_folder_resume_keeps_the_filled_table(tmp_path):
    out = tmp_path / "study"
    r = runner.invoke(app, ["doe", "bbd", "--out", str(out), "--table-only"])
    assert r.exit_code == 0, r.output
    table = (out / "run_table.csv").read_text()
    header = table.splitlines()[0]
    assert header == ("run,std_order,D_coded,phi_coded,beta_coded,D_mm,phi_deg,beta_deg,folder,"
                      "Y1_resistance_N,Y2_stability_pct")
    rows = list(csv.DictReader(table.splitlines()))
    assert [(float(x["D_mm"]), float(x["phi_deg"]), float(x["beta_deg"])) for x in rows] == table3_points()
    assert all(x["Y1_resistance_N"] == "" for x in rows)
    # the user fills in the responses (here: Table 3's), the study is resumed: nothing is lost
    t3 = list(csv.DictReader(table3_path().read_text().splitlines()))
    for x, y in zip(rows, t3):
        x["Y1_resistance_N"], x["Y2_stability_pct"] = y["Y1_resistance_N"], y["Y2_stability_pct"]
    with open(out / "run_table.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=header.split(","))
        w.writeheader()
        w.writerows(rows)
    filled = (out / "run_table.csv").read_text()
    r = runner.invoke(app, ["doe", "bbd", "--out", str(out), "--table-only"])
    assert r.exit_code == 0 and "resuming" in r.output
    assert (out / "run_table.csv").read_text() == filled
    # the filled run table is a results file: same fit as Table 3
    from opener_cad.doe.rsm import fit_results

    a = fit_results(read_results(out / "run_table.csv"))
    b = fit_results(read_results(table3_path()))
    assert np.allclose(a[0].coefficients, b[0].coefficients) and np.allclose(a[1].coefficients, b[1].coefficients)
    # another plan into the same folder is refused, --force starts afresh
    r = runner.invoke(app, ["doe", "bbd", "--out", str(out), "--table-only", "--center-points", "3"])
    assert r.exit_code == 2 and "different plan" in r.output and "--force" in r.output
    assert (out / "run_table.csv").read_text() == filled
    r = runner.invoke(app, ["doe", "bbd", "--out", str(out), "--table-only", "--center-points", "3", "--force"])
    assert r.exit_code == 0 and len((out / "run_table.csv").read_text().splitlines()) == 16


def test_study_refuses_a_folder_of_other_files(tmp_path):
    (tmp_path / "mine.txt").write_text("x")
    with pytest.raises(StudyExistsError):
        runs = make_runs(TABLE2)
        study.prepare(tmp_path, TABLE2, runs, study.DEFAULT_RESPONSES, study.plan(TABLE2, runs, 5, False, None))
    assert not (tmp_path / "run_table.csv").exists()


def test_randomized_study_resumes_with_its_seed(tmp_path):
    out = tmp_path / "s"
    r1 = runner.invoke(app, ["doe", "bbd", "--out", str(out), "--table-only", "--randomize"])
    assert r1.exit_code == 0 and "seed" in r1.output
    r2 = runner.invoke(app, ["doe", "bbd", "--out", str(out), "--table-only", "--randomize"])
    assert r2.exit_code == 0 and "resuming" in r2.output
    r3 = runner.invoke(app, ["doe", "bbd", "--out", str(out), "--table-only", "--seed", "3"])
    assert r3.exit_code == 2 and "--randomize" in r3.output


def test_the_runs_mesh_deflection_is_part_of_the_plan(tmp_path):
    """--tolerance goes into doe.json; resuming with another one or without it is refused, with it resumes."""
    import json

    out = tmp_path / "s"
    r1 = runner.invoke(app, ["doe", "bbd", "--out", str(out), "--table-only", "--tolerance", "0.5 mm"])
    assert r1.exit_code == 0, r1.output
    assert json.loads((out / "doe.json").read_text())["mesh_deflection_mm"] == 0.5
    for other in (["--tolerance", "0.02 in"], []):  # 0.508 mm; the default 0.05 mm
        r = runner.invoke(app, ["doe", "bbd", "--out", str(out), "--table-only", *other])
        assert r.exit_code == 2 and "different plan" in r.stderr, (other, r.output)
    r2 = runner.invoke(app, ["doe", "bbd", "--out", str(out), "--table-only", "--tolerance", "0.5mm"])
    assert r2.exit_code == 0 and "resuming" in r2.output
    for bad, why in (("-1 mm", "above 0 mm"), ("20 mm", "tolerance"), ("0.5 kg", "wrong unit")):
        r = runner.invoke(app, ["doe", "bbd", "--out", str(tmp_path / "t"), "--table-only", "--tolerance", bad])
        assert r.exit_code == 2 and why in r.stderr and len(r.stderr.strip().splitlines()) == 1, (bad, r.output)
        assert not (tmp_path / "t").exists()


# ------------------------------------------------------------------ the real builder, end to end
def test_real_build_of_two_runs(tmp_path):
    """Runs 1 and 5 of Table 3 with the real CAD build, in two workers: every file, and the geometry
    is the run's D, φ, β."""
    import trimesh

    runs = [r for r in make_runs(TABLE2) if r.run in (1, 5)]
    out = build_runs(designs_of(runs), tmp_path, workers=2)
    assert [o.status for o in out] == ["built", "built"], [o.error for o in out]
    for r in runs:
        folder = tmp_path / r.name
        names = {p.name for p in folder.iterdir()}
        assert {"opener.step", "report.json", "report.md", "furrow.png", "disk_left.stl", "disk_right.stl"} <= names
        rep = json.loads((folder / "report.json").read_text())
        assert [rep["params"][k]["value"] for k in TABLE2.keys] == list(r.actual)
        D, phi, _ = r.actual
        n1, n2 = (np.array(n) for n in rep["geometry"]["disk_normals"])
        # the two disks' normals make 180° - φ
        assert np.degrees(np.arccos(np.clip(n1 @ n2, -1, 1))) == pytest.approx(180 - phi, abs=1e-6)
        mesh = trimesh.load(folder / "disk_left.stl")
        centre = np.array(rep["geometry"]["disk_centres_mm"][0])
        reach = np.linalg.norm(mesh.vertices - centre, axis=1).max()
        assert reach == pytest.approx(D / 2, rel=0.01)
