"""The analysis of a DEM pass against hand-computed figures on synthetic data (no LIGGGHTS).

The window and the stations from the plan's positions; batch means; eqs. 21-23; the probe
against a brute-force probe written here; a lattice bed with a trench of known depth; the
calibration's steps; the soil's [dem] section and the bin option.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from opener_cad.dem import analysis
from opener_cad.dem.particles import probe_heights, trim_to_surface


def test_steady_window_by_hand():
    # motion at 0.01 s; rear of the footprint at -0.22 m, front at -0.01 m; bin 0.8 m; 1.5 m/s; 0.6 s of motion
    w = analysis.steady_window(0.01, -0.22, -0.01, 0.8, 1.5, 0.6)
    assert w.start_s == pytest.approx(0.01 + (0.22 + 0.05) / 1.5)  # rear 50 mm past x = 0
    assert w.end_s == pytest.approx(0.01 + (0.8 - 0.10 + 0.01) / 1.5)  # front 100 mm before the far wall
    short = analysis.steady_window(0.01, -0.22, -0.01, 0.8, 1.5, 0.2)  # --steps cut the motion short
    assert short.end_s == pytest.approx(0.21)


def test_batch_means_by_hand():
    # 10 batches of 3 samples with batch means 0, 1, ..., 9
    y = np.repeat(np.arange(10.0), 3) + np.tile([-0.5, 0.0, 0.5], 10)
    mean, se = analysis.batch_means(y, 10)
    assert mean == pytest.approx(4.5)
    assert se == pytest.approx(math.sqrt(sum((k - 4.5) ** 2 for k in range(10)) / 9) / math.sqrt(10))
    # the first len % n samples are left out of the batches, not of the mean
    y2 = np.concatenate([[100.0], y])
    m2, se2 = analysis.batch_means(y2, 10)
    assert m2 == pytest.approx(np.mean(y2)) and se2 == pytest.approx(se)
    assert math.isnan(analysis.batch_means(np.ones(5), 10)[1])


def test_resistance_is_minus_the_summed_fx_over_the_window():
    t = np.linspace(0, 1, 1001)
    fx = {"a": -np.where(t < 0.5, 10 * t, 100.0), "b": np.full_like(t, -20.0)}  # entry ramp, then steady
    fz = {"a": np.full_like(t, 5.0), "b": np.full_like(t, 1.0)}
    r = analysis.resistance(t, fx, fz, analysis.Window(0.6, 0.9))
    assert r["Y1_resistance_N"] == pytest.approx(120.0) and r["Y1_se_N"] == pytest.approx(0.0, abs=1e-9)
    assert r["Fz_N"] == pytest.approx(6.0) and r["Y1_by_part_N"] == pytest.approx({"a": 100.0, "b": 20.0})
    with pytest.raises(ValueError, match="steady window"):
        analysis.resistance(t, fx, fz, analysis.Window(0.6, 0.61))


def test_stations_by_hand():
    w = analysis.Window(0.2, 0.5)
    # disks' lowest points at -0.1 m when the motion starts at 0; rear at -0.3 m; travel 0.9 m; 1.5 m/s
    xs = analysis.stations(-0.1, -0.3, 0.9, w, 0.0, 1.5)
    xa, xb = -0.1 + 1.5 * 0.2, min(-0.3 + 0.9 - 0.02, -0.1 + 1.5 * 0.5)  # 0.2 and 0.58
    assert xs == pytest.approx(xa + (xb - xa) / 5 * (np.arange(5) + 0.5))
    with pytest.raises(ValueError, match="no stretch"):
        analysis.stations(-0.1, -0.3, 0.4, w, 0.0, 1.5)


def test_stability_is_eqs_21_to_23():
    r = analysis.stability([40.0, 42.0, 38.0, 41.0, 39.0])
    assert r["mean"] == pytest.approx(40.0)
    assert r["S"] == pytest.approx(math.sqrt(10.0 / 4))  # (0 + 4 + 4 + 1 + 1) / (n - 1)
    assert r["U_pct"] == pytest.approx(100 * (1 - math.sqrt(2.5) / 40))
    assert analysis.stability([35.0] * 5)["U_pct"] == pytest.approx(100.0)


def _brute_probe(p, x, y, r):
    """The probe written out particle by particle: the highest touch of a sphere of radius r lowered at (x, y)."""
    best = -np.inf
    for px, py, pz, pr in zip(p["x"], p["y"], p["z"], p["radius"]):
        rho2 = (px - x) ** 2 + (py - y) ** 2
        if rho2 < (pr + r) ** 2:
            best = max(best, pz + math.sqrt((pr + r) ** 2 - rho2) - r)
    return best if np.isfinite(best) else np.nan


def _random_bed(n=300, seed=3):
    rng = np.random.default_rng(seed)
    return {"id": np.arange(1, n + 1), "x": rng.uniform(0, 0.2, n), "y": rng.uniform(-0.05, 0.05, n),
            "z": rng.uniform(-0.05, 0.0, n), "radius": np.full(n, 0.005), "vx": np.zeros(n), "vy": np.zeros(n),
            "vz": np.zeros(n)}


def test_probe_heights_agree_with_a_brute_force_probe():
    p = _random_bed()
    xs, ys = np.linspace(0.01, 0.19, 7), np.linspace(-0.04, 0.04, 9)
    h = probe_heights(p, xs, ys, 0.005)
    for i, x in enumerate(xs):
        for j, y in enumerate(ys):
            assert h[i, j] == pytest.approx(_brute_probe(p, x, y, 0.005), abs=1e-12)
    assert np.isnan(probe_heights(p, [5.0], [5.0], 0.005)).all()  # touches nothing


def _lattice(length=0.3, width=0.12, depth=0.08, r=0.005):
    """Spheres on a square lattice of spacing 2r, the top layer's tops at z = 0."""
    xs = np.arange(r, length, 2 * r)
    ys = np.arange(-width / 2 + r, width / 2, 2 * r)
    zs = -r - 2 * r * np.arange(int(depth / (2 * r)))
    gx, gy, gz = (a.ravel() for a in np.meshgrid(xs, ys, zs, indexing="ij"))
    n = len(gx)
    return {"id": np.arange(1, n + 1), "x": gx, "y": gy, "z": gz, "radius": np.full(n, r),
            "vx": np.zeros(n), "vy": np.zeros(n), "vz": np.zeros(n)}


