"""One design's review, in memory: every file of ``review/`` as bytes (nothing is written here; the
exporters encode the figures, :func:`opener_cad.pipeline.write_outputs` writes the files)."""

from __future__ import annotations

import json
from dataclasses import dataclass, field

from ..exporters.pdf import pdf_bytes
from ..exporters.png import png_bytes
from .source import ReviewSource

INDEX = "index.html"


@dataclass
class Review:
    files: dict  # name -> bytes, in the order they are listed
    views: list = field(default_factory=list)  # opener_cad.review.render.RenderedView
    section: object = None  # opener_cad.review.section.SectionView
    drawing: object = None  # opener_cad.review.drawing.Drawing


def make_review(source: ReviewSource, width: int = 1200, height: int = 900) -> Review:
    """Renders, section, drawing (SVG and PDF), glTF and the HTML page of ``source``."""
    from ..parts import PART_COLOURS
    from .drawing import build_drawing, scale_text
    from .gltf import glb_bytes
    from .html import design_page
    from .render import render_views
    from .section import binding_clearance, section_view
    from .sheet import sheet_figure, svg_text

    d = source.design
    views = render_views(source.meshes, PART_COLOURS, width=width, height=height)
    verdict = binding_clearance(source.rules)
    section = section_view(source.solids, PART_COLOURS, d, verdict)
    section_png = png_bytes(section.figure)
    created = str(source.report.get("created", ""))
    meta = {"design": d.name, "date": created[:10], "version": str(source.report.get("tool", {}).get("version", ""))}
    drawing = build_drawing(source.solids, source.layout, meta)
    svg = svg_text(drawing.sheet).encode("utf-8")
    pdf = pdf_bytes(sheet_figure(drawing.sheet),
                    {"Title": drawing.sheet.title, "Creator": f"opener-cad {meta['version']}"})
    glb = glb_bytes(source.meshes, PART_COLOURS, name=d.name)

    files = {v.name + ".png": v.png for v in views}
    files["section.png"] = section_png
    files["section.json"] = (json.dumps(section.annotation, indent=2, ensure_ascii=False) + "\n").encode("utf-8")
    files["views.json"] = (json.dumps({v.name: v.to_dict() for v in views}, indent=2) + "\n").encode("utf-8")
    files["drawing.svg"] = svg
    files["drawing.pdf"] = pdf
    files["opener.glb"] = glb
    files["furrow.png"] = source.furrow_png

    captions = {v.name: f"{v.title}; scale bar {v.scale_bar_mm:g} mm" for v in views}
    if verdict is None:
        note = "Section through the seed baffle's outlet; no rule verdicts in this build."
    else:
        note = (f"Section at the seed baffle's tightest point: {section.annotation['label']}, rule "
                f"{verdict['id']}, measured by the checker between {_pt(verdict['points_mm'][0])} and "
                f"{_pt(verdict['points_mm'][1])} mm. Cut faces exact (OCCT).")
    info = (f"Sheet {drawing.sheet.name} at {scale_text(drawing.scale)}; first-angle projection; exact hidden-line "
            f"removal on the B-rep (OCCT HLRBRep), hidden edges dashed. Also as drawing.pdf and drawing.svg.")
    images = {v.name: v.png for v in views} | {"section": section_png, "furrow": source.furrow_png}
    links = {"drawing (PDF)": "drawing.pdf", "drawing (SVG)": "drawing.svg", "3-D model (glTF)": "opener.glb",
             "section record": "section.json", "report.json": "../report.json", "report.md": "../report.md",
             "STEP assembly": "../opener.step"}
    page = design_page(source, images, captions, note, svg, info, links)
    files = {INDEX: page.encode("utf-8")} | files
    return Review(files, views, section, drawing)


def _pt(p) -> str:
    return "(" + ", ".join(f"{c:.2f}" for c in p) + ")"
