"""A drawing sheet as a list of primitives, and its two renderings: SVG text and a one-page PDF.

Sheet coordinates are millimetres from the sheet's top-left corner, y downwards
(as in SVG). Line styles follow ISO 128 (a thick continuous line for visible
edges, thin dashed for hidden ones, thin for dimensions and thin chain lines
for references); text is real text (SVG ``<text>``, PDF text), never outlines.
Pure: :func:`svg_text` returns a string, :func:`sheet_figure` a matplotlib figure (its PDF is
:func:`opener_cad.exporters.pdf.pdf_bytes`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Sequence
from xml.sax.saxutils import escape, quoteattr

import numpy as np

#: ISO 216 A sheets, landscape (width, height) mm.
SHEETS = {"A4": (297.0, 210.0), "A3": (420.0, 297.0), "A2": (594.0, 420.0), "A1": (841.0, 594.0),
          "A0": (1189.0, 841.0)}

#: Line styles: stroke width (mm) and dash pattern (mm; None: continuous). ISO 128-2 widths 0.5/0.25.
STYLES = {
    "visible": (0.5, None),
    "hidden": (0.25, (3.0, 1.5)),
    "dim": (0.18, None),
    "thin": (0.25, None),
    "chain": (0.25, (8.0, 1.5, 1.0, 1.5)),
    "border": (0.7, None),
    "frame": (0.35, None),
}
FONT = "DejaVu Sans, Liberation Sans, Arial, Helvetica, sans-serif"


@dataclass(frozen=True)
class Line:
    points: np.ndarray  # (n, 2) sheet mm
    style: str = "visible"
    group: str = ""
    colour: str = "#000000"


@dataclass(frozen=True)
class Fill:
    points: np.ndarray  # (n, 2) closed polygon, sheet mm
    group: str = ""
    colour: str = "#000000"


@dataclass(frozen=True)
class Text:
    x: float
    y: float  # baseline
    text: str
    size: float = 3.5  # mm (cap height about 0.7 of this)
    anchor: str = "middle"  # start | middle | end
    angle: float = 0.0  # degrees, counter-clockwise as seen on the sheet
    group: str = ""
    cls: str = ""
    data: Mapping[str, str] = field(default_factory=dict)  # data-* attributes (SVG only)
    bold: bool = False
    colour: str = "#000000"


@dataclass
class Sheet:
    name: str
    width: float
    height: float
    items: list = field(default_factory=list)
    groups: dict = field(default_factory=dict)  # group id -> {attribute: value} (SVG)
    title: str = ""

    def line(self, points, style="visible", group="", colour="#000000") -> None:
        pts = np.asarray(points, dtype=float)
        if len(pts) >= 2:
            self.items.append(Line(pts, style, group, colour))

    def fill(self, points, group="", colour="#000000") -> None:
        self.items.append(Fill(np.asarray(points, dtype=float), group, colour))

    def text(self, x, y, text, **kw) -> None:
        self.items.append(Text(float(x), float(y), str(text), **kw))


def _fmt(v: float) -> str:
    return f"{v:.3f}".rstrip("0").rstrip(".") if abs(v) >= 5e-4 else "0"


def _path(points: np.ndarray, closed: bool = False) -> str:
    head = f"M{_fmt(points[0, 0])} {_fmt(points[0, 1])}"
    body = "".join(f" L{_fmt(x)} {_fmt(y)}" for x, y in points[1:])
    return head + body + (" Z" if closed else "")


def svg_text(sheet: Sheet) -> str:
    """The sheet as a standalone SVG document, sized in millimetres."""
    css = ["text { font-family: " + FONT + "; }"]
    for name, (width, dash) in STYLES.items():
        rule = f"fill: none; stroke-width: {width}; stroke-linecap: round; stroke-linejoin: round;"
        if dash:
            rule += f" stroke-dasharray: {' '.join(_fmt(d) for d in dash)};"
        css.append(f"path.{name} {{ {rule} }}")
    out = ['<?xml version="1.0" encoding="UTF-8"?>',
           f'<svg xmlns="http://www.w3.org/2000/svg" width="{_fmt(sheet.width)}mm" height="{_fmt(sheet.height)}mm" '
           f'viewBox="0 0 {_fmt(sheet.width)} {_fmt(sheet.height)}" data-sheet="{sheet.name}">',
           f"<title>{escape(sheet.title)}</title>",
           "<style>" + " ".join(css) + "</style>",
           f'<rect x="0" y="0" width="{_fmt(sheet.width)}" height="{_fmt(sheet.height)}" fill="#ffffff"/>']
    order = [""] + [g for g in sheet.groups]
    by_group: dict[str, list] = {g: [] for g in order}
    for item in sheet.items:
        by_group.setdefault(item.group, []).append(item)
    for group in by_group:
        items = by_group[group]
        if group:
            attrs = "".join(f" {k}={quoteattr(str(v))}" for k, v in sheet.groups.get(group, {}).items())
            out.append(f'<g id={quoteattr(group)}{attrs}>')
        for item in items:
            if isinstance(item, Line):
                out.append(f'<path class="{item.style}" stroke="{item.colour}" d="{_path(item.points)}"/>')
            elif isinstance(item, Fill):
                out.append(f'<path fill="{item.colour}" stroke="none" d="{_path(item.points, True)}"/>')
            else:
                data = "".join(f" data-{k}={quoteattr(str(v))}" for k, v in item.data.items())
                cls = f' class="{item.cls}"' if item.cls else ""
                rot = f' transform="rotate({_fmt(-item.angle)} {_fmt(item.x)} {_fmt(item.y)})"' if item.angle else ""
                weight = ' font-weight="bold"' if item.bold else ""
                out.append(f'<text x="{_fmt(item.x)}" y="{_fmt(item.y)}" font-size="{_fmt(item.size)}" '
                           f'text-anchor="{item.anchor}" fill="{item.colour}"{weight}{cls}{rot}{data}>'
                           f"{escape(item.text)}</text>")
        if group:
            out.append("</g>")
    out.append("</svg>")
    return "\n".join(out) + "\n"


def sheet_figure(sheet: Sheet):
    """The sheet as a matplotlib figure of the sheet's size (for its one-page PDF, text as text)."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.collections import LineCollection, PolyCollection
    from matplotlib.figure import Figure

    pt = 72.0 / 25.4  # points per mm
    with matplotlib.rc_context({"lines.scale_dashes": False, "font.family": "DejaVu Sans"}):
        fig = Figure(figsize=(sheet.width / 25.4, sheet.height / 25.4))
        ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
        ax.set_xlim(0.0, sheet.width)
        ax.set_ylim(sheet.height, 0.0)
        ax.set_axis_off()
        # one collection per line style and colour: a few PDF paths instead of one per edge
        lines: dict[tuple[str, str], list] = {}
        fills: dict[str, list] = {}
        for item in sheet.items:
            if isinstance(item, Line):
                lines.setdefault((item.style, item.colour), []).append(item.points)
            elif isinstance(item, Fill):
                fills.setdefault(item.colour, []).append(item.points)
            else:
                ha = {"start": "left", "middle": "center", "end": "right"}[item.anchor]
                ax.text(item.x, item.y, item.text, fontsize=item.size * pt, ha=ha, va="baseline",
                        rotation=item.angle, rotation_mode="anchor", color=item.colour,
                        fontweight="bold" if item.bold else "normal")
        for (style, colour), segments in lines.items():
            width, dash = STYLES[style]
            ax.add_collection(LineCollection(segments, colors=colour, linewidths=width * pt,
                                             linestyles=(0.0, [d * pt for d in dash]) if dash else "solid",
                                             capstyle="round", joinstyle="round"))
        for colour, polygons in fills.items():
            ax.add_collection(PolyCollection(polygons, facecolors=colour, edgecolors="none", linewidths=0))
    return fig


