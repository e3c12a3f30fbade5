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
import time
from pathlib import Path

from timing import best_of

TARGET_S = 2.0


def timed(fn, *args, **kwargs):
    w, c = time.perf_counter(), time.process_time()
    value = fn(*args, **kwargs)
    return value, time.perf_counter() - w, time.process_time() - c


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


def commands(repeat: int) -> tuple[list[tuple[str, float, float]], dict]:
    exe = str(Path(sys.executable).with_name("opener-cad"))
    tmp = tempfile.mkdtemp()
    runs = {"build": [exe, "build", "--out", f"{tmp}/a", "--force"],
            "build --review": [exe, "build", "--out", f"{tmp}/b", "--force", "--review"],
            "review DIR (of 'build')": [exe, "review", f"{tmp}/a", "--force"]}
    best = {}
    for key, argv in runs.items():
        run, _ = best_of(repeat, lambda i, argv=argv: argv)
        best[key] = (run["wall"], run["cpu"])
    rows = [(f"command: {k} (best of {repeat})", w, c) for k, (w, c) in best.items()]
    (bw, bc), (rw, rc) = best["build"], best["build --review"]
    rows.append(("command: review beyond the build (build --review minus build)", rw - bw, rc - bc))
    return rows, {"wall": rw - bw, "cpu": rc - bc}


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
    command_rows, beyond = commands(args.repeat)
    rows += command_rows
    width = max(len(r[0]) for r in rows)
    print(f"review of the default design: {os.cpu_count()} cores, load average {load[0]:.2f} {load[1]:.2f} "
          f"{load[2]:.2f} at the start (other work inflates wall times; compare CPU times)")
    print(f"{'stage':<{width}}  {'wall s':>7}  {'CPU s':>7}")
    for name, wall, cpu in rows:
        print(f"{name:<{width}}  {wall:7.3f}  {cpu:7.3f}")
    print(f"review modules a plain 'build' loads: {review_modules_of_build()} (must be 0)")
    for key in ("wall", "cpu"):
        verdict = "met" if beyond[key] <= TARGET_S else f"MISSED by {beyond[key] - TARGET_S:.2f} s"
        print(f"target: review beyond the build ({key}) <= {TARGET_S:g} s: {beyond[key]:.2f} s, {verdict}")


if __name__ == "__main__":
    main()
