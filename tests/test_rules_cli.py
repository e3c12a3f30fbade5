"""The checker on the command line (check, rules measures) and in the build's report."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from opener_cad.cli import app
from opener_cad.rules import load_deck
from opener_cad.rules.catalogue import MEASURE_BY_KEY

runner = CliRunner()
REPORT_KEYS = {"id", "severity", "status", "value", "unit", "limit", "message"}


def test_check_default_design_passes_with_exit_0():
    res = runner.invoke(app, ["check"])
    assert res.exit_code == 0, res.output
    n = len(load_deck().rules)
    assert f"{n} rules: {n} passed, 0 failed" in res.output


def test_check_json_and_markdown_of_a_failing_design_exit_1(tmp_path):
    design = tmp_path / "thick.toml"
    design.write_text('seed_baffle_thickness = "24 mm"\n')
    res = runner.invoke(app, ["check", str(design), "--format", "json"])
    assert res.exit_code == 1, res.output
    data = json.loads(res.output)
    assert data["design"] == "thick"
    by_id = {r["id"]: r for r in data["rules"]}
    assert set(by_id) == {r.id for r in load_deck().rules}
    v = by_id["seed_baffle.disk_clearance"]
    assert REPORT_KEYS <= set(v) and v["status"] == "fail" and v["unit"] == "mm"
    assert v["parts"] == ["seed_baffle", "disk_left"] and len(v["points_mm"]) == 2
    assert {f["parameter"] for f in v["fixes"]} == {"seed_baffle_thickness", "seed_baffle_outlet_height",
                                                   "disk_angle"}
    res = runner.invoke(app, ["check", "--seed-baffle-thickness", "0.945 in", "--format", "md", "--no-fixes"])
    assert res.exit_code == 1
    assert "| `seed_baffle.disk_clearance` | error | **fail** |" in res.output
    assert "fix:" not in res.output


def test_warnings_alone_exit_0():
    res = runner.invoke(app, ["check", "--disk-diameter", "410 mm", "--no-fixes"])
    assert res.exit_code == 0, res.output
    assert "FAIL" in res.output and "factor.disk_diameter" in res.output


def test_check_bad_input_exit_2():
    for args in (["check", "--disk-angle", "12 mm"], ["check", "--format", "yaml"], ["check", "nope.toml"]):
        res = runner.invoke(app, args)
        assert res.exit_code == 2, (args, res.output)
        assert "Traceback" not in res.output


def test_rules_measures_with_values():
    res = runner.invoke(app, ["rules", "measures", "--values", "--format", "json", "--disk-angle", "14 deg"])
    assert res.exit_code == 0, res.output
    rows = {r["key"]: r for r in json.loads(res.output)["measures"]}
    assert set(rows) == set(MEASURE_BY_KEY)
    assert rows["factor.disk_angle"]["value"] == 14.0
    assert rows["clearance.seed_baffle.disk"]["value"] > 0


def test_build_writes_the_verdicts_and_keeps_exit_0_when_rules_fail(tmp_path):
    out = tmp_path / "b"
    res = runner.invoke(app, ["build", "--seed-baffle-thickness", "24 mm", "--out", str(out)])
    assert res.exit_code == 0, res.output
    report = json.loads((out / "report.json").read_text())
    rules = report["rules"]
    assert all(REPORT_KEYS <= set(r) for r in rules)
    assert [r["id"] for r in rules if r["status"] == "fail"] == ["seed_baffle.disk_clearance"]
    md = (out / "report.md").read_text()
    assert "## Design rules" in md and "seed_baffle.disk_clearance" in md and "fix:" in md
