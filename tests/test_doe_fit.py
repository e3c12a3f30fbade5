"""The quadratic fit on the paper's Table 3 against the paper's Tables 4 and 5 and eqs. 24 and 25,
and against independent computations (reduced-model refits, leave-one-out refits)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from opener_cad.cli import app
from opener_cad.doe.render import coded_equation, de_number, de_p
from opener_cad.doe.results import read_results, table3_path
from opener_cad.doe.rsm import fit_results, model_matrix, quadratic_terms

Y1, Y2 = "Y1_resistance_N", "Y2_stability_pct"

# The paper's Table 4 (Y1) and Table 5 (Y2), as printed: source -> (SS, df, MS, F, p).
# None: not printed; p "< 0.0001" is written as "<0.0001".
TABLE4 = {
    "Model": ("26831.17", 9, "2981.24", "20.66", "0.0003"),
    "D": ("2669.42", 1, "2669.42", "18.50", "0.0036"),
    "φ": ("5463.12", 1, "5463.12", "37.85", "0.0005"),
    "β": ("9483.67", 1, "9483.67", "65.71", "<0.0001"),
    "Dφ": ("256.55", 1, "256.55", "1.78", "0.2242"),
    "Dβ": ("16.16", 1, "16.16", "0.1120", "0.7477"),
    "φβ": ("63.88", 1, "63.88", "0.4426", "0.5272"),
    "D²": ("1168.75", 1, "1168.75", "8.10", "0.0248"),
    "φ²": ("3252.00", 1, "3252.00", "22.53", "0.0021"),
    "β²": ("3582.46", 1, "3582.46", "24.82", "0.0016"),
    "Residual": ("1010.32", 7, "144.33", None, None),
    "Lack of Fit": ("481.72", 3, "160.57", "1.22", "0.4124"),
    "Pure Error": ("528.60", 4, "132.15", None, None),
    "Cor Total": ("27841.49", 16, None, None, None),
}
TABLE5 = {
    "Model": ("205.22", 9, "22.80", "47.59", "<0.0001"),
    "D": ("66.01", 1, "66.01", "137.76", "<0.0001"),
    "φ": ("4.02", 1, "4.02", "8.39", "0.0231"),
    "β": ("5.30", 1, "5.30", "11.06", "0.0127"),
    "Dφ": ("2.79", 1, "2.79", "5.82", "0.0466"),
    "Dβ": ("1.21", 1, "1.21", "2.53", "0.1561"),
    "φβ": ("0.1190", 1, "0.1190", "0.2484", "0.6335"),
    "D²": ("110.26", 1, "110.26", "230.11", "<0.0001"),
    "φ²": ("11.32", 1, "11.32", "23.63", "0.0018"),
    "β²": ("0.1688", 1, "0.1688", "0.3524", "0.5714"),
    "Residual": ("3.35", 7, "0.4792", None, None),
    "Lack of Fit": ("2.28", 3, "0.7613", "2.85", "0.1692"),
    "Pure Error": ("1.07", 4, "0.2676", None, None),
    "Cor Total": ("208.57", 16, None, None, None),
}
# Eqs. 24 and 25, coded factors, in the order Intercept, D, φ, β, Dφ, Dβ, φβ, D², φ², β².
EQ24 = ["391.22", "18.27", "26.13", "34.43", "8.01", "-2.01", "-4.00", "16.66", "27.79", "29.17"]
EQ25 = ["93.12", "-2.87", "-0.7088", "-0.8138", "-0.8350", "-0.5500", "0.1725", "-5.12", "-1.64", "0.2003"]


def half_unit(printed: str) -> float:
    """Half a unit in the last printed digit, plus float noise: the printed-rounding tolerance."""
    decimals = len(printed.split(".")[1]) if "." in printed else 0
    return 0.5 * 10.0 ** -decimals + 1e-9


def assert_printed(value: float, printed: str, what: str) -> None:
    if printed.startswith("<"):
        assert value < float(printed[1:]), f"{what}: {value} is not {printed}"
        return
    assert abs(value - float(printed)) <= half_unit(printed), f"{what}: {value} does not round to {printed}"


@pytest.fixture  # per test, so that each test calls the fit (mutation testing selects by calls)
def fits():
    res = read_results(table3_path())
    return {f.response: f for f in fit_results(res)}, res


@pytest.mark.parametrize("response,table", [(Y1, TABLE4), (Y2, TABLE5)])
def test_anova_reproduces_the_paper(fits, response, table):
    fit = fits[0][response]
    assert [r.source for r in fit.anova] == list(table)
    for source, (ss, df, ms, f, p) in table.items():
        row = fit.anova_row(source)
        assert row.df == df, source
        # Sums of squares: within 0.05 for Y1, whose data the paper prints to three decimals only
        # (its Y1 SS for phi, D², β² and Cor Total cannot be matched more closely from Table 3);
        # at the printed rounding for Y2.
        if response == Y1:
            assert abs(row.ss - float(ss)) <= 0.05, f"{source} SS {row.ss} vs {ss}"
        else:
            assert_printed(row.ss, ss, f"{source} SS")
        if ms is not None:
            if response == Y1 and df == 1:
                assert abs(row.ms - float(ms)) <= 0.05, f"{source} MS"  # MS = SS for one df
            else:
                assert_printed(row.ms, ms, f"{source} MS")
        if f is not None:
            assert_printed(row.f, f, f"{source} F")
            assert_printed(row.p, p, f"{source} p")


@pytest.mark.parametrize("response,eq", [(Y1, EQ24), (Y2, EQ25)])
def test_coefficients_reproduce_eqs_24_25(fits, response, eq):
    fit = fits[0][response]
    for coef, printed in zip(fit.coefficient_table, eq):
        assert_printed(coef.estimate, printed, f"{response} {coef.label}")
        # and Design-Expert's printing (ties away from zero: 0.20025 -> 0.2003) gives the paper's text
        assert de_number(coef.estimate) == printed


def test_printed_equations_are_the_papers(fits):
    eq25 = coded_equation(fits[0][Y2], "Y2")
    assert eq25 == ("Y2 = +93.12 -2.87 D -0.7088 φ -0.8138 β -0.8350 Dφ -0.5500 Dβ +0.1725 φβ "
                    "-5.12 D² -1.64 φ² +0.2003 β²")
    eq24 = coded_equation(fits[0][Y1], "Y1")
    assert eq24 == ("Y1 = +391.22 +18.27 D +26.13 φ +34.43 β +8.01 Dφ -2.01 Dβ -4.00 φβ "
                    "+16.66 D² +27.79 φ² +29.17 β²")


def _design(res):
    return model_matrix(quadratic_terms(3), res.coded)


@pytest.mark.parametrize("response", [Y1, Y2])
def test_type3_ss_equal_reduced_model_refits(fits, response):
    """Independent: each term's SS is the rise of the residual SS when it alone is dropped (lstsq)."""
    fitmap, res = fits
    fit = fitmap[response]
    y = res.response(response)
    X = _design(res)
    full = np.linalg.lstsq(X, y, rcond=None)
    sse = float(((y - X @ full[0]) ** 2).sum())
    assert math.isclose(fit.anova_row("Residual").ss, sse, rel_tol=1e-10)
    for j, coef in enumerate(fit.coefficient_table[1:], start=1):
        Xr = np.delete(X, j, axis=1)
        br = np.linalg.lstsq(Xr, y, rcond=None)[0]
        ss = float(((y - Xr @ br) ** 2).sum()) - sse
        assert math.isclose(fit.anova_row(coef.label).ss, ss, rel_tol=1e-9, abs_tol=1e-9)
    # lack of fit + pure error = residual; pure error from the five centre runs by hand
    centre = np.all(res.coded == 0, axis=1)
    assert centre.sum() == 5
    pe = float(((y[centre] - y[centre].mean()) ** 2).sum())
    assert math.isclose(fit.anova_row("Pure Error").ss, pe, rel_tol=1e-12)
    assert math.isclose(fit.anova_row("Lack of Fit").ss + pe, sse, rel_tol=1e-12)


