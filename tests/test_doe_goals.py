"""Goals and the desirability (opener_cad/doe/desirability.py) at their limits, refusals word for word.

Derringer and Suich's one-sided ramps by hand (d = ((high - y) / (high - low))^w for 'min', the
mirror for 'max'), the margin in ramp widths, the geometric mean weighted by importance written out
(D = (prod d_i^r_i)^(1 / sum r_i)), and every refusal as the line a person reads: the goal, the value
given and what is allowed.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from opener_cad.doe.desirability import Goal, desirability_at, optimize, parse_goal
from opener_cad.doe.errors import DoeError
from opener_cad.doe.results import read_results, table3_path
from opener_cad.doe.rsm import fit_results


def fits():
    return fit_results(read_results(table3_path()))


def refusal(call) -> str:
    with pytest.raises(DoeError) as info:
        call()
    return str(info.value)


def test_goal_refusals_word_for_word():
    assert refusal(lambda: Goal("Y1", "least", 1.0, 2.0)) == "goal Y1=least: allowed are min, max"
    assert refusal(lambda: Goal("Y1", "min", 2.0, 2.0)) == \
        "goal Y1: the ramp's low limit 2 must be below its high limit 2"
    assert refusal(lambda: Goal("Y1", "max", 3.5, 2.25)) == \
        "goal Y1: the ramp's low limit 3.5 must be below its high limit 2.25"
    assert refusal(lambda: Goal("Y1", "min", 1.0, 2.0, weight=0.09)) == "goal Y1: weight 0.09 outside [0.1, 10]"
    assert refusal(lambda: Goal("Y1", "min", 1.0, 2.0, weight=10.5)) == "goal Y1: weight 10.5 outside [0.1, 10]"
    assert refusal(lambda: Goal("Y1", "min", 1.0, 2.0, importance=0)) == "goal Y1: importance 0 not in 1..5"
    assert refusal(lambda: Goal("Y1", "min", 1.0, 2.0, importance=6)) == "goal Y1: importance 6 not in 1..5"


def test_goals_on_the_limits_of_weight_and_importance_are_accepted():
    for weight in (0.1, 10.0):
        for importance in (1, 5):
            g = Goal("Y1", "max", 1.0, 2.0, weight=weight, importance=importance)
            assert g.desirability([1.5]).tolist() == pytest.approx([0.5**weight], rel=1e-12)


def test_parse_goal_refusals_word_for_word():
    f = fits()
    assert refusal(lambda: parse_goal("Y1", f)) == "--goal 'Y1': expected RESPONSE=min or RESPONSE=max"
    assert refusal(lambda: parse_goal("Y1=most", f)) == "--goal 'Y1=most': the goal must be min or max"
    assert refusal(lambda: parse_goal("Y9=min", f)) == (
        "response 'Y9': not a response column of the results (they are Y1_resistance_N, Y2_stability_pct)")
    # spaces and capitals are read; the ramp runs over the observed range of the response
    g = parse_goal(" Y2_stability_pct = MAX ", f)
    y = read_results(table3_path()).response("Y2_stability_pct")
    assert (g.response, g.kind, g.low, g.high) == ("Y2_stability_pct", "max", float(y.min()), float(y.max()))


def test_ramps_and_margins_by_hand():
    lo, hi = 10.0, 20.0
    y = np.array([5.0, 10.0, 12.5, 20.0, 30.0])
    mn, mx = Goal("y", "min", lo, hi), Goal("y", "max", lo, hi, weight=0.5)
    assert mn.desirability(y).tolist() == [1.0, 1.0, 0.75, 0.0, 0.0]
    assert mx.desirability(y) == pytest.approx([0.0, 0.0, 0.25**0.5, 1.0, 1.0], abs=1e-15)
    # margin: how far beyond the full limit (low for min, high for max), in ramp widths
    assert mn.margin(y) == pytest.approx((lo - y) / (hi - lo), abs=1e-15)
    assert mx.margin(y) == pytest.approx((y - hi) / (hi - lo), abs=1e-15)
    assert (mn.full_limit, mx.full_limit) == (lo, hi)
    # lists of ints are read as numbers
    assert mn.desirability([15]).tolist() == [0.5]


def test_the_geometric_mean_weighted_by_importance():
    f = fits()
    res = read_results(table3_path())
    # goals whose ramps put both responses strictly inside at the centre of the box
    y1, y2 = f[0].predict(np.zeros((1, 3)))[0], f[1].predict(np.zeros((1, 3)))[0]
    g1 = Goal(f[0].response, "min", y1 - 30.0, y1 + 10.0, importance=1)  # d1 = 10 / 40
    g2 = Goal(f[1].response, "max", y2 - 1.0, y2 + 3.0, weight=2.0, importance=4)  # d2 = (1 / 4)^2
    centre = [fac.actual(0.0) for fac in res.factors]
    s = desirability_at(f, [g1, g2], centre)
    d1, d2 = 10.0 / 40.0, (1.0 / 4.0) ** 2
    assert s.desirabilities == pytest.approx({f[0].response: d1, f[1].response: d2}, rel=1e-9)
    assert s.desirability == pytest.approx((d1**1 * d2**4) ** (1 / 5), rel=1e-9)
    assert s.actual == pytest.approx(tuple(centre), abs=1e-12) and s.coded == pytest.approx((0, 0, 0), abs=1e-12)
    # one response at d = 0 makes D = 0, whatever the other
    g0 = Goal(f[1].response, "max", y2 + 1.0, y2 + 3.0)
    assert desirability_at(f, [g1, g0], centre).desirability == 0.0


def test_optimize_refusals_word_for_word():
    f = fits()
    g = [parse_goal("Y1=min", f)]
    assert refusal(lambda: optimize(f, [])) == "no goals: give at least one --goal RESPONSE=min|max"
    assert refusal(lambda: optimize(f, g + g)) == "each response may have one goal only"
    assert refusal(lambda: optimize(f, g, starts=0)) == "starting points = 0: at least 1"
    # a fit of Y2 over D and phi alone (the 17 runs projected) does not share Y1's factors
    from opener_cad.doe.rsm import fit_quadratic

    res = read_results(table3_path())
    y2 = res.response("Y2_stability_pct")
    plane = fit_quadratic(res.factors[:2], res.coded[:, :2], y2, "Y2_stability_pct")
    assert refusal(lambda: optimize([f[0], plane], g + [Goal(plane.response, "max", 80.0, 95.0)])) == \
        "the fits do not share their factors"
    two = fit_results(read_results(table3_path()))  # the same factors: accepted
    opt = optimize(two, g, starts=1, seed=3)
    assert opt.starts == 1 and opt.seed == 3 and len(opt.solutions) == 1


def test_optimize_keeps_distinct_solutions_best_first():
    f = fits()
    goal = Goal(f[1].response, "max", float(f[1].observed_min), 99.0)  # out of reach: D < 1 everywhere
    opt = optimize([f[1]], [goal], starts=12, seed=1, keep=4)
    ds = [s.desirability for s in opt.solutions]
    assert ds == sorted(ds, reverse=True) and len(ds) <= 4 and opt.region is None
    assert opt.best is opt.solutions[0]
    for i, a in enumerate(opt.solutions):
        # each solution's D is the ramp of its own prediction (weight 1)
        y = f[1].predict(np.array([a.coded]))[0]
        assert a.desirability == pytest.approx((y - goal.low) / (goal.high - goal.low), rel=1e-12)
        for b in opt.solutions[i + 1:]:
            assert max(abs(p - q) for p, q in zip(a.coded, b.coded)) > 1e-3
    assert math.isclose(opt.solutions[0].predictions[f[1].response],
                        float(f[1].predict(np.array([opt.solutions[0].coded]))[0]), rel_tol=1e-12)


def assert_region_bounds_against_a_grid(opt, fits, goals, n=121):
    """The region's bounds against an n^3 grid of the fitted models: every grid point where both goals
    are met lies inside them, and the grid's extremes come within a grid step of each bound. Returns
    the grid and the points inside."""
    g = np.linspace(-1, 1, n)
    C = np.array(np.meshgrid(g, g, g, indexing="ij")).reshape(3, -1).T
    inside = C[(fits[0].predict(C) <= goals[0].low) & (fits[1].predict(C) >= goals[1].high)]
    step = 2 / (n - 1)
    for j, fac in enumerate(opt.factors):
        lo, hi = opt.region.bounds[fac.key]
        assert fac.actual(inside[:, j].min()) >= lo - 1e-6 and fac.actual(inside[:, j].max()) <= hi + 1e-6
        assert fac.actual(inside[:, j].min()) - lo <= step * fac.half_range + 1e-9
        assert hi - fac.actual(inside[:, j].max()) <= step * fac.half_range + 1e-9
    return C, inside


def test_the_region_of_desirability_one_against_a_grid():
    # the paper's goals (Y1 down to its observed minimum, Y2 up to its observed maximum) are met together
    # on a small region
    f = fits()
    res = read_results(table3_path())
    goals = [parse_goal("Y1=min", f), parse_goal("Y2=max", f)]
    opt = optimize(f, goals, starts=8, seed=0, design_points=res.coded)
    r = opt.region
    assert r is not None and opt.solutions[0].desirability >= 1 - 1e-12
    C, inside = assert_region_bounds_against_a_grid(opt, f, goals)
    assert r.fraction == pytest.approx(len(inside) / len(C), abs=0.005) and r.samples == 2**16
    best = opt.best
    assert best is r.representative and best.desirability == 1.0 and r.contains(best.actual, opt.factors)
    # the representative point is the deepest: its smallest margin is at least every grid point's
    margins = np.minimum((goals[0].low - f[0].predict(C)) / (goals[0].high - goals[0].low),
                         (f[1].predict(C) - goals[1].high) / (goals[1].high - goals[1].low))
    y = best.predictions
    deepest = min((goals[0].low - y[f[0].response]) / (goals[0].high - goals[0].low),
                  (y[f[1].response] - goals[1].high) / (goals[1].high - goals[1].low))
    assert deepest >= margins.max() - 1e-9
    assert not r.contains([fac.actual(1.5) for fac in opt.factors], opt.factors)


def test_the_optimum_of_one_goal_is_the_models_maximum_by_hand():
    # Y2's fitted model is convex in beta (its beta^2 coefficient is positive), so its maximum over the
    # box lies on a face beta = +-1; there it is concave in (D, phi) and its maximum is where the
    # gradient vanishes: 2 b_AA x1 + b_AB x2 = -(b_A + b_AC x3), b_AB x1 + 2 b_BB x2 = -(b_B + b_BC x3).
    # A goal beyond reach (99 %) makes the optimum that maximum.
    y2 = fits()[1]
    b = dict(zip((t.name() for t in y2.terms), y2.coefficients))
    assert b["C²"] > 0 and b["A²"] < 0 and 4 * b["A²"] * b["B²"] > b["AB"] ** 2
    best = None
    for x3 in (-1.0, 1.0):
        M = np.array([[2 * b["A²"], b["AB"]], [b["AB"], 2 * b["B²"]]])
        x12 = np.linalg.solve(M, -np.array([b["A"] + b["AC"] * x3, b["B"] + b["BC"] * x3]))
        x = np.array([x12[0], x12[1], x3])
        assert np.all(np.abs(x) <= 1)
        value = float(y2.predict(x[None, :])[0])
        best = (x, value) if best is None or value > best[1] else best
    goal = Goal(y2.response, "max", float(y2.observed_min), 99.0)
    opt = optimize([y2], [goal], starts=20, seed=0)
    s = opt.solutions[0]
    assert s.coded == pytest.approx(tuple(best[0]), abs=1e-6)
    assert s.predictions[y2.response] == pytest.approx(best[1], abs=1e-9)
    assert s.desirability == pytest.approx((best[1] - goal.low) / (goal.high - goal.low), rel=1e-9)


# Made-up responses in closed form (not fitted: their optimum and d = 1 region are known exactly), on the
# paper's three factors. A stand-in for a ResponseFit: a response name, the factors and predict(coded).
class _ClosedForm:
    def __init__(self, response, factors, fun):
        self.response, self.factors, self._fun = response, factors, fun

    def predict(self, coded):
        X = np.atleast_2d(np.asarray(coded, dtype=float))
        return self._fun(X[:, 0], X[:, 1], X[:, 2])


def _bowl(factors):
    """y = 10 - (x1-0.3)^2 - (x2+0.2)^2 - (x3-0.1)^2: maximal (10) at (0.3, -0.2, 0.1); with the goal
    max, low 5, high 9.9 d = 1 exactly on the ball of radius sqrt(0.1) about that point."""
    return _ClosedForm("bowl", factors, lambda a, b, c: 10 - (a - 0.3) ** 2 - (b + 0.2) ** 2 - (c - 0.1) ** 2)


def test_the_region_of_a_ball_by_hand_without_warnings():
    import warnings

    factors = fits()[0].factors
    goal = Goal("bowl", "max", 5.0, 9.9)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no start outside the box, no unknown solver option
        opt = optimize([_bowl(factors)], [goal], starts=12, seed=1)
    assert opt.region is not None and opt.solutions[0].desirability == 1.0
    centre, radius = np.array([0.3, -0.2, 0.1]), math.sqrt(0.1)
    for f, c in zip(factors, centre):
        lo, hi = opt.region.bounds[f.key]
        assert f.coded(lo) == pytest.approx(c - radius, abs=1e-6)
        assert f.coded(hi) == pytest.approx(c + radius, abs=1e-6)
    # the deepest point (largest margin (y - 9.9) / 4.9) is the bowl's top
    assert opt.best.coded == pytest.approx(tuple(centre), abs=1e-6)
    assert opt.best.predictions["bowl"] == pytest.approx(10.0, abs=1e-11)


def test_the_optimum_of_a_slanted_valley_on_the_boxs_face_by_hand():
    # y = -(x1-1.5)^2 - 10 (x2-x1+0.5)^2: unconstrained maximum at (1.5, 1.0), outside the box; in the box
    # x1 <= 1 and the valley floor x2 = x1 - 0.5 gives the maximum -0.25 at (1, 0.5) (any x3).
    # Clipping the free maximum onto the box would give (1, 1) and y = -2.75 instead.
    factors = fits()[0].factors
    valley = _ClosedForm("valley", factors, lambda a, b, c: -(a - 1.5) ** 2 - 10 * (b - a + 0.5) ** 2 + 0 * c)
    goal = Goal("valley", "max", -20.0, 0.0)
    opt = optimize([valley], [goal], starts=8, seed=0)
    s = opt.solutions[0]
    assert opt.region is None
    assert s.coded[:2] == pytest.approx((1.0, 0.5), abs=1e-5)
    assert s.predictions["valley"] == pytest.approx(-0.25, abs=1e-8)
    assert s.desirability == pytest.approx((-0.25 + 20) / 20, abs=1e-9)


def test_region_bounds_of_a_band_cut_by_the_box_by_hand():
    # y = (x2 - 2 x1 - 0.5)^2, goal min with low 0.01: d = 1 on the band |x2 - 2 x1 - 0.5| <= 0.1. Its
    # largest x1 in the box is where the band's lower edge x2 = 2 x1 + 0.4 meets x2 = 1: x1 = 0.3; its
    # smallest where the upper edge x2 = 2 x1 + 0.6 meets x2 = -1: x1 = -0.8. Beyond the box the band
    # runs on without end.
    factors = fits()[0].factors
    band = _ClosedForm("band", factors, lambda a, b, c: (b - 2 * a - 0.5) ** 2 + 0 * c)
    goal = Goal("band", "min", 0.01, 1.0)
    opt = optimize([band], [goal], starts=6, seed=0)
    assert opt.region is not None
    f1, f2 = factors[0], factors[1]
    lo, hi = opt.region.bounds[f1.key]
    assert (f1.coded(lo), f1.coded(hi)) == pytest.approx((-0.8, 0.3), abs=1e-6)
    lo, hi = opt.region.bounds[f2.key]
    assert (f2.coded(lo), f2.coded(hi)) == pytest.approx((-1.0, 1.0), abs=1e-6)


def test_importance_as_an_exact_fraction_weights_the_geometric_mean():
    # importance 3 given as a Fraction (it is in 1..5): D = (d1^3 d2^1)^(1/4) all the same
    from fractions import Fraction

    factors = fits()[0].factors
    lin1 = _ClosedForm("a", factors, lambda a, b, c: a)
    lin2 = _ClosedForm("b", factors, lambda a, b, c: b)
    goals = [Goal("a", "max", -1.0, 1.0, importance=Fraction(3)), Goal("b", "max", -1.0, 1.0, importance=1)]
    point = [f.actual(v) for f, v in zip(factors, (0.0, 0.5, 0.0))]
    s = desirability_at([lin1, lin2], goals, point)
    d1, d2 = 0.5, 0.75
    assert s.desirability == pytest.approx((d1 ** 3 * d2) ** 0.25, rel=1e-12)


def test_desirability_exactly_at_the_threshold_counts_as_one():
    # y = (1 - 1e-12) x1, goal max with low 0, high 1: the best d is 1 - 1e-12 at x1 = 1 exactly (a face of
    # the box), the rounding allowance from which D counts as 1 (module doc), so a region is reported
    from opener_cad.doe import desirability

    t = 1.0 - 1e-12
    assert desirability.ONE == t and math.exp(math.log(t)) == t  # D = d exactly, no rounding
    factors = fits()[0].factors
    ramp = _ClosedForm("ramp", factors, lambda a, b, c: t * a + 0 * b * c)
    opt = optimize([ramp], [Goal("ramp", "max", 0.0, 1.0)], starts=4, seed=0)
    assert opt.solutions[0].coded[0] == 1.0 and opt.solutions[0].desirability == t
    assert opt.region is not None
