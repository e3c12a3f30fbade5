"""The four part drawings: the disk, the bracket, the seed baffle and the soil baffle (pure).

Each sheet's dimensions are read from the model: the disk's from the circles and planes
of its exact solid (:func:`~opener_cad.workshop.features.disk_features`), the plates' from
their faces flattened out of the B-rep (:mod:`opener_cad.workshop.plates`), the stub axles'
from the bracket's cylinders. The disk is drawn in its own frame (axis z', inner face on
z' = 0): a view on its outer face, the section A-A through its axis (hatched) and the
detail B of the bevel; the bracket and the baffles in the opener's frame (docs/frame.md),
in the review's first-angle views: front (looking against the travel), side (from the
opener's right) and, for the bracket's flange, top.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from ..exporters.dxf import Arc, Circle, Line
from ..review.drawing import Dimensioner, fmt_angle, fmt_length, scale_text
from ..review.hlr import project
from ..review.sheet import SHEETS, Sheet
from ..review.views import FRONT, SIDE, TOP, ViewDirection
from .drawing import (PartDrawing, TitleField, ViewSpec, detail_scale, draw_views, hatch, kg, notes, place_views,
                      title_block)
from .features import axle_features, disk_features, holes_along
from .flat import planar_faces
from .grades import BAR_STEEL, material_of

FACE = ViewDirection("face", "view on the outer face (hub side)", (0.0, 0.0, 1.0), (1.0, 0.0, 0.0))
SECTION = ViewDirection("section", "section A-A through the axis", (-1.0, 0.0, 0.0), (0.0, 0.0, 1.0))


@dataclass(frozen=True)
class SheetSource:
    """What every part sheet reads."""

    design: object  # opener_cad.design.Design
    layout: object  # opener_cad.layout.Layout
    solids: Mapping[str, object]  # placed exact solids by part
    plates: Mapping[str, object]  # opener_cad.workshop.plates.Plate by key
    masses: Mapping[str, float]  # kg by part
    general_tolerance: str  # 'ISO 2768-m'
    sha256: str  # the design file's
    date: str = ""
    version: str = ""


def _title(sheet: Sheet, src: SheetSource, part: str, heading: str, quantity: int, k: float, number: int) -> None:
    m = material_of(part)
    d = src.design
    title_block(sheet, heading, [
        [TitleField("DESIGN", d.name, "design", 50), TitleField("MATERIAL AND GRADE", f"{m.name}, {m.grade}",
                                                                 "material", 130)],
        [TitleField("MASS (EACH)", kg(src.masses[part]), "mass", 32), TitleField("QUANTITY", str(quantity),
                                                                                  "quantity", 22),
         TitleField("SCALE", scale_text(k), "scale", 22),
         TitleField("SHEET", f"{sheet.name}, {number} of 4", "sheet", 34),
         TitleField("DATE", src.date, "date", 30), TitleField("VERSION", f"opener-cad {src.version}", "version", 40,
                                                              2.6)],
        [TitleField("GENERAL TOLERANCES", src.general_tolerance, "general_tolerance", 50),
         TitleField("PROJECTION", "first angle (ISO 5456-2)", "projection", 60),
         TitleField("UNITS", "mm, degrees; hidden edges dashed", "units", 70, 2.6)],
        [TitleField("DESIGN FILE SHA-256 (design.toml)", src.sha256, "sha256", 180, 2.3)],
    ])


def _new_sheet(specs, src: SheetSource, what: str):
    sheet_name, k, views = place_views(specs)
    W, H = SHEETS[sheet_name]
    sheet = Sheet(sheet_name, W, H, title=f"opener-cad workshop drawing: {what} of '{src.design.name}'")
    draw_views(sheet, views, specs)
    return sheet, k, views


def to_local(solid, rotation, origin):
    """``solid`` moved by the inverse of (rotation, origin): into the frame whose axes are ``rotation``'s columns."""
    from ..parts._kernel import location_from

    r = np.asarray(rotation, dtype=float)
    return solid.moved(location_from(r.T, -r.T @ np.asarray(origin, dtype=float)))


