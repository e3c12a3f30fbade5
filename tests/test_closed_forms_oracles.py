"""opener_cad/closed_forms.py against independent computations, quick enough for mutation testing.

* The seed-baffle clearance of every method (corner form, rim search, interference, bounds only)
  against OCCT's distance between the built seed baffle and the left disk's plate, the checker's own
  measure, for a few seeded designs of each method over the allowed ranges (the 300-design check of
  tests/test_space_closed_forms.py, cut to what reaches each branch).
* The dual closed form of a slice of the plate and of the hub against tests/oracles.py's brute-force
  hull of sampled circles (exact for the sampled hull, inside the true one by R (1 - cos(pi/n))).
"""

from __future__ import annotations

import numpy as np
import pytest
from oracles import circle_points, max_y_of_hull_at_height

from opener_cad import closed_forms as cf
from opener_cad.design import PARAMETERS, Design
from opener_cad.design_arrays import design_arrays
from opener_cad.frame import frame_arrays, opener_frame, plate_circles
from opener_cad.layout import opener_layout

EXACT = 1e-6  # mm: OCCT's distance against a closed form, both to round-off of a few operations
PER_METHOD = 3


def _designs_of_each_method():
    rng = np.random.default_rng(2024)
    vals = {p.key: rng.uniform(p.low, p.high, 6000) for p in PARAMETERS}
    da = design_arrays(vals)
    idx = np.nonzero(cf.buildable(da))[0]
    sub = design_arrays({k: v[idx] for k, v in vals.items()})
    method = cf.seed_baffle_clearance(sub).method
    picked = {m: idx[np.nonzero(method == m)[0][:PER_METHOD]] for m in range(4)}
    return {m: [Design(**{k: float(v[i]) for k, v in vals.items()}) for i in ii] for m, ii in picked.items()}


DESIGNS = _designs_of_each_method()


def _occt_clearance(design):
    from opener_cad.parts.seed_baffle import build_seed_baffle
    from opener_cad.rules.clearance import measure_pair
    from opener_cad.rules.solids import disk_pieces, piece_face

    lay = opener_layout(design)
    return measure_pair("seed_baffle", build_seed_baffle(lay), "disk_left", disk_pieces(lay.frame).plate_left,
                        1e-6, inner_face=piece_face(lay.frame, "left", "plate"))


@pytest.mark.parametrize("method", [cf.CORNER, cf.RIM, cf.INTERFERENCE, cf.UNKNOWN],
                         ids=list(cf.METHOD_NAMES))
def test_clearance_of_each_method_against_occt(method):
    designs = DESIGNS[method]
    assert len(designs) == PER_METHOD  # the seeded draw reaches the branch
    seen = set()
    for d in designs:
        c = cf.seed_baffle_clearance(design_arrays(d.values()))
        assert int(c.method) == method
        pc = _occt_clearance(d)
        lower, upper, value = float(c.lower), float(c.upper), float(c.value)
        if method in (cf.CORNER, cf.RIM):  # the exact value: equal to OCCT's, bounds closed on it
            assert pc.state == "clear"
            assert value == pytest.approx(pc.clearance, abs=EXACT)
            assert lower == upper == value
            # the minimising points: the corner form's corner and foot, or the rim search's pair
            if method == cf.CORNER:
                corner = np.array([float(x) for x in c.corner])
                foot = np.array([float(x) for x in c.foot])
                assert np.linalg.norm(corner - foot) == pytest.approx(pc.clearance, abs=EXACT)
                assert min(np.linalg.norm(corner - np.array(pa)) for pa, _ in pc.points or [(pc.point_a, 0)]) < 1e-4
        elif method == cf.INTERFERENCE:  # reaches into the disk: the upper bound is negative
            assert pc.state == "interference"
            assert np.isneginf(lower) and upper < 0
            assert np.isnan(value)
            assert pc.clearance <= upper + EXACT
        else:  # bounds only, holding the exact value: a separating plane's gap, or none where the
            # projections overlap (then the baffle may reach into the plate, as OCCT finds it does)
            assert np.isnan(value)
            assert np.isfinite(upper) and upper >= 0.0
            assert lower - EXACT <= pc.clearance <= upper + EXACT
            assert np.isneginf(lower) or 0.0 <= lower <= upper
            seen.add((bool(np.isneginf(lower)), pc.state))
    if method == cf.UNKNOWN:  # both cases among the seeded designs
        assert seen == {(False, "clear"), (True, "interference")}