@pytest.mark.parametrize("response", [Y1, Y2])
def test_fit_statistics_by_definition(fits, response):
    """PRESS by 17 literal leave-one-out refits; R², adjusted R², adequate precision, C.V. by their formulas."""
    fitmap, res = fits
    fit = fitmap[response]
    y = res.response(response)
    X = _design(res)
    n, p = X.shape
    press = 0.0
    for i in range(n):
        keep = np.arange(n) != i
        b = np.linalg.lstsq(X[keep], y[keep], rcond=None)[0]
        press += float((y[i] - X[i] @ b) ** 2)
    sst = float(((y - y.mean()) ** 2).sum())
    b = np.linalg.lstsq(X, y, rcond=None)[0]
    yhat = X @ b
    sse = float(((y - yhat) ** 2).sum())
    mse = sse / (n - p)
    s = fit.stats
    assert math.isclose(s.press, press, rel_tol=1e-9)
    assert math.isclose(s.pred_r2, 1 - press / sst, rel_tol=1e-9)
    assert math.isclose(s.r2, 1 - sse / sst, rel_tol=1e-12)
    assert math.isclose(s.adj_r2, 1 - (sse / (n - p)) / (sst / (n - 1)), rel_tol=1e-12)
    assert math.isclose(s.adeq_precision, (yhat.max() - yhat.min()) / math.sqrt(p * mse / n), rel_tol=1e-9)
    assert math.isclose(s.cv_percent, 100 * math.sqrt(mse) / y.mean(), rel_tol=1e-12)
    # standard errors: sqrt(MSE (X'X)^-1_jj)
    se = np.sqrt(mse * np.diag(np.linalg.inv(X.T @ X)))
    assert np.allclose([c.se for c in fit.coefficient_table], se, rtol=1e-10)