def test_a_trench_of_known_depth_is_measured_at_every_station():
    """A lattice bed; 'after the pass' the spheres with centres above -40 mm within |y| < 25 mm are gone.
    The furrow bottom is then the top of the layer at z_c = -45 mm, or between its spheres lower by up to
    (2 - sqrt(2)) r: the depth lies in [40 mm, 40 mm + 0.59 r] plus the before-surface's own dip."""
    r = 0.005
    before = _lattice(r=r)
    keep = ~((np.abs(before["y"]) < 0.025) & (before["z"] > -0.040))
    after = {k: v[keep] for k, v in before.items()}
    xs = np.array([0.1, 0.12, 0.14, 0.16, 0.18])
    d = analysis.station_depths(before, after, xs, 0.12)
    surface = np.array(d["surface_m"])
    assert np.all(surface <= 0.0) and np.all(surface > -(2 - math.sqrt(2)) * r)  # the lattice's dips
    for h, s in zip(d["depth_m"], surface):
        assert 0.040 + s <= h + 1e-12 <= 0.040 + s + (2 - math.sqrt(2)) * r + 1e-12
    st = analysis.stability(np.array(d["depth_m"]) * 1e3)
    assert st["U_pct"] == pytest.approx(100.0, abs=0.5)  # the same trench at every station