HULL_DESIGNS = [
    Design(),
    Design(disk_diameter=400, disk_angle=20, convergence_angle=75, disk_bevel_width=0),
    Design(disk_diameter=300, disk_angle=35, convergence_angle=40, depth=80, disk_thickness=10,
           disk_bevel_width=15, disk_edge_thickness=1),
]


@pytest.mark.parametrize("design", HULL_DESIGNS, ids=["default", "no bevel", "steep"])
def test_plate_and_hub_slices_against_the_sampled_hull(design):
    n = 600
    fr = opener_frame(design)
    da = design_arrays(design.values())
    f = frame_arrays(da)
    args = (f.centre[1], f.centre[2], f.normal[1], f.normal[2])
    c, nrm = fr.centre_left, fr.normal_left
    for circles in (plate_circles(da), cf.hub_circles(da)):
        pts = np.vstack([circle_points(c + float(a) * nrm, nrm, float(r), n) for r, a in circles])
        zlo, zhi = pts[:, 2].min(), pts[:, 2].max()
        for z0 in np.linspace(zlo + 3.0, zhi - 3.0, 5):  # away from the tangent heights, where a chord is short
            got = float(cf.hull_slice_max_y(*args, circles, z0))
            want = max_y_of_hull_at_height(pts, z0)
            # the sampled hull lies inside the true one: the closed form is never below it
            # 600 points per circle lie R (1 - cos(pi/n)) ~ 3e-3 mm inside it; a slice crossing the
            # hull's side at a slant sees a few times that
            assert want - 1e-9 <= got <= want + 1e-2, (z0, got, want)
        for z0 in (zlo - 0.5, zhi + 0.5):  # no slice outside the hull's height
            assert np.isneginf(cf.hull_slice_max_y(*args, circles, z0))


def _width_oracle(design, z0, n=1500):
    """Width at z0 from the sampled hulls of the left disk's plate and hub (tests/oracles.py) and the
    plates in the plane of symmetry where opener_layout puts them; and whether an axle end or the soil
    baffle reaches z0 (where the closed form is a lower bound only)."""
    fr = opener_frame(design)
    lay = opener_layout(design)
    c, nrm = fr.centre_left, fr.normal_left
    plate = [(design.radius, 0.0), (design.radius, design.disk_edge_thickness),
             (design.radius - design.disk_bevel_width, design.disk_thickness)]
    hub = [(design.hub_diameter / 2, design.disk_thickness),
           (design.hub_diameter / 2, design.disk_thickness + design.hub_length)]
    halves = [0.0]
    for circles in (plate, hub):
        pts = np.vstack([circle_points(c + a * nrm, nrm, r, n) for r, a in circles])
        y = max_y_of_hull_at_height(pts, z0)
        if y is not None:
            halves.append(y)
    if lay.seed_outlet_z <= z0 <= lay.flange_bottom_z:
        halves.append(design.seed_baffle_thickness / 2)
    if lay.boss_centre_xz[1] - lay.boss_radius <= z0:
        halves.append(design.bracket_thickness / 2)
    half = max(halves)
    soil_reaches = lay.soil_baffle_box[2] <= z0 and design.soil_baffle_thickness / 2 > half
    # the axle: a cylinder from the axle point along the normal, axle_length long
    ends = [fr.axle_point, fr.axle_point + lay.axle_length * nrm]
    tilt = np.sqrt(1 - nrm[2] ** 2)
    axle_low = min(p[2] for p in ends) - design.axle_diameter / 2 * tilt
    return 2 * half, not soil_reaches and axle_low > z0


