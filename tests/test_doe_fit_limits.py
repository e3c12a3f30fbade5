"""The quadratic fit (opener_cad/doe/rsm.py) at the edges of what it accepts, and its refusals word for word.

Each refusal is a line a person reads at the CLI (exit 2): it names the file, the column where one is
at fault, the figures (runs, terms, levels) and what would be accepted, each figure derived here from
k, the number of factors: p = (k + 1)(k + 2) / 2 terms need p + 1 runs; a Box-Behnken design has
2 k (k - 1) edge runs plus centre points. Just past each limit the fit goes through, and its lack of fit,
pure error and residual are checked against numpy's least squares on the same runs.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats as sps

from opener_cad.doe.errors import ResultsFileError
from opener_cad.doe.results import read_results, table3_path
from opener_cad.doe.rsm import fit_quadratic, fit_results, model_matrix, quadratic_terms

TABLE3 = table3_path().read_text(encoding="utf-8").splitlines()
K = 3
P = (K + 1) * (K + 2) // 2  # 10
Y2 = "Y2_stability_pct"


def write(tmp_path, lines, name="results.csv"):
    p = tmp_path / name
    p.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return p


def runs(*numbers):
    """Table 3's header and the runs of those numbers."""
    return [TABLE3[0]] + [line for line in TABLE3[1:] if int(line.split(",")[0]) in numbers]


def refusal(path) -> str:
    with pytest.raises(ResultsFileError) as info:
        fit_results(read_results(path))
    return str(info.value)


def test_too_few_runs_word_for_word(tmp_path):
    p = write(tmp_path, runs(*range(1, P)))  # p - 1 = 9 runs
    assert refusal(p) == (f"{p}: too few runs to fit the model: {P - 1} runs, the full quadratic in {K} factors "
                          f"has {P} terms and needs at least {P + 1} runs (a Box-Behnken design has "
                          f"{2 * K * (K - 1)} plus centre points)")
    p10 = write(tmp_path, runs(*range(1, P + 1)), "ten.csv")  # p runs: one short still
    assert f"{P} runs" in refusal(p10) and f"at least {P + 1} runs" in refusal(p10)


def test_a_factor_with_two_levels_word_for_word(tmp_path):
    lines = [TABLE3[0]] + [line.replace(",360,", ",320,") for line in TABLE3[1:]]
    p = write(tmp_path, lines)
    assert refusal(p) == f"{p}: column 'D_mm': the factor has 2 distinct levels: a quadratic model needs 3"


def test_runs_that_do_not_span_the_model_word_for_word(tmp_path):
    # D and phi always at the same coded level: x1 = x2 makes x2, x2 x3, x1 x2 and x2^2 copies of
    # x1, x1 x3, x1^2 and x1^2, so the 3 x 3 grid of (x1, x3) supports 1, x1, x3, x1 x3, x1^2, x3^2: 6 terms
    lines = ["run,D_mm,phi_deg,beta_deg,Y2_stability_pct"]
    levels = {-1: (320, 10), 0: (360, 15), 1: (400, 20)}
    r = 0
    for a in (-1, 0, 1):
        for c, beta in ((-1, 55), (0, 65), (1, 75)):
            for _ in range(2 if a == c == 0 else 1):
                r += 1
                lines.append(f"{r},{levels[a][0]},{levels[a][1]},{beta},{80 + r * 0.7 + a * c:.3f}")
    # 10 runs are too few for the count check; two more edge runs of the same kind
    lines += [f"{r + 1},320,10,75,88.1", f"{r + 2},400,20,55,86.4"]
    p = write(tmp_path, lines)
    assert refusal(p) == (f"{p}: the runs support only 6 of the {P} terms of the full quadratic model: the factor "
                          "settings do not form a response-surface design")


def test_no_replicated_centre_word_for_word(tmp_path):
    p = write(tmp_path, runs(*[n for n in range(1, 18) if n not in (8, 9, 10, 14)]))  # run 3 the one centre
    assert refusal(p) == (f"{p}: no replicated centre points: lack of fit needs pure error, from at least two "
                          "runs at the same settings (a Box-Behnken design repeats its centre point)")


def test_a_constant_response_word_for_word(tmp_path):
    lines = [TABLE3[0]] + [",".join(line.split(",")[:5] + ["90.00"]) for line in TABLE3[1:]]
    p = write(tmp_path, lines)
    res = read_results(p)
    with pytest.raises(ResultsFileError) as info:
        fit_results(res, [Y2])
    assert str(info.value) == (f"{p}: column '{Y2}': the response is the same (90) in every run: nothing to fit")
    # the file's name reaches the message from fit_quadratic too, not only from fit_results
    with pytest.raises(ResultsFileError) as info:
        fit_quadratic(res.factors, res.coded, res.response(Y2), Y2, "here.csv")
    assert str(info.value).startswith("here.csv: column ")


