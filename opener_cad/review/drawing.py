"""The dimensioned drawing of the opener: three orthographic views, a partial auxiliary view, a title block.

The views are OCCT's exact hidden-line projections of the placed solids
(:mod:`opener_cad.review.hlr`), in first-angle projection (ISO 5456-2): the
front view (looking against the travel) at the top left, the view from its left
(the opener's right side, looking along +y) to its right at the same heights,
the top view below the front view at the same y. Standing where the projection
puts them they carry no labels. View A looks along the hinge line through m,
where both inner faces are seen edge-on, so that the disk angle phi is drawn in
true size; it stands in the first free place (below the side view, else right of
it), labelled, at the next larger ISO 5455 scale than the sheet's.

The dimensions are the ones that define the opener: D, phi, beta, the
convergence point m with its heights above the furrow bottom and the soil
surface, eq. 20's b, the working depth h, the seed baffle's thickness and outlet
height, and the bolt pattern. Each dimension's text carries ``data-quantity`` in
the SVG so that a reader (or a test) can find it; its words are the value.

The sheet and scale are the first of :data:`CANDIDATES` on which the views, the
room their dimensions take, View A and the title block all fit: the largest ISO
5455 scale at which the drawing fits A3 or A2, the smaller sheet first (the
default design: A2 at 1:2); A1 or A0 at 1:20 only beyond that. Pure: a
:class:`Drawing` holds the sheet; SVG and PDF are :mod:`opener_cad.review.sheet`'s
renderings of it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from .hlr import Projection, project
from .sheet import SHEETS, Sheet, clip_polyline
from .views import FRONT, SIDE, TOP, ViewDirection

PRINCIPAL_VIEWS = (FRONT, SIDE, TOP)

#: ISO 5455 reduction scales, largest first, and the sheets a workshop prints (ISO 216, landscape).
SCALES = (1.0, 0.5, 0.2, 0.1, 0.05)
WORKSHOP_SHEETS = ("A3", "A2")
#: (sheet, scale) in order of preference: the largest scale at which the drawing fits A3 or A2 (the
#: smaller sheet first); A1 and A0 only when nothing fits A2 at 1:20.
CANDIDATES = [(s, k) for k in SCALES for s in WORKSHOP_SHEETS] + [("A1", 0.05), ("A0", 0.05)]

BORDER_LEFT, BORDER = 20.0, 10.0  # ISO 5457: a wider margin on the left for filing
TITLE_W, TITLE_H = 180.0, 58.0  # ISO 7200: at most 180 mm wide
DIM_TEXT = 3.5  # mm, ISO 3098
ARROW_L, ARROW_W = 3.0, 1.0
# Room around the principal views for their dimensions (sheet mm). The views stand in ISO 5456-2's
# first-angle arrangement and so carry no labels; what lies outside them: left of the front and top
# views the depth h and the bolt holes' leader, between front and side view the seed outlet's
# height, right of the side view the heights of m, below the front view eq. 20's b, right of the
# top view the bolt spacing along the travel.
LEFT_ROOM, MID_ROOM, RIGHT_ROOM, TOP_ROOM, ROW_ROOM, BOTTOM_ROOM = 34.0, 40.0, 44.0, 6.0, 12.0, 4.0
TOP_RIGHT_ROOM = 24.0  # right of the top view: the bolt spacing along the travel
AUX_HALF_MM = 45.0  # half-size of View A's window about m (model mm)
AUX_LABEL_ROOM, AUX_SIDE_ROOM, GAP = 16.0, 28.0, 6.0  # View A's label above it, the φ text beside it


def fmt_length(v: float) -> str:
    """A length for a dimension: at most two decimals, no trailing zeros ('344', '82.28')."""
    text = f"{v:.2f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def fmt_angle(v: float) -> str:
    return fmt_length(v) + "°"


def scale_text(k: float) -> str:
    return f"1:{fmt_length(1 / k)}" if k <= 1 else f"{fmt_length(k)}:1"


@dataclass
class PlacedView:
    """A view on the sheet: sheet = (ox + X k, oy - Y k) for view coordinates (X, Y) mm."""

    projection: Projection
    scale: float
    ox: float
    oy: float
    window: tuple | None = None  # (Xmin, Ymin, Xmax, Ymax) view mm for a partial view

    @property
    def view(self) -> ViewDirection:
        return self.projection.view

    def sheet_xy(self, points) -> np.ndarray:
        """Sheet mm (n, 2) of frame points (n, 3)."""
        xy = self.view.to_2d(points)
        return self.to_sheet(xy)

    def to_sheet(self, xy) -> np.ndarray:
        xy = np.atleast_2d(np.asarray(xy, dtype=float))
        return np.column_stack([self.ox + xy[:, 0] * self.scale, self.oy - xy[:, 1] * self.scale])

    def box(self) -> tuple[float, float, float, float]:
        """(left, top, right, bottom) sheet mm of the view's lines."""
        x0, y0, x1, y1 = self.window if self.window else self.projection.extents()
        (left, bottom), (right, top) = self.to_sheet([(x0, y0), (x1, y1)])
        return left, top, right, bottom