WIDTH_CASES = {  # each sets another branch: the disks, a part in the plane of symmetry, a lower bound
    "default": {},
    "seed baffle sets the bottom width": {"seed_baffle_outlet_height": 0.5, "seed_baffle_thickness": 30.0},
    "bracket sets the surface width": {"bracket_boss_diameter": 300.0, "bracket_thickness": 60.0,
                                       "flange_clearance": 200.0},
    "soil baffle through the surface": {"soil_baffle_lift": 0.0, "soil_baffle_thickness": 60.0,
                                        "convergence_angle": 30.0},
    "axle through the surface": {"disk_diameter": 200.0, "depth": 80.0, "hub_diameter": 180.0, "bore_diameter": 150.0,
                                 "axle_diameter": 140.0, "bracket_boss_diameter": 160.0},
}
#: mm: 1500 points per circle; where a slice cuts the hull near its tangent height the sampled hull's
#: chord lies up to about 5e-4 mm inside the true one
HULL_TOL = 2e-3


@pytest.mark.parametrize("label", list(WIDTH_CASES))
def test_furrow_widths_against_the_sampled_parts(label):
    d = Design(**WIDTH_CASES[label])
    da = design_arrays(d.values())
    f = frame_arrays(da)
    for name, got, z0 in (("surface", cf.surface_width(da, f), 0.0),
                          ("bottom", cf.bottom_width(da, f), -d.depth + 1.0),
                          ("bottom, 2 mm step", cf.bottom_width(da, f, step=2.0), -d.depth + 2.0),
                          ("half depth", cf.furrow_width(da, f, -d.depth / 2), -d.depth / 2)):
        want, holds = _width_oracle(d, z0)
        assert bool(got.holds) == holds, (name, label)
        # the sampled hull lies inside the exact one: the closed form is never narrower
        assert want - 1e-9 <= float(got.width) <= want + HULL_TOL, (name, label, float(got.width), want)


def test_a_soil_baffle_as_thick_as_the_seed_baffle_that_sets_the_width_leaves_it_exact():
    # 10 mm below the surface the disks' slice is narrower than the 30 mm seed baffle, and the soil
    # baffle (30 mm, its lower edge at the convergence point) reaches down past that height: a plate no
    # thicker than the one that sets the width cannot widen it, rim cut-outs or not
    d = Design(seed_baffle_outlet_height=0.5, seed_baffle_thickness=30.0, soil_baffle_thickness=30.0,
               soil_baffle_lift=0.0, convergence_angle=30.0)
    z0 = -10.0
    assert opener_layout(d).soil_baffle_box[2] <= z0
    want, holds = _width_oracle(d, z0)
    assert want == pytest.approx(30.0) and holds
    da = design_arrays(d.values())
    got = cf.furrow_width(da, frame_arrays(da), z0)
    assert float(got.width) == pytest.approx(30.0) and bool(got.holds)


def test_an_axle_end_a_hair_above_the_surface_leaves_the_surface_width_exact():
    # the "axle through the surface" opener with the depth set so that the axle's lowest point lies
    # 0.05 mm above the soil surface, then 0.05 mm below it: the lowest point of a circle of radius r in
    # a plane with unit normal n lies r sqrt(1 - n_z^2) below its centre (tests/test_closed_forms_oracles'
    # _width_oracle), here about 0.12 mm less than r
    from scipy.optimize import brentq

    base = dict(WIDTH_CASES["axle through the surface"])
    del base["depth"]

    def axle_low(depth):
        d = Design(**base, depth=depth)
        fr, lay = opener_frame(d), opener_layout(d)
        ends = [fr.axle_point, fr.axle_point + lay.axle_length * fr.normal_left]
        return min(p[2] for p in ends) - d.axle_diameter / 2 * np.sqrt(1 - fr.normal_left[2] ** 2)

    for gap, exact in ((0.05, True), (-0.05, False)):
        depth = brentq(lambda h: axle_low(h) - gap, 20.0, 80.0, xtol=1e-9)
        d = Design(**base, depth=depth)
        assert bool(_width_oracle(d, 0.0)[1]) is exact
        da = design_arrays(d.values())
        assert bool(cf.surface_width(da, frame_arrays(da)).holds) is exact, gap


