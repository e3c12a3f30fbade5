"""Time the design review of the default design, beyond the build, and check that `build` is not slower.

Prints wall-clock and CPU seconds (CPU is what to compare on a shared machine):

1. in one process, after the build (`build_design` + `write_build`): the review's stages
   (renders, section, drawing with SVG and PDF, glTF, HTML) and all of `make_review` plus
   writing `review/`; the first round pays the imports (VTK's renderer, matplotlib's PDF
   backend), the next ones do not;
2. the commands in fresh processes: `build`, `build --review`, `review DIR`; the review's cost
   beyond the build is `build --review` minus `build`;
3. the import of the CLI (`import opener_cad.cli`, which `build` pays): its time and whether it
   loads any of the review (it must not).

Target (issue 11): the review of the default design under 2 s beyond the build; `build` without
`--review` not slower than before.

    python benchmarks/bench_review.py [--repeat N]
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def timed(fn, *args, **kwargs):
    w, c = time.perf_counter(), time.process_time()
    value = fn(*args, **kwargs)
    return value, time.perf_counter() - w, time.process_time() - c


def in_process(repeat: int) -> list[tuple[str, float, float]]:
    from opener_cad.build import build_design, write_build
    from opener_cad.design import Design
    from opener_cad.exporters.folder import write_files_folder
    from opener_cad.parts import PART_COLOURS
    from opener_cad.review.bundle import make_review
    from opener_cad.review.drawing import build_drawing
    from opener_cad.review.gltf import glb_bytes
    from opener_cad.review.render import render_views
    from opener_cad.review.section import binding_clearance, section_view
    from opener_cad.review.sheet import pdf_bytes, svg_text
    from opener_cad.review.source import figure_png, source_from_build

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        result, w, c = timed(build_design, Design())
        _, w2, c2 = timed(write_build, result, Path(tmp) / "b")
        rows.append(("build (build_design + write_build)", w + w2, c + c2))
        for i in range(repeat):
            tag = "first" if i == 0 else f"again {i}"
            source, w, c = timed(source_from_build, result)
            rows.append((f"[{tag}] source (furrow plot)", w, c))
            _, w, c = timed(render_views, source.meshes, PART_COLOURS)
            rows.append((f"[{tag}] renders (4 views, 1200x900)", w, c))
            sec, w, c = timed(section_view, source.solids, PART_COLOURS, source.design, binding_clearance(source.rules))
            _, w2, c2 = timed(figure_png, sec.figure)
            rows.append((f"[{tag}] section (+ PNG)", w + w2, c + c2))
            drawing, w, c = timed(build_drawing, source.solids, source.layout, {"design": "default"})
            rows.append((f"[{tag}] drawing (HLR, 4 views)", w, c))
            _, w, c = timed(svg_text, drawing.sheet)
            _, w2, c2 = timed(pdf_bytes, drawing.sheet)
            rows.append((f"[{tag}] drawing SVG + PDF", w + w2, c + c2))
            _, w, c = timed(glb_bytes, source.meshes, PART_COLOURS)
            rows.append((f"[{tag}] opener.glb", w, c))
            review, w, c = timed(make_review, source_from_build(result))
            _, w2, c2 = timed(write_files_folder, Path(tmp) / "b" / "review", review.files, force=True)
            rows.append((f"[{tag}] WHOLE review (make_review + write)", w + w2, c + c2))
    return rows


def command(args: list[str], cwd: str) -> tuple[float, float]:
    """(wall, CPU of the child) seconds of one command."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    w = time.perf_counter()
    done = subprocess.run(args, cwd=cwd, capture_output=True, text=True)
    wall = time.perf_counter() - w
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(args)} failed:\n{done.stderr}")
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def commands(repeat: int) -> list[tuple[str, float, float]]:
    exe = str(Path(sys.executable).with_name("opener-cad"))
    best: dict[str, tuple[float, float]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(repeat):
            for key, args in (("build", [exe, "build", "--out", "a", "--force"]),
                              ("build --review", [exe, "build", "--out", "b", "--force", "--review"]),
                              ("review DIR (of 'build')", [exe, "review", "a", "--force"])):
                wall, cpu = command(args, tmp)
                old = best.get(key)
                best[key] = (min(wall, old[0]), min(cpu, old[1])) if old else (wall, cpu)
            shutil.rmtree(os.path.join(tmp, "a", "review"), ignore_errors=True)
    rows = [(f"command: {k}", w, c) for k, (w, c) in best.items()]
    (bw, bc), (rw, rc) = best["build"], best["build --review"]
    rows.append(("command: review beyond the build (difference)", rw - bw, rc - bc))
    return rows


def cli_import() -> list[tuple[str, float, float]]:
    code = ("import time, sys; t = time.perf_counter(); c = time.process_time(); import opener_cad.cli; "
            "print(time.perf_counter() - t, time.process_time() - c, "
            "sum(m.startswith('opener_cad.review') for m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    wall, cpu, review_modules = float(out[0]), float(out[1]), int(out[2])
    return [(f"import opener_cad.cli ({review_modules} review modules loaded)", wall, cpu)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    rows = in_process(args.repeat) + commands(args.repeat) + cli_import()
    width = max(len(r[0]) for r in rows)
    print(f"{'stage':<{width}}  {'wall s':>7}  {'CPU s':>7}")
    for name, wall, cpu in rows:
        print(f"{name:<{width}}  {wall:7.3f}  {cpu:7.3f}")
    print(f"(load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores: wall times are noisy on a shared "
          "machine; compare CPU)")


if __name__ == "__main__":
    main()