def _wire_points(face, deflection: float = 0.02) -> list[np.ndarray]:
    """Each wire of a face as points (n, 3), edges in order."""
    from OCP.BRepAdaptor import BRepAdaptor_Curve
    from OCP.BRepTools import BRepTools_WireExplorer
    from OCP.GCPnts import GCPnts_TangentialDeflection

    out = []
    for wire in [face.outerWire()] + list(face.innerWires()):
        pts = []
        explorer = BRepTools_WireExplorer(wire.wrapped, face.wrapped)
        while explorer.More():
            curve = BRepAdaptor_Curve(explorer.Current())
            disc = GCPnts_TangentialDeflection(curve, 0.1, deflection)
            seg = [[disc.Value(i).X(), disc.Value(i).Y(), disc.Value(i).Z()] for i in range(1, disc.NbPoints() + 1)]
            if explorer.Orientation() == 1:  # TopAbs_REVERSED
                seg.reverse()
            pts.extend(seg)
            explorer.Next()
        out.append(np.array(pts))
    return out


# ----------------------------------------------------------------------------- the disk


def disk_sheet(src: SheetSource) -> PartDrawing:
    import cadquery as cq

    f = src.layout.frame
    local = to_local(src.solids["disk_left"], f.rotation_left, f.centre_left)
    feat = disk_features(local, (0.0, 0.0, 0.0), (0.0, 0.0, 1.0))
    R, t, top = feat.diameter / 2, feat.thickness, feat.thickness + feat.hub_length
    rh, rb, e, bw = feat.hub_diameter / 2, feat.bore / 2, feat.edge_land, feat.bevel_width
    big = 4 * R + 4 * top
    half = local.cut(cq.Solid.makeBox(big, big, big, cq.Vector(-big, -big / 2, -big / 2)))
    window = (-3.0, R - bw - 4.0, t + 4.0, R + 2.5)
    specs = [ViewSpec("face", project({"disk": local}, FACE), (0, 0), (10, 16, 14, 10)),
             ViewSpec("section", project({"disk": half}, SECTION), (0, 1), (22, 16, 34, 16), label="A–A")]
    specs.append(ViewSpec("detail", specs[1].projection, (0, 2), (14, 22, 26, 18), window=window, detail=True,
                          label=f"B ({scale_text(detail_scale(window))})", label_above=16.0))
    sheet, k, views = _new_sheet(specs, src, "disk")
    dims = Dimensioner(sheet)
    sec, det, face = views["section"], views["detail"], views["face"]
    # hatching of the cut faces (the planar faces of the half in x' = 0)
    for group, pv in (("hatch-section", sec), ("hatch-detail", det)):
        loops = []
        for cut, offset in planar_faces(half, (-1.0, 0.0, 0.0)):
            if abs(offset) < 1e-6:
                loops += [pv.sheet_xy(p) for p in _wire_points(cut)]
        if group == "hatch-detail":
            loops = _clip_loops(loops, det.box())
        hatch(sheet, loops, group)
    g = "dims-section"
    l, tp, r, b = sec.box()
    P = lambda y, z: sec.sheet_xy([(0.0, y, z)])[0]  # noqa: E731
    dims.linear(P(R, 0), P(-R, 0), True, l - 12.0, f"⌀{fmt_length(feat.diameter)}", "disk_diameter",
                feat.diameter, g)
    dims.linear(P(rh, top), P(-rh, top), True, r + 10.0, f"⌀{fmt_length(feat.hub_diameter)}", "hub_diameter",
                feat.hub_diameter, g)
    dims.linear(P(rb, top), P(-rb, top), True, r + 22.0, f"⌀{fmt_length(feat.bore)}", "bore_diameter", feat.bore, g)
    dims.linear(P(-rh, t), P(-rh, top), False, b + 9.0, fmt_length(feat.hub_length), "hub_length", feat.hub_length,
                g, text_side="after")
    # detail B: the thickness, the land and the bevel's width
    g = "dims-detail"
    l, tp, r, b = det.box()
    Q = lambda y, z: det.sheet_xy([(0.0, y, z)])[0]  # noqa: E731
    y_flat = R - bw - 2.0
    dims.linear(Q(y_flat, 0), Q(y_flat, t), False, b + 8.0, fmt_length(t), "disk_thickness", t, g,
                text_side="after")
    dims.linear(Q(R, 0), Q(R, e), False, tp - 6.0, fmt_length(e), "disk_edge_thickness", e, g, text_side="after")
    dims.linear(Q(R - bw, t), Q(R, e), True, r + 10.0, fmt_length(bw), "disk_bevel_width", bw, g)
    # the detail's circle on the section, the cutting plane on the face view
    c = sec.sheet_xy([(0.0, R - bw / 2, t / 2)])[0]
    radius = max(bw, t) * sec.scale + 4.0
    ring = np.column_stack([c[0] + radius * np.cos(np.linspace(0, 2 * np.pi, 40)),
                            c[1] + radius * np.sin(np.linspace(0, 2 * np.pi, 40))])
    sheet.line(ring, "thin", "marks")
    sheet.text(c[0] + radius + 1.5, c[1] + radius, "B", size=5.0, anchor="start", group="marks", bold=True)
    a, z = face.sheet_xy([(0.0, R + 8.0, top), (0.0, -R - 8.0, top)])
    sheet.line([a, z], "chain", "marks")
    for end in (a, z):
        sheet.line([end, end + (6.0, 0.0)], "visible", "marks")
        sheet.text(end[0] + 8.5, end[1] + 1.5, "A", size=5.0, anchor="start", group="marks", bold=True)
    records = dims.records + notes(sheet, [
        (f"Bevel ground on the outer face: {fmt_length(bw)} mm wide, to a {fmt_length(e)} mm land at the rim.",
         None, None),
        (f"Blank: {fmt_length(t)} mm plate, ⌀{fmt_length(feat.diameter)} with the ⌀{fmt_length(feat.bore)} bore "
         f"(disk_blank.dxf); hub from ⌀{fmt_length(feat.hub_diameter)} bar.", None, None),
        ("Left and right disks are identical: make 2.", None, None)])
    _title(sheet, src, "disk_left", "DISK (BEVELLED, WITH HUB)", 2, k, 1)
    return PartDrawing("disk", "disk", sheet, k, records)


