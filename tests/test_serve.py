"""opener-cad serve's library, without a server: the page's values read as the CLI reads them, the closed
forms and the map the page shows (against independent derivations and against the commands whose numbers
they are), the study's predictions, and where Save and Build may write."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

import numpy as np
import pytest

from opener_cad.design import PARAMETERS, Design
from opener_cad.errors import OpenerError, OutputError, OutputExistsError, ParameterError
from opener_cad.serve.inputs import canonical, error_line, page_design, value_texts

CLI = [str(Path(sys.executable).with_name("opener-cad"))]

#: (design option, value) the CLI refuses, each for another reason.
BAD_VALUES = [("disk_diameter", "344 kg"), ("disk_diameter", "900 mm"), ("disk_angle", "nan"),
              ("disk_angle", "-3 deg"), ("depth", "forty"), ("axle_diameter", "40 mm"), ("depth", "0 mm"),
              ("convergence_angle", "1.5 rad")]


def cli_error(key: str, value: str) -> str:
    """The CLI's one line for ``--key value`` (opener-cad check refuses it before building)."""
    from typer.testing import CliRunner

    from opener_cad.cli import app

    result = CliRunner().invoke(app, ["check", f"--{key.replace('_', '-')}", value])
    assert result.exit_code == 2, result.output
    (line,) = result.stderr.strip().splitlines()
    return line


@pytest.mark.parametrize("key, value", BAD_VALUES)
def test_a_bad_value_gets_the_clis_one_line_error(key, value):
    with pytest.raises(ParameterError) as info:
        page_design({key: value}, Design())
    assert info.value.parameter == key
    # the same message; where the CLI names its source, the page names its own
    assert error_line(info.value) == cli_error(key, value).replace("(command line)", "(page)")


def test_the_values_must_be_texts_or_numbers_and_the_name_a_design_name():
    for values, parameter in (([1, 2], "values"), ({"disk_diameter": [344]}, "disk_diameter"),
                              ({"disk_diameter": True}, "disk_diameter"), ({"disk_diametr": "344 mm"}, "disk_diametr")):
        with pytest.raises(ParameterError) as info:
            page_design(values, Design())
        assert info.value.parameter == parameter
    assert "did you mean disk_diameter" in str(pytest.raises(ParameterError, page_design, {"disk_diametr": "1"},
                                                             Design()).value)
    for name in ("../..", "a/b", ".hidden", 7):
        with pytest.raises(ParameterError) as info:
            page_design({}, Design(), name)
        assert info.value.parameter == "name"


def test_values_take_units_and_bare_numbers_are_in_the_listed_unit():
    d = page_design({"disk_diameter": "15 in", "disk_angle": "0.25 rad", "depth": 45}, Design(depth=30), "wide")
    assert d.name == "wide" and d.disk_diameter == 381.0 and d.depth == 45.0
    assert d.disk_angle == pytest.approx(math.degrees(0.25), abs=5e-5)  # kept to a design file's six digits
    assert d.convergence_angle == 58.4  # not given: the base's


def test_the_design_is_kept_as_its_design_file_holds_it(tmp_path):
    """canonical(): what the page shows is what Save writes and what a design file read back gives."""
    from opener_cad.design import load_design_file

    odd = Design(name="odd", disk_angle=math.degrees(0.2234567), disk_diameter=345.678901)
    kept = canonical(odd)
    path = tmp_path / "odd.toml"
    path.write_text(odd.to_toml())
    assert kept == load_design_file(str(path))
    assert kept != odd and abs(kept.disk_angle - odd.disk_angle) < 1e-4
    assert canonical(kept) is kept
    texts = value_texts(kept)
    assert set(texts) == {p.key for p in PARAMETERS}
    assert texts["disk_diameter"] == "345.679 mm" and texts["disk_angle"].endswith(" deg")


# ---------------------------------------------------------------------------- the closed forms

@pytest.fixture(scope="module")
def deck():
    from opener_cad.rules import load_deck

    return load_deck()


@pytest.fixture(scope="module")
def soil():
    from opener_cad.forces.model import mechanics

    return mechanics()


def _figure(view, key):
    return next(f for f in view["figures"] if f["key"] == key)["value"]


