"""The cutting files read back with ezdxf: millimetres, exact entities, closed contours whose areas and
lengths (computed here, entity by entity, independently of the writer) are the B-rep faces', and holes at
their centres."""

from __future__ import annotations

import functools
import io
import math
import re

import numpy as np
import pytest

OTHER = {"disk_diameter": 380.0, "disk_angle": 16.5, "convergence_angle": 70.0, "depth": 45.0,
         "disk_thickness": 5.0, "bore_diameter": 35.0, "axle_diameter": 30.0, "bracket_thickness": 12.0,
         "seed_baffle_thickness": 18.0, "soil_baffle_thickness": 8.0, "flange_width": 110.0,
         "bolt_spacing_x": 140.0, "bolt_spacing_y": 50.0, "bolt_hole_diameter": 11.0}
DESIGNS = [({}, "default"), (OTHER, "other")]
#: The issue's tolerances: areas within 0.01 mm^2, lengths and centres within 0.01 mm.
AREA_TOL, LENGTH_TOL = 0.01, 0.01
#: Two ends of a contour's entities meet when they are nearer than this (mm); the writer's coordinates are
#: OCCT's doubles, mapped by one rotation.
JOIN_MM = 1e-6


@functools.lru_cache(maxsize=None)
def _built(items: tuple):
    from opener_cad.design import Design
    from opener_cad.exporters.dxf import dxf_bytes
    from opener_cad.parts import build_parts
    from opener_cad.workshop.plates import cutting_file, opener_plates

    parts = build_parts(Design().replace(**dict(items)))
    plates = opener_plates(dict(parts.items()), parts.layout)
    return parts, {k: dxf_bytes(cutting_file(p, "t", "0" * 64)) for k, p in plates.items()}


def built(changes):
    return _built(tuple(sorted(changes.items())))


def read(data: bytes):
    import ezdxf

    return ezdxf.read(io.StringIO(data.decode("utf-8")))


# ----------------------------------------------------------------------------- geometry of the entities, here


def _ellipse_point(e, t):
    c = np.array(e.dxf.center)[:2]
    major = np.array(e.dxf.major_axis)[:2]
    minor = e.dxf.ratio * np.array([-major[1], major[0]])
    return c + math.cos(t) * major + math.sin(t) * minor, -math.sin(t) * major + math.cos(t) * minor


def piece(e):
    """(start, end, signed area integral 1/2 (x dy - y dx) from start to end, length) of one entity."""
    from scipy.integrate import quad

    kind = e.dxftype()
    if kind == "LINE":
        a, b = np.array(e.dxf.start)[:2], np.array(e.dxf.end)[:2]
        return a, b, (a[0] * b[1] - b[0] * a[1]) / 2, float(np.linalg.norm(b - a))
    if kind in ("ARC", "CIRCLE"):
        c, r = np.array(e.dxf.center)[:2], e.dxf.radius
        t0, t1 = (0.0, 2 * math.pi) if kind == "CIRCLE" else (math.radians(e.dxf.start_angle),
                                                              math.radians(e.dxf.end_angle))
        if t1 <= t0:
            t1 += 2 * math.pi
        a, b = c + r * np.array([math.cos(t0), math.sin(t0)]), c + r * np.array([math.cos(t1), math.sin(t1)])
        green = (r * r * (t1 - t0) + c[0] * (b[1] - a[1]) - c[1] * (b[0] - a[0])) / 2
        return a, b, green, r * (t1 - t0)
    assert kind == "ELLIPSE", kind
    t0, t1 = e.dxf.start_param, e.dxf.end_param
    if t1 <= t0:
        t1 += 2 * math.pi

    def green(t):
        p, v = _ellipse_point(e, t)
        return (p[0] * v[1] - p[1] * v[0]) / 2

    area = quad(green, t0, t1, epsabs=1e-11, epsrel=1e-13, limit=200)[0]
    length = quad(lambda t: float(np.linalg.norm(_ellipse_point(e, t)[1])), t0, t1, epsabs=1e-11, epsrel=1e-13,
                  limit=200)[0]
    return _ellipse_point(e, t0)[0], _ellipse_point(e, t1)[0], area, length


