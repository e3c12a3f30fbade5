"""Shared by the review's tests: builds and reviews made once per test process, and readers of the outputs."""

from __future__ import annotations

import functools
import re
import xml.etree.ElementTree as ET

import numpy as np

SVG_NS = {"svg": "http://www.w3.org/2000/svg"}
#: The failing design of the issue: a 24 mm seed baffle in the default opener.
FAILING = {"seed_baffle_thickness": 24.0}


@functools.lru_cache(maxsize=None)
def _outputs(items: tuple):
    from opener_cad.design import Design
    from opener_cad.pipeline import build_outputs

    return build_outputs(Design().replace(**dict(items)))


def outputs_of(changes: dict | None = None):
    """The BuildOutputs (build, rules, report; no files) of the default design with ``changes`` (mm/deg)."""
    return _outputs(tuple(sorted((changes or {}).items())))


def build_of(changes: dict | None = None):
    """The BuildResult of the default design with ``changes``."""
    return outputs_of(changes).result


@functools.lru_cache(maxsize=None)
def _review(items: tuple):
    from opener_cad.pipeline import furrow_png
    from opener_cad.review import make_review, source_from_build

    outputs = _outputs(items)
    return make_review(source_from_build(outputs.result, outputs.report, furrow_png(outputs.result)))


def review_of(changes: dict | None = None):
    """The in-memory review (opener_cad.review.Review) of the default design with ``changes``."""
    return _review(tuple(sorted((changes or {}).items())))


def svg_root(svg: bytes):
    return ET.fromstring(svg)


def path_points(element) -> np.ndarray:
    """Every coordinate pair of the <path d="M x y L x y ..."> elements under ``element`` (sheet mm)."""
    pts = []
    for path in element.iter(f"{{{SVG_NS['svg']}}}path"):
        nums = [float(v) for v in re.findall(r"-?\d+(?:\.\d+)?(?:e-?\d+)?", path.get("d", ""))]
        pts.extend(zip(nums[0::2], nums[1::2]))
    return np.array(pts)


def text_boxes(root) -> list[tuple[str, str, np.ndarray, np.ndarray]]:
    """(text, id of its group, lower corner, upper corner) of every <text> of an SVG sheet (sheet mm): the
    box of its glyphs, estimated as 0.6 of the font size per character, from 0.75 of the size above the
    baseline to 0.2 below it, turned by its rotation."""
    parents = {child: parent for parent in root.iter() for child in parent}
    out = []
    for t in root.iter(f"{{{SVG_NS['svg']}}}text"):
        x, y, size, text = float(t.get("x")), float(t.get("y")), float(t.get("font-size")), t.text or ""
        w = 0.6 * size * len(text)
        a = {"start": 0.0, "middle": -0.5, "end": -1.0}[t.get("text-anchor")]
        corners = np.array([[a * w, -0.75 * size], [(a + 1) * w, -0.75 * size], [a * w, 0.2 * size],
                            [(a + 1) * w, 0.2 * size]])
        turn = re.search(r"rotate\(([-\d.]+)", t.get("transform", ""))
        if turn:  # SVG's rotate() turns clockwise as seen on the sheet (y down)
            th = np.radians(float(turn.group(1)))
            corners = corners @ np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]]).T
        c = corners + (x, y)
        out.append((text, parents[t].get("id", ""), c.min(axis=0), c.max(axis=0)))
    return out


def number_in(text: str) -> float:
    """The (first) number written in a dimension's text: '⌀344' -> 344, 'b = 18.39 (eq. 20)' -> 18.39."""
    match = re.search(r"-?\d+(?:\.\d+)?", text)
    assert match, f"no number in {text!r}"
    return float(match.group())


def exact_view_bounds(solids, towards_eye, right) -> tuple[float, float, float, float]:
    """(Xmin, Ymin, Xmax, Ymax) mm of the solids seen along a view, from OCCT's bounding box of the
    solids turned into the view's frame (X = right, Y = towards_eye x right)."""
    import cadquery as cq
    from OCP.gp import gp_Trsf

    from kernel_helpers import exact_bounds

    e = np.asarray(towards_eye, dtype=float) / np.linalg.norm(towards_eye)
    r = np.asarray(right, dtype=float) / np.linalg.norm(right)
    u = np.cross(e, r)
    rows = np.vstack([r, u, e])
    trsf = gp_Trsf()
    trsf.SetValues(*rows[0], 0.0, *rows[1], 0.0, *rows[2], 0.0)
    lo, hi = np.full(2, np.inf), np.full(2, -np.inf)
    for solid in solids.values():
        x0, y0, _, x1, y1, _ = exact_bounds(solid.moved(cq.Location(trsf)))
        lo = np.minimum(lo, (x0, y0))
        hi = np.maximum(hi, (x1, y1))
    return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])


def make_study(folder, built_runs=("run_01", "run_09"), responses=True):
    """A Box-Behnken study folder of the paper's Table 2 ('doe bbd --table-only'), its responses filled in
    from the paper's Table 3 when ``responses``, and ``built_runs`` built for real (the others not)."""
    import csv

    from typer.testing import CliRunner

    from opener_cad.cli import app
    from opener_cad.doe.batch import build_runs
    from opener_cad.doe.levels import TABLE2
    from opener_cad.doe.results import table3_path

    res = CliRunner().invoke(app, ["doe", "bbd", "--out", str(folder), "--table-only"])
    assert res.exit_code == 0, res.output
    table = folder / "run_table.csv"
    rows = list(csv.DictReader(table.open(newline="")))
    if responses:
        paper = {r["run"]: r for r in csv.DictReader(table3_path().open(newline=""))}
        for r in rows:
            r["Y1_resistance_N"] = paper[r["run"]]["Y1_resistance_N"]
            r["Y2_stability_pct"] = paper[r["run"]]["Y2_stability_pct"]
        with table.open("w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]), lineterminator="\n")
            w.writeheader()
            w.writerows(rows)
    cols = [f.column for f in TABLE2.factors]
    designs = [(r["folder"], TABLE2.design({f.key: float(r[c]) for f, c in zip(TABLE2.factors, cols)}, r["folder"]))
               for r in rows if r["folder"] in built_runs]
    outcomes = build_runs(designs, folder, workers=1)
    assert all(o.status == "built" for o in outcomes), outcomes
    return folder