@pytest.mark.parametrize("D, phi, beta", [(344, 12.9, 58.4), (320, 10, 55), (400, 20, 75), (360, 9, 65)])
def test_closed_forms_against_eq20_and_the_corner_oracle(deck, soil, D, phi, beta):
    """b by eq. 20 written out here; the clearance by direct construction (tests/oracles.py)."""
    from oracles import seed_baffle_oracle

    from opener_cad.serve.live import closed_form_view

    design = Design(disk_diameter=D, disk_angle=phi, convergence_angle=beta)
    view = closed_form_view(design, deck, soil)
    b = D * (1 - math.cos(math.radians(beta))) * math.sin(math.radians(phi) / 2)
    assert _figure(view, "furrow.eq20_width") == pytest.approx(b, rel=1e-12)
    oracle = seed_baffle_oracle(design)
    assert oracle["valid"]
    assert view["clearance"]["method"] == ("corner" if oracle["value"] >= 0 else "unknown")
    assert _figure(view, "clearance.seed_baffle.closed_form") == pytest.approx(oracle["value"], abs=1e-9)
    verdict = {r["id"]: r["status"] for r in view["rules"]}["seed_baffle.disk_clearance"]
    assert verdict == ("pass" if oracle["value"] >= 1.6 else "fail")
    assert {r["id"] for r in view["after_build"]} >= {"mesh.valid", "parts.interference"}
    assert view["buildable"]


