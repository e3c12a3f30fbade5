"""``dem run``: a build folder's opener drawn through a consolidated soil bed in LIGGGHTS; Y1, Y2 and the rest.

:func:`run_pass` does it all and returns ``(run folder, result)``:

1. everything that can be refused is refused first (the build folder, the soil, the bin, the plan's
   steady window and stations, the run folder);
2. the bed (:func:`ensure_bed`): a settled bed and its consolidation with the soil's cohesion
   (:mod:`opener_cad.dem.decks`), each kept in the bed cache (``beds_dir``, default
   ``outputs/dem-beds``) under the sha256 of exactly what made it: the deck's text without its
   comments, the trimming rule and the engine's version. The bed depends on the soil's constants,
   the bin, the particle diameter, the seed and the process grid; the design plays no part, so
   every design of a study reuses it. Each cache entry is a staged folder published whole;
   a folder that exists is complete;
3. the pass (:mod:`opener_cad.dem.passdeck`) in a staged folder beside ``DIR/dem/<run-id>``: the
   deck, the bed's data file, the engine's log, forces.txt and the dumps; then the analysis
   (:mod:`opener_cad.dem.analysis`), forces.png and furrow.png, and ``result.json`` written last;
   the folder is renamed into place only then. A failed run (an :class:`~opener_cad.errors.EngineError`)
   or a killed one leaves no ``DIR/dem/<run-id>/``, so never a ``result.json`` (a failed run's deck and log
   are kept in ``DIR/dem/<run-id>.failed/``, the error names that log); running again
   starts afresh (a killed run's ``.<run-id>.*.partial`` folder is removed by the next run of that
   id once its process is gone).
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from ..errors import EngineError, ParameterError
from . import analysis, decks, engine, particles, passdeck
from .seeds import DEFAULT_SEED, check_seed
from .soilbin import SoilBin, check_fits
from .soilmodel import DemSoil

SCHEMA = "opener-cad/dem-result/1"
RESULT_FILE = "result.json"
DECK_FILE = "in.pass"
LOG_FILE = "log.liggghts"
DEFAULT_BEDS = Path("outputs") / "dem-beds"
BED_RECIPE = 1  # raise when the bed recipe changes in a way the deck text does not show

#: progress(stage, done_s, total_s): simulated time of each stage ("bed: settling", "bed: consolidating", "pass").
Progress = Callable[[str, float, float], None]


@dataclass(frozen=True)
class RunOptions:
    bin_name: str
    bin: SoilBin
    seed: int = DEFAULT_SEED
    np: int = 2
    steps: int | None = None
    dump_every: int = 0
    run_id: str | None = None
    force: bool = False
    beds_dir: Path = DEFAULT_BEDS

    def __post_init__(self):
        check_seed(self.seed)
        if self.np < 1:
            raise ParameterError("np", self.np, "must be at least 1 process")
        if self.steps is not None and self.steps < 1:
            raise ParameterError("steps", self.steps, "must be a whole number of at least 1")
        if self.dump_every < 0:
            raise ParameterError("dump", self.dump_every, "must be 0 (no dumps) or a number of steps")
        if self.run_id is not None and (not self.run_id or "/" in self.run_id or self.run_id.startswith(".")):
            raise ParameterError("run_id", self.run_id, "must be a plain folder name (no '/', not starting with '.')")


def procs_for(np_: int) -> str | None:
    """The processor grid: 1 x 2 x 1 on two processes (the bin's two halves in y, one disk each; measured
    faster than LIGGGHTS' own choice), LIGGGHTS' choice otherwise (and under a launcher)."""
    if os.environ.get(engine.LAUNCHER_ENV, "").strip():
        return None
    return "1 2 1" if np_ == 2 else None


def default_run_id(soil: DemSoil, options: RunOptions) -> str:
    return f"{options.bin_name}-seed{options.seed}-{soil.name}"


def _key(*parts: str) -> str:
    h = hashlib.sha256()
    for p in parts:
        h.update(p.encode("utf-8"))
        h.update(b"\0")
    return h.hexdigest()


def _without_comments(deck: str) -> str:
    return "\n".join(line for line in deck.splitlines() if line.strip() and not line.lstrip().startswith("#"))


def _engine_version() -> str:
    """LIGGGHTS' banner version, by running it on an empty input (cached per process)."""
    global _VERSION_CACHE
    if _VERSION_CACHE is None:
        import subprocess

        exe = engine.engine_path()
        try:
            out = subprocess.run([exe, "-h"], capture_output=True, text=True, timeout=60).stdout
        except (OSError, subprocess.SubprocessError) as exc:
            raise EngineError(f"cannot start {exe} ({exc})", "(no log)") from None
        import re

        m = re.search(r"LIGGGHTS \(Version ([^,)]+)", out)
        _VERSION_CACHE = m.group(1).strip() if m else "unknown"
    return _VERSION_CACHE


_VERSION_CACHE: str | None = None


def _progress_of(progress: Progress | None, stage: str, dt: float, total_steps: int):
    if progress is None:
        return None
    total = total_steps * dt
    progress(stage, 0.0, total)
    return lambda step: progress(stage, min(step, total_steps) * dt, total)


def _remove_stale_stages(target: Path) -> None:
    """Remove ``.<name>.<pid>.*.partial`` folders beside ``target`` whose process is gone (a killed run)."""
    from ..exporters.atomic import remove_folder

    if not target.parent.is_dir():
        return
    for p in target.parent.glob(f".{target.name}.*.partial"):
        parts = p.name[len(target.name) + 2:].split(".")
        pid = int(parts[0]) if parts and parts[0].isdigit() else None
        if pid is None:
            continue
        try:
            os.kill(pid, 0)
            alive = True
        except ProcessLookupError:
            alive = False
        except PermissionError:
            alive = True
        if not alive:
            remove_folder(p)


def _keep_failure(stage: Path, failed: Path, exc: EngineError) -> EngineError:
    """Copy a failed stage's deck and log to ``failed`` (the stage itself is removed); the error, pointing there."""
    from ..exporters.atomic import write_into_folder

    files = {p.name: p.read_bytes() for p in Path(stage).iterdir()
             if p.is_file() and (p.name.startswith("in.") or p.name.startswith("log."))}
    files["screen.txt"] = getattr(exc, "screen", "").encode("utf-8")  # the engine's last screen lines
    write_into_folder(failed, files)
    return EngineError(exc.reason, str(failed / LOG_FILE))


def _staged(target: Path, force: bool):
    from ..exporters.atomic import staged_folder

    _remove_stale_stages(target)
    return staged_folder(target, force=force, tag=str(os.getpid()))


# ---------------------------------------------------------------------------
# the bed

def _make_bed_stage(folder: Path, deck: str, steps: int, dt: float, label: str, np_: int, beds_dir: Path,
                    progress: Progress | None, info: dict, finish) -> None:
    """Make the bed stage ``folder`` unless it is complete (holds bed.json): run ``deck`` for ``steps`` time
    steps of ``dt`` in a staged folder, then ``finish(stage, run)`` writes the stage's bed files and returns
    the bed.json record, written last. Its run's times add to ``info``; ``info["reused"]`` turns false. A
    failed run's deck and log are kept in ``failed-<stage>``; a stage made meanwhile by another run is used."""
    from ..errors import OutputExistsError
    from ..exporters.atomic import write_text_atomic

    if (folder / "bed.json").is_file():
        return
    info["reused"] = False
    try:
        with _staged(folder, force=False) as stage:
            write_text_atomic(stage / "in.deck", deck)
            try:
                run = engine.run_deck(stage, "in.deck", LOG_FILE, np_, steps, _progress_of(progress, label, dt, steps))
            except EngineError as exc:
                raise _keep_failure(stage, beds_dir / f"failed-{folder.name}", exc) from None
            write_text_atomic(stage / "bed.json", json.dumps(finish(stage, run), indent=1) + "\n")
            info["made_wall_s"] += run.wall_s
            info["made_cpu_s"] += run.cpu_s
    except OutputExistsError:
        pass  # made meanwhile by another run: that one is complete


def ensure_bed(soil: DemSoil, b: SoilBin, seed: int, np_: int, beds_dir: Path,
               progress: Progress | None = None) -> tuple[dict, dict]:
    """(trimmed consolidated bed particles, bed info), from the cache or made now."""
    from ..exporters.atomic import write_text_atomic

    procs = procs_for(np_)
    version = _engine_version()
    beds_dir = Path(beds_dir)
    steps = decks.bed_steps(soil)
    info: dict = {"cache": str(beds_dir), "engine_version": version, "reused": True, "made_wall_s": 0.0,
                  "made_cpu_s": 0.0}

    settle = decks.settle_deck(soil, b, seed, procs=procs)
    key1 = _key("settled", str(BED_RECIPE), version, _without_comments(settle))
    f1 = beds_dir / f"settled-{key1[:20]}"

    def settled(stage: Path, run) -> dict:
        raw = particles.read_dump_text((stage / decks.SETTLED_DUMP).read_text())
        write_text_atomic(stage / "settled.data", particles.data_text(
            raw, decks.consolidate_box(b), soil.particle_density, "settled bed (opener-cad)"))
        return {"key": key1, "particles": particles.count(raw), "wall_s": run.wall_s, "cpu_s": run.cpu_s,
                "engine_version": version}

    _make_bed_stage(f1, settle, steps.settle, steps.settle_dt, "bed: settling", np_, beds_dir, progress, info,
                    settled)
    cons = decks.consolidate_deck(soil, b, str((f1 / "settled.data").resolve()), procs=procs)
    key2 = _key("consolidated", key1, _without_comments(cons).replace(str(f1.resolve()), "settled.data"))
    f2 = beds_dir / f"consolidated-{key2[:20]}"

    def consolidated(stage: Path, run) -> dict:
        raw = particles.read_dump_text((stage / decks.CONSOLIDATED_DUMP).read_text())
        length, width, _ = b.size_m
        bed, trim = particles.trim_to_surface(raw, length, width)
        write_text_atomic(stage / "bed.dump", particles.dump_text(bed))
        return {"key": key2, "settled": key1, "particles": particles.count(bed), "trim": trim,
                "overlaps": particles.overlaps(bed), "wall_s": run.wall_s, "cpu_s": run.cpu_s,
                "engine_version": version, "soil": soil.constants(), "bin_mm": list(b.size_m),
                "seed": seed, "processors": procs}

    _make_bed_stage(f2, cons, steps.consolidate_total, steps.dt, "bed: consolidating", np_, beds_dir, progress,
                    info, consolidated)
    meta = json.loads((f2 / "bed.json").read_text())
    info.update({"key": key2, "folder": str(f2), "particles": meta["particles"], "trim": meta["trim"],
                 "overlaps": meta["overlaps"]})
    return particles.read_dump_text((f2 / "bed.dump").read_text()), info


# ---------------------------------------------------------------------------
# the pass

def _deflection(build_dir: Path):
    try:
        return json.loads((Path(build_dir) / "report.json").read_text())["tolerances"]["mesh_deflection_mm"]
    except (OSError, ValueError, KeyError):
        return None


def _swept_profile(build_dir: Path):
    try:
        report = json.loads((Path(build_dir) / "report.json").read_text())
        return np.asarray(report["furrow"]["profile_mm"], dtype=float)
    except (OSError, ValueError, KeyError):
        return None


def run_pass(build_dir: Path, soil: DemSoil, options: RunOptions, progress: Progress | None = None,
             soil_file: dict | None = None) -> tuple[Path, dict]:
    """Run one pass (module docstring); ``soil_file``: the soil file's name, path and sha256 for the result."""
    from ..exporters.atomic import check_writable_target, write_text_atomic
    from ..exporters.png import write_png
    from .figures import forces_figure, furrow_figure
    from .folder import load_manifest, part_points

    t_start = time.perf_counter()
    load0 = os.getloadavg()
    build_dir = Path(build_dir)
    manifest = load_manifest(build_dir)
    op = passdeck.opener_parts(manifest, part_points(build_dir, manifest))
    b = options.bin
    check_fits(b, op.below_half_width_mm, op.depth_mm, soil.particle_diameter_m * 1e3)
    plan = passdeck.plan_pass(b, op, soil, options.steps)
    length = b.size_m[0]
    window = analysis.steady_window(plan.motion_start_s, plan.rear0_m, plan.front0_m, length, op.speed_m_s,
                                    plan.motion_steps * plan.dt)
    samples = (window.end_s - window.start_s) / (plan.out_every * plan.dt)
    if samples < 2 * analysis.BATCHES:
        need = f"a bin longer than {b.length_mm:g} mm" if options.steps is None else "more --steps"
        raise ParameterError("bin" if options.steps is None else "steps", b.text if options.steps is None else
                             options.steps, f"leaves no steady window for this opener "
                             f"({window.start_s:.3f}-{window.end_s:.3f} s): use {need}")
    try:
        xs = analysis.stations(plan.shift_m, plan.rear0_m, plan.travel_m, window, plan.motion_start_s, op.speed_m_s)
    except ValueError as exc:
        raise ParameterError("bin", b.text, f"too short for 5 furrow stations behind this opener ({exc})") from None
    run_id = options.run_id or default_run_id(soil, options)
    run_dir = build_dir / "dem" / run_id
    check_writable_target(run_dir, options.force)

    bed, bed_info = ensure_bed(soil, b, options.seed, options.np, options.beds_dir, progress)
    procs = procs_for(options.np)
    with _staged(run_dir, options.force) as stage:
        mesh_dir = Path(os.path.relpath(build_dir.resolve(), stage.resolve())).as_posix()
        deck = passdeck.pass_deck(b, op, soil, plan, mesh_dir, procs=procs, dump_every=options.dump_every)
        write_text_atomic(stage / DECK_FILE, deck)
        write_text_atomic(stage / passdeck.BED_FILE, particles.data_text(bed, plan.box, soil.particle_density))
        if options.dump_every:
            from ..exporters.atomic import write_into_folder

            write_into_folder(stage / "post", {"README.txt": "VTK particle dumps and STL snapshots of the opener "
                                                             "(open the .vtk series in ParaView)\n"})
        failed = run_dir.with_name(f"{run_id}.failed")
        try:
            run = engine.run_deck(stage, DECK_FILE, LOG_FILE, options.np, plan.total_steps,
                                  _progress_of(progress, "pass", plan.dt, plan.total_steps))
        except EngineError as exc:
            raise _keep_failure(stage, failed, exc) from None
        try:
            result = _analyse(stage, plan, op, b, soil, window, xs, manifest)
        except (ValueError, KeyError, OSError, StopIteration) as exc:
            raise _keep_failure(stage, failed, EngineError(f"the pass's output cannot be analysed ({exc})",
                                                           "")) from None
        forces, fig_data = result.pop("_forces"), result.pop("_figure")
        title = f"{op.design}, {b.text}, {soil.particle_diameter_m * 1e3:g} mm spheres, seed {options.seed}"
        write_png(stage / "forces.png", forces_figure(forces["time"], forces["y1"], forces["fz"], window,
                                                      result["Y1_resistance_N"], result["Y1_se_N"], title))
        write_png(stage / "furrow.png", furrow_figure(fig_data["y_m"], fig_data["after_m"], fig_data["surface_m"],
                                                      xs, fig_data["depth_m"], _swept_profile(build_dir),
                                                      op.depth_mm, result["Y2_stability_pct"], title))
        wall = time.perf_counter() - t_start
        result.update({
            "schema": SCHEMA, "run_id": run_id, "design": op.design, "build_folder": str(build_dir),
            "particles": run.atoms_first, "particles_lost": run.lost, "timestep_s": plan.dt,
            "steps": {"relax": plan.relax_steps, "motion": plan.motion_steps, "stop": plan.stop_steps,
                      "total": plan.total_steps},
            "simulated_time_s": plan.total_steps * plan.dt, "travel_mm": plan.travel_m * 1e3,
            "wall_time_s": wall, "pass_wall_time_s": run.wall_s, "pass_cpu_time_s": run.cpu_s,
            "engine_loop_time_s": run.loop_s, "particle_steps": run.particle_steps,
            "particle_steps_per_s": run.particle_steps / run.wall_s if run.wall_s else None,
            "engine_particle_steps_per_s": run.particle_steps / run.loop_s if run.loop_s else None,
            "load_average": {"start": list(load0), "end": list(os.getloadavg())},
            "engine": {"name": "LIGGGHTS", "version": run.version or _engine_version(), "command": run.command,
                       "warnings": run.warnings},
            "np": options.np, "processors": procs, "seed": options.seed,
            "bin": {"name": options.bin_name, "size_mm": [b.length_mm, b.width_mm, b.depth_mm]},
            "particle_diameter_mm": soil.particle_diameter_m * 1e3,
            "meshes": {"deflection_mm": _deflection(build_dir),
                       "triangles": {p["name"]: p.get("mesh", {}).get("triangles") for p in manifest["parts"]},
                       "loaded_below_mm": passdeck.KEEP_BELOW_MM},
            "soil": {**(soil_file or {"name": soil.name, "path": soil.path, "sha256": soil.sha256}),
                     "constants": soil.constants()},
            "bed": bed_info,
            "files": {"deck": DECK_FILE, "log": LOG_FILE, "forces": passdeck.FORCES_FILE, "forces_png": "forces.png",
                      "furrow_png": "furrow.png", "before": passdeck.BEFORE_DUMP, "after": passdeck.AFTER_DUMP},
        })
        write_text_atomic(stage / RESULT_FILE, json.dumps(result, indent=1, default=float) + "\n")
    return run_dir, result


def _analyse(stage: Path, plan, op, b: SoilBin, soil: DemSoil, window, xs, manifest) -> dict:
    from .liggghts import read_forces

    f = read_forces(stage / passdeck.FORCES_FILE)
    names = [p["name"] for p in op.parts]
    t = f["time"]
    fx = {n: f[n]["force"][:, 0] for n in names}
    fz = {n: f[n]["force"][:, 2] for n in names}
    y1 = analysis.resistance(t, fx, fz, window)
    sel = window.select(t)
    torques = {}
    for p in op.parts:
        m = p["motion"]
        if "axis_point_mm" not in m:
            continue
        a0 = np.asarray(m["axis_point_mm"]) * 1e-3 + np.array([plan.shift_m, 0.0, 0.0])
        tq = analysis.axle_torque(t, f[p["name"]]["force"], f[p["name"]]["torque"], f[p["name"]]["point"], a0,
                                  np.asarray(m["translation_velocity_m_s"]), plan.motion_start_s)
        axis = np.asarray(m["axis_direction"], dtype=float)
        about = tq[sel] @ axis
        mean, se = analysis.batch_means(about)
        torques[p["name"]] = {"about_axle_N_m": mean, "about_axle_se_N_m": se,
                              "vector_N_m": tq[sel].mean(axis=0).tolist(),
                              "sense": "about axis_direction of manifest.json (right-hand rule; positive turns the "
                                       "disk the way it rolls forward)"}
    before = particles.read_dump_text((stage / passdeck.BEFORE_DUMP).read_text())
    after = particles.read_dump_text((stage / passdeck.AFTER_DUMP).read_text())
    depth = analysis.station_depths(before, after, xs, b.size_m[1])
    st = analysis.stability(np.asarray(depth["depth_m"]) * 1e3)
    return {
        "Y1_resistance_N": y1["Y1_resistance_N"], "Y1_se_N": y1["Y1_se_N"], "Y1_sd_N": y1["Y1_sd_N"],
        "Y1_window_s": [window.start_s, window.end_s], "Y1_samples": y1["samples"], "Y1_batches": analysis.BATCHES,
        "Y1_by_part_N": y1["Y1_by_part_N"], "Y1_halves_N": y1["Y1_halves_N"],
        "Y1_definition": "-sum over parts of F_x (force of the particles on each mesh), mean over the steady window: "
                         f"from the rear of the parts below the surface {analysis.SETTLE_M * 1e3:g} mm past the soil's "
                         f"start to their front {analysis.END_M * 1e3:g} mm before the far wall; SE by "
                         f"{analysis.BATCHES} batch means",
        "Fz_N": y1["Fz_N"], "Fz_se_N": y1["Fz_se_N"], "axle_torques": torques,
        "Y2_stability_pct": st["U_pct"], "furrow_depths_mm": (np.asarray(depth["depth_m"]) * 1e3).tolist(),
        "furrow_depth_mean_mm": st["mean"], "furrow_depth_S_mm": st["S"],
        "stations_x_mm": (np.asarray(xs) * 1e3).tolist(),
        "furrow_bottom_y_mm": (np.asarray(depth["bottom_y_m"]) * 1e3).tolist(),
        "working_depth_mm": op.depth_mm,
        "depth_definition": "at each station: the mean height of the bed before the pass across the bin "
                            "(|y| <= W/2 - 2r) minus the lowest height after the pass, once the bed settled, within "
                            f"|y| <= {analysis.BOTTOM_HALF_WIDTH_M * 1e3:g} mm; heights from a probe sphere of a "
                            f"particle's radius lowered vertically, mean of {analysis.PROBE_ROWS} rows over x +- r; "
                            "stations: centres of 5 equal segments of the stretch the disks cut in the steady window "
                            "and the opener's rear had passed",
        "_forces": {"time": t, "y1": -sum(fx.values()), "fz": sum(fz.values())},
        "_figure": depth,
    }
