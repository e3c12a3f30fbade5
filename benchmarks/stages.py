"""The work of one CLI command, stage by stage, in a fresh process: what bench_build, bench_check and
bench_space print.

Run as ``python benchmarks/stages.py build OUT``, ``python benchmarks/stages.py check`` or ``python
benchmarks/stages.py map OUT``: it does what ``opener-cad build --out OUT`` (``opener-cad check``,
the map of benchmarks/bench_space.py) does, with the same functions in the same order, but imports
each library on its own first, so that every import and every stage is timed apart. A build and a
check run in two processes as the command does (:func:`opener_cad.pipeline.build_to_folder`,
:func:`opener_cad.pipeline.check_in_memory`).

This process's stages are its wall and CPU time from start to end; waiting for the helper is a
stage of its own. The helper's calls run meanwhile on the other core: each is timed in the
helper (CPU), so that this process's CPU and the helper's add up to the command's. It prints one
JSON object: ``{"stages": [[name, wall s, cpu s], ...], "helper": [[name, cpu s], ...],
"events": [["submit" or "wait", call name, this process's CPU s so far], ...], "helper_memory":
{...}, "modules": [...]}`` (the events give the order of the two processes' work, from which
timing.py estimates the wall time on an idle machine; the modules are the top-level ones this
process has loaded: the benchmark checks that the real command loads the same ones). The map
has no helper: its "helper" and "events" are empty.
"""

from __future__ import annotations

import json
import os
import sys
import time


class Clock:
    def __init__(self):
        self.stages: list[list] = []
        self._wall, self._cpu = time.perf_counter(), time.process_time()

    def lap(self, name: str) -> None:
        wall, cpu = time.perf_counter(), time.process_time()
        self.stages.append([name, wall - self._wall, cpu - self._cpu])
        self._wall, self._cpu = wall, cpu


#: The libraries this process loads before it forks the helper, in the order it first needs them:
#: a build's helper needs no trimesh (this process loads it after the fork), a check's meshes too.
#: The helper renders furrow.png: only it loads matplotlib.
LIBRARIES = {
    "build": ("typer", "numpy", "OCP", "cadquery"),
    "check": ("typer", "numpy", "OCP", "cadquery", "trimesh"),
    "map": ("typer", "numpy", "matplotlib.figure", "matplotlib.backends.backend_agg", "contourpy"),
}

#: The map bench_space.py times: disk angle by disk diameter over the paper's ranges, 200 x 200 points,
#: three seed-baffle thicknesses (the defaults of ``opener-cad map``).
MAP_ARGS = ["map", "--x", "disk_angle", "--y", "disk_diameter", "--seed-baffle-thickness", "16,20,24",
            "--resolution", "200"]


def timed(name: str, fn, *args):
    """A helper's call: (name, CPU s in the helper, result); the last one also reports the helper's memory."""
    cpu = time.process_time()
    value = fn(*args)
    return name, time.process_time() - cpu, _memory(), value


def _memory() -> dict:
    """This process's peak RSS and its private memory now (MiB), from /proc."""
    out = {}
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmHWM:"):
                out["peak_rss_mib"] = int(line.split()[1]) / 1024
    with open("/proc/self/smaps_rollup") as fh:
        private = sum(int(line.split()[1]) for line in fh if line.startswith(("Private_Clean:", "Private_Dirty:")))
    out["private_mib"] = private / 1024
    return out


def main() -> None:
    command = sys.argv[1]
    clock = Clock()
    import gc
    import importlib

    gc.disable()  # as opener_cad.cli.main does
    for name in LIBRARIES[command]:
        importlib.import_module(name)
        clock.lap(f"import {name}" + (" (and scipy)" if name == "trimesh" else ""))
    import opener_cad.cli  # noqa: F401 - the CLI itself, as the command loads it

    if command == "map":
        return _map(clock, sys.argv[2])
    from opener_cad import pipeline
    from opener_cad.build import build_result
    from opener_cad.design import Design
    from opener_cad.helper import Helper, allow_fork
    from opener_cad.mesh.remesh import dem_mesh, mesh_from_arrays
    from opener_cad.parts import PART_NAMES, build_parts
    from opener_cad.rules import check_measures, combine_measures, load_deck
    from opener_cad.tolerances import Tolerances

    clock.lap("import opener_cad")
    design, tol = Design(), Tolerances()
    deck = load_deck()
    clock.lap("rule deck")
    allow_fork()
    helper = Helper.start()
    if helper is None:
        raise SystemExit("stages.py: could not fork the helper")
    meshed_there = pipeline.HELPER_MESHES_IN_CHECK if command == "check" else ()
    events, helper_times, memory = [], [], {}
    start_cpu = time.process_time() - sum(s[2] for s in clock.stages)

    def submit(name, fn, *args):
        events.append(["submit", name, time.process_time() - start_cpu])
        return name, helper.submit(timed, name, fn, *args)

    def from_helper(call):
        events.append(["wait", call[0], time.process_time() - start_cpu])
        name, cpu, mem, value = helper.result(call[1])
        helper_times.append([name, cpu])
        memory.update(mem)
        return value

    calls = []
    if meshed_there:
        calls.append(submit("helper: kernel (parts), mesh " + ", ".join(meshed_there), pipeline._helper_meshes,
                            design, tol, meshed_there))
    calls.append(submit("helper: measures of the solids" + ("" if meshed_there else " (and kernel)"),
                        pipeline._solid_measures, design, tol))
    if command == "build":
        calls.append(submit("helper: import matplotlib", pipeline._load_plotting))
    clock.lap("fork the helper")
    if "trimesh" not in sys.modules:
        import trimesh  # noqa: F401

        clock.lap("import trimesh (and scipy)")

    parts = build_parts(design)
    clock.lap("kernel (parts)")
    meshes = {name: dem_mesh(solid, tol) for name, solid in parts.items() if name not in meshed_there}
    clock.lap("mesh (DEM quality)" + (" but " + ", ".join(meshed_there) if meshed_there else ""))
    if meshed_there:
        meshes.update({n: mesh_from_arrays(*a) for n, a in from_helper(calls.pop(0)).items()})
        clock.lap("wait for the helper's meshes")
    result = build_result(design, parts, {name: meshes[name] for name in PART_NAMES}, tol)
    clock.lap("mesh quality, mass, furrow (41 slices)")
    if command == "build":
        picture = submit("helper: furrow.png", pipeline._furrow_png, result.furrow, result.design)
    solid = from_helper(calls.pop(0))
    clock.lap("wait for the helper's measures")
    checks = check_measures(deck, combine_measures(result, solid), design, parts, tol)
    clock.lap("rules: verdicts and fixes")
    if command == "check":
        from opener_cad.rules.render import render

        render(checks, "text")
        clock.lap("render")
    else:
        from opener_cad.dem.manifest import build_manifest, part_files
        from opener_cad.report import build_report

        files = part_files(list(parts))
        manifest = build_manifest(result, files)
        report = build_report(result, checks, {"parts_stl": {n: f["stl"] for n, f in files.items()}})
        clock.lap("manifest and report")
        from_helper(calls.pop(0))  # matplotlib is loaded by now
        _export(clock, pipeline, result, files, manifest, report, sys.argv[2], lambda: from_helper(picture))
    helper.close()
    clock.lap("end the helper")
    _done(clock, helper_times, events, memory)