def test_trimming_puts_the_mean_probe_height_at_zero():
    rng = np.random.default_rng(7)
    n = 20000  # a dense random cloud of 10 mm spheres (overlaps do not matter to the probe), 23 mm too high
    p = {"id": np.arange(1, n + 1), "x": rng.uniform(0, 0.3, n), "y": rng.uniform(-0.06, 0.06, n),
         "z": rng.uniform(-0.1, 0.023, n), "radius": np.full(n, 0.005)}
    out, fig = trim_to_surface(p, 0.3, 0.12)
    assert abs(fig["surface_mean_mm"]) < 1.0 and fig["removed"] > 0
    assert np.all(out["z"] <= fig["cut_m"])


def test_calibration_steps():
    from opener_cad.dem.calibrate import EXPONENT, Evaluation, calibrate, next_k

    e0 = Evaluation(1.5e6, 434.9, 13.9, "a", 0, 0)
    assert next_k([e0], 391.2) == pytest.approx(1.5e6 * (391.2 / 434.9) ** (1 / EXPONENT), rel=5e-4)
    assert next_k([e0], 391.2) == float(f"{next_k([e0], 391.2):.4g}")  # the k evaluated is the k the file writes
    e1 = Evaluation(1.4e6, 350.0, 10.0, "b", 0, 0)
    slope = math.log(434.9 / 350.0) / math.log(1.5 / 1.4)
    assert next_k([e0, e1], 391.2) == pytest.approx(1.4e6 * (391.2 / 350.0) ** (1 / slope), rel=5e-4)

    def model(k):  # Y1 = 391.2 (k / 1.47e6)^2.2: the root is 1.47e6
        return Evaluation(k, 391.2 * (k / 1.47e6) ** 2.2, 1.0, "m", 0, 0)

    history, chosen, ok = calibrate(model, 1.6e6, 391.2, None, 6)
    assert ok and abs(chosen.y1 - 391.2) <= 3.912 and len(history) <= 3
    history, chosen, ok = calibrate(model, 1.0e6, 391.2, 1e-6, 2)
    assert not ok and len(history) == 2


def test_table3_target_is_the_centre_point_mean():
    from opener_cad.dem.calibrate import table3_target
    from opener_cad.errors import ParameterError

    t = table3_target((3, 8, 9, 10, 14))
    assert t.y1 == pytest.approx(391.2, abs=0.05)
    assert t.factors == {"disk_diameter": 360.0, "disk_angle": 15.0, "convergence_angle": 65.0}
    with pytest.raises(ParameterError, match="one design"):
        table3_target((1, 2))


@pytest.mark.parametrize("text, size", [("reduced", (800, 200, 100)), ("full", (1500, 500, 200)),
                                        ("1000 x 300 x 120 mm", (1000, 300, 120)),
                                        ("0.8 m x 0.2 m x 0.1 m", (800, 200, 100))])
def test_bin_option(text, size):
    from opener_cad.dem.soilbin import parse_bin

    _, b = parse_bin(text)
    assert (b.length_mm, b.width_mm, b.depth_mm) == pytest.approx(size)


@pytest.mark.parametrize("text", ["big", "800 x 200", "800 x 200 x 100 deg", "800 x -200 x 100 mm"])
def test_bad_bin_option(text):
    from opener_cad.dem.soilbin import parse_bin
    from opener_cad.errors import ParameterError

    with pytest.raises(ParameterError, match="bin"):
        parse_bin(text)


def test_default_soil_dem_section():
    from opener_cad.dem.soilmodel import load_dem_soil

    s, soil = load_dem_soil()
    assert s.contact_model == "hertz tangential history cohesion sjkr rolling_friction epsd2"
    assert s.soil_shear_modulus == pytest.approx(15e6) and s.steel_shear_modulus == pytest.approx(79e9)
    assert s.particle_diameter_m == pytest.approx(0.010)
    # the Rayleigh time of a 5 mm sphere, 2290 kg/m^3, G 15 MPa, nu 0.32: pi r sqrt(rho/G) / (0.1631 nu + 0.8766)
    t_r = math.pi * 0.005 * math.sqrt(2290 / 15e6) / (0.1631 * 0.32 + 0.8766)
    assert s.timestep() == pytest.approx(0.1 * t_r, rel=2e-3) and s.timestep() == pytest.approx(2.09e-5)
    dem = soil.section("dem")
    assert all(c.source for c in dem.values())
    assert dem["soil_shear_modulus"].judgement and not dem["particle_density"].judgement


