"""DXF cutting files of flat plates: exact lines, arcs, circles and ellipse arcs, in millimetres (pure bytes).

A :class:`CuttingFile` is what one DXF holds: the closed contours to cut (the outer
contour and the holes), curves to mark (a weld seat), lines of text, and properties
(part, material, thickness, ...). :func:`dxf_bytes` writes it with ezdxf as an AutoCAD
2010 (AC1024) drawing: ``$INSUNITS`` = 4 (millimetres) and ``$MEASUREMENT`` = 1 (metric),
the contours on the layer :data:`CUT_LAYER`, the marks and the text on :data:`MARK_LAYER`,
and the properties both as the drawing's custom properties (``$CUSTOMPROPERTYTAG``) and
in the text. Every curve is the exact entity (LINE, ARC, CIRCLE, ELLIPSE), never a
polyline of a mesh. Coordinates are the plate's own 2-D frame, mm; arcs and ellipse
arcs run counter-clockwise, as DXF draws them.
"""

from __future__ import annotations

import io
from dataclasses import dataclass, field
from typing import Mapping, Union

CUT_LAYER = "CUT"
MARK_LAYER = "MARK"
TEXT_HEIGHT_MM = 5.0


@dataclass(frozen=True)
class Line:
    start: tuple[float, float]
    end: tuple[float, float]


@dataclass(frozen=True)
class Arc:
    """A circular arc, counter-clockwise from ``start_deg`` to ``end_deg`` (degrees from +X)."""

    centre: tuple[float, float]
    radius: float
    start_deg: float
    end_deg: float


@dataclass(frozen=True)
class Circle:
    centre: tuple[float, float]
    radius: float


@dataclass(frozen=True)
class EllipseArc:
    """P(t) = centre + cos t * major + sin t * ratio * major turned +90 deg, counter-clockwise from
    ``start`` to ``end`` (radians), as DXF's ELLIPSE."""

    centre: tuple[float, float]
    major: tuple[float, float]  # the major half-axis as a vector, mm
    ratio: float  # minor / major, in (0, 1]
    start: float
    end: float


Entity = Union[Line, Arc, Circle, EllipseArc]


@dataclass(frozen=True)
class CuttingFile:
    """One plate's cutting file (mm, the plate's own frame)."""

    contours: tuple[tuple[Entity, ...], ...]  # closed loops to cut: the outer contour first, then the holes
    marks: tuple[tuple[Entity, ...], ...] = ()  # curves to mark, not to cut (where a part is welded on)
    text: tuple[str, ...] = ()  # lines of text on the marking layer, below the plate
    properties: Mapping[str, str] = field(default_factory=dict)  # custom properties of the drawing


def _add(msp, entity: Entity, layer: str) -> None:
    attrs = {"layer": layer}
    if isinstance(entity, Line):
        msp.add_line(entity.start, entity.end, dxfattribs=attrs)
    elif isinstance(entity, Arc):
        msp.add_arc(entity.centre, entity.radius, entity.start_deg, entity.end_deg, dxfattribs=attrs)
    elif isinstance(entity, Circle):
        msp.add_circle(entity.centre, entity.radius, dxfattribs=attrs)
    elif isinstance(entity, EllipseArc):
        msp.add_ellipse(entity.centre, major_axis=(*entity.major, 0.0), ratio=entity.ratio,
                        start_param=entity.start, end_param=entity.end, dxfattribs=attrs)
    else:  # pragma: no cover - a programming error
        raise TypeError(f"not a DXF entity of a cutting file: {entity!r}")


def dxf_bytes(cutting: CuttingFile) -> bytes:
    """The DXF file of ``cutting`` (UTF-8 text, as an R2010 file is encoded)."""
    import ezdxf
    from ezdxf import units

    doc = ezdxf.new("R2010", setup=False)
    doc.units = units.MM  # $INSUNITS = 4
    doc.header["$MEASUREMENT"] = 1
    doc.header["$LUNITS"] = 2  # decimal
    doc.layers.add(CUT_LAYER, color=1)  # red: cut
    doc.layers.add(MARK_LAYER, color=5)  # blue: mark, do not cut
    for key, value in cutting.properties.items():
        doc.header.custom_vars.append(key, str(value))
    msp = doc.modelspace()
    for loop in cutting.contours:
        for entity in loop:
            _add(msp, entity, CUT_LAYER)
    for loop in cutting.marks:
        for entity in loop:
            _add(msp, entity, MARK_LAYER)
    for i, line in enumerate(cutting.text):  # below the plate, whose frame starts at y = 0
        msp.add_text(line, height=TEXT_HEIGHT_MM, dxfattribs={"layer": MARK_LAYER}).set_placement(
            (0.0, -(i + 2) * 1.6 * TEXT_HEIGHT_MM))
    stream = io.StringIO()
    doc.write(stream)
    return stream.getvalue().encode(doc.output_encoding)