def _done(clock, helper_times=(), events=(), memory=None) -> None:
    loaded = sorted({m.split(".")[0] for m in sys.modules})
    print(json.dumps({"stages": clock.stages, "helper": list(helper_times), "events": list(events),
                      "helper_memory": memory or {}, "modules": loaded}))
    sys.stdout.flush()
    os._exit(0)  # as opener_cad.cli.main ends: no teardown of the CAD kernel's libraries


def _map(clock, out: str) -> None:
    """opener_cad.space.jobs.map_job, step by step (MAP_ARGS)."""
    from pathlib import Path

    from opener_cad.exporters.atomic import staged_folder, write_text_atomic
    from opener_cad.exporters.png import write_png
    from opener_cad.exporters.tables import PNG_COMPRESS_LEVEL
    from opener_cad.space import jobs
    from opener_cad.space.figures import map_figures

    clock.lap("import opener_cad")
    inputs = jobs.map_inputs("disk_angle", "disk_diameter", thickness="16,20,24", resolution=200, out=out)
    clock.lap("inputs: deck, soil, ranges")
    grid = jobs.compute_map(inputs)
    clock.lap("grid: closed forms and verdicts")
    summary = jobs.map_summary(inputs, grid)
    csv_text = jobs.map_csv(grid)
    clock.lap("grid.csv text")
    json_text = jobs.map_json(grid, summary)
    clock.lap("grid.json text")
    pictures = map_figures(grid)
    with staged_folder(Path(out)) as stage:
        stem, fig = next(pictures)
        clock.lap("figure: boundaries and artists")
        write_png(stage / f"{stem}.png", fig, compress_level=PNG_COMPRESS_LEVEL)
        clock.lap("draw and write the first PNG")
        for stem, fig in pictures:
            write_png(stage / f"{stem}.png", fig, compress_level=PNG_COMPRESS_LEVEL)
        clock.lap("draw and write the other PNGs")
        write_text_atomic(stage / "grid.csv", csv_text)
        write_text_atomic(stage / "grid.json", json_text)
        clock.lap("write grid.csv, grid.json")
    clock.lap("publish the folder")
    _done(clock)


def _export(clock, pipeline, result, files, manifest, report, out: str, picture) -> None:
    """pipeline.write_outputs, one exporter at a time."""
    from pathlib import Path

    from opener_cad.exporters.atomic import staged_folder, write_bytes_atomic, write_text_atomic
    from opener_cad.exporters.obj import write_obj
    from opener_cad.exporters.step import write_assembly_step
    from opener_cad.exporters.stl import write_stl
    from opener_cad.parts import PART_COLOURS
    from opener_cad.report import report_markdown

    with staged_folder(Path(out)) as stage:
        for name, mesh in result.meshes.items():
            write_stl(stage / files[name]["stl"], mesh, part=name)
        clock.lap("export: STL")
        for name, mesh in result.meshes.items():
            write_obj(stage / files[name]["obj"], mesh, part=name)
        clock.lap("export: OBJ")
        write_text_atomic(stage / "manifest.json", json.dumps(manifest, indent=2) + "\n")
        clock.lap("export: manifest.json")
        write_assembly_step(stage / pipeline.ASSEMBLY_FILE, dict(result.parts.items()), PART_COLOURS,
                            name=result.design.name)
        clock.lap("export: STEP")
        png = picture()
        clock.lap("wait for the helper's furrow.png")
        write_bytes_atomic(stage / pipeline.FURROW_PNG, png)
        clock.lap("export: furrow.png")
        write_text_atomic(stage / pipeline.DESIGN_FILE, result.design.to_toml())
        write_text_atomic(stage / pipeline.REPORT_MD, report_markdown(report))
        write_text_atomic(stage / pipeline.REPORT_JSON, json.dumps(report, indent=2) + "\n")
        clock.lap("export: design.toml, reports")
    clock.lap("export: publish the folder")


if __name__ == "__main__":
    main()