# ----------------------------------------------------------------------------
# the branches that the OCCT comparisons above reach too seldom (issue 13's survivors)

def _random_buildable(n, seed):
    rng = np.random.default_rng(seed)
    vals = {p.key: rng.uniform(p.low, p.high, n) for p in PARAMETERS}
    da = design_arrays(vals)
    idx = np.nonzero(cf.buildable(da))[0]
    return design_arrays({k: v[idx] for k, v in vals.items()})


def test_the_corner_form_is_the_nearest_corner_by_its_distance_from_the_inner_face_plane():
    """Over an array of designs: the corner form, its corner and its foot against each of the four
    corners' signed distance from the left inner-face plane, -(p - centre) . normal (frame.py's plane,
    layout.py's outline), the least of them picked by hand. In buildable designs the outlet's rear
    corner is always the least (the others lie above it or ahead of it), so the array holds designs in
    the allowed ranges that the layout refuses too (outlet above the flange), where another corner is."""
    from opener_cad.layout import flange_bottom_z, seed_baffle_corners

    rng = np.random.default_rng(7)
    da = design_arrays({p.key: rng.uniform(p.low, p.high, 2000) for p in PARAMETERS})
    f = frame_arrays(da)
    res = cf.seed_baffle_clearance(da)
    pts = seed_baffle_corners(da, f.axle[0], flange_bottom_z(da, f.top_z))
    half = da.seed_baffle_thickness / 2
    dist = np.stack([-((x - f.centre[0]) * f.normal[0] + (half - f.centre[1]) * f.normal[1]
                       + (z - f.centre[2]) * f.normal[2]) for x, z in pts])  # (4, k)
    i = np.argmin(dist, axis=0)
    assert len(set(i.tolist())) >= 2  # the least corner is not always the same one
    ar = np.arange(len(i))
    np.testing.assert_allclose(res.corner_form, dist[i, ar], atol=1e-9)
    np.testing.assert_allclose(res.corner[0], np.stack([np.broadcast_to(x, i.shape) for x, _ in pts])[i, ar],
                               atol=1e-9)
    np.testing.assert_allclose(res.corner[2], np.stack([np.broadcast_to(z, i.shape) for _, z in pts])[i, ar],
                               atol=1e-9)
    for k in range(3):  # the foot: the corner moved along the normal by its distance, onto the plane
        np.testing.assert_allclose(res.foot[k], res.corner[k] + dist[i, ar] * f.normal[k], atol=1e-9)


def _brute_quad_nearest(x, z, qx, qz, n=4001):
    """Nearest point of a convex quad by dense sampling of its edges; the point itself where it lies
    inside (all cross products of one sign, either orientation)."""
    t = np.linspace(0.0, 1.0, n)
    ex = np.concatenate([qx[i] + t * (qx[(i + 1) % 4] - qx[i]) for i in range(4)])
    ez = np.concatenate([qz[i] + t * (qz[(i + 1) % 4] - qz[i]) for i in range(4)])
    cr = [(qx[(i + 1) % 4] - qx[i]) * (z - qz[i]) - (qz[(i + 1) % 4] - qz[i]) * (x - qx[i]) for i in range(4)]
    if all(c >= 0 for c in cr) or all(c <= 0 for c in cr):
        return x, z
    j = np.argmin((ex - x) ** 2 + (ez - z) ** 2)
    return ex[j], ez[j]


