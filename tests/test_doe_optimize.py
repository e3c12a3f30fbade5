"""The desirability optimum on the paper's Table 3, the d = 1 region, --build, and the plots."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from opener_cad.cli import app
from opener_cad.doe.desirability import Goal, desirability_at, optimize, parse_goal
from opener_cad.doe.errors import DoeError
from opener_cad.doe.results import read_results, table3_path
from opener_cad.doe.rsm import fit_results

runner = CliRunner()
PAPER_OPTIMUM = (344.0, 12.9, 58.4)


@pytest.fixture(scope="module")  # one 100-start optimisation; test_doe_goals.py calls optimize in its tests
def study():
    res = read_results(table3_path())
    fits = fit_results(res)
    goals = [parse_goal("Y1=min", fits), parse_goal("Y2=max", fits)]
    return res, fits, goals, optimize(fits, goals, design_points=res.coded)


def test_default_goals_are_design_experts(study):
    res, fits, goals, _ = study
    y1, y2 = goals
    assert (y1.kind, y1.low, y1.high, y1.weight, y1.importance) == ("min", 373.485, 496.598, 1.0, 3)
    assert (y2.kind, y2.low, y2.high, y2.weight, y2.importance) == ("max", 81.53, 93.56, 1.0, 3)


def test_derringer_suich_ramps_by_hand():
    g = Goal("y", "min", 10.0, 20.0)
    assert g.desirability([5, 10, 12.5, 20, 30]).tolist() == [1, 1, 0.75, 0, 0]
    h = Goal("y", "max", 10.0, 20.0, weight=2)
    assert h.desirability([12.0]).tolist() == pytest.approx([0.04])


def test_paper_optimum_is_at_desirability_one(study):
    """The paper's point: Y1 = 370.2 N <= 373.485 (the observed minimum) and Y2 = 93.85 % >= 93.56
    (the observed maximum), so both ramps give 1 there."""
    _, fits, goals, _ = study
    s = desirability_at(fits, goals, PAPER_OPTIMUM)
    assert s.predictions["Y1_resistance_N"] == pytest.approx(370.234, abs=0.1)
    assert s.predictions["Y2_stability_pct"] == pytest.approx(93.87, abs=0.1)
    assert s.desirability == 1.0


def test_region_of_desirability_one_contains_the_paper_optimum(study):
    _, fits, goals, opt = study
    assert opt.region is not None and opt.solutions[0].desirability == 1.0
    r = opt.region
    assert r.contains(PAPER_OPTIMUM, opt.factors)
    assert 0 < r.fraction < 0.1
    # the bounds, checked independently on a dense grid (Y1 <= 373.485 N and Y2 >= 93.56 %)
    from test_doe_goals import assert_region_bounds_against_a_grid

    assert (goals[0].low, goals[1].high) == (373.485, 93.56)
    C, inside = assert_region_bounds_against_a_grid(opt, fits, goals)
    assert r.fraction == pytest.approx(len(inside) / len(C), abs=0.003)
    # the chosen point lies in the region and has D = 1
    best = opt.best
    assert best.desirability == 1.0 and r.contains(best.actual, opt.factors)


def test_without_a_region_the_best_point_is_reported():
    """A single goal whose limit cannot be passed inside the box: D < 1, no region."""
    res = read_results(table3_path())
    fits = fit_results(res)
    y2 = fits[1]
    goal = Goal(y2.response, "max", y2.observed_min, 99.0)
    opt = optimize([y2], [goal], starts=20, design_points=res.coded)
    assert opt.region is None and opt.solutions[0].desirability < 1
    # the maximum of the fitted Y2 on a grid is not above the optimiser's
    g = np.linspace(-1, 1, 41)
    C = np.array(np.meshgrid(g, g, g, indexing="ij")).reshape(3, -1).T
    assert opt.solutions[0].predictions[y2.response] >= y2.predict(C).max() - 1e-6


def test_goal_errors(study):
    _, fits, _, _ = study
    for text in ("Y1", "Y1=maximum", "Y9=min"):
        with pytest.raises(DoeError):
            parse_goal(text, fits)


def test_cli_optimize_text_and_json():
    r = runner.invoke(app, ["doe", "optimize", str(table3_path()), "--goal", "Y1=min", "--goal", "Y2=max",
                            "--starts", "30"])
    assert r.exit_code == 0, r.output
    assert "Desirability 1 over a region" in r.output and "Y1_resistance_N <= 373.485" in r.output
    j = runner.invoke(app, ["doe", "optimize", str(table3_path()), "--goal", "Y1=min", "--goal", "Y2=max",
                            "--starts", "30", "--format", "json"])
    data = json.loads(j.output)
    b = data["region"]["bounds"]
    assert b["disk_diameter"]["low"] <= 344 <= b["disk_diameter"]["high"]
    assert b["disk_angle"]["low"] <= 12.9 <= b["disk_angle"]["high"]
    assert b["convergence_angle"]["low"] <= 58.4 <= b["convergence_angle"]["high"]
    assert data["chosen"]["desirability"] == 1.0
    bad = runner.invoke(app, ["doe", "optimize", str(table3_path()), "--goal", "Y1=min", "--goal", "Y1=max"])
    assert bad.exit_code == 2 and "one goal" in bad.output


def test_cli_optimize_build(tmp_path):
    out = tmp_path / "optimum"
    r = runner.invoke(app, ["doe", "optimize", str(table3_path()), "--goal", "Y1=min", "--goal", "Y2=max",
                            "--starts", "10", "--build", str(out)])
    assert r.exit_code == 0, r.output
    rep = json.loads((out / "report.json").read_text())
    data = json.loads(runner.invoke(app, ["doe", "optimize", str(table3_path()), "--goal", "Y1=min",
                                          "--goal", "Y2=max", "--starts", "10", "--format", "json"]).output)
    for key in ("disk_diameter", "disk_angle", "convergence_angle"):
        assert rep["params"][key]["value"] == pytest.approx(data["chosen"]["factors"][key]["value"])
    again = runner.invoke(app, ["doe", "optimize", str(table3_path()), "--goal", "Y1=min", "--starts", "5",
                                "--build", str(out)])
    assert again.exit_code == 2 and "--force" in again.output


def test_cli_plot(tmp_path):
    out = tmp_path / "plots"
    r = runner.invoke(app, ["doe", "plot", str(table3_path()), "--out", str(out), "--response", "Y1"])
    assert r.exit_code == 0, r.output
    names = sorted(p.name for p in out.iterdir())
    assert len(names) == 6  # 3 pairs x (surface, contour)
    assert "Y1_resistance_N__D_phi_surface.png" in names and "Y1_resistance_N__phi_beta_contour.png" in names
    assert all((out / n).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for n in names)
    r = runner.invoke(app, ["doe", "plot", str(table3_path()), "--out", str(tmp_path / "p2"), "--at", "optimum"])
    assert r.exit_code == 2 and "--goal" in r.output
    r = runner.invoke(app, ["doe", "plot", str(table3_path()), "--out", str(out)])
    assert r.exit_code == 2 and "--force" in r.output