@pytest.mark.parametrize("response", [Y1, Y2])
def test_actual_equation_predicts_like_the_coded_one(fits, response):
    fit = fits[0][response]
    rng = np.random.default_rng(7)
    coded = rng.uniform(-1, 1, size=(50, 3))
    actual = np.column_stack([f.actual(coded[:, j]) for j, f in enumerate(fit.factors)])
    assert np.allclose(fit.predict(coded), fit.predict_actual(actual), rtol=1e-10, atol=1e-8)


def test_paper_optimum_prediction(fits):
    """At the paper's optimum (D 344 mm, φ 12.9°, β 58.4°) the model gives its 370.234 N and 93.87 %
    within 0.1 (the paper's factor values are rounded)."""
    fitmap, _ = fits
    point = np.array([[344.0, 12.9, 58.4]])
    assert abs(fitmap[Y1].predict_actual(point)[0] - 370.234) < 0.1
    assert abs(fitmap[Y2].predict_actual(point)[0] - 93.87) < 0.1


def test_de_number_formatting():
    assert de_number(26831.162) == "26831.16"
    assert de_number(0.11199) == "0.1120"
    assert de_number(-0.70875) == "-0.7088"
    assert de_number(0.20024999999999998) == "0.2003"
    assert de_number(18.27, signed=True) == "+18.27"
    assert de_p(8.4e-5) == "< 0.0001" and de_p(0.41238) == "0.4124"


runner = CliRunner()


def test_cli_fit_text_json_markdown(tmp_path):
    path = str(table3_path())
    text = runner.invoke(app, ["doe", "fit", path])
    assert text.exit_code == 0, text.output
    for piece in ["Type III", "Lack of Fit", "Pure Error", "Cor Total", "Predicted R²", "Adeq Precision",
                  "C.V. %", "+93.12 -2.87 D -0.7088 φ", "terms of actual factors", "< 0.0001"]:
        assert piece in text.output
    js = runner.invoke(app, ["doe", "fit", path, "--format", "json"])
    assert js.exit_code == 0
    data = json.loads(js.output)
    assert [f["response"] for f in data["fits"]] == [Y1, Y2]
    model = data["fits"][0]["anova"][0]
    assert model["source"] == "Model" and model["df"] == 9 and abs(model["f_value"] - 20.66) < 0.005
    md = runner.invoke(app, ["doe", "fit", path, "--format", "md", "--response", "Y2"])
    assert md.exit_code == 0 and "| Source |" in md.output and Y1 not in md.output
    out = tmp_path / "fit.md"
    r = runner.invoke(app, ["doe", "fit", path, "--format", "md", "--out", str(out)])
    assert r.exit_code == 0 and out.read_text().startswith("## Response")
    again = runner.invoke(app, ["doe", "fit", path, "--out", str(out)])
    assert again.exit_code == 2 and "--force" in again.output
    bad = runner.invoke(app, ["doe", "fit", path, "--format", "xml"])
    assert bad.exit_code == 2 and "allowed are text, json, md" in bad.output


def test_cli_example_is_table3():
    r = runner.invoke(app, ["doe", "example"])
    assert r.exit_code == 0
    lines = r.output.strip().splitlines()
    assert lines[0] == "run,D_mm,phi_deg,beta_deg,Y1_resistance_N,Y2_stability_pct" and len(lines) == 18