def test_quad_nearest_of_several_quads_of_either_orientation_against_dense_edge_sampling():
    rng = np.random.default_rng(11)
    k, m = 16, 30
    qx, qz = np.empty((k, 4)), np.empty((k, 4))
    for q in range(k):  # convex quads: four points on an ellipse in angular order, some clockwise
        ang = np.sort(rng.uniform(0, 2 * np.pi, 4))
        ang = ang if q % 2 == 0 else ang[::-1]
        a, b = rng.uniform(5, 40, 2)
        cx, cz = rng.uniform(-100, 100, 2)
        qx[q], qz[q] = cx + a * np.cos(ang), cz + b * np.sin(ang)
    x = qx.mean(axis=1)[:, None] + rng.uniform(-60, 60, (k, m))
    z = qz.mean(axis=1)[:, None] + rng.uniform(-60, 60, (k, m))
    nx_, nz_ = cf._quad_nearest(x, z, qx, qz)
    inside = 0
    for q in range(k):
        for p in range(m):
            bx, bz = _brute_quad_nearest(x[q, p], z[q, p], qx[q], qz[q])
            inside += (bx, bz) == (x[q, p], z[q, p])
            assert np.hypot(nx_[q, p] - bx, nz_[q, p] - bz) < 0.05, (q, p)
    assert 0 < inside < k * m  # points inside and outside


def test_hull_slice_at_the_lowest_point_of_its_lowest_circle_is_that_point():
    """At the height of the hull's lowest point (the lowest point of its lower circle) the slice is that
    point: its y by hand, c + a n - r (e_z - n_z n) / sqrt(1 - n_z^2); just below, no slice."""
    ny, nz = 0.8, -0.6  # a tilted axis (the x-component does not enter)
    cy, cz = 3.0, 200.0
    circles = ((250.0, 0.0), (240.0, 12.0))
    tilt = np.sqrt(1 - nz * nz)
    lows = [(cz + a * nz - r * tilt, cy + a * ny + r * nz * ny / tilt) for r, a in circles]
    z_low, y_low = min(lows)
    got = cf.hull_slice_max_y(np.array([cy]), np.array([cz]), np.array([ny]), np.array([nz]), circles,
                              np.array([z_low]))
    np.testing.assert_allclose(got, [y_low], atol=1e-4)
    below = cf.hull_slice_max_y(np.array([cy]), np.array([cz]), np.array([ny]), np.array([nz]), circles,
                                np.array([z_low - 1e-6]))
    assert below[0] == -np.inf