def test_the_analytic_y1_is_that_of_opener_cad_forces(deck, soil):
    from opener_cad.serve.live import closed_form_view

    cases = [([], {}), (["-D", "380", "--disk-angle", "17 deg", "--depth", "50 mm"],
                        {"disk_diameter": "380", "disk_angle": "17 deg", "depth": "50 mm"})]
    for options, values in cases:
        done = subprocess.run(CLI + ["forces", "--format", "json"] + options, capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        expected = json.loads(done.stdout)["Y1_resistance_N"]
        view = closed_form_view(page_design(values, Design()), deck, soil)
        assert _figure(view, "analytic.Y1_resistance_N") == pytest.approx(expected, rel=1e-12)


def test_the_map_is_that_of_opener_cad_map_through_the_design(deck, tmp_path):
    """The page's map over (phi, D) is opener-cad map's grid with every other parameter at the design's value
    and the design's seed-baffle thickness as the one boundary."""
    from opener_cad.serve.live import MapAxes, map_view

    design = Design(seed_baffle_thickness=22, depth=45, convergence_angle=62)
    axes = MapAxes("disk_angle", "disk_diameter")
    view = map_view(design, axes, deck, resolution=40)
    at = [f"{k}={v} {p.unit}" for p in PARAMETERS for k, v in [(p.key, getattr(design, p.key))]
          if k not in ("disk_angle", "disk_diameter", "seed_baffle_thickness")]
    cmd = CLI + ["map", "--x", "disk_angle", "--y", "disk_diameter", "--resolution", "40", "--seed-baffle-thickness",
                 "22 mm", "--out", str(tmp_path / "map")] + [a for item in at for a in ("--at", item)]
    done = subprocess.run(cmd, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    grid = json.loads((tmp_path / "map" / "grid.json").read_text())
    # grid.json holds six significant digits (opener_cad/space/jobs.py, MAP_DIGITS)
    assert view["x"]["values"] == pytest.approx(grid["x_values"], rel=1e-5)
    assert view["y"]["values"] == pytest.approx(grid["y_values"], rel=1e-5)
    feasible = np.frombuffer(__import__("base64").b64decode(view["feasible"]), dtype=np.uint8).reshape(40, 40)
    assert np.array_equal(feasible.astype(int) - 1, np.asarray(grid["figures"]["feasible"]).reshape(40, 40))
    assert view["feasible_fraction"] == pytest.approx(float(done.stdout.split("feasible on ")[1].split(" %")[0]) / 100,
                                                      abs=5e-4)
    assert view["point"] == [design.disk_angle, design.disk_diameter]
    assert view["optimum"] == [12.9, 344.0] and len(view["table3"]) == 17 and view["boundary"]


def test_the_map_range_holds_the_design_and_its_axes_are_checked(deck):
    from opener_cad.serve.live import MapAxes, axis_range, map_view

    lo, hi = axis_range("disk_angle", 25.0)
    assert lo == 10.0 and 25.0 < hi < 60.0
    lo, hi = axis_range("disk_angle", 0.5)  # widened, but phi stays inside the open range (0, 60)
    assert 0 < lo < 0.5
    view = map_view(Design(disk_angle=25), MapAxes("disk_angle", "seed_baffle_thickness"), deck, resolution=20)
    assert view["list"] is None and view["x"]["range"][1] > 25
    for axes in (MapAxes("disk_angle", "disk_angle"), MapAxes("disk_angel", "depth")):
        with pytest.raises(ParameterError):
            map_view(Design(), axes, deck)


def test_parameter_rows_are_those_of_opener_cad_params():
    from opener_cad.serve.live import parameter_rows

    done = subprocess.run(CLI + ["params", "--format", "json"], capture_output=True, text=True)
    listed = json.loads(done.stdout)
    rows = parameter_rows(Design(disk_angle=30))
    assert [r["key"] for r in rows] == [p["key"] for p in listed]
    for row, p in zip(rows, listed):
        assert {k: row[k] for k in p} == p
        lo, hi = row["slider"]
        assert lo < hi and lo <= row["value"] <= hi and 0 < row["step"] <= (hi - lo) / 100
    assert next(r for r in rows if r["key"] == "disk_angle")["text"] == "30 deg"


# ---------------------------------------------------------------------------- the study

def test_the_study_at_the_papers_optimum_is_what_docs_study_md_quotes():
    """docs/study.md: the model predicts 370.20 N and 93.85 % at the paper's optimum, both desirabilities 1."""
    from opener_cad.doe.results import table3_path
    from opener_cad.serve.study import load_study, study_view

    model = load_study(str(table3_path()))
    view = study_view(model, Design())
    paper = view["paper_optimum"]
    assert round(paper["predictions"]["Y1_resistance_N"], 2) == 370.20
    assert round(paper["predictions"]["Y2_stability_pct"], 2) == 93.85
    assert paper["desirability"] == pytest.approx(1.0) and view["current"] == paper
    assert view["study_optimum"] == "searching"
    outside = study_view(model, Design(disk_angle=25))["current"]
    assert not outside["inside"] and "desirability" not in outside
    # outside the box: the fitted equation itself, not the clipped point of the optimisation
    fit = next(f for f in model.fits if f.response == "Y1_resistance_N")
    assert outside["predictions"]["Y1_resistance_N"] == pytest.approx(float(fit.predict_actual(
        np.array([[344.0, 25.0, 58.4]]))[0]))


def test_a_study_that_is_none_is_refused(tmp_path):
    from opener_cad.serve.study import load_study

    with pytest.raises(OpenerError, match="not a study folder"):
        load_study(str(tmp_path / "nothing"))
    empty = tmp_path / "empty.csv"
    empty.write_text("run,D_mm,phi_deg,beta_deg,Y1_resistance_N\n1,320,10,65,\n")
    with pytest.raises(OpenerError):
        load_study(str(empty))


# ---------------------------------------------------------------------------- where the page writes

def test_save_writes_the_design_file_inside_the_folder_and_refuses_to_replace(tmp_path):
    from opener_cad.design import load_design_file
    from opener_cad.serve.files import save_design

    design = Design(name="wide", disk_angle=14)
    path = save_design(design, tmp_path / "out")
    assert path == tmp_path / "out" / "wide.toml" and load_design_file(str(path)) == design
    with pytest.raises(OutputExistsError):
        save_design(design.replace(disk_angle=15), tmp_path / "out")
    assert load_design_file(str(path)) == design
    save_design(design.replace(disk_angle=15), tmp_path / "out", force=True)
    assert load_design_file(str(path)).disk_angle == 15


def test_names_and_links_that_lead_out_of_the_folder_are_refused(tmp_path):
    from opener_cad.serve.files import build_folder_target, design_file_target, download, inside

    out = tmp_path / "out"
    out.mkdir()
    for name in ("../..", "..", "a/../../b", "/etc/passwd", ".", ""):
        with pytest.raises(ParameterError):
            design_file_target(out, name)
        with pytest.raises(ParameterError):
            build_folder_target(out, name, force=True)
    (out / "escape").symlink_to(tmp_path)
    with pytest.raises(OutputError, match="outside the output folder"):
        inside(out, "escape", "x.toml")
    with pytest.raises(OutputError, match="outside the output folder"):
        download(out, "escape", "report.json")
    assert list(tmp_path.iterdir()) == [out]


def test_the_downloads_of_a_build_folder(tmp_path):
    from opener_cad.serve.files import download

    folder = tmp_path / "out" / "d"
    (folder / "review").mkdir(parents=True)
    for name in ("disk_left.stl", "bracket.stl"):
        (folder / name).write_bytes(name.encode() * 100)
    (folder / "report.json").write_text("{}")
    (folder / "opener.step").write_text("ISO-10303-21;")
    (folder / "review" / "index.html").write_text("<html></html>")
    data, kind, name = download(tmp_path / "out", "d", "stl.zip")
    archive = zipfile.ZipFile(__import__("io").BytesIO(data))
    assert sorted(archive.namelist()) == ["bracket.stl", "disk_left.stl"] and kind == "application/zip"
    assert archive.read("bracket.stl") == (folder / "bracket.stl").read_bytes()
    assert download(tmp_path / "out", "d", "opener.step")[0] == b"ISO-10303-21;"
    assert download(tmp_path / "out", "d", "review/index.html")[1] == "text/html"
    for bad in ("review/../../../x", "design.toml", "review/none.png"):
        with pytest.raises(OutputError):
            download(tmp_path / "out", "d", bad)
    with pytest.raises(OutputError, match="not a build folder"):
        download(tmp_path / "out", "review", "report.json")


# ---------------------------------------------------------------------------- the kernel's inbox

class FakeConn:
    def __init__(self, messages):
        self.messages, self.sent = list(messages), []

    def poll(self):
        return bool(self.messages)

    def recv(self):
        return self.messages.pop(0)

    def send(self, message):
        self.sent.append(message)


def test_the_newest_build_supersedes_the_others_and_folders_keep_their_turn():
    from opener_cad.serve.kernel import Inbox, Stop, Superseded

    conn = FakeConn([("build", 1, "a"), ("folder", 2, "f"), ("build", 3, "b"), ("build", 4, "c")])
    inbox = Inbox(conn)
    assert inbox.next_job() == ("folder", 2, "f")
    assert conn.sent == [("superseded", 1), ("superseded", 3)]
    assert inbox.next_job() == ("build", 4, "c")
    inbox.check()  # nothing waits: the build goes on
    conn.messages.append(("build", 5, "d"))
    with pytest.raises(Superseded):
        inbox.check()
    conn.messages.append(("stop",))
    with pytest.raises(Stop):
        inbox.check()


def test_a_discarded_helper_call_is_dropped_and_a_long_lived_helper_keeps_nothing():
    """The kernel process's helper lives as long as the server: a superseded build's call is discarded
    (Helper.discard) and its result dropped when it comes; answered calls keep neither args nor results."""
    code = textwrap.dedent("""
        import json, time
        from opener_cad import helper as H
        H.allow_fork()
        h = H.Helper.start()
        if h is None:
            print(json.dumps(None)); raise SystemExit
        slow = h.submit(time.sleep, 0.3)
        h.discard(slow)
        fast = h.submit(divmod, 7, 2)
        answer = h.result(fast)
        late = h.submit(divmod, 9, 4)
        time.sleep(0.5)  # its result is in the pipe before the caller gives up on it
        h.discard(late)
        again = h.result(h.submit(divmod, 11, 3))
        print(json.dumps({"answer": answer, "again": again, "results": len(h._results),
                          "discarded": sorted(h._discarded), "calls": [c is None for c in h._calls]}))
        h.close()
    """)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout.strip().splitlines()[-1])
    if out is None:
        pytest.skip("one core: no helper")
    assert out["answer"] == [3, 1] and out["again"] == [3, 2]
    assert out["results"] == 0 and out["discarded"] == [] and out["calls"] == [True] * 4


def test_the_live_build_on_one_core_gives_the_checkers_verdicts_and_is_dropped_when_superseded(default_build):
    """live_build without a helper (a one-core machine): the verdicts of check_build on the same build, the
    furrow of the build; a check() that raises between two stages stops it there."""
    from opener_cad.rules import check_build
    from opener_cad.serve.kernel import Superseded, live_build

    stages = []
    built = live_build(default_build.design, stage=stages.append)
    assert built.payload["rules"] == [v.to_dict() for v in check_build(default_build).verdicts]
    assert built.payload["furrow"] == default_build.furrow.to_report()
    assert stages == ["kernel", "meshing", "measures", "verdicts", "model"] and not built.payload["helper"]
    assert built.glb[:4] == b"glTF"
    calls = []

    def newer_after_the_kernel():
        calls.append(1)
        if len(calls) == 2:
            raise Superseded()

    stages.clear()
    with pytest.raises(Superseded):
        live_build(default_build.design.replace(disk_angle=14), check=newer_after_the_kernel, stage=stages.append)
    assert stages == ["kernel", "meshing"]  # dropped after the first part's mesh
