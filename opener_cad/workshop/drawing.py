"""One part on one sheet: views in first-angle arrangement, section hatching, a title block (pure).

The views are the review's exact hidden-line projections (:func:`opener_cad.review.hlr.project`)
placed by :func:`place_views`: a grid of cells where the views of one row share their
heights and the views of one column their widths, as ISO 5456-2's first-angle projection
places them (the view from the left on the right, the view from above below), each with
room around it for its dimensions; a detail view (its own scale, a window of another view)
sits in a cell of its own. The sheet and the scale are the first of :data:`CANDIDATES` on
which every view, its room and the title block fit. Dimensions are drawn by the review's
:class:`~opener_cad.review.drawing.Dimensioner`, whose texts carry ``data-quantity``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..review.drawing import BORDER, BORDER_LEFT, SCALES, PlacedView, scale_text
from ..review.sheet import SHEETS, Sheet, clip_polyline

#: The sheets a workshop prints a part on, smaller first, and the scales (ISO 5455) largest first.
PART_SHEETS = ("A3", "A2")
CANDIDATES = [(s, k) for k in SCALES for s in PART_SHEETS] + [("A1", 0.05), ("A0", 0.05)]
#: ISO 5455 enlargement scales for a detail view, largest first.
DETAIL_SCALES = (10.0, 5.0, 2.0, 1.0)
DETAIL_SIZE_MM = 90.0  # the most a detail view may take on the sheet
TITLE_W, TITLE_H = 180.0, 58.0  # ISO 7200
NOTES_H = 30.0  # above the title block: the notes and tables of the sheet
MARGIN = 4.0  # between the frame and the first cells
HATCH_MM = 2.5  # spacing of the section hatching (ISO 128-50: 45 deg, thin lines)


@dataclass
class ViewSpec:
    """A view to place: its projection, its cell (row, column), the room (left, top, right, bottom) sheet mm
    its dimensions take, and for a detail a window (view mm) and its own scale."""

    name: str
    projection: object  # opener_cad.review.hlr.Projection
    cell: tuple[int, int]
    room: tuple[float, float, float, float] = (12.0, 12.0, 12.0, 12.0)
    window: tuple | None = None
    detail: bool = False
    label: str = ""
    label_above: float = 9.0  # sheet mm from the view's top to the label's baseline

    def extents(self):
        return self.window if self.window else self.projection.extents()


def detail_scale(window) -> float:
    size = max(window[2] - window[0], window[3] - window[1])
    return next((s for s in DETAIL_SCALES if size * s <= DETAIL_SIZE_MM), DETAIL_SCALES[-1])


def _layout(specs: list[ViewSpec], sheet: str, k: float):
    """{name: (ox, oy, scale)} of every view, or None when they (and the title block) do not fit."""
    W, H = SHEETS[sheet]
    scale = {v.name: (detail_scale(v.window) if v.detail else k) for v in specs}
    rows = sorted({v.cell[0] for v in specs})
    cols = sorted({v.cell[1] for v in specs})
    x0s, x1s, y0s, y1s = {}, {}, {}, {}
    for v in specs:  # the aligned views of a column share X, of a row share Y
        ex = v.extents()
        key_c, key_r = (v.cell[1], v.detail and v.name), (v.cell[0], v.detail and v.name)
        x0s[key_c] = min(x0s.get(key_c, np.inf), ex[0])
        x1s[key_c] = max(x1s.get(key_c, -np.inf), ex[2])
        y0s[key_r] = min(y0s.get(key_r, np.inf), ex[1])
        y1s[key_r] = max(y1s.get(key_r, -np.inf), ex[3])
    width = {c: max((v.room[0] + (x1s[(c, v.detail and v.name)] - x0s[(c, v.detail and v.name)]) * scale[v.name]
                     + v.room[2]) for v in specs if v.cell[1] == c) for c in cols}
    height = {r: max((v.room[1] + (y1s[(r, v.detail and v.name)] - y0s[(r, v.detail and v.name)]) * scale[v.name]
                      + v.room[3]) for v in specs if v.cell[0] == r) for r in rows}
    col_x, x = {}, BORDER_LEFT + MARGIN
    for c in cols:
        col_x[c], x = x, x + width[c]
    row_y, y = {}, BORDER + MARGIN
    for r in rows:
        row_y[r], y = y, y + height[r]
    if x > W - BORDER or y > H - BORDER:
        return None
    title = (W - BORDER - TITLE_W, H - BORDER - TITLE_H - NOTES_H)
    out = {}
    for v in specs:
        c, r, s = v.cell[1], v.cell[0], scale[v.name]
        kc, kr = (c, v.detail and v.name), (r, v.detail and v.name)
        ox = col_x[c] + v.room[0] - x0s[kc] * s
        oy = row_y[r] + v.room[1] + y1s[kr] * s
        right = col_x[c] + v.room[0] + (x1s[kc] - x0s[kc]) * s + v.room[2]
        bottom = row_y[r] + v.room[1] + (y1s[kr] - y0s[kr]) * s + v.room[3]
        if right > title[0] and bottom > title[1]:  # runs into the title block
            return None
        out[v.name] = (ox, oy, s)
    return out


def place_views(specs: list[ViewSpec]) -> tuple[str, float, dict[str, PlacedView]]:
    """(sheet, scale, {name: PlacedView}) on the first candidate that holds every view."""
    for sheet, k in CANDIDATES:
        placed = _layout(specs, sheet, k)
        if placed is not None:
            return sheet, k, {v.name: PlacedView(v.projection, placed[v.name][2], placed[v.name][0],
                                                 placed[v.name][1], v.window) for v in specs}
    raise ValueError("the part does not fit on an A0 sheet at 1:20")


def draw_views(sheet: Sheet, views: dict[str, PlacedView], specs: list[ViewSpec]) -> None:
    """Every view's hidden (dashed) and visible lines, a detail clipped to its window, and the labels."""
    for spec in specs:
        pv = views[spec.name]
        group = f"view-{spec.name}"
        v = pv.view
        sheet.groups[group] = {"class": "view", "data-view": spec.name, "data-title": v.title,
                               "data-scale": scale_text(pv.scale)}
        for style, lines in (("hidden", pv.projection.hidden), ("visible", pv.projection.visible)):
            for line in lines:
                for piece in (clip_polyline(line, pv.window) if pv.window else [line]):
                    sheet.line(pv.to_sheet(piece), style, group)
        if spec.label:
            left, top, right, _ = pv.box()
            sheet.text((left + right) / 2, top - spec.label_above, spec.label, size=5.0, group=f"label-{spec.name}",
                       bold=True)


