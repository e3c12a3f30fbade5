"""Time workshop/ of the default design beyond the build.

Prints wall-clock and CPU seconds (user + sys; CPU is what to compare on a shared machine), and the
load average at the start:

1. in one process, after the build (`pipeline.build_outputs`): the workshop's stages (the plates
   flattened, the bill, the four sheets with their HLR views, parts.pdf, the SVGs, the DXFs) and the
   whole `make_workshop`; the first round pays the imports (ezdxf, matplotlib's PDF backend);
2. the commands in fresh processes, best of N each (`benchmarks/timing.py`): `build`,
   `build --workshop` and `workshop DIR`; the workshop's cost beyond the build is
   `build --workshop` minus `build`.

Target (issue 21): the workshop folder of the default design under 3 s beyond the build.

    nice -n 19 python benchmarks/bench_workshop.py [--repeat N]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

from timing import best_of

TARGET_S = 3.0


def timed(fn, *args, **kwargs):
    w, c = time.perf_counter(), time.process_time()
    value = fn(*args, **kwargs)
    return value, time.perf_counter() - w, time.process_time() - c


def in_process(repeat: int) -> list[tuple[str, float, float]]:
    from opener_cad.design import Design
    from opener_cad.exporters.dxf import dxf_bytes
    from opener_cad.exporters.pdf import pdf_pages_bytes
    from opener_cad.pipeline import build_outputs
    from opener_cad.review.sheet import sheet_figure, svg_text
    from opener_cad.workshop.bom import bill_of_materials
    from opener_cad.workshop.folder import design_sha256, make_workshop, source_from_report
    from opener_cad.workshop.plates import cutting_file, opener_plates
    from opener_cad.workshop.sheets import SheetSource, part_drawings

    rows = []
    outputs, w, c = timed(build_outputs, Design())
    rows.append(("build (build_outputs)", w, c))
    r = outputs.result
    solids = dict(r.parts.items())
    for i in range(repeat):
        tag = "first" if i == 0 else f"again {i}"
        src = source_from_report(r.design, r.parts.layout, solids, outputs.report, "ISO 2768-m")
        plates, w, c = timed(opener_plates, solids, r.parts.layout)
        rows.append((f"[{tag}] plates flattened (5 faces)", w, c))
        _, w, c = timed(bill_of_materials, solids, r.parts.layout, plates, src.masses)
        rows.append((f"[{tag}] bill of materials", w, c))
        sheet_src = SheetSource(r.design, r.parts.layout, solids, plates, src.masses, "ISO 2768-m",
                                design_sha256(r.design))
        drawings, w, c = timed(part_drawings, sheet_src)
        rows.append((f"[{tag}] four sheets (HLR views, dimensions)", w, c))
        _, w, c = timed(lambda: pdf_pages_bytes([sheet_figure(d.sheet) for d in drawings]))
        rows.append((f"[{tag}] parts.pdf (4 pages)", w, c))
        _, w, c = timed(lambda: [svg_text(d.sheet) for d in drawings])
        rows.append((f"[{tag}] four SVGs", w, c))
        _, w, c = timed(lambda: [dxf_bytes(cutting_file(p, "default", "0" * 64)) for p in plates.values()])
        rows.append((f"[{tag}] five DXFs", w, c))
        _, w, c = timed(make_workshop, src)
        rows.append((f"[{tag}] WHOLE make_workshop", w, c))
    return rows


def commands(repeat: int) -> tuple[list[tuple[str, float, float]], dict]:
    exe = str(Path(sys.executable).with_name("opener-cad"))
    tmp = tempfile.mkdtemp()
    runs = {"build": [exe, "build", "--out", f"{tmp}/a", "--force"],
            "build --workshop": [exe, "build", "--out", f"{tmp}/b", "--force", "--workshop"],
            "workshop DIR (of 'build')": [exe, "workshop", f"{tmp}/a", "--force"]}
    best = {}
    for key, argv in runs.items():
        run, _ = best_of(repeat, lambda i, argv=argv: argv)
        best[key] = (run["wall"], run["cpu"])
    rows = [(f"command: {k} (best of {repeat})", w, c) for k, (w, c) in best.items()]
    (bw, bc), (ww, wc) = best["build"], best["build --workshop"]
    rows.append(("command: workshop beyond the build (build --workshop minus build)", ww - bw, wc - bc))
    return rows, {"wall": ww - bw, "cpu": wc - bc}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    load = os.getloadavg()
    rows = in_process(args.repeat)
    command_rows, beyond = commands(args.repeat)
    rows += command_rows
    width = max(len(r[0]) for r in rows)
    end = os.getloadavg()
    print(f"workshop of the default design: {os.cpu_count()} cores, load average {load[0]:.2f} {load[1]:.2f} "
          f"{load[2]:.2f} at the start, {end[0]:.2f} at the end (other work inflates wall times; compare CPU times)")
    print(f"{'stage':<{width}}  {'wall s':>7}  {'CPU s':>7}")
    for name, wall, cpu in rows:
        print(f"{name:<{width}}  {wall:7.3f}  {cpu:7.3f}")
    for key in ("wall", "cpu"):
        verdict = "met" if beyond[key] <= TARGET_S else f"MISSED by {beyond[key] - TARGET_S:.2f} s"
        print(f"target: workshop beyond the build ({key}) <= {TARGET_S:g} s: {beyond[key]:.2f} s, {verdict}")


if __name__ == "__main__":
    main()