def contours(entities) -> list[dict]:
    """The closed contours the entities make, chained end to end; each {area, length, entities}. Fails when
    an entity does not join up."""
    pieces = [(e, *piece(e)) for e in entities]
    out = []
    while pieces:
        e, a, b, green, length = pieces.pop(0)
        members, total, run, start, end = [e], green, length, a, b
        while np.linalg.norm(end - start) > JOIN_MM:
            for i, (f, fa, fb, fg, fl) in enumerate(pieces):
                if np.linalg.norm(fa - end) < JOIN_MM:
                    end, total = fb, total + fg
                    break
                if np.linalg.norm(fb - end) < JOIN_MM:  # traversed backwards
                    end, total = fa, total - fg
                    break
            else:
                raise AssertionError(f"open contour: nothing starts at {end} (from {e.dxftype()} at {start})")
            members.append(f)
            run += fl
            pieces.pop(i)
        out.append({"area": abs(total), "length": run, "entities": members})
    return out


# ----------------------------------------------------------------------------- the B-rep faces, found here


def _planar(solid):
    """(face, outward normal, a point) of every planar face (cadquery's own normal, orientation included)."""
    out = []
    for f in solid.Faces():
        if f.geomType() == "PLANE":
            out.append((f, np.array(f.normalAt().toTuple()), np.array(f.Center().toTuple())))
    return out


def wire_area(wire) -> float:
    import cadquery as cq

    return cq.Face.makeFromWires(wire).Area()


def reference_face(parts, key):
    """The B-rep face a plate is cut to, found without the package's selector: the disk's largest planar
    face, the bracket's planar face of largest area facing -y (only its outline: the axle is welded there),
    its flange's highest face facing +z, each baffle's largest planar face."""
    if key == "disk_blank":
        return max(_planar(parts["disk_left"]), key=lambda r: r[0].Area())[0], True
    if key == "bracket_plate":
        faces = [r for r in _planar(parts["bracket"]) if r[1] @ (0, -1, 0) > 0.999999]
        return max(faces, key=lambda r: r[0].Area())[0], False
    if key == "flange":
        faces = [r for r in _planar(parts["bracket"]) if r[1] @ (0, 0, 1) > 0.999999]
        return max(faces, key=lambda r: r[2][2])[0], True
    return max(_planar(parts[key]), key=lambda r: r[0].Area())[0], True


KEYS = ("disk_blank", "bracket_plate", "flange", "seed_baffle", "soil_baffle")


@pytest.mark.parametrize("changes, label", DESIGNS, ids=[d[1] for d in DESIGNS])
@pytest.mark.parametrize("key", KEYS)
def test_contours_are_closed_and_measure_as_the_brep_face(changes, label, key):
    parts, files = built(changes)
    doc = read(files[key])
    assert doc.header["$INSUNITS"] == 4 and doc.header["$MEASUREMENT"] == 1  # millimetres, metric
    cut = [e for e in doc.modelspace() if e.dxf.layer == "CUT"]
    assert cut and {e.dxftype() for e in cut} <= {"LINE", "ARC", "CIRCLE", "ELLIPSE"}
    found = sorted(contours(cut), key=lambda c: -c["area"])
    face, with_holes = reference_face(parts, key)
    outer = face.outerWire()
    inner = sorted(face.innerWires(), key=lambda w: -wire_area(w)) if with_holes else []
    assert len(found) == 1 + len(inner), (key, len(found), len(inner))
    expect = [(wire_area(outer), outer.Length())] + [(wire_area(w), w.Length()) for w in inner]
    for c, (area, length) in zip(found, expect):
        assert c["area"] == pytest.approx(area, abs=AREA_TOL), key
        assert c["length"] == pytest.approx(length, abs=LENGTH_TOL), key
    if with_holes:  # the face's own area: outer less the holes
        assert found[0]["area"] - sum(c["area"] for c in found[1:]) == pytest.approx(face.Area(), abs=AREA_TOL)
    # no polylines anywhere, and the text and properties say what the plate is
    assert not [e for e in doc.modelspace() if e.dxftype() in ("LWPOLYLINE", "POLYLINE", "SPLINE", "MESH")]
    props = dict(doc.header.custom_vars)
    assert props["UNITS"] == "mm" and "steel" in props["MATERIAL"]
    texts = " ".join(e.dxf.text for e in doc.modelspace() if e.dxftype() == "TEXT" and e.dxf.layer == "MARK")
    assert props["THICKNESS"] in texts


