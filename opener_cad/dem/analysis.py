"""Y1, Y2 and the other figures of a pass, from its forces and its particle dumps (numpy; no files).

**The steady window** (:func:`steady_window`). Y1 is averaged from the moment the rear of the
opener's parts below the surface has entered the soil (x = 0) and travelled ``SETTLE_M`` further,
to the moment their front is ``END_M`` before the bin's far wall (or the motion ends, if ``--steps``
cut it short). Before it the opener is still entering (the force rises); after it the soil
is squeezed against the end wall. Both ends follow from the plan alone (positions and speed),
never from the force signal.

**Y1** (:func:`resistance`): the furrow resistance, the horizontal force opposing the travel,
summed over every part: Y1(t) = -sum over parts of F_x(t), F the force the particles exert on
the mesh (LIGGGHTS' stress module), averaged over the window. Its standard error is by batch
means (:func:`batch_means`): the window cut into ``BATCHES`` contiguous batches, SE = sd of the
batch means / sqrt(batches); the force samples are correlated over a few ms, a batch spans tens.

**Furrow depth at a station** (:func:`station_depths`): h = (undisturbed surface) - (furrow bottom).
The undisturbed surface is the mean probe height of the bed before the pass across the bin's width
(|y| <= W/2 - 2 r) at the station; the furrow bottom is the lowest probe height of the bed after the
pass and after it settled (the opener stopped for ``STOP_S``) within |y| <= ``BOTTOM_HALF_WIDTH_M``
of the opener's plane of symmetry. Each probe profile is the mean of ``PROBE_ROWS`` rows spread
over x +- r around the station, sampled every ``PROBE_DY_M`` across y; the probe is a sphere of the
particles' radius lowered vertically (:mod:`opener_cad.dem.particles`).

**The stations** (:func:`stations`): 5 equally spaced x (the centres of 5 equal segments) of the stretch
the disks' lowest points cut during the steady window and that the opener's rear had passed by
``REAR_CLEAR_M`` when it stopped.

**Y2** (:func:`stability`): the paper's eqs. 21-23: h_mean = sum h_i / n, S = sqrt(sum (h_i - h_mean)^2 /
(n - 1)), U = (1 - S / h_mean) x 100 %.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SETTLE_M = 0.05
END_M = 0.10
BATCHES = 10
N_STATIONS = 5
REAR_CLEAR_M = 0.02
BOTTOM_HALF_WIDTH_M = 0.03
PROBE_ROWS = 5
PROBE_DY_M = 0.0025


@dataclass(frozen=True)
class Window:
    start_s: float
    end_s: float

    def select(self, t: np.ndarray) -> np.ndarray:
        return (t >= self.start_s) & (t <= self.end_s)


def steady_window(motion_start_s: float, rear0_m: float, front0_m: float, length_m: float, speed: float,
                  motion_s: float, settle_m: float = SETTLE_M, end_m: float = END_M) -> Window:
    """The steady window (s) of a pass (module docstring); it may be empty (end <= start)."""
    t0 = motion_start_s + (0.0 - rear0_m + settle_m) / speed
    t1 = min(motion_start_s + (length_m - end_m - front0_m) / speed, motion_start_s + motion_s)
    return Window(t0, t1)


def batch_means(y: np.ndarray, n_batches: int = BATCHES) -> tuple[float, float]:
    """(mean of ``y``, its standard error from ``n_batches`` contiguous batches of equal size).

    The first len(y) mod n_batches samples are left out of the batches (not of the mean);
    NaN standard error with fewer samples than batches."""
    y = np.asarray(y, dtype=float)
    m = len(y) // n_batches * n_batches
    if m < n_batches or n_batches < 2:
        return float(np.mean(y)) if len(y) else float("nan"), float("nan")
    b = y[len(y) - m:].reshape(n_batches, -1).mean(axis=1)
    return float(np.mean(y)), float(np.std(b, ddof=1) / np.sqrt(n_batches))


def resistance(time: np.ndarray, fx_by_part: dict[str, np.ndarray], fz_by_part: dict[str, np.ndarray],
               window: Window, n_batches: int = BATCHES) -> dict:
    """Y1 and Fz over the window (module docstring): mean, batch-means SE, sd, per part, the two halves' means."""
    sel = window.select(time)
    n = int(sel.sum())
    if n < 2 * n_batches:
        raise ValueError(f"the steady window {window.start_s:.3f}-{window.end_s:.3f} s holds {n} force samples; "
                         f"at least {2 * n_batches} are needed")
    y = -sum(fx_by_part.values())[sel]
    fz = sum(fz_by_part.values())[sel]
    mean, se = batch_means(y, n_batches)
    fz_mean, fz_se = batch_means(fz, n_batches)
    half = n // 2
    return {"Y1_resistance_N": mean, "Y1_se_N": se, "Y1_sd_N": float(np.std(y, ddof=1)), "samples": n,
            "Fz_N": fz_mean, "Fz_se_N": fz_se,
            "Y1_by_part_N": {k: float(np.mean(-v[sel])) for k, v in fx_by_part.items()},
            "Y1_halves_N": [float(np.mean(y[:half])), float(np.mean(y[half:]))]}