def test_prism_circle_distance_against_a_densely_sampled_circle_and_a_box():
    """Rectangular prisms (the quad an axis-aligned rectangle, so the nearest point of the box to a
    point is a clip of each coordinate) against circles in tilted planes: the distance by sampling
    the circle at 200 000 points, for several at once."""
    rng = np.random.default_rng(5)
    k = 8
    x0, z0 = rng.uniform(-50, 50, k), rng.uniform(-50, 50, k)
    wx, wz = rng.uniform(5, 30, k), rng.uniform(20, 80, k)
    qx = np.stack([x0, x0, x0 - wx, x0 - wx], axis=1)  # the layout's order: counter-clockwise
    qz = np.stack([z0, z0 + wz, z0 + wz, z0], axis=1)
    half = rng.uniform(1, 5, k)
    n = np.stack([rng.uniform(-0.3, 0.3, k), np.ones(k), rng.uniform(-0.3, 0.3, k)], axis=1)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    c = np.stack([rng.uniform(-40, 40, k), rng.uniform(8, 30, k), rng.uniform(-40, 40, k)], axis=1)
    r = rng.uniform(60, 150, k)
    dist, p, q = cf._prism_circle_distance(qx, qz, half, c, n, r)
    psi = np.linspace(0, 2 * np.pi, 200_000, endpoint=False)
    for i in range(k):
        e1 = np.cross(n[i], [1.0, 0.0, 0.0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(n[i], e1)
        pts = c[i] + r[i] * (np.cos(psi)[:, None] * e1 + np.sin(psi)[:, None] * e2)
        box = np.stack([np.clip(pts[:, 0], x0[i] - wx[i], x0[i]), np.clip(pts[:, 1], -half[i], half[i]),
                        np.clip(pts[:, 2], z0[i], z0[i] + wz[i])], axis=1)
        brute = np.linalg.norm(pts - box, axis=1).min()
        assert dist[i] == pytest.approx(brute, abs=1e-4), i
        assert np.linalg.norm(q[i] - c[i]) == pytest.approx(r[i], abs=1e-9)  # q on the circle
        assert abs(np.dot(q[i] - c[i], n[i])) < 1e-9
        assert x0[i] - wx[i] - 1e-9 <= p[i][0] <= x0[i] + 1e-9 and abs(p[i][1]) <= half[i] + 1e-9  # p in the box
        assert z0[i] - 1e-9 <= p[i][2] <= z0[i] + wz[i] + 1e-9


def test_an_interference_is_bounded_above_by_zero_even_with_no_corner_in_the_disk():
    """INTERFERENCE means a point of the prism lies inside the plate, so the exact clearance (minus a
    depth) is at most 0, whether or not a corner of the prism lies over the face past the inner face
    (the bound is then 0 itself). The buildable designs of this sample hold such a design."""
    da = _random_buildable(20000, 1)
    res = cf.seed_baffle_clearance(da)
    hit = res.method == cf.INTERFERENCE
    assert hit.sum() >= 10
    assert (res.upper[hit] <= 0).all()
    assert (res.lower[hit] == -np.inf).all()
    assert (res.upper[hit] == 0).any()  # the case: no corner of the prism past the face over the disk
    assert (res.lower <= res.upper).all()


def test_a_prism_reaching_into_the_plate_or_its_bevel_is_found_as_interference():
    """Brute force: points of the prism's edges across its thickness (each outline corner, y from -T/2
    to +T/2, 401 points) inside the plate at least eps = min(e, t)/2 past the inner face, the plate
    being bore to rim to a depth e, then the bevel's straight line from radius R at depth e to R - w at
    depth t (the hull of frame.plate_circles). Where such a point exists the clearance is never CORNER
    or RIM, and INTERFERENCE nearly always: the closed form walks each corner to eps past the face
    only, so a prism that reaches the plate only deeper may stay UNKNOWN (2 of 331 designs of another
    sample of 3000). In-range designs, some refused by the layout: they reach the bevel more often."""
    from opener_cad.layout import flange_bottom_z, seed_baffle_corners

    rng = np.random.default_rng(1)
    da = design_arrays({p.key: rng.uniform(p.low, p.high, 20000)[:600] for p in PARAMETERS})
    f = frame_arrays(da)
    pts = seed_baffle_corners(da, f.axle[0], flange_bottom_z(da, f.top_z))
    half = da.seed_baffle_thickness / 2
    R, rb = da.disk_diameter / 2, da.bore_diameter / 2
    e, t, w = da.disk_edge_thickness, da.disk_thickness, da.disk_bevel_width
    eps = np.minimum(e, t) / 2
    y = np.linspace(-1, 1, 401)[:, None] * half
    found = np.zeros(len(R), bool)
    for x, z in pts:
        rel = [np.broadcast_to(x, y.shape) - f.centre[0], y - f.centre[1], np.broadcast_to(z, y.shape) - f.centre[2]]
        depth = sum(r_ * n_ for r_, n_ in zip(rel, f.normal))  # past the inner face, into the body
        rho = np.sqrt(sum((r_ - depth * n_) ** 2 for r_, n_ in zip(rel, f.normal)))
        rim = np.where(depth <= e, R, R - w * (depth - e) / np.maximum(t - e, 1e-300))
        found |= ((depth >= eps) & (depth <= t) & (rho >= rb) & (rho <= rim)).any(axis=0)
    method = cf.seed_baffle_clearance(da).method[found]
    assert found.sum() >= 50
    assert not np.isin(method, (cf.CORNER, cf.RIM)).any()
    assert (method == cf.INTERFERENCE).mean() >= 0.97