@dataclass
class Drawing:
    sheet: Sheet
    scale: float
    views: dict  # name -> PlacedView
    dimensions: list = field(default_factory=list)  # {"quantity", "value", "text", "view"}


# ----------------------------------------------------------------------------- dimension primitives


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def _readable(direction: np.ndarray) -> np.ndarray:
    """The direction (sheet, y down) along which text reads left-to-right or bottom-to-top."""
    d = _unit(direction)
    if d[0] < -1e-9 or (abs(d[0]) <= 1e-9 and d[1] > 0):
        d = -d
    return d


def _angle_deg(direction: np.ndarray) -> float:
    """Counter-clockwise angle on the sheet of a sheet direction (y down)."""
    return float(np.degrees(np.arctan2(-direction[1], direction[0])))


def _arrow(sheet: Sheet, tip, towards, group: str, colour: str = "#000000") -> None:
    """A filled arrowhead with its tip at ``tip``, pointing along ``towards`` (sheet direction)."""
    d = _unit(towards)
    n = np.array([-d[1], d[0]])
    base = np.asarray(tip) - d * ARROW_L
    sheet.fill([tip, base + n * ARROW_W / 2, base - n * ARROW_W / 2], group=group, colour=colour)


class Dimensioner:
    """Draws dimensions on a sheet and records what each one says."""

    def __init__(self, sheet: Sheet):
        self.sheet = sheet
        self.records: list[dict] = []

    def _text(self, pos, text, angle, quantity, value, group, anchor="middle"):
        self.sheet.text(pos[0], pos[1], text, size=DIM_TEXT, anchor=anchor, angle=angle, group=group, cls="dim",
                        data={"quantity": quantity})
        self.records.append({"quantity": quantity, "value": float(value), "text": text, "view": group})

    def linear(self, p1, p2, vertical: bool, at: float, text: str, quantity: str, value: float, group: str,
               text_side: str = "middle") -> None:
        """The horizontal (or ``vertical``) distance of p1 and p2 (sheet), its dimension line on
        y = ``at`` (x = ``at``); extension lines from the points; the text above the line (left of a
        vertical one), or beside it (``text_side`` 'before' or 'after') when the dimension is short."""
        p1, p2 = np.asarray(p1, float), np.asarray(p2, float)
        d = np.array([0.0, -1.0]) if vertical else np.array([1.0, 0.0])  # reading direction
        n = np.array([d[1], -d[0]])  # 'above' the text
        if vertical:
            a, b = np.array([at, p1[1]]), np.array([at, p2[1]])
        else:
            a, b = np.array([p1[0], at]), np.array([p2[0], at])
        for p, f in ((p1, a), (p2, b)):
            gap = f - p
            length = np.linalg.norm(gap)
            if length > 1.0:
                u = gap / length
                self.sheet.line([p + u * 1.0, f + u * 2.0], "dim", group)
        span = b - a
        length = float(np.linalg.norm(span))
        width = 0.62 * DIM_TEXT * len(text)
        inside = length > 2 * ARROW_L + 2 and (text_side == "middle" and length > width + 2)
        u = span / length if length > 1e-9 else d
        if length > 2 * ARROW_L + 1:
            self.sheet.line([a, b], "dim", group)
            _arrow(self.sheet, a, -u, group)
            _arrow(self.sheet, b, u, group)
        else:  # arrows outside, pointing in
            self.sheet.line([a - u * (ARROW_L + 4), b + u * (ARROW_L + 4)], "dim", group)
            _arrow(self.sheet, a, u, group)
            _arrow(self.sheet, b, -u, group)
        angle = _angle_deg(d)
        if inside:
            pos = (a + b) / 2 + n * 1.2
            self._text(pos, text, angle, quantity, value, group)
        else:
            # beside the line, past the end named by text_side
            first, last = (a, b) if (b - a) @ d >= 0 else (b, a)
            if text_side == "before":
                pos = first - d * (ARROW_L + 5) + n * 1.2
                self._text(pos, text, angle, quantity, value, group, anchor="end")
            else:
                pos = last + d * (ARROW_L + 5) + n * 1.2
                self._text(pos, text, angle, quantity, value, group, anchor="start")

    def diameter(self, a, b, text: str, quantity: str, value: float, group: str, at: float = 0.72) -> None:
        """A diameter from rim point a to rim point b (sheet), text along it at fraction ``at``."""
        a, b = np.asarray(a, float), np.asarray(b, float)
        self.sheet.line([a, b], "dim", group)
        u = _unit(b - a)
        _arrow(self.sheet, a, -u, group)
        _arrow(self.sheet, b, u, group)
        d = _readable(u)
        n = np.array([d[1], -d[0]])
        pos = a + (b - a) * at + n * 1.2
        self._text(pos, text, _angle_deg(d), quantity, value, group)

    def angle(self, arc: np.ndarray, text: str, quantity: str, value: float, group: str, text_at=None,
              anchor: str = "start") -> None:
        """An angle drawn as ``arc`` (sheet points from one leg to the other), arrows at both ends."""
        self.sheet.line(arc, "dim", group)
        _arrow(self.sheet, arc[0], arc[0] - arc[min(2, len(arc) - 1)], group)
        _arrow(self.sheet, arc[-1], arc[-1] - arc[max(-3, -len(arc))], group)
        mid = arc[len(arc) // 2] if text_at is None else np.asarray(text_at, float)
        self._text(mid, text, 0.0, quantity, value, group, anchor=anchor)

    def leader(self, target, text_pos, text: str, quantity: str, value: float, group: str) -> None:
        target, text_pos = np.asarray(target, float), np.asarray(text_pos, float)
        shoulder = text_pos + np.array([4.0 if text_pos[0] >= target[0] else -4.0, 0.0])
        self.sheet.line([target, text_pos, shoulder], "dim", group)
        _arrow(self.sheet, target, target - text_pos, group)
        anchor = "start" if text_pos[0] >= target[0] else "end"
        self._text(shoulder + np.array([1.0 if anchor == "start" else -1.0, -0.8]), text, 0.0, quantity, value,
                   group, anchor=anchor)


def _arc3d(centre, e1, e2, radius, n=48) -> np.ndarray:
    """Points (n, 3) of the arc about ``centre`` from direction e1 to direction e2 (in their plane)."""
    e1 = _unit(e1)
    e2p = _unit(e2 - (e2 @ e1) * e1)
    total = np.arccos(np.clip(_unit(e2) @ e1, -1, 1))
    t = np.linspace(0.0, total, n)
    return np.asarray(centre) + radius * (np.outer(np.cos(t), e1) + np.outer(np.sin(t), e2p))


# ----------------------------------------------------------------------------- layout


def _sizes(projections: Mapping[str, Projection], k: float) -> dict:
    out = {}
    for name, p in projections.items():
        x0, y0, x1, y1 = p.extents()
        out[name] = ((x1 - x0) * k, (y1 - y0) * k)
    return out


def _clear(box, other) -> bool:
    """Whether two boxes (left, top, right, bottom) do not overlap."""
    return box[2] <= other[0] or other[2] <= box[0] or box[3] <= other[1] or other[3] <= box[1]


def _layout(projections: Mapping[str, Projection], sheet: str, k: float):
    """(sheet origins of the three views, centre of View A) at scale k on ``sheet``, or None when the
    views, their dimensions, View A and the title block do not all fit inside the frame."""
    W, H = SHEETS[sheet]
    s = _sizes(projections, k)
    (wf, hf), (ws, _), (wt, ht) = s["front"], s["side"], s["top"]
    left, top = BORDER_LEFT + LEFT_ROOM, BORDER + TOP_ROOM
    side_left = left + wf + MID_ROOM
    row2 = top + hf + ROW_ROOM
    frame = (BORDER_LEFT, BORDER, W - BORDER, H - BORDER)
    title = (W - BORDER - TITLE_W, H - BORDER - TITLE_H, W - BORDER, H - BORDER)
    # each view with the room its dimensions take
    taken = [(BORDER_LEFT, BORDER, side_left + ws + RIGHT_ROOM, top + hf + ROW_ROOM),  # front and side
             (BORDER_LEFT, row2, left + wt + TOP_RIGHT_ROOM, row2 + ht + BOTTOM_ROOM)]  # top
    if any(b[2] > frame[2] or b[3] > frame[3] or not _clear(b, title) for b in taken):
        return None
    # View A in the first place it fits: below the side view (right of the top view), else right of it
    a = 2 * AUX_HALF_MM * aux_scale(k)
    need_w, need_h = a + 2 * AUX_SIDE_ROOM, a + AUX_LABEL_ROOM + GAP
    slots = [(taken[1][2], taken[0][3], frame[2], frame[3]), (taken[0][2], BORDER, frame[2], frame[3])]
    for x0, y0, x1, y1 in slots:
        # the tallest free box of the slot that keeps clear of the title block
        for y_end in (title[1], y1):
            x_end = x1 if y_end <= title[1] else title[0]
            if x_end - x0 >= need_w and y_end - y0 >= need_h:
                aux_centre = ((x0 + x_end) / 2, y0 + AUX_LABEL_ROOM + (y_end - y0 - AUX_LABEL_ROOM) / 2)
                break
        else:
            continue
        break
    else:
        return None
    ex = {n: p.extents() for n, p in projections.items()}
    fy1 = ex["front"][3]
    origins = {
        "front": (left - ex["front"][0] * k, top + fy1 * k),
        "side": (side_left - ex["side"][0] * k, top + fy1 * k),  # the same heights as the front view
        "top": (left - ex["top"][0] * k, row2 + ex["top"][3] * k),  # the same y as the front view
    }
    return origins, aux_centre


def aux_scale(k: float) -> float:
    """View A is a detail: the next larger ISO 5455 scale than the sheet's, at most 1:1."""
    larger = [s for s in SCALES if s > k]
    return larger[-1] if larger else k


def choose_sheet(projections: Mapping[str, Projection]) -> tuple[str, float]:
    """The first of :data:`CANDIDATES` that holds the drawing."""
    for sheet, k in CANDIDATES:
        if _layout(projections, sheet, k) is not None:
            return sheet, k
    raise ValueError("the opener does not fit on an A0 sheet at 1:20")


# ----------------------------------------------------------------------------- the drawing


def _draw_view(sheet: Sheet, pv: PlacedView, group: str) -> None:
    for style, lines in (("hidden", pv.projection.hidden), ("visible", pv.projection.visible)):
        for line in lines:
            pieces = clip_polyline(line, pv.window) if pv.window else [line]
            for piece in pieces:
                sheet.line(pv.to_sheet(piece), style, group)


def _group_attrs(pv: PlacedView, title: str) -> dict:
    v = pv.view
    return {"class": "view", "data-view": v.name, "data-title": title,
            "data-towards-eye": " ".join(f"{c:.9g}" for c in v.towards_eye),
            "data-right": " ".join(f"{c:.9g}" for c in v.right)}


def build_drawing(solids: Mapping[str, object], layout, meta: Mapping[str, str]) -> Drawing:
    """The drawing of the placed ``solids`` (CadQuery, mm) laid out by ``layout`` (opener_cad.layout).

    ``meta``: 'design', 'date', 'version' for the title block."""
    f = layout.frame
    d = layout.design
    projections = {v.name: project(solids, v) for v in PRINCIPAL_VIEWS}
    sheet_name, k = choose_sheet(projections)
    origins, aux_centre = _layout(projections, sheet_name, k)
    W, H = SHEETS[sheet_name]
    sheet = Sheet(sheet_name, W, H, title=f"opener-cad drawing of '{meta.get('design', d.name)}'")
    dims = Dimensioner(sheet)
    views = {name: PlacedView(projections[name], k, *origins[name]) for name in origins}

    # View A: the disks only, along the hinge line, a window about m
    u = np.asarray(f.hinge_direction, dtype=float)
    aux_dir = ViewDirection("hinge", "VIEW A: along the hinge line through m (partial)", tuple(u), (0.0, 1.0, 0.0))
    aux_proj = project({n: solids[n] for n in ("disk_left", "disk_right")}, aux_dir)
    mx, my = aux_dir.to_2d([f.m])[0]
    window = (mx - AUX_HALF_MM, my - AUX_HALF_MM, mx + AUX_HALF_MM, my + AUX_HALF_MM)
    ka = aux_scale(k)
    aux = PlacedView(aux_proj, ka, aux_centre[0] - mx * ka, aux_centre[1] + my * ka, window)
    views["hinge"] = aux

    for name, pv in views.items():
        group = f"view-{name}"
        sheet.groups[group] = _group_attrs(pv, pv.view.title)
        _draw_view(sheet, pv, group)
    # the principal views stand where first-angle projection puts them and carry no label (ISO 5456-2);
    # View A, a view in the direction of the arrow A, is labelled with its scale
    left, top, right, bottom = aux.box()
    sheet.text((left + right) / 2, top - 9.0, "A", size=5.0, group="label-hinge", bold=True)
    sheet.text((left + right) / 2, top - 3.5, f"along the hinge line through m, partial; scale {scale_text(ka)}",
               size=2.5, group="label-hinge")

    front, side, top = views["front"], views["side"], views["top"]
    _reference_levels(sheet, front, d, "dims-front")
    _reference_levels(sheet, side, d, "dims-side")
    _front_dimensions(dims, front, layout)
    _side_dimensions(dims, side, layout)
    _top_dimensions(dims, top, layout)
    _aux_dimensions(dims, aux, layout, side)
    _frame_and_title(sheet, k, meta, d)
    return Drawing(sheet, k, views, dims.records)


def _reference_levels(sheet: Sheet, pv: PlacedView, design, group: str) -> None:
    """The soil surface z = 0 and the furrow bottom z = -h across a view (thin chain lines)."""
    left, _, right, _ = pv.box()
    for z, label in ((0.0, "soil surface z = 0"), (-design.depth, f"furrow bottom z = -{fmt_length(design.depth)}")):
        y = pv.sheet_xy([(0.0, 0.0, z)])[0, 1] if pv.view.name != "top" else None
        if y is None:
            continue
        sheet.line([(left - 6, y), (right + 6, y)], "chain", group, colour="#6d4c41")
        sheet.text(right + 6, y - 0.8, label, size=2.5, anchor="end", group=group, colour="#6d4c41")


def _front_dimensions(dims: Dimensioner, pv: PlacedView, layout) -> None:
    f, d = layout.frame, layout.design
    g = "dims-front"
    left, top, right, bottom = pv.box()
    # working depth h, left of the view
    p0 = pv.sheet_xy([(0.0, f.centre_right[1], 0.0)])[0]
    p1 = pv.sheet_xy([(0.0, f.centre_right[1], -d.depth)])[0]
    p0[0] = p1[0] = left
    dims.linear(p0, p1, True, left - 12.0, fmt_length(d.depth), "depth", d.depth, g)
    # eq. 20's b between the inner-face rim points beta away from m, below the view
    rl, rr = f.rim_point(d.convergence_angle, "left"), f.rim_point(d.convergence_angle, "right")
    a, c = pv.sheet_xy([rr, rl])
    b_val = float(np.linalg.norm(rl - rr))
    dims.linear(a, c, False, bottom + 12.0, f"b = {fmt_length(b_val)} (eq. 20)", "eq20_width", b_val, g,
                text_side="after")
    # seed baffle thickness, in the band between the disks' tops and the flange
    zb = (f.top_z + layout.flange_bottom_z) / 2
    x_seed = layout.bracket_rear_x - 1.0
    ta, tb = pv.sheet_xy([(x_seed, -d.seed_baffle_thickness / 2, zb), (x_seed, d.seed_baffle_thickness / 2, zb)])
    dims.linear(ta, tb, False, ta[1], fmt_length(d.seed_baffle_thickness), "seed_baffle_thickness",
                d.seed_baffle_thickness, g, text_side="after")


def _side_dimensions(dims: Dimensioner, pv: PlacedView, layout) -> None:
    f, d = layout.frame, layout.design
    g = "dims-side"
    sheet = dims.sheet
    left, top, right, bottom = pv.box()
    centre = f.centre_left
    # D: the diameter of the inner face's rim along the ellipse's major axis (a true diameter)
    n = f.normal_left
    axis = np.cross(n, np.asarray(pv.view.towards_eye, dtype=float))  # in the disk plane and the view plane
    axis = _unit(axis)
    a, c = pv.sheet_xy([centre - axis * d.radius, centre + axis * d.radius])
    if a[1] < c[1]:
        a, c = c, a
    dims.diameter(a, c, f"⌀{fmt_length(d.disk_diameter)}", "disk_diameter", d.disk_diameter, g)
    # beta: at the centre, from the radius to m to the radius to the rim point beta from m
    low = f.rim_point(d.convergence_angle, "left")
    arc = pv.sheet_xy(_arc3d(centre, f.m - centre, low - centre, 0.33 * d.radius))
    cs, ms, ls = pv.sheet_xy([centre, f.m, low])
    sheet.line([cs, ms], "thin", g)
    sheet.line([cs, ls], "thin", g)
    dims.angle(arc, f"β {fmt_angle(d.convergence_angle)}", "convergence_angle", d.convergence_angle, g,
               text_at=arc[len(arc) // 2] + np.array([1.5, 3.0]))
    # m, and its heights above the furrow bottom and the soil surface, right of the view
    sheet.fill(_circle(ms, 0.9), group=g)
    sheet.text(ms[0] - 2.0, ms[1] - 2.0, "m", size=DIM_TEXT, anchor="end", group=g, bold=True)
    bottom = pv.sheet_xy([(f.m[0], 0.0, -d.depth)])[0]
    surface = pv.sheet_xy([(f.m[0], 0.0, 0.0)])[0]
    x_dim = right + 16.0
    dims.linear(ms, bottom, True, x_dim, fmt_length(f.m_height_above_bottom), "m_above_bottom",
                f.m_height_above_bottom, g)
    dims.linear(ms, surface, True, x_dim + 12.0, fmt_length(f.m_height_above_surface),
                "m_above_surface", f.m_height_above_surface, g, text_side="after")
    # seed outlet height above the furrow bottom, left of the view
    outlet = min(layout.seed_baffle_outline, key=lambda p: (p[1], p[0]))
    o = pv.sheet_xy([(outlet[0], 0.0, outlet[1])])[0]
    ob = pv.sheet_xy([(outlet[0], 0.0, -d.depth)])[0]
    dims.linear(o, ob, True, left - 10.0, fmt_length(d.seed_baffle_outlet_height), "seed_outlet_height",
                d.seed_baffle_outlet_height, g)
    sheet.text(left - 12.0, o[1] - 5.0, "seed outlet", size=2.5, anchor="middle", group=g)


def _top_dimensions(dims: Dimensioner, pv: PlacedView, layout) -> None:
    d = layout.design
    g = "dims-top"
    sheet = dims.sheet
    left, top, right, bottom = pv.box()
    z = layout.flange_top_z
    holes = [np.array([hx, hy, z]) for hx, hy in layout.bolt_holes_xy]
    for h in holes:
        c = pv.sheet_xy([h])[0]
        arm = d.bolt_hole_diameter / 2 * pv.scale + 1.5
        sheet.line([c - (arm, 0), c + (arm, 0)], "chain", g)
        sheet.line([c - (0, arm), c + (0, arm)], "chain", g)
    rear = [h for h in holes if h[0] < layout.flange_x[0] + (layout.flange_x[1] - layout.flange_x[0]) / 2]
    rear.sort(key=lambda h: h[1])
    pa, pb = pv.sheet_xy([rear[0], rear[-1]])
    # across the travel between the rear holes, on the flange behind them (the band above the view
    # holds eq. 20's b of the front view)
    dims.linear(pa, pb, False, pa[1] - (d.bolt_hole_diameter / 2 * pv.scale + 5.0), fmt_length(d.bolt_spacing_y),
                "bolt_spacing_y", d.bolt_spacing_y, g)
    left_side = sorted([h for h in holes if h[1] > 0], key=lambda h: h[0])
    qa, qb = pv.sheet_xy([left_side[0], left_side[-1]])
    dims.linear(qa, qb, True, right + 10.0, fmt_length(d.bolt_spacing_x), "bolt_spacing_x",
                d.bolt_spacing_x, g)
    centres = pv.sheet_xy(holes)
    target = min(centres, key=lambda c: (c[0], c[1]))  # the hole at the view's top left
    edge = target + np.array([-1.0, -1.0]) / np.sqrt(2) * d.bolt_hole_diameter / 2 * pv.scale
    dims.leader(edge, (left - 6.0, edge[1] - 10.0), f"4× ⌀{fmt_length(d.bolt_hole_diameter)}", "bolt_hole_diameter",
                d.bolt_hole_diameter, g)


def _aux_dimensions(dims: Dimensioner, aux: PlacedView, layout, side: PlacedView) -> None:
    f, d = layout.frame, layout.design
    g = "dims-hinge"
    sheet = dims.sheet
    u = np.asarray(f.hinge_direction, dtype=float)

    def across(centre):  # in the disk's plane, square to the hinge, from m towards the centre
        w = centre - f.m
        return _unit(w - (w @ u) * u)

    wl, wr = across(f.centre_left), across(f.centre_right)
    reach = 0.8 * AUX_HALF_MM
    ms = aux.sheet_xy([f.m])[0]
    for w in (wl, wr):  # the inner faces' traces, edge-on in this view
        sheet.line([ms, aux.sheet_xy([f.m + w * reach])[0]], "chain", g)
    arc = aux.sheet_xy(_arc3d(f.m, wr, wl, 0.62 * AUX_HALF_MM))
    left_end = min(arc[0], arc[-1], key=lambda p: p[0])
    dims.angle(arc, f"φ {fmt_angle(d.disk_angle)}", "disk_angle", d.disk_angle, g,
               text_at=left_end + np.array([-4.0, 1.2]), anchor="end")
    sheet.fill(_circle(ms, 0.9), group=g)
    sheet.text(ms[0] + 2.5, ms[1] - 2.0, "m", size=DIM_TEXT, anchor="start", group=g, bold=True)
    # the viewing arrow 'A' on the side view, along the hinge line towards m
    s_far, s_near = side.sheet_xy([f.m + u * 35.0 / side.scale, f.m + u * 13.0 / side.scale])
    sheet.line([s_far, s_near], "thin", g)
    _arrow(sheet, s_near, s_near - s_far, g)
    sheet.text(s_far[0] + 2.0, s_far[1] - 1.5, "A", size=5.0, anchor="start", group=g, bold=True)


def _circle(c, r, n=16) -> np.ndarray:
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.column_stack([c[0] + r * np.cos(t), c[1] + r * np.sin(t)])


def _frame_and_title(sheet: Sheet, k: float, meta: Mapping[str, str], design) -> None:
    W, H = sheet.width, sheet.height
    g = "frame"
    sheet.line([(BORDER_LEFT, BORDER), (W - BORDER, BORDER), (W - BORDER, H - BORDER), (BORDER_LEFT, H - BORDER),
                (BORDER_LEFT, BORDER)], "border", g)
    x0, y0 = W - BORDER - TITLE_W, H - BORDER - TITLE_H
    x1, y1 = W - BORDER, H - BORDER
    tb = "title-block"
    sheet.groups[tb] = {"class": "title-block"}
    sheet.line([(x0, y1), (x0, y0), (x1, y0)], "border", tb)
    rows = [y0 + 12, y0 + 22, y0 + 32, y0 + 42]
    for y in rows:
        sheet.line([(x0, y), (x1, y)], "frame", tb)
    for x, ya, yb in ((x0 + 70, rows[0], rows[2]), (x0 + 125, rows[0], rows[2])):
        sheet.line([(x, ya), (x, yb)], "frame", tb)

    def field(x, y, label, value, key, size=3.5):
        sheet.text(x + 2, y + 3.2, label, size=2.0, anchor="start", group=tb, colour="#444444")
        sheet.text(x + 2, y + 8.3, value, size=size, anchor="start", group=tb, cls="field", data={"field": key})

    sheet.text(x0 + 2, y0 + 8.5, "Double-disk furrow opener: assembly", size=5.0, anchor="start", group=tb,
               bold=True)
    sheet.text(x1 - 2, y0 + 8.5, "opener-cad", size=3.0, anchor="end", group=tb)
    field(x0, rows[0], "DESIGN", meta.get("design", design.name), "design")
    field(x0 + 70, rows[0], "DATE", meta.get("date", ""), "date")
    field(x0 + 125, rows[0], "VERSION", f"opener-cad {meta.get('version', '')}", "version", size=3.0)
    field(x0, rows[1], "SCALE", scale_text(k), "scale")
    field(x0 + 70, rows[1], "SHEET", f"{sheet.name}, {fmt_length(W)} × {fmt_length(H)} mm", "sheet", size=3.0)
    field(x0 + 125, rows[1], "UNITS", "mm, degrees", "units", size=3.0)
    field(x0, rows[2], "PROJECTION", "first angle (ISO 5456-2)", "projection", size=3.0)
    sheet.text(x0 + 72, rows[2] + 3.2, "FACTORS", size=2.0, anchor="start", group=tb, colour="#444444")
    sheet.text(x0 + 72, rows[2] + 8.3,
               f"D {fmt_length(design.disk_diameter)} mm, φ {fmt_angle(design.disk_angle)}, "
               f"β {fmt_angle(design.convergence_angle)}, h {fmt_length(design.depth)} mm; steel",
               size=3.0, anchor="start", group=tb, cls="field", data={"field": "factors"})
    sheet.text(x0 + 2, rows[3] + 3.2, "FRAME", size=2.0, anchor="start", group=tb, colour="#444444")
    sheet.text(x0 + 2, rows[3] + 8.0, "+x travel, +y left (seen from behind), +z up; z = 0 soil surface,",
               size=2.8, anchor="start", group=tb, cls="field", data={"field": "frame"})
    sheet.text(x0 + 2, rows[3] + 12.5, "y = 0 plane of symmetry, x = 0 through the disk centres. "
               "Hidden edges dashed.", size=2.8, anchor="start", group=tb)
