"""The pictures of a DEM run (matplotlib figures; pure: the exporters save them).

- :func:`forces_figure`: Y1(t) = -sum F_x and sum F_z over the pass, the steady window shaded, Y1 marked;
- :func:`furrow_figure`: the furrow cross-section from the particles after the pass at each station,
  the surface before it, over the section the opener sweeps (the build's mesh slices, report.json's
  ``furrow.profile_mm``), with the 5 depths.
"""

from __future__ import annotations

import numpy as np


def _figure(size=(8.0, 4.5)):
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    return Figure(figsize=size, dpi=100)


def forces_figure(time_s, y1_n, fz_n, window, y1: float, se: float, title: str):
    fig = _figure()
    ax = fig.add_subplot(1, 1, 1)
    ax.plot(time_s, y1_n, lw=0.6, color="#1f4e79", label="Y1(t) = -sum of F_x over the parts")
    ax.plot(time_s, fz_n, lw=0.6, color="#8c8c8c", alpha=0.8, label="sum of F_z")
    ax.axvspan(window.start_s, window.end_s, color="#f0a030", alpha=0.2,
               label=f"steady window {window.start_s:.3f}-{window.end_s:.3f} s")
    ax.hlines(y1, window.start_s, window.end_s, color="k", ls="--", lw=1.0, label=f"Y1 = {y1:.1f} ± {se:.1f} N")
    ax.set_xlabel("simulated time [s]")
    ax.set_ylabel("force [N]")
    ax.set_title(title, fontsize=9)
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    return fig


def furrow_figure(y_m, profiles_after_m, surface_m, stations_x_m, depths_m, swept_profile_mm, working_depth_mm: float,
                  y2_pct: float, title: str):
    """``profiles_after_m``: one probe profile (len(y_m),) per station; ``surface_m``: the undisturbed surface
    height per station; ``swept_profile_mm``: (n, 2) z, width of the swept section (or None)."""
    fig = _figure((8.0, 5.0))
    ax = fig.add_subplot(1, 1, 1)
    y = np.asarray(y_m) * 1e3
    if swept_profile_mm is not None and len(swept_profile_mm):
        p = np.asarray(swept_profile_mm, dtype=float)
        ax.fill_betweenx(p[:, 0], -p[:, 1] / 2, p[:, 1] / 2, color="#c8a165", alpha=0.45,
                         label="section the opener sweeps (build, mesh slices)")
    colours = ("#1f77b4", "#2ca02c", "#d62728", "#9467bd", "#17becf")
    for i, (x, prof, h) in enumerate(zip(stations_x_m, profiles_after_m, depths_m)):
        ax.plot(y, np.asarray(prof) * 1e3, lw=1.0, color=colours[i % len(colours)],
                label=f"station {i + 1}, x = {x * 1e3:.0f} mm: h = {h * 1e3:.1f} mm")
    ax.axhline(float(np.mean(surface_m)) * 1e3, color="k", lw=0.8, ls=":",
               label="surface before the pass (mean over the stations)")
    ax.axhline(-working_depth_mm, color="#b22222", lw=0.8, ls="--", label=f"working depth {working_depth_mm:g} mm")
    ax.set_xlabel("y [mm] (left +)")
    ax.set_ylabel("bed height [mm] (probe of a particle's radius)")
    ax.set_title(f"{title}: Y2 = {y2_pct:.1f} %", fontsize=9)
    ax.grid(True, lw=0.3)
    top = max([30.0] + [float(np.nanmax(np.asarray(p) * 1e3)) + 5 for p in profiles_after_m
                        if np.isfinite(np.asarray(p)).any()])
    ax.set_ylim(-working_depth_mm - 25, top)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2, frameon=False)
    fig.subplots_adjust(bottom=0.3)
    return fig
