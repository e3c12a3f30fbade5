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

from timing import beyond_the_build, print_stages, timed

TARGET_S = 3.0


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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    load = os.getloadavg()
    rows = in_process(args.repeat)
    command_rows, beyond = beyond_the_build("--workshop", "workshop", args.repeat)
    print_stages("workshop of the default design", load, rows + command_rows, "workshop", beyond, TARGET_S)


if __name__ == "__main__":
    main()
