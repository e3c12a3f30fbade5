"""The report of a Box-Behnken study folder (``opener-cad doe report``): a page a person reads in a browser.

One thumbnail per run with its levels, its responses and its rule failures; the
ANOVA table, fit statistics and coded equation of every response whose column is
complete; the response surfaces and contour plots; the desirability optimum.
A run whose folder is complete is pictured from its STL files; one not built yet
is built in memory (parts and a plain tessellation, nothing written) so that
every run has its picture. :func:`study_report` returns the files as bytes;
:func:`write_study_report` publishes them as ``STUDY/review/`` through the exporters.
The renderer and the page shell are the design review's (:mod:`opener_cad.review`).
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass
from html import escape
from pathlib import Path
from typing import Sequence

import numpy as np

from ..errors import BuildFolderError

#: The paper's goals, used when the study has its two responses and no goal is given.
PAPER_GOALS = ("Y1_resistance_N=min", "Y2_stability_pct=max")


@dataclass(frozen=True)
class StudyRun:
    run: str
    folder: str
    actual: tuple[float, ...]
    coded: tuple[float, ...]
    responses: dict  # name -> float (nan when empty)
    built: bool
    failed_rules: tuple[str, ...]  # ids of failing rules (built runs)


def read_study(folder: Path):
    """(Levels, Results, [StudyRun]) of a study folder; a :class:`BuildFolderError` says what is missing."""
    from .batch import is_complete
    from .levels import Factor, Levels
    from .results import read_results
    from .study import PLAN_FILE, RUN_TABLE

    folder = Path(folder)
    plan_path, table_path = folder / PLAN_FILE, folder / RUN_TABLE
    if not folder.is_dir() or not plan_path.is_file() or not table_path.is_file():
        raise BuildFolderError(str(folder), f"not a study folder: it needs {PLAN_FILE} and {RUN_TABLE} "
                                            "(made by 'opener-cad doe bbd')")
    try:
        plan = json.loads(plan_path.read_text(encoding="utf-8"))
        factors = tuple(Factor(f["key"], float(f["levels"][0]), float(f["levels"][2]))
                        for f in plan["levels"]["factors"])
    except (OSError, ValueError, KeyError, IndexError, TypeError) as exc:
        raise BuildFolderError(str(plan_path), f"not a study plan ({exc})") from None
    from ..design import Design

    levels = Levels(factors, base=Design().replace(**plan.get("fixed", {})), source=str(plan_path))
    results = read_results(table_path, factors)
    with open(table_path, newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    runs = []
    for i, row in enumerate(rows):
        name = row.get("folder") or f"run_{i + 1:02d}"
        run_dir = folder / name
        built = is_complete(run_dir)
        failed: tuple[str, ...] = ()
        if built:
            try:
                rep = json.loads((run_dir / "report.json").read_text(encoding="utf-8"))
                failed = tuple(r["id"] for r in rep.get("rules", []) if r.get("status") == "fail")
            except (OSError, ValueError, KeyError):
                built = False
        runs.append(StudyRun(results.runs[i], name, tuple(float(x) for x in results.actual[i]),
                             tuple(float(c) for c in results.coded[i]),
                             {k: float(v[i]) for k, v in results.responses.items()}, built, failed))
    return levels, results, runs


def run_meshes(folder: Path, run: StudyRun, levels) -> dict:
    """{part: trimesh mm} of a run: its STL files when built, else its parts tessellated in memory."""
    run_dir = Path(folder) / run.folder
    if run.built:
        from ..dem.folder import load_manifest, part_points
        from ..review.source import mesh_of_corners

        return {name: mesh_of_corners(p) for name, p in part_points(run_dir, load_manifest(run_dir)).items()}
    from ..mesh.occt import tessellate
    from ..parts import build_parts
    from ..tolerances import Tolerances

    design = levels.design(dict(zip(levels.keys, run.actual)), run.folder)
    coarse = Tolerances(mesh_deflection=0.2)  # a thumbnail's pixel is about 1 mm
    return {name: tessellate(solid, coarse) for name, solid in build_parts(design).items()}


def _fit_html(fit) -> str:
    from ..review.html import table
    from .render import de_number, de_p, fit_to_dict

    d = fit_to_dict(fit)
    rows = [[escape(r["source"]), de_number(r["sum_of_squares"]), str(r["df"]), de_number(r["mean_square"]),
             de_number(r["f_value"]), de_p(r["p_value"])] for r in d["anova"]]
    s = d["fit_statistics"]
    stats = [["Std. dev.", de_number(s["std_dev"])], ["Mean", de_number(s["mean"])],
             ["C.V. %", de_number(s["cv_percent"])], ["R²", de_number(s["r2"])],
             ["Adjusted R²", de_number(s["adjusted_r2"])], ["Predicted R²", de_number(s["predicted_r2"])],
             ["Adeq. precision", de_number(s["adequate_precision"])]]
    name = escape(fit.response)
    return (f"<h3>{name}</h3><div class=\"grid\"><div>"
            + table(["source", "sum of squares", "df", "mean square", "F", "p"], rows, numeric=(1, 2, 3, 4, 5),
                    table_id=f"anova-{name}")
            + "</div><div>" + table(["statistic", "value"], stats, numeric=(1,)) + "</div></div>"
            + f"<p>Coded equation: <code>{escape(d['coded_equation'])}</code></p>")


def study_report(folder: Path, goals: Sequence[str] | None = None) -> dict:
    """{file name: bytes} of the study report of ``folder`` ('index.html', the thumbnails and plots).

    ``goals``: 'RESPONSE=min|max' for the optimum (default: the paper's, when its two responses are
    complete)."""
    from ..exporters.png import png_bytes
    from ..parts import PART_COLOURS
    from ..review.html import img, page, table
    from ..review.render import VIEW_BY_NAME, render_views
    from .desirability import optimize, parse_goal
    from .plots import all_figures
    from .rsm import fit_results

    folder = Path(folder)
    levels, results, runs = read_study(folder)
    files: dict[str, bytes] = {}
    body = []

    # --- runs with thumbnails
    cards = []
    meshes = [run_meshes(folder, run, levels) for run in runs]
    # one scale for every thumbnail: the corners of the union of the runs' bounding boxes
    corners = np.array([[m.bounds for m in ms.values()] for ms in meshes]).reshape(-1, 3)
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    box = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    for run, ms in zip(runs, meshes):
        view = render_views(ms, PART_COLOURS, views=(VIEW_BY_NAME["iso"],), width=360, height=270,
                            overlays=False, frame_points=box)[0]
        thumb = f"{run.folder}.png"
        files[thumb] = view.png
        lv = "<br>".join(f"{escape(f.label)} = {a:.4g} {escape(f.unit)} ({c:+g})"
                         for f, a, c in zip(levels.factors, run.actual, run.coded))
        resp = "<br>".join(f"{escape(k)} = " + ("–" if math.isnan(v) else f"{v:.6g}")
                           for k, v in run.responses.items())
        state = ("built" if run.built else "not built yet (pictured from its parts in memory)")
        if run.failed_rules:
            state += f"; <b>{len(run.failed_rules)} rules fail</b>: " + escape(", ".join(run.failed_rules))
        cards.append(f"<figure class=\"run\" data-run=\"{escape(run.run)}\">{img(view.png, 'image/png', run.folder)}"
                     f"<figcaption><b>run {escape(run.run)}</b> (<code>{escape(run.folder)}</code>)<br>{lv}<br>"
                     f"{resp}<br><span class=\"note\">{state}</span></figcaption></figure>")
    body.append(f"<section id=\"runs\"><h2>Runs ({len(runs)})</h2><p class=\"note\">Every thumbnail is drawn "
                "at the same scale, from the front left and above.</p><div class=\"grid\">" + "".join(cards)
                + "</div></section>")

    # --- fits
    complete = [k for k, v in results.responses.items() if not np.isnan(v).any()]
    incomplete = [k for k in results.responses if k not in complete]
    fits = fit_results(results, complete) if complete else []
    sec = ["<section id=\"anova\"><h2>Response-surface analysis (full quadratic, coded factors)</h2>"]
    if not fits:
        sec.append("<p>No response column is complete yet: fill in run_table.csv from the simulations.</p>")
    for fit in fits:
        sec.append(_fit_html(fit))
    if incomplete:
        sec.append("<p class=\"note\">Not fitted (empty cells): " + escape(", ".join(incomplete)) + ".</p>")
    sec.append("</section>")
    body.append("".join(sec))

    # --- optimum (first: the surfaces are drawn through it)
    opt = None
    goal_texts = list(goals or ())
    if not goal_texts and all(g.split("=")[0] in complete for g in PAPER_GOALS):
        goal_texts = list(PAPER_GOALS)
    if fits and goal_texts:
        parsed = [parse_goal(g, fits) for g in goal_texts]
        used = [f for f in fits if f.response in {g.response for g in parsed}]
        opt = optimize(used, parsed, design_points=results.coded)

    # --- surfaces
    if fits:
        k = len(levels.factors)
        hold = np.array(opt.best.coded) if opt is not None else np.zeros(k)
        figs = []
        for name, fig in all_figures(fits, hold, hold if opt is not None else None, results.coded):
            files[name] = png_bytes(fig, dpi=80)
            figs.append(f"<figure>{img(files[name], 'image/png', name)}"
                        f"<figcaption>{escape(name)}</figcaption></figure>")
        held = "the optimum" if opt is not None else "their centre"
        body.append(f"<section id=\"surfaces\"><h2>Response surfaces</h2><p class=\"note\">The factors not "
                    f"plotted are held at {held}.</p><div class=\"grid\">" + "".join(figs) + "</div></section>")

    if opt is not None:
        best = opt.best
        rows = [[escape(f.label), f"{a:.4g} {escape(f.unit)}", f"{c:+.3f}"]
                for f, a, c in zip(opt.factors, best.actual, best.coded)]
        preds = [[escape(g.response), escape(g.kind), f"{best.predictions[g.response]:.6g}",
                  f"{best.desirabilities[g.response]:.3f}"] for g in opt.goals]
        region = ""
        if opt.region is not None:
            region = ("<p>D = 1 over a region; the point deepest inside it is shown. Bounds: "
                      + escape(", ".join(f"{f.label} {opt.region.bounds[f.key][0]:.4g}–"
                                         f"{opt.region.bounds[f.key][1]:.4g} {f.unit}" for f in opt.factors))
                      + ".</p>")
        body.append("<section id=\"optimum\"><h2>Optimum (desirability)</h2>"
                    f"<p>Goals: {escape(', '.join(goal_texts))}; overall desirability D = {best.desirability:.3f}.</p>"
                    + table(["factor", "value", "coded"], rows, numeric=(1, 2), table_id="optimum-table")
                    + table(["response", "goal", "prediction", "desirability"], preds, numeric=(2, 3))
                    + region + "</section>")
    elif fits:
        body.append("<section id=\"optimum\"><h2>Optimum</h2><p>No goals: give --goal RESPONSE=min|max.</p></section>")

    header = [f"Box-Behnken study in {escape(str(folder))}: {len(runs)} runs, factors "
              + escape(", ".join(f.describe() for f in levels.factors)),
              f"{sum(r.built for r in runs)} of {len(runs)} runs built"]
    html = page(f"Study report: {folder.name}", header, "\n".join(body))
    return {"index.html": html.encode("utf-8")} | files


def write_study_report(folder: Path, goals: Sequence[str] | None = None, force: bool = False
                       ) -> tuple[Path, dict]:
    """Write ``folder/review/`` with the study report; returns (the review folder, its files).

    A folder that is no study is refused before anything else, an existing ``review/``
    unless ``force``; nothing appears unless every file was written."""
    from ..exporters.atomic import check_writable_target, write_folder
    from ..pipeline import REVIEW_DIR

    folder = Path(folder)
    read_study(folder)  # refuse a folder that is no study before anything else
    target = folder / REVIEW_DIR
    check_writable_target(target, force)
    files = study_report(folder, goals)
    write_folder(target, files, force=force)
    return target, files