def _lstsq_anova(coded, y):
    X = model_matrix(quadratic_terms(K), coded)
    b = np.linalg.lstsq(X, y, rcond=None)[0]
    sse = float(((y - X @ b) ** 2).sum())
    groups = {}
    for i, row in enumerate(coded):
        groups.setdefault(tuple(row), []).append(i)
    pe = sum(float(((y[g] - y[g].mean()) ** 2).sum()) for g in map(list, groups.values()))
    return sse, pe, len(y) - len(groups), len(groups) - P


@pytest.mark.parametrize("dropped, lack_of_fit_df", [((1, 2, 4, 9, 10, 14), 0), ((1, 2, 9, 10, 14), 1)])
def test_just_enough_runs_fit_with_and_without_lack_of_fit(tmp_path, dropped, lack_of_fit_df):
    # p + 1 = 11 runs (10 settings, the centre twice): no lack of fit left; one more edge run gives it one df
    res = read_results(write(tmp_path, runs(*[n for n in range(1, 18) if n not in dropped])))
    fit = fit_results(res, [Y2])[0]
    y = res.response(Y2)
    sse, pe, df_pe, df_lof = _lstsq_anova(res.coded, y)
    assert (len(y), df_pe, df_lof) == (17 - len(dropped), 1, lack_of_fit_df)
    assert math.isclose(fit.anova_row("Residual").ss, sse, rel_tol=1e-9)
    assert fit.anova_row("Residual").df == len(y) - P
    assert math.isclose(fit.anova_row("Pure Error").ss, pe, rel_tol=1e-12)
    sources = [r.source for r in fit.anova]
    if lack_of_fit_df == 0:
        assert "Lack of Fit" not in sources
    else:
        lof = fit.anova_row("Lack of Fit")
        assert lof.df == 1 and math.isclose(lof.ss, sse - pe, rel_tol=1e-9)
        assert math.isclose(lof.f, (sse - pe) / pe, rel_tol=1e-9)
        assert math.isclose(lof.p, float(sps.f.sf((sse - pe) / pe, 1, 1)), rel_tol=1e-9)


def test_a_response_varying_by_hundredths_is_fitted(tmp_path):
    # a total sum of squares far below 1 is still a response to fit
    lines = [TABLE3[0]] + [",".join(line.split(",")[:5] + [f"{90 + 0.01 * (i % 3):.2f}"])
                           for i, line in enumerate(TABLE3[1:])]
    res = read_results(write(tmp_path, lines))
    y = res.response(Y2)
    assert 0 < float(((y - y.mean()) ** 2).sum()) < 1e-2
    fit = fit_results(res, [Y2])[0]
    assert math.isclose(fit.anova_row("Cor Total").ss, float(((y - y.mean()) ** 2).sum()), rel_tol=1e-9)


def test_coefficient_table_against_least_squares_and_its_definitions():
    res = read_results(table3_path())
    y = res.response(Y2)
    fit = fit_results(res, [Y2])[0]
    X = model_matrix(quadratic_terms(K), res.coded)
    n = len(y)
    b = np.linalg.lstsq(X, y, rcond=None)[0]
    fitted = X @ b
    mse = float(((y - fitted) ** 2).sum()) / (n - P)
    se = np.sqrt(mse * np.diag(np.linalg.inv(X.T @ X)))
    t975 = 2.364624251592785  # Student's t, 97.5 % point, 7 degrees of freedom (tables give 2.3646)
    for j, term in enumerate(fit.terms):
        c = fit.coefficient(term.name())
        assert c.term == term.name() and c.estimate == pytest.approx(b[j], rel=1e-10, abs=1e-12)
        assert c.ci_low == pytest.approx(b[j] - t975 * se[j], rel=1e-9)
        assert c.ci_high == pytest.approx(b[j] + t975 * se[j], rel=1e-9)
        if j == 0:
            assert c.vif is None
        else:  # VIF_j = 1 / (1 - R_j^2), R_j^2 of column j regressed on the others
            others = np.delete(X, j, axis=1)
            fit_j = others @ np.linalg.lstsq(others, X[:, j], rcond=None)[0]
            r2 = 1 - ((X[:, j] - fit_j) ** 2).sum() / ((X[:, j] - X[:, j].mean()) ** 2).sum()
            assert c.vif == pytest.approx(1 / (1 - r2), rel=1e-9)
    assert fit.fitted == pytest.approx(fitted, rel=1e-12)
    assert fit.residuals == pytest.approx(y - fitted, abs=1e-9)
    assert (fit.observed_min, fit.observed_max, fit.n_runs) == (float(y.min()), float(y.max()), n)
    # predictions at float32 coded points are the polynomial's in double precision
    pts = np.array([[0.3, -0.7, 0.9], [-0.45, 0.15, 0.55]], dtype=np.float32)  # products need 48 bits
    exact = model_matrix(quadratic_terms(K), pts.astype(float)) @ b
    assert fit.predict(pts) == pytest.approx(exact, rel=1e-13)