def _clip_loops(loops, box):
    """Loops clipped to a box (Sutherland-Hodgman per side): the part of a hatched region inside a detail."""
    x0, y0, x1, y1 = box
    out = []
    for loop in loops:
        pts = list(loop)
        for axis, bound, keep_below in ((0, x0, False), (0, x1, True), (1, y0, False), (1, y1, True)):
            if not pts:
                break
            new = []
            for i, p in enumerate(pts):
                q = pts[i - 1]
                inside_p = p[axis] <= bound if keep_below else p[axis] >= bound
                inside_q = q[axis] <= bound if keep_below else q[axis] >= bound
                if inside_p != inside_q:
                    s = (bound - q[axis]) / (p[axis] - q[axis])
                    new.append(q + (p - q) * s)
                if inside_p:
                    new.append(p)
            pts = new
        if len(pts) >= 3:
            out.append(np.array(pts))
    return out


# ----------------------------------------------------------------------------- the bracket


def _flat_point(plate, X, Y) -> np.ndarray:
    fr = plate.flat.frame
    return fr.origin + X * fr.x + Y * fr.y


def bracket_sheet(src: SheetSource) -> PartDrawing:
    f = src.layout.frame
    bracket = src.solids["bracket"]
    plate, flange = src.plates["bracket_plate"], src.plates["flange"]
    solids = {"bracket": bracket}
    specs = [ViewSpec("front", project(solids, FRONT), (0, 0), (14, 26, 16, 12)),
             ViewSpec("side", project(solids, SIDE), (0, 1), (24, 30, 22, 16)),
             ViewSpec("top", project(solids, TOP), (1, 0), (24, 14, 22, 24))]
    sheet, k, views = _new_sheet(specs, src, "bracket")
    dims = Dimensioner(sheet)
    front, side, top = views["front"], views["side"], views["top"]
    arc = next(e for e in plate.flat.outer.entities if isinstance(e, Arc))
    w, h = plate.cut_size_mm
    P = lambda X, Y: _flat_point(plate, X, Y)  # noqa: E731
    lf, wf = flange.cut_size_mm
    F = lambda X, Y: _flat_point(flange, X, Y)  # noqa: E731
    g = "dims-side"
    l, tp, r, b = side.box()
    sx = lambda p: side.sheet_xy([p])[0]  # noqa: E731
    dims.linear(sx(P(0, arc.centre[1])), sx(P(w, arc.centre[1])), False, b + 9.0, fmt_length(w),
                "bracket_plate_width", w, g)
    dims.linear(sx(P(0, arc.centre[1])), sx(P(0, h)), True, l - 10.0, fmt_length(h - arc.centre[1]),
                "bracket_plate_height", h - arc.centre[1], g)
    tip = sx(P(arc.centre[0] + arc.radius * math.cos(math.radians(-60)),
               arc.centre[1] + arc.radius * math.sin(math.radians(-60))))
    dims.leader(tip, tip + (10.0, 6.0), f"R{fmt_length(arc.radius)}", "bracket_boss_radius", arc.radius, g)
    fz = flange.flat.frame.origin[2]
    dims.linear(sx(F(0, 0)), sx(F(lf, 0)), False, tp - 8.0, fmt_length(lf), "flange_length", lf, g)
    dims.linear(sx(F(0, 0)), sx(P(0, h) + (0, 0, fz - P(0, h)[2])), False, tp - 18.0,
                fmt_length(P(0, h)[0] - F(0, 0)[0]), "plate_from_flange_end", P(0, h)[0] - F(0, 0)[0], g)
    tf = flange.thickness_mm
    dims.linear(sx(F(lf, 0)), sx(F(lf, 0) - (0, 0, tf)), True, r + 8.0, fmt_length(tf), "flange_thickness", tf, g,
                text_side="after")
    # top: the bolt pattern in the flange
    g = "dims-top"
    l, tp, r, b = top.box()
    tx = lambda p: top.sheet_xy([p])[0]  # noqa: E731
    holes = sorted([(e.centre, e.radius) for loop in flange.holes for e in loop.entities if isinstance(e, Circle)])
    centres = [F(*c) for c, _ in holes]
    for c in centres:
        s = tx(c)
        arm = holes[0][1] * top.scale + 1.5
        sheet.line([s - (arm, 0), s + (arm, 0)], "chain", g)
        sheet.line([s - (0, arm), s + (0, arm)], "chain", g)
    xs = sorted({round(c[0], 6) for c in centres})
    ys = sorted({round(c[1], 6) for c in centres})
    rear = [c for c in centres if abs(c[0] - xs[0]) < 1e-6]
    lside = [c for c in centres if abs(c[1] - ys[-1]) < 1e-6]
    sy, sxp = ys[-1] - ys[0], xs[-1] - xs[0]
    dims.linear(tx(min(rear, key=lambda c: c[1])), tx(max(rear, key=lambda c: c[1])), False,
                b + 8.0, fmt_length(sy), "bolt_spacing_y", sy, g)
    dims.linear(tx(min(lside, key=lambda c: c[0])), tx(max(lside, key=lambda c: c[0])), True, r + 9.0,
                fmt_length(sxp), "bolt_spacing_x", sxp, g)
    dims.linear(tx(F(0, 0)), tx(F(0, wf)), False, b + 16.0, fmt_length(wf), "flange_width", wf, g)
    dims.linear(tx(F(0, 0)), tx(min(rear, key=lambda c: c[1])), True, l - 10.0, fmt_length(xs[0] - F(0, 0)[0]),
                "bolt_offset_x", xs[0] - F(0, 0)[0], g)
    hd = 2 * holes[0][1]
    corner = tx(max(lside, key=lambda c: c[0]))
    edge = corner + np.array([-1.0, -1.0]) / np.sqrt(2) * holes[0][1] * top.scale
    dims.leader(edge, (edge[0] - 14.0, edge[1] - 8.0), f"{len(holes)}× ⌀{fmt_length(hd)} through",
                "bolt_hole_diameter", hd, g)
    # front: the plate's thickness and the stub axles
    g = "dims-front"
    l, tp, r, b = front.box()
    axle = axle_features(bracket, f.normal_left)
    t = plate.thickness_mm
    zm = (arc.centre[1] + h) / 2
    fx = lambda p: front.sheet_xy([p])[0]  # noqa: E731
    mid = P(w / 2, zm)
    dims.linear(fx(mid - (0, t / 2, 0)), fx(mid + (0, t / 2, 0)), False, fx(mid)[1], fmt_length(t),
                "bracket_thickness", t, g, text_side="after")
    end = axle.root + axle.direction * axle.length * 0.8
    dims.leader(fx(end + (0, 0, -axle.diameter / 2)), fx(end) + (8.0, 14.0), f"2× ⌀{fmt_length(axle.diameter)}",
                "axle_diameter", axle.diameter, g)
    plan = math.degrees(math.atan2(abs(axle.direction[0]), abs(axle.direction[1])))
    lean = math.degrees(math.asin(min(1.0, abs(axle.direction[2]))))
    records = dims.records + notes(sheet, [
        (f"Stub axles, 2× ⌀{fmt_length(axle.diameter)} {BAR_STEEL.grade}, along each disk's axis;", None, None),
        ("the axes cross y = 0 at the round end's centre.", None, None),
        (f"axle length from the plate's mid-plane: {fmt_length(axle.length)}", "axle_length", axle.length),
        (f"axle turned {fmt_angle(plan)} in plan from square to the travel", "axle_plan_angle", plan),
        (f"axle tilted {fmt_angle(lean)} from horizontal (down outwards)", "axle_lean_angle", lean),
        ("Weld plate to flange and the stub axles to the plate; cutting files bracket_plate.dxf, flange.dxf.",
         None, None)])
    _title(sheet, src, "bracket", "BRACKET (WELDED)", 1, k, 2)
    return PartDrawing("bracket", "bracket", sheet, k, records)