@pytest.mark.parametrize("edit, words", [
    (("15 MPa", "15 mm"), "wrong unit"),
    (("rolling_friction epsd2", "rolling_friction banana"), "rolling_friction' takes one of"),
    (('value = "0.32"', 'value = "0.7"'), "must lie in"),
    (("timestep_fraction", "timestep_fractoin"), "did you mean timestep_fraction"),
])
def test_bad_dem_section_names_file_and_line(tmp_path, edit, words):
    from opener_cad.dem.soilmodel import load_dem_soil
    from opener_cad.soil import SoilFileError, resolve_soil_path

    text = resolve_soil_path(None).read_text()
    assert edit[0] in text
    bad = text.replace(edit[0], edit[1], 1)
    p = tmp_path / "bad.toml"
    p.write_text(bad)
    line = next(i for i, ln in enumerate(bad.splitlines(), 1) if edit[1] in ln)
    with pytest.raises(SoilFileError) as exc:
        load_dem_soil(p)
    assert words in str(exc.value) and f"{p}:{line}" in str(exc.value)


def test_seed_must_be_a_prime_above_10000():
    """LIGGGHTS refuses other seeds mid-run ('random seed value is > 10000 and a prime number'): refused first."""
    from opener_cad.dem.run import RunOptions
    from opener_cad.dem.soilbin import BINS
    from opener_cad.errors import ParameterError

    for seed in (10007, 10009, 10037):
        RunOptions("tiny", BINS["tiny"], seed=seed)
    for seed in (10008, 9973, 1):
        with pytest.raises(ParameterError, match="prime number above 10000"):
            RunOptions("tiny", BINS["tiny"], seed=seed)


def test_the_calibrated_soil_file_reads_back_with_its_history(tmp_path):
    from opener_cad.dem.calibrate import Evaluation, soil_file_text, table3_target
    from opener_cad.dem.soilmodel import load_dem_soil
    from opener_cad.soil import resolve_soil_path

    original = resolve_soil_path(None).read_text()
    history = [Evaluation(1.5e6, 420.0, 12.0, "a", 600, 900), Evaluation(1.46e6, 392.0, 13.0, "b", 610, 905)]
    text = soil_file_text(original, history[-1], history, table3_target((3, 8, 9, 10, 14)), True,
                          {"bin": "800 x 200 x 100 mm"}, "2026-12-15", "opener-cad dem calibrate")
    again = soil_file_text(text, history[-1], history, table3_target((3, 8, 9, 10, 14)), True, {}, "2026-12-16", "x")
    assert sum(ln.startswith("[dem.calibration]") for ln in again.splitlines()) == 1 and "2026-12-15" not in again  # a new calibration replaces one
    p = tmp_path / "cal.toml"
    p.write_text(text)
    s, soil = load_dem_soil(p)
    assert s.soil_soil_cohesion_energy_density == pytest.approx(1.46e6)
    k = soil.section("dem")["soil_soil_cohesion_energy_density"]
    assert k.calibrated and "391.2 N" in k.source
    cal = soil.tables["dem.calibration"]
    assert cal["target_runs"] == [3, 8, 9, 10, 14] and len(cal["history"]) == 2 and cal["converged"] is True
    assert cal["history"][1]["Y1"] == "392.0 N"
    # everything else is as it was: the mechanics section still serves the force model
    from opener_cad.forces.model import mechanics

    assert mechanics(p).c == 15e3
