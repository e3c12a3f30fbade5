"""The work of one CLI command, stage by stage, in a fresh process: what bench_build, bench_check and
bench_space print.

Run as ``python benchmarks/stages.py build OUT``, ``python benchmarks/stages.py check`` or ``python
benchmarks/stages.py map OUT``: it does what ``opener-cad build --out OUT`` (``opener-cad check``,
the map of benchmarks/bench_space.py) does, with the same functions in the same order, but imports
each library on its own first, so that every import and every stage is timed apart. It prints one
JSON object: ``{"stages": [[name, wall s, cpu s], ...], "modules": [...]}``, the stages in order,
and the top-level modules it has loaded (the benchmark checks that the real command loads the same
ones).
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


#: The libraries a command loads, in the order it first needs them ('check' writes no PNG: no matplotlib).
LIBRARIES = {
    "build": ("typer", "numpy", "OCP", "cadquery", "scipy.spatial", "trimesh", "matplotlib.figure",
              "matplotlib.backends.backend_agg"),
    "check": ("typer", "numpy", "OCP", "cadquery", "scipy.spatial", "trimesh"),
    "map": ("typer", "numpy", "matplotlib.figure", "matplotlib.backends.backend_agg", "contourpy"),
}

#: The map bench_space.py times: disk angle by disk diameter over the paper's ranges, 200 x 200 points,
#: three seed-baffle thicknesses (the defaults of ``opener-cad map``).
MAP_ARGS = ["map", "--x", "disk_angle", "--y", "disk_diameter", "--seed-baffle-thickness", "16,20,24",
            "--resolution", "200"]


def main() -> None:
    command = sys.argv[1]
    clock = Clock()
    import importlib

    for name in LIBRARIES[command]:
        importlib.import_module(name)
        clock.lap(f"import {name}")
    import opener_cad.cli  # noqa: F401 - the CLI itself, as the command loads it

    if command == "map":
        return _map(clock, sys.argv[2])
    from opener_cad import pipeline
    from opener_cad.build import mesh_parts
    from opener_cad.design import Design
    from opener_cad.furrow import furrow_figures
    from opener_cad.mesh.mass import mass_properties
    from opener_cad.mesh.quality import stored_quality
    from opener_cad.parts import build_parts
    from opener_cad.rules import check_measures, compute_measures, load_deck
    from opener_cad.tolerances import Tolerances

    clock.lap("import opener_cad")
    design, tol = Design(), Tolerances()
    deck = load_deck()
    clock.lap("rule deck")
    parts = build_parts(design)
    clock.lap("kernel (parts)")
    meshes = mesh_parts(parts, tol)
    clock.lap("mesh (DEM quality)")
    quality = {n: stored_quality(m, tol) for n, m in meshes.items()}
    clock.lap("mesh quality")
    mass = {n: mass_properties(s) for n, s in parts.items()}
    clock.lap("mass properties")
    furrow = furrow_figures(design, meshes, tol)
    clock.lap("furrow (41 slices)")
    from opener_cad.build import BuildResult

    result = BuildResult(design, tol, "mm", parts, meshes, quality, mass, furrow)
    measures = compute_measures(result)
    clock.lap("rules: measures")
    checks = check_measures(deck, measures, design, parts, tol)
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
        _export(clock, pipeline, result, files, manifest, report, sys.argv[2])
    _done(clock)


def _done(clock) -> None:
    loaded = sorted({m.split(".")[0] for m in sys.modules})
    print(json.dumps({"stages": clock.stages, "modules": loaded}))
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


def _export(clock, pipeline, result, files, manifest, report, out: str) -> None:
    """pipeline.write_outputs, one exporter at a time."""
    from pathlib import Path

    from opener_cad.exporters.atomic import staged_folder, write_text_atomic
    from opener_cad.exporters.obj import write_obj
    from opener_cad.exporters.png import write_png
    from opener_cad.exporters.step import write_assembly_step
    from opener_cad.exporters.stl import write_stl
    from opener_cad.parts import PART_COLOURS
    from opener_cad.plots import furrow_figure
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
        write_png(stage / pipeline.FURROW_PNG, furrow_figure(result.furrow, result.design))
        clock.lap("export: furrow.png")
        write_text_atomic(stage / pipeline.DESIGN_FILE, result.design.to_toml())
        write_text_atomic(stage / pipeline.REPORT_MD, report_markdown(report))
        write_text_atomic(stage / pipeline.REPORT_JSON, json.dumps(report, indent=2) + "\n")
        clock.lap("export: design.toml, reports")
    clock.lap("export: publish the folder")


if __name__ == "__main__":
    main()