# ----------------------------------------------------------------------------- the baffles


def _plate_sheet(src: SheetSource, part: str, heading: str, number: int, extra) -> PartDrawing:
    plate = src.plates[part]
    solids = {part: src.solids[part]}
    specs = [ViewSpec("front", project(solids, FRONT), (0, 0), (14, 14, 14, 12)),
             ViewSpec("side", project(solids, SIDE), (0, 1), (22, 18, 26, 18))]
    sheet, k, views = _new_sheet(specs, src, part.replace("_", " "))
    dims = Dimensioner(sheet)
    front, side = views["front"], views["side"]
    w, h = plate.cut_size_mm
    P = lambda X, Y: _flat_point(plate, X, Y)  # noqa: E731
    sx = lambda p: side.sheet_xy([p])[0]  # noqa: E731
    fx = lambda p: front.sheet_xy([p])[0]  # noqa: E731
    t = plate.thickness_mm
    mid = P(w / 2, h / 2) + (0, t / 2, 0)
    dims.linear(fx(mid - (0, t / 2, 0)), fx(mid + (0, t / 2, 0)), False, fx(mid)[1], fmt_length(t),
                f"{part}_thickness", t, "dims-front", text_side="after")
    note_lines = extra(dims, side, sx, P, plate)
    records = dims.records + notes(sheet, note_lines + [
        (f"Cut from {fmt_length(t)} mm plate to {part}.dxf ({fmt_length(w)} × {fmt_length(h)} mm).", None, None)])
    _title(sheet, src, part, heading, 1, k, number)
    return PartDrawing(part, part.replace("_", " "), sheet, k, records)