def test_table4_is_table3_unrounded():
    """Why Y1's sums of squares are matched within 0.05 and not at the printed rounding: there are Y1
    values, each within ±0.0005 of Table 3's (so they print as Table 3), for which every entry of
    Table 4 and every coefficient of eq. 24 is reproduced at the printed rounding. The differences come
    from Table 3's three decimals, not from a typo in Table 4."""
    from scipy.optimize import least_squares

    from opener_cad.doe.rsm import fit_quadratic

    res = read_results(table3_path())
    y0 = res.response(Y1)
    sources = list(TABLE4)
    target = np.array([float(TABLE4[s][0]) for s in sources])

    def fit(d):
        return fit_quadratic(res.factors, res.coded, y0 + d, Y1)

    X = _design(res)
    inv = np.linalg.inv(X.T @ X)
    centre = np.all(res.coded == 0, axis=1)

    def sums_of_squares(y):  # the table's SS column, by the textbook formulas (fast, for the search)
        b = inv @ X.T @ y
        sse = float(((y - X @ b) ** 2).sum())
        sst = float(((y - y.mean()) ** 2).sum())
        pe = float(((y[centre] - y[centre].mean()) ** 2).sum())
        terms = list(b[1:] ** 2 / np.diag(inv)[1:])
        return np.array([sst - sse] + terms + [sse, sse - pe, pe, sst])

    def scaled_misfit(d):
        return (sums_of_squares(y0 + d) - target) / 0.005

    sol = least_squares(scaled_misfit, np.zeros(len(y0)), bounds=(-0.0005, 0.0005))
    assert np.all(np.abs(sol.x) <= 0.0005)
    f = fit(sol.x)
    for source, (ss, df, ms, fv, p) in TABLE4.items():
        row = f.anova_row(source)
        assert_printed(row.ss, ss, f"{source} SS")
        if ms is not None:
            assert_printed(row.ms, ms, f"{source} MS")
        if fv is not None:
            assert_printed(row.f, fv, f"{source} F")
            assert_printed(row.p, p, f"{source} p")
    for coef, printed in zip(f.coefficient_table, EQ24):
        assert_printed(coef.estimate, printed, coef.label)


def test_four_factor_study_recovers_a_known_polynomial(tmp_path):
    """A 4-factor Box-Behnken run table (levels file with depth), responses from a known quadratic in
    actual units plus seeded noise on the centre runs only: the fit's linear and interaction
    coefficients are the polynomial's (rewritten in coded units by lstsq on random points), the
    intercept moves by the centre runs' mean noise, and the coded and actual equations agree."""
    import csv

    from opener_cad.doe.bbd import make_runs
    from opener_cad.doe.levels import load_levels
    from opener_cad.doe.study import run_table_text

    lv_path = tmp_path / "levels.toml"
    lv_path.write_text('[factors.disk_diameter]\nlevels = ["320 mm", "360 mm", "400 mm"]\n'
                       '[factors.disk_angle]\nlow = "10 deg"\nhigh = "20 deg"\n'
                       '[factors.convergence_angle]\nlow = "55 deg"\nhigh = "75 deg"\n'
                       '[factors.depth]\nlow = "30 mm"\nhigh = "50 mm"\n')
    lv = load_levels(lv_path)
    runs = make_runs(lv, center_points=4)

    def truth(D, phi, beta, h):  # actual units
        return 100 + 0.5 * D - 3 * phi + 0.2 * beta + h + 0.01 * D * phi - 0.002 * D * h + 0.001 * D ** 2 \
            + 0.05 * phi ** 2 - 0.01 * beta ** 2 + 0.02 * h * beta

    rows = list(csv.DictReader(run_table_text(lv, runs, ["Y"]).splitlines()))
    noise = np.random.default_rng(3).normal(0, 0.5, size=len(rows))
    for r, e in zip(rows, noise):
        x = [float(r[c]) for c in ("D_mm", "phi_deg", "beta_deg", "h_mm")]
        centre = r["D_coded"] == r["phi_coded"] == r["beta_coded"] == r["h_coded"] == "0"
        r["Y"] = f"{truth(*x) + (e if centre else 0.0):.12g}"
    path = tmp_path / "results.csv"
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    fit = fit_results(read_results(path))[0]
    assert fit.n_runs == 28 and [r.df for r in fit.anova if r.source in ("Model", "Residual", "Lack of Fit",
                                                                        "Pure Error")] == [14, 13, 10, 3]
    # noise on the centre runs only leaves the linear and interaction terms alone
    centre_shift = float(noise[[i for i, r in enumerate(rows) if r["D_coded"] == r["phi_coded"] == r["beta_coded"]
                                == r["h_coded"] == "0"]].mean())
    rng = np.random.default_rng(5)
    pts = np.column_stack([rng.uniform(f.low, f.high, 30) for f in lv.factors])
    coded = np.column_stack([f.coded(pts[:, j]) for j, f in enumerate(lv.factors)])
    assert np.allclose(fit.predict(coded), fit.predict_actual(pts), rtol=1e-10)
    X = model_matrix(fit.terms, coded)
    want = np.linalg.lstsq(X, truth(*pts.T), rcond=None)[0]  # the truth's coded coefficients, by lstsq
    diff = fit.coefficients - want
    linear_and_interactions = [j for j, t in enumerate(fit.terms) if t.degree >= 1 and max(t.powers) == 1]
    assert np.allclose(diff[linear_and_interactions], 0, atol=1e-8)
    assert abs(diff[0] - centre_shift) < 1e-8