def hatch(sheet: Sheet, loops: list[np.ndarray], group: str, spacing: float = HATCH_MM) -> None:
    """45-degree hatching (thin lines) of the region the closed ``loops`` (sheet mm) bound, even-odd."""
    edges = [(p[i], p[(i + 1) % len(p)]) for p in loops for i in range(len(p))]
    d = np.array([1.0, -1.0]) / np.sqrt(2)  # along the hatch (45 deg on the sheet, y down)
    n = np.array([d[1], -d[0]])
    pts = np.vstack(loops)
    lo, hi = (pts @ n).min(), (pts @ n).max()
    for c in np.arange(lo + spacing / 2, hi, spacing):
        hits = []
        for a, b in edges:
            fa, fb = a @ n - c, b @ n - c
            if (fa < 0) != (fb < 0):
                p = a + (b - a) * (fa / (fa - fb))
                hits.append(p @ d)
        hits.sort()
        base = n * c
        for s0, s1 in zip(hits[0::2], hits[1::2]):
            sheet.line([base + d * s0, base + d * s1], "thin", group)


@dataclass(frozen=True)
class TitleField:
    label: str
    value: str
    key: str
    width: float  # mm of the block's 180
    size: float = 3.0


def title_block(sheet: Sheet, heading: str, rows: list[list[TitleField]]) -> None:
    """The frame (ISO 5457) and the title block (ISO 7200) at the bottom right: the heading, then rows of
    labelled fields; each value carries ``data-field`` = its key."""
    W, H = sheet.width, sheet.height
    sheet.line([(BORDER_LEFT, BORDER), (W - BORDER, BORDER), (W - BORDER, H - BORDER), (BORDER_LEFT, H - BORDER),
                (BORDER_LEFT, BORDER)], "border", "frame")
    x0, y0, x1 = W - BORDER - TITLE_W, H - BORDER - TITLE_H, W - BORDER
    g = "title-block"
    sheet.groups[g] = {"class": "title-block"}
    sheet.line([(x0, H - BORDER), (x0, y0), (x1, y0)], "border", g)
    sheet.text(x0 + 2, y0 + 8.0, heading, size=5.0, anchor="start", group=g, bold=True, cls="field",
               data={"field": "part"})
    sheet.text(x1 - 2, y0 + 8.0, "opener-cad", size=3.0, anchor="end", group=g)
    y = y0 + 11.0
    row_h = (TITLE_H - 11.0) / len(rows)
    for row in rows:
        sheet.line([(x0, y), (x1, y)], "frame", g)
        x = x0
        for f in row:
            if x > x0:
                sheet.line([(x, y), (x, y + row_h)], "frame", g)
            sheet.text(x + 1.5, y + 3.0, f.label, size=1.8, anchor="start", group=g, colour="#444444")
            sheet.text(x + 1.5, y + row_h - 2.2, f.value, size=f.size, anchor="start", group=g, cls="field",
                       data={"field": f.key})
            x += f.width
        y += row_h


def notes(sheet: Sheet, lines: list[tuple[str, str | None, float | None]]) -> list[dict]:
    """Lines of text above the title block; a line with a quantity key carries ``data-quantity`` (its value is
    recorded like a dimension's). Returns the records."""
    x = sheet.width - BORDER - TITLE_W
    y = sheet.height - BORDER - TITLE_H - NOTES_H + 4.0
    records = []
    for i, (text, quantity, value) in enumerate(lines):
        data = {"quantity": quantity} if quantity else {}
        sheet.text(x, y + i * 4.2, text, size=2.8, anchor="start", group="notes", cls="dim" if quantity else "",
                   data=data)
        if quantity:
            records.append({"quantity": quantity, "value": float(value), "text": text, "view": "notes"})
    return records


@dataclass
class PartDrawing:
    key: str  # the file stem: '<key>.svg'
    title: str
    sheet: Sheet
    scale: float
    dimensions: list = field(default_factory=list)  # the Dimensioner's records


def kg(v: float) -> str:
    return f"{v:.3f} kg"