def clip_polyline(points: np.ndarray, box: Sequence[float]) -> list[np.ndarray]:
    """The parts of a polyline (n, 2) inside ``box`` = (xmin, ymin, xmax, ymax) (Liang-Barsky per segment)."""
    x0, y0, x1, y1 = box
    pieces, current = [], []
    for a, b in zip(points[:-1], points[1:]):
        d = b - a
        t0, t1 = 0.0, 1.0
        keep = True
        for p, q in ((-d[0], a[0] - x0), (d[0], x1 - a[0]), (-d[1], a[1] - y0), (d[1], y1 - a[1])):
            if p == 0:
                if q < 0:
                    keep = False
                    break
                continue
            r = q / p
            if p < 0:
                t0 = max(t0, r)
            else:
                t1 = min(t1, r)
            if t0 > t1:
                keep = False
                break
        if not keep:
            if len(current) >= 2:
                pieces.append(np.array(current))
            current = []
            continue
        s, e = a + t0 * d, a + t1 * d
        if current and np.allclose(current[-1], s):
            current.append(e)
        else:
            if len(current) >= 2:
                pieces.append(np.array(current))
            current = [s, e]
        if t1 < 1.0:
            pieces.append(np.array(current))
            current = []
    if len(current) >= 2:
        pieces.append(np.array(current))
    return pieces