def _lines(plate):
    return [e for e in plate.flat.outer.entities if isinstance(e, Line)]


def seed_baffle_sheet(src: SheetSource) -> PartDrawing:
    def extra(dims, side, sx, P, plate):
        g = "dims-side"
        l, tp, r, b = side.box()
        w, h = plate.cut_size_mm
        horizontal = [e for e in _lines(plate) if abs(e.start[1] - e.end[1]) < 1e-9]
        top = max(horizontal, key=lambda e: e.start[1])
        bottom = min(horizontal, key=lambda e: e.start[1])
        for e, at, key in ((top, tp - 8.0, "seed_baffle_top_length"), (bottom, b + 9.0, "seed_baffle_outlet_length")):
            length = abs(e.end[0] - e.start[0])
            dims.linear(sx(P(*e.start)), sx(P(*e.end)), False, at, fmt_length(length), key, length, g)
        dims.linear(sx(P(w, 0)), sx(P(w, h)), True, r + 10.0, fmt_length(h), "seed_baffle_height", h, g)
        return [("Rear edge square; its top against the flange, its front edge against the bracket plate.",
                 None, None)]

    return _plate_sheet(src, "seed_baffle", "SEED BAFFLE", 3, extra)


def soil_baffle_sheet(src: SheetSource) -> PartDrawing:
    f = src.layout.frame

    def extra(dims, side, sx, P, plate):
        g = "dims-side"
        l, tp, r, b = side.box()
        w, h = plate.cut_size_mm
        dims.linear(sx(P(0, h)), sx(P(w, h)), False, tp - 8.0, fmt_length(w), "soil_baffle_length", w, g)
        dims.linear(sx(P(0, 0)), sx(P(0, h)), True, l - 10.0, fmt_length(h), "soil_baffle_height", h, g)
        cuts = holes_along(src.solids["soil_baffle"], f.normal_left)
        radius = cuts[0].radius
        curve = next(e for e in plate.flat.outer.entities if not isinstance(e, Line))
        mid = 0.5 * (curve.start + curve.end)
        c, major = np.asarray(curve.centre), np.asarray(curve.major)
        minor = curve.ratio * np.array([-major[1], major[0]])
        tip = sx(P(*(c + math.cos(mid) * major + math.sin(mid) * minor)))
        dims.leader(tip, tip + (-16.0, 10.0), f"R{fmt_length(radius)} about each disk axis", "soil_cut_radius",
                    radius, g)
        return list((n, None, None) for n in plate.notes)

    return _plate_sheet(src, "soil_baffle", "SOIL BAFFLE", 4, extra)


SHEET_BUILDERS = (disk_sheet, bracket_sheet, seed_baffle_sheet, soil_baffle_sheet)


def part_drawings(src: SheetSource) -> list[PartDrawing]:
    """The four sheets, in the order of parts.pdf."""
    return [build(src) for build in SHEET_BUILDERS]

