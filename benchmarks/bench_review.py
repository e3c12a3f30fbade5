"""Time the design review of the default design beyond the build, and check that `build` is not slower.

Prints wall-clock and CPU seconds (user + sys; CPU is what to compare on a shared machine):

1. in one process, after the build (`pipeline.build_outputs` + `write_outputs`): the review's
   stages (renders, section, drawing with its SVG and PDF, glTF, the page) and the whole review
   (`make_review` and writing `review/`); the first round pays the imports (VTK's renderer,
   matplotlib's PDF backend), the next ones do not;
2. the commands in fresh processes, best of N each (`benchmarks/timing.py`): `build`,
   `build --review` and `review DIR`; the review's cost beyond the build is `build --review`
   minus `build`;
3. what `build` without `--review` loads of the review (it must load none of it).

Target (issue 11): the review of the default design under 2 s beyond the build; `build` without
`--review` not slower than before.

    python benchmarks/bench_review.py [--repeat N]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from timing import beyond_the_build, print_stages, timed

TARGET_S = 2.0


def in_process(repeat: int) -> list[tuple[str, float, float]]:
    from opener_cad.design import Design
    from opener_cad.exporters.atomic import write_folder
    from opener_cad.exporters.pdf import pdf_bytes
    from opener_cad.exporters.png import png_bytes
    from opener_cad.parts import PART_COLOURS
    from opener_cad.pipeline import build_outputs, furrow_png, write_outputs
    from opener_cad.review import make_review, source_from_build
    from opener_cad.review.drawing import build_drawing
    from opener_cad.review.gltf import glb_bytes
    from opener_cad.review.render import render_views
    from opener_cad.review.section import binding_clearance, section_view
    from opener_cad.review.sheet import sheet_figure, svg_text

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        outputs, w, c = timed(build_outputs, Design())
        _, w2, c2 = timed(write_outputs, outputs, Path(tmp) / "b")
        rows.append(("build (build_outputs + write_outputs)", w + w2, c + c2))
        result = outputs.result
        for i in range(repeat):
            tag = "first" if i == 0 else f"again {i}"
            source, w, c = timed(lambda: source_from_build(result, outputs.report, furrow_png(result)))
            rows.append((f"[{tag}] furrow plot (once for build and review)", w, c))
            _, w, c = timed(render_views, source.meshes, PART_COLOURS)
            rows.append((f"[{tag}] renders (4 views, 1200x900)", w, c))
            sec, w, c = timed(section_view, source.solids, PART_COLOURS, source.design, binding_clearance(source.rules))
            _, w2, c2 = timed(png_bytes, sec.figure)
            rows.append((f"[{tag}] section (+ PNG)", w + w2, c + c2))
            drawing, w, c = timed(build_drawing, source.solids, source.layout, {"design": "default"})
            rows.append((f"[{tag}] drawing (HLR, 4 views)", w, c))
            _, w, c = timed(svg_text, drawing.sheet)
            _, w2, c2 = timed(lambda: pdf_bytes(sheet_figure(drawing.sheet)))
            rows.append((f"[{tag}] drawing SVG + PDF", w + w2, c + c2))
            _, w, c = timed(glb_bytes, source.meshes, PART_COLOURS)
            rows.append((f"[{tag}] opener.glb", w, c))
            review, w, c = timed(make_review, source)
            _, w2, c2 = timed(write_folder, Path(tmp) / "b" / "review", review.files, force=True)
            rows.append((f"[{tag}] WHOLE review (make_review + write)", w + w2, c + c2))
    return rows


def review_modules_of_build() -> int:
    """How many opener_cad.review modules a plain 'build' has loaded when it ends."""
    with tempfile.TemporaryDirectory() as tmp:
        code = ("import sys\nsys.argv = ['opener-cad', 'build', '--out', %r]\nfrom opener_cad.cli import app\n"
                "try:\n    app()\nexcept SystemExit:\n    pass\n"
                "print(sum(m.startswith('opener_cad.review') for m in sys.modules))" % f"{tmp}/o")
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return int(done.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    load = os.getloadavg()
    rows = in_process(args.repeat)
    command_rows, beyond = beyond_the_build("--review", "review", args.repeat)
    print_stages("review of the default design", load, rows + command_rows, "review", beyond, TARGET_S)
    print(f"review modules a plain 'build' loads: {review_modules_of_build()} (must be 0)")


if __name__ == "__main__":
    main()