def test_an_exact_fit_has_no_error_and_infinite_f(tmp_path):
    # y = 90 + 2 x_A + 0.1 x_B in coded factors: the model fits exactly; the B term's SS (0.1^2 times
    # its 8 runs at +-1 = 0.08) is below 1 and still has F = inf against a zero residual
    res = read_results(table3_path())
    lines = [TABLE3[0]]
    for line, x in zip(TABLE3[1:], res.coded):
        cells = line.split(",")
        cells[5] = f"{90 + 2 * x[0] + 0.1 * x[1]:.4f}"
        lines.append(",".join(cells))
    exact = read_results(write(tmp_path, lines))
    fit = fit_results(exact, [Y2])[0]
    assert fit.anova_row("Residual").ss == 0.0 and list(fit.residuals) == [0.0] * 17
    for source, ss in (("Model", 2**2 * 8 + 0.1**2 * 8), ("D", 2**2 * 8), ("φ", 0.1**2 * 8)):
        row = fit.anova_row(source)
        assert row.ss == pytest.approx(ss, rel=1e-9) and row.f == math.inf and row.p == 0.0
    assert fit.stats.adeq_precision == math.inf and fit.stats.std_dev == 0.0 and fit.stats.r2 == 1.0
    # without a path the messages name "results"
    const = np.full(17, 5.0)
    with pytest.raises(ResultsFileError, match=r"^results: column 'Y2_stability_pct': the response is the same"):
        fit_quadratic(exact.factors, exact.coded, const, Y2)


def test_a_single_precision_response_is_fitted_in_double_precision():
    res = read_results(table3_path())
    y32 = res.response(Y2).astype(np.float32)  # e.g. read by a library that keeps float32
    y = y32.astype(float)
    fit = fit_quadratic(res.factors, res.coded, y32, Y2)
    X = model_matrix(quadratic_terms(K), res.coded)
    b = np.linalg.lstsq(X, y, rcond=None)[0]
    sst = float(((y - y.mean()) ** 2).sum())
    sse = float(((y - X @ b) ** 2).sum())
    assert fit.anova_row("Cor Total").ss == pytest.approx(sst, rel=1e-12)
    assert fit.stats.r2 == pytest.approx(1 - sse / sst, rel=1e-12)
    assert fit.stats.mean == pytest.approx(float(y.mean()), rel=1e-15)


def test_fit_quadratic_names_its_file_in_its_own_refusals():
    res = read_results(table3_path())
    with pytest.raises(ResultsFileError, match=r"^few\.csv: too few runs to fit the model: 9 runs"):
        fit_quadratic(res.factors, res.coded[:9], res.response(Y2)[:9], Y2, "few.csv")


def test_replicates_are_the_same_settings_not_merely_near_ones(tmp_path):
    # run 1 moved from (D, phi, beta) = (400, 10, 65) to (376, 17, 65): coded (0.4, 0.4, 0), near the
    # centre but not on it; pure error still comes from the five centre runs alone
    lines = list(TABLE3)
    cells = lines[1].split(",")
    assert cells[:4] == ["1", "400", "10", "65"]
    lines[1] = ",".join(["1", "376", "17", "65"] + cells[4:])
    res = read_results(write(tmp_path, lines))
    y = res.response(Y2)
    centre = np.all(res.coded == 0, axis=1)
    assert centre.sum() == 5
    fit = fit_results(res, [Y2])[0]
    pe = fit.anova_row("Pure Error")
    assert pe.df == 4 and pe.ss == pytest.approx(float(((y[centre] - y[centre].mean()) ** 2).sum()), rel=1e-12)


def test_a_response_with_zero_mean_has_no_coefficient_of_variation(tmp_path):
    # y = 2 x_A + 0.5 x_B: dyadic values summing to exactly 0 over the Box-Behnken runs
    res = read_results(table3_path())
    lines = [TABLE3[0]] + [",".join(line.split(",")[:5] + [f"{2 * x[0] + 0.5 * x[1]:.1f}"])
                           for line, x in zip(TABLE3[1:], res.coded)]
    fit = fit_results(read_results(write(tmp_path, lines)), [Y2])[0]
    assert fit.stats.mean == 0.0 and math.isnan(fit.stats.cv_percent)