def stations(x_low0_m: float, rear0_m: float, travel_m: float, window: Window, motion_start_s: float,
             speed: float, n: int = N_STATIONS, rear_clear_m: float = REAR_CLEAR_M) -> np.ndarray:
    """The ``n`` station x (m) (module docstring); ``x_low0_m``: x of the disks' lowest points when the motion
    starts. Raises ValueError when the stretch is empty."""
    xa = x_low0_m + speed * (window.start_s - motion_start_s)
    xb = min(rear0_m + travel_m - rear_clear_m, x_low0_m + speed * (window.end_s - motion_start_s))
    if xb <= xa:
        raise ValueError(f"no stretch for the stations: the disks cut x = {xa * 1e3:.0f} mm at the window's start "
                         f"but the rear passed only {xb * 1e3:.0f} mm")
    seg = (xb - xa) / n
    return xa + seg * (np.arange(n) + 0.5)


def station_profile(particles: dict, x: float, ys: np.ndarray, radius: float, rows: int = PROBE_ROWS) -> np.ndarray:
    """Probe heights (len(ys),) m at station x: the mean of ``rows`` rows over x +- radius."""
    from .particles import probe_heights

    with np.errstate(all="ignore"):
        h = probe_heights(particles, np.linspace(x - radius, x + radius, rows), ys, radius)
        return np.nanmean(h, axis=0) if np.isfinite(h).any() else np.full(len(ys), np.nan)


def station_depths(before: dict, after: dict, xs: np.ndarray, width_m: float,
                   bottom_half_width_m: float = BOTTOM_HALF_WIDTH_M, dy: float = PROBE_DY_M) -> dict:
    """Depth (m) at each station and the profiles behind it (module docstring)."""
    r = float(np.median(before["radius"]))
    half = width_m / 2 - 2 * r
    ys = np.arange(-half, half + 1e-9, dy)
    inner = np.abs(ys) <= bottom_half_width_m
    out = {"y_m": ys, "surface_m": [], "bottom_m": [], "bottom_y_m": [], "before_m": [], "after_m": [],
           "depth_m": []}
    for x in xs:
        pb = station_profile(before, x, ys, r)
        pa = station_profile(after, x, ys, r)
        surface = float(np.nanmean(pb))
        inside = np.where(inner, pa, np.nan)
        j = int(np.nanargmin(inside)) if np.isfinite(inside).any() else None
        bottom = float(inside[j]) if j is not None else float("nan")
        out["surface_m"].append(surface)
        out["bottom_m"].append(bottom)
        out["bottom_y_m"].append(float(ys[j]) if j is not None else float("nan"))
        out["before_m"].append(pb)
        out["after_m"].append(pa)
        out["depth_m"].append(surface - bottom)
    return out


def stability(depths) -> dict:
    """The paper's eqs. 21-23 for the station depths (any unit): h_mean, S, U (%)."""
    h = np.asarray(depths, dtype=float)
    if len(h) < 2:
        raise ValueError("eqs. 21-23 need at least 2 stations")
    mean = float(h.sum() / len(h))
    s = float(np.sqrt(((h - mean) ** 2).sum() / (len(h) - 1)))
    return {"mean": mean, "S": s, "U_pct": (1 - s / mean) * 100.0}


def axle_torque(time: np.ndarray, force: np.ndarray, torque: np.ndarray, point: np.ndarray,
                axle0_m: np.ndarray, velocity: np.ndarray, motion_start_s: float) -> np.ndarray:
    """Torque (n, 3) N m about a disk's moving axle point a(t) = a0 + v (t - t_motion), from the stress
    module's torque T about its reference point p(t): T + (p - a) x F."""
    a = np.asarray(axle0_m) + np.outer(np.asarray(time) - motion_start_s, velocity)
    return torque + np.cross(point - a, force)