def _frame(doc):
    """(origin, X, Y) of the plate's frame in the opener's, from the file's FRAME property."""
    text = dict(doc.header.custom_vars)["FRAME"]
    vecs = [np.array([float(v) for v in g.split(",")]) for g in re.findall(r"\(([^)]*)\)", text)[:3]]
    return vecs[0], vecs[1], vecs[2]


@pytest.mark.parametrize("changes, label", DESIGNS, ids=[d[1] for d in DESIGNS])
def test_thickness_and_holes_are_the_designs(changes, label):
    from opener_cad.design import Design

    parts, files = built(changes)
    d, layout = Design().replace(**changes), parts.layout
    thickness = {"disk_blank": d.disk_thickness, "bracket_plate": d.bracket_thickness,
                 "flange": d.flange_thickness, "seed_baffle": d.seed_baffle_thickness,
                 "soil_baffle": d.soil_baffle_thickness}
    for key, t in thickness.items():
        doc = read(files[key])
        assert dict(doc.header.custom_vars)["THICKNESS"] == f"{t:.2f} mm", key
    # the flange's holes: at the layout's bolt pattern, mapped by the file's own frame
    doc = read(files["flange"])
    origin, x, y = _frame(doc)
    circles = [e for e in doc.modelspace() if e.dxftype() == "CIRCLE" and e.dxf.layer == "CUT"]
    centres = sorted((round(float(c.dxf.center[0]), 6), round(float(c.dxf.center[1]), 6)) for c in circles)
    holes = [np.array([hx, hy, layout.flange_top_z]) - origin for hx, hy in layout.bolt_holes_xy]
    expect = sorted((h @ x, h @ y) for h in holes)
    assert len(centres) == 4
    for c, e in zip(centres, expect):
        assert np.linalg.norm(np.subtract(c, e)) < LENGTH_TOL
    assert {round(c.dxf.radius * 2, 9) for c in circles} == {d.bolt_hole_diameter}
    # pattern: spacing along X and Y as the design says, in the flange's middle
    xs, ys = sorted({c[0] for c in centres}), sorted({c[1] for c in centres})
    assert xs[1] - xs[0] == pytest.approx(d.bolt_spacing_x, abs=LENGTH_TOL)
    assert ys[1] - ys[0] == pytest.approx(d.bolt_spacing_y, abs=LENGTH_TOL)
    assert (ys[0] + ys[1]) / 2 == pytest.approx(d.flange_width / 2, abs=LENGTH_TOL)
    # the disk blank: a circle of D about its centre, the bore at the same centre
    doc = read(files["disk_blank"])
    rings = sorted((e.dxf.radius, tuple(e.dxf.center)[:2]) for e in doc.modelspace() if e.dxftype() == "CIRCLE")
    assert [2 * r for r, _ in rings] == pytest.approx([d.bore_diameter, d.disk_diameter], abs=1e-9)
    for _, c in rings:
        assert np.linalg.norm(np.subtract(c, (d.radius, d.radius))) < LENGTH_TOL


def test_the_bracket_plate_marks_the_axle_seat_and_cuts_no_hole():
    parts, files = built({})
    doc = read(files["bracket_plate"])
    marks = [e for e in doc.modelspace() if e.dxf.layer == "MARK" and e.dxftype() != "TEXT"]
    assert marks and contours(marks)  # a closed curve where the stub axle meets the face
    seat = contours(marks)[0]["area"]
    axle = parts.layout.design.axle_diameter
    # an oblique section of the axle: at least the axle's own cross-section
    assert seat >= math.pi * axle ** 2 / 4 - AREA_TOL
    assert len(contours([e for e in doc.modelspace() if e.dxf.layer == "CUT"])) == 1
