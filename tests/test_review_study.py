"""The study report: a thumbnail per run with levels and responses, ANOVA, surfaces, the optimum."""

from __future__ import annotations

import csv
import json
import re

import pytest
from typer.testing import CliRunner

from opener_cad.cli import app
from review_helpers import make_study

runner = CliRunner()


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    folder = make_study(tmp_path_factory.mktemp("study") / "bbd")
    res = runner.invoke(app, ["doe", "report", str(folder)])
    assert res.exit_code == 0, res.output
    return folder


def cells(html: str, table_id: str) -> list[list[str]]:
    body = re.search(rf'<table id="{re.escape(table_id)}">(.*?)</table>', html, re.S).group(1)
    rows = re.findall(r"<tr[^>]*>(.*?)</tr>", body, re.S)
    return [[re.sub(r"<[^>]+>", "", c).strip() for c in re.findall(r"<t[dh][^>]*>(.*?)</t[dh]>", r, re.S)]
            for r in rows]


def test_one_thumbnail_per_run_with_levels_and_responses(study):
    html = (study / "review" / "index.html").read_text()
    rows = list(csv.DictReader((study / "run_table.csv").open(newline="")))
    cards = re.findall(r'<figure class="run" data-run="([^"]+)">(.*?)</figure>', html, re.S)
    assert [c[0] for c in cards] == [r["run"] for r in rows]
    for (run, card), row in zip(cards, rows):
        assert card.count("<img src=\"data:image/png;base64,") == 1
        assert f"D = {float(row['D_mm']):.4g} mm" in card
        assert f"β = {float(row['beta_deg']):.4g} deg" in card
        assert f"Y1_resistance_N = {float(row['Y1_resistance_N']):.6g}" in card
        built = row["folder"] in ("run_01", "run_09")
        assert ("not built yet" in card) == (not built), run
        assert (study / "review" / f"{row['folder']}.png").is_file()
    assert "2 of 17 runs built" in html


def test_anova_and_optimum_are_those_of_doe_fit_and_optimize(study):
    from opener_cad.doe.render import de_number

    html = (study / "review" / "index.html").read_text()
    fits = json.loads(runner.invoke(app, ["doe", "fit", str(study / "run_table.csv"), "--format", "json"]).stdout)
    for fit in fits["fits"]:
        table = cells(html, f"anova-{fit['response']}")
        model = next(r for r in table if r and r[0] == "Model")
        row = next(r for r in fit["anova"] if r["source"] == "Model")
        assert model[1] == de_number(row["sum_of_squares"]) and model[4] == de_number(row["f_value"])
    opt = json.loads(runner.invoke(app, ["doe", "optimize", str(study / "run_table.csv"), "--goal", "Y1=min",
                                          "--goal", "Y2=max", "--format", "json"]).stdout)
    shown = cells(html, "optimum-table")[1:]
    for (label, value, coded), (key, chosen) in zip(shown, opt["chosen"]["factors"].items()):
        assert value.split()[0] == f"{chosen['value']:.4g}", key
    # the surfaces: two responses x three pairs x (surface, contour)
    assert len(re.findall(r'<figure><img src="data:image/png;base64,[^"]+" alt="Y[12]_[A-Za-z_]+__', html)) == 12


def test_incomplete_responses_are_not_fitted(tmp_path):
    folder = make_study(tmp_path / "s", built_runs=(), responses=True)
    table = folder / "run_table.csv"
    rows = list(csv.DictReader(table.open(newline="")))
    rows[3]["Y2_stability_pct"] = ""
    with table.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]), lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    res = runner.invoke(app, ["doe", "report", str(folder)])
    assert res.exit_code == 0, res.output
    html = (folder / "review" / "index.html").read_text()
    assert 'id="anova-Y1_resistance_N"' in html and 'id="anova-Y2_stability_pct"' not in html
    assert "Not fitted (empty cells): Y2_stability_pct" in html
    assert "No goals" in html and 'id="optimum-table"' not in html
    assert "0 of 17 runs built" in html
    # with a goal on the complete response the optimum is there; again without --force is refused
    assert runner.invoke(app, ["doe", "report", str(folder)]).exit_code == 2
    res = runner.invoke(app, ["doe", "report", str(folder), "--goal", "Y1=min", "--force"])
    assert res.exit_code == 0, res.output
    assert 'id="optimum-table"' in (folder / "review" / "index.html").read_text()
