"""Every measure of one design, computed once from the built parts and meshes (pure, no printing).

:func:`compute_measures` takes a :class:`~opener_cad.build.BuildResult` (the placed
solids, their meshes and mesh quality, the furrow figures) and returns a
:class:`MeasureSet`: one :class:`Measure` per key of the catalogue, each a value
in its kind's unit with the parts and the two points it was measured between.
Each group of the catalogue has its function here (:data:`GROUPS`). Clearances
are exact (OCCT distance and boolean common on the solids); the meshes are used
only for the mesh checks and the furrow figures.

The groups of the solids (:data:`SOLID_GROUPS`) need only the design, its placed parts
and the tolerances, not the meshes: :func:`solid_measures` computes them alone (the
command line does so in a helper process while it meshes, :mod:`opener_cad.pipeline`),
and :func:`combine_measures` adds the groups of the meshes and the furrow to them.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Callable, Mapping, Optional

import numpy as np

from ..parts import PART_NAMES
from ..units import unit_of
from .catalogue import MEASURE_BY_KEY, MEASURES
from .clearance import VOLUME_NOISE_MM3, PairClearance, common, measure_pair
from .closed_form import seed_baffle_closed_form
from .records import jsonable, where_measured

if TYPE_CHECKING:
    from ..build import BuildResult
    from ..design import Design
    from ..parts import Parts
    from ..tolerances import Tolerances


@dataclass(frozen=True)
class Measure:
    """One measured quantity of a design."""

    key: str
    value: float | None  # in the unit of its kind; None: not applicable
    parts: tuple[str, ...] = ()
    points: tuple = ()  # ((x, y, z), (x, y, z)) mm: the two points of a clearance
    note: str = ""
    detail: Mapping = field(default_factory=dict)

    @property
    def kind(self) -> str:
        return MEASURE_BY_KEY[self.key].kind

    @property
    def unit(self) -> str:
        return unit_of(self.kind)

    def to_dict(self) -> dict:
        out = {"key": self.key, "value": jsonable(self.value), "unit": self.unit, "kind": self.kind,
               **where_measured(self.parts, self.points)}
        if self.note:
            out["note"] = self.note
        if self.detail:
            out["detail"] = jsonable(self.detail)
        return out


@dataclass(frozen=True)
class MeasureSet:
    """The measures of one design, by key."""

    design_name: str
    measures: Mapping[str, Measure]
    pairs: tuple[PairClearance, ...] = ()  # every pair of parts (for the interference table)

    def __getitem__(self, key: str) -> Measure:
        return self.measures[key]

    def __contains__(self, key: str) -> bool:
        return key in self.measures

    def to_list(self) -> list[dict]:
        return [self.measures[m.key].to_dict() for m in MEASURES if m.key in self.measures]


def _measure(key: str, value, **kw) -> Measure:
    return Measure(key, None if value is None else float(value), **kw)


@dataclass(frozen=True)
class SolidMeasures:
    """The measures of :data:`SOLID_GROUPS` of one design, by key, and the clearance of every pair of parts."""

    measures: Mapping[str, Measure]
    pairs: tuple[PairClearance, ...]


class _Context:
    """What the groups share while one design is measured: the design, its parts and tolerances, the
    build (None while only the solids are measured), and the clearances found so far."""

    def __init__(self, design: Design, parts: Parts, tolerances: Tolerances, mirror_symmetric: bool,
                 result: Optional[BuildResult] = None):
        self.design = design
        self.parts = parts
        self.tolerances = tolerances
        self.result = result
        self.frame = parts.layout.frame
        self.mirror_symmetric = mirror_symmetric
        self.measures: dict[str, Measure] = {}
        self.known: dict[tuple[str, str, str], PairClearance] = {}  # (part, disk, piece) -> clearance
        self.pairs: tuple[PairClearance, ...] = ()
        self._pieces = None

    @property
    def pieces(self):
        """The disks split into plate and hub (built on first use)."""
        if self._pieces is None:
            from .solids import disk_pieces

            self._pieces = disk_pieces(self.frame)
        return self._pieces

    def add(self, *measures: Measure) -> None:
        for m in measures:
            self.measures[m.key] = m


def mirrored(pc: PairClearance, a: str, b: str) -> PairClearance:
    """The clearance of the mirror images (in y = 0) of the two solids of ``pc``, renamed ``a`` and ``b``."""

    def flip(p):
        return (p[0], -p[1], p[2])

    return dataclasses.replace(pc, a=a, b=b, point_a=flip(pc.point_a), point_b=flip(pc.point_b),
                               points=tuple((flip(p), flip(q)) for p, q in pc.points))


# ----------------------------------------------------------------------------
# one function per group of the catalogue

def factor_measures(ctx: _Context) -> None:
    d = ctx.design
    ctx.add(*(_measure(f"factor.{key}", getattr(d, key))
              for key in ("disk_diameter", "disk_angle", "convergence_angle", "depth")))


def seed_baffle_measures(ctx: _Context) -> None:
    ctx.add(_measure("seed_baffle.thickness", ctx.design.seed_baffle_thickness, parts=("seed_baffle",)))


def clearance_measures(ctx: _Context) -> None:
    """Clearances of the bracket and both baffles to the disks' plates and hubs (exact, OCCT), and the
    closed form of the seed-baffle clearance beside the exact one.

    The opener is built symmetric in y = 0 (the right disk is the left one mirrored; the bracket and
    both baffles are their own mirror images), so a part's clearances to the right disk and hub are
    those to the left ones, mirrored: with ``mirror_symmetric`` the left side is measured and mirrored
    (half the exact distance queries), else both sides are measured (the tests check both agree)."""
    from .solids import piece_face

    f, parts = ctx.frame, ctx.parts
    for part, other, piece in (("seed_baffle", "disk", "plate"), ("seed_baffle", "hub", "hub"),
                               ("bracket", "disk", "plate"), ("bracket", "hub", "hub"),
                               ("soil_baffle", "rim", "plate")):
        per_side = {}
        for side in ("left", "right"):
            target = f"{'disk' if piece == 'plate' else 'hub'}_{side}"
            if side == "right" and ctx.mirror_symmetric:
                pc = mirrored(per_side["left"], part, target)
            else:
                solid = ctx.pieces.plate(side) if piece == "plate" else ctx.pieces.hub(side)
                pc = measure_pair(part, parts[part], target, solid, ctx.tolerances.contact,
                                  inner_face=piece_face(f, side, piece))
            per_side[side] = pc
            ctx.known[(part, f"disk_{side}", piece)] = pc
            ctx.add(_measure(f"clearance.{part}.{other}_{side}", pc.clearance, parts=(part, target),
                             points=(pc.point_a, pc.point_b), note=pc.state,
                             detail={"overlap_volume_mm3": pc.overlap_volume, "state": pc.state}))
        # the nearer side; on a tie (to 1e-6 mm, the symmetric case) the left one
        side = min(per_side, key=lambda s: (round(per_side[s].clearance, 6), s))
        ctx.add(dataclasses.replace(ctx.measures[f"clearance.{part}.{other}_{side}"],
                                    key=f"clearance.{part}.{other}"))

    cf = seed_baffle_closed_form(ctx.parts.layout)
    exact = ctx.measures["clearance.seed_baffle.disk_left"].value
    ctx.add(_measure("clearance.seed_baffle.closed_form", cf.value, parts=("seed_baffle", "disk_left"),
                     points=(tuple(cf.corner), tuple(cf.foot)),
                     note="s sin(phi/2) - (t/2) cos(phi/2) at the binding corner"
                     + ("" if cf.valid else "; nearest point off the inner face"),
                     detail={"hinge_distance_mm": cf.hinge_distance, "valid": cf.valid}),
            _measure("clearance.seed_baffle.closed_form_error", abs(exact - cf.value) if cf.valid else None,
                     parts=("seed_baffle", "disk_left"),
                     note="" if cf.valid else "closed form does not apply: the nearest point is off the inner face"))


def interference_measures(ctx: _Context) -> None:
    """The overlap of every pair of parts (exact boolean common), and where the two disks touch."""
    from .solids import piece_face

    parts, f = ctx.parts, ctx.frame
    faces = {side: piece_face(f, side, "plate") for side in ("left", "right")}
    pairs = []
    names = list(PART_NAMES)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            pairs.append(_pair(ctx, a, parts[a], b, parts[b], faces))
    ctx.pairs = tuple(pairs)
    overlapping = [p for p in pairs if p.interferes]
    worst = max(pairs, key=lambda p: p.overlap_volume)
    ctx.add(_measure("interference.volume", sum(p.overlap_volume for p in overlapping),
                     parts=(worst.a, worst.b) if worst.interferes else (),
                     note=", ".join(f"{p.a} / {p.b} {p.overlap_volume:.4g} mm^3" for p in overlapping),
                     points=(worst.point_a, worst.point_b) if worst.interferes else (),
                     detail={"pairs": [{"parts": [p.a, p.b], "state": p.state, "distance_mm": p.distance,
                                        "overlap_volume_mm3": p.overlap_volume} for p in pairs]}),
            _measure("interference.pairs", len(overlapping),
                     detail={"overlapping": [[p.a, p.b] for p in overlapping]}))
    dd = next(p for p in pairs if {p.a, p.b} == {"disk_left", "disk_right"})
    offsets = [max(np.linalg.norm(np.asarray(pa) - f.m), np.linalg.norm(np.asarray(pb) - f.m))
               for pa, pb in dd.points] or [math.inf]
    ctx.add(_measure("disks.contact_offset", max(max(offsets), dd.distance, dd.depth),
                     parts=("disk_left", "disk_right"), points=(dd.point_a, dd.point_b), note=dd.state,
                     detail={"m_mm": f.m.tolist(), "solutions": len(dd.points)}))


def height_measures(ctx: _Context) -> None:
    f = ctx.frame
    low = min(ctx.parts["seed_baffle"].Vertices(), key=lambda v: v.Z)
    ctx.add(_measure("height.m_above_surface", f.m_height_above_surface, points=(tuple(f.m), (f.m[0], f.m[1], 0.0))),
            _measure("height.m_above_bottom", f.m_height_above_bottom,
                     points=(tuple(f.m), (f.m[0], f.m[1], f.bottom_z))),
            _measure("height.seed_outlet_above_bottom", low.Z - f.bottom_z, parts=("seed_baffle",),
                     points=((low.X, low.Y, low.Z), (low.X, low.Y, f.bottom_z))))


def furrow_measures(ctx: _Context) -> None:
    fr = ctx.result.furrow
    ctx.add(_measure("furrow.eq20_width", fr.eq20_width_mm),
            _measure("furrow.surface_width", fr.surface_width_mm),
            _measure("furrow.bottom_width", fr.bottom_width_mm, note=f"slice {fr.step_mm:g} mm above the bottom"),
            _measure("furrow.area", fr.area_mm2),
            _measure("furrow.surface_to_eq20_ratio", fr.ratio))


def soil_measures(ctx: _Context) -> None:
    """What reaches below the soil surface, and what of it the disks do not shelter."""
    from .solids import below_surface_box, shelter_volume

    box = below_surface_box(ctx.frame)
    below, exposed = [], {}
    exposed_depth, exposed_point = 0.0, None
    for name in PART_NAMES:
        solid = ctx.parts[name]
        if solid.BoundingBox().zmin >= 0:
            continue
        part_below, vol = common(solid, box)
        if vol <= VOLUME_NOISE_MM3:
            continue
        below.append(name)
        if name.startswith("disk_"):
            continue
        vol_out, lowest = shelter_volume(ctx.frame, part_below, vol)
        if vol_out > VOLUME_NOISE_MM3:
            exposed[name] = vol_out
            if -lowest[2] > exposed_depth:
                exposed_depth, exposed_point = -lowest[2], lowest
    ctx.add(_measure("soil.parts_below_surface", len(below), parts=tuple(below), detail={"parts": below}),
            _measure("soil.exposed_volume", sum(exposed.values()), parts=tuple(exposed),
                     note=", ".join(f"{n} {v:.4g} mm^3 outside the disks' shelter" for n, v in exposed.items())
                     + (f", down to z = {-exposed_depth:.4g} mm" if exposed else ""),
                     points=(exposed_point, (exposed_point[0], exposed_point[1], 0.0)) if exposed_point else (),
                     detail={"exposed_mm3": exposed}),
            _measure("soil.exposed_depth", exposed_depth, parts=tuple(exposed)))


def mesh_measures(ctx: _Context) -> None:
    """The meshes' verdicts, as :mod:`opener_cad.mesh.quality` gives them (the report and the DEM checks
    read the same), and their sizes."""
    quality = ctx.result.quality
    per_part = {name: quality[name].to_report() for name in PART_NAMES}
    defective = [name for name in PART_NAMES if not quality[name].valid]
    biggest = max(PART_NAMES, key=lambda n: quality[n].triangles)
    ctx.add(_measure("mesh.defective_parts", len(defective), parts=tuple(defective),
                     note="; ".join(f"{n}: {', '.join(quality[n].problems)}" for n in defective),
                     detail={"parts": per_part}),
            _measure("mesh.degenerate_triangles", sum(q.zero_area for q in quality.values())),
            _measure("mesh.max_triangles", quality[biggest].triangles, parts=(biggest,)),
            _measure("mesh.total_triangles", sum(q.triangles for q in quality.values())))


#: The catalogue's groups and the function that measures each, in the catalogue's order.
GROUPS: dict[str, Callable[[_Context], None]] = {
    "factors": factor_measures,
    "seed baffle": seed_baffle_measures,
    "clearance": clearance_measures,
    "interference": interference_measures,  # after the clearances: it reuses them
    "heights": height_measures,
    "furrow": furrow_measures,
    "soil": soil_measures,
    "mesh": mesh_measures,
}
#: The groups that read only the design, its placed solids and the tolerances (no mesh, no furrow).
SOLID_GROUPS = ("factors", "seed baffle", "clearance", "interference", "heights", "soil")


def solid_measures(design: Design, parts: Parts, tolerances: Tolerances,
                   mirror_symmetric: bool = True) -> SolidMeasures:
    """The measures of :data:`SOLID_GROUPS` of ``design`` built as ``parts`` (see
    :func:`clearance_measures` for ``mirror_symmetric``)."""
    ctx = _Context(design, parts, tolerances, mirror_symmetric)
    for name in SOLID_GROUPS:
        GROUPS[name](ctx)
    return SolidMeasures(dict(ctx.measures), ctx.pairs)


def combine_measures(result: BuildResult, solid: SolidMeasures) -> MeasureSet:
    """All measures of the catalogue for one built design: ``solid`` (its :func:`solid_measures`)
    and the other groups (meshes, furrow)."""
    ctx = _Context(result.design, result.parts, result.tolerances, True, result)
    ctx.add(*solid.measures.values())
    for name, measure_group in GROUPS.items():
        if name not in SOLID_GROUPS:
            measure_group(ctx)
    missing = [m.key for m in MEASURES if m.key not in ctx.measures]
    if missing:  # a measure in the catalogue without code is a bug of this module
        raise RuntimeError(f"measures not computed: {missing}")
    return MeasureSet(result.design.name, {m.key: ctx.measures[m.key] for m in MEASURES}, solid.pairs)


def compute_measures(result: BuildResult, mirror_symmetric: bool = True) -> MeasureSet:
    """All measures of the catalogue for one built design (see the module docstring and
    :func:`clearance_measures` for ``mirror_symmetric``)."""
    return combine_measures(result, solid_measures(result.design, result.parts, result.tolerances,
                                                   mirror_symmetric))


def _pair(ctx: _Context, a, sa, b, sb, faces) -> PairClearance:
    """Interference of two parts, reported as (part, disk) when one is a disk.

    A disk is its plate and its hub: a part whose measured clearances to both
    (``ctx.known``) are above the contact distance, or whose bounding box is over
    1 mm from an unmeasured piece, cannot overlap it, and its distance is the
    nearer clearance. Otherwise the common part is computed (``measure_pair``)."""
    contact = ctx.tolerances.contact
    if a.startswith("disk") and not b.startswith("disk"):
        a, sa, b, sb = b, sb, a, sa
    if b.startswith("disk") and not a.startswith("disk"):
        side = b.split("_")[-1]
        near = {piece: pc for (p, d, piece), pc in ctx.known.items() if p == a and d == b}
        clear = bool(near)
        for piece in ("plate", "hub"):
            if piece in near:
                clear = clear and near[piece].distance > contact
            else:
                solid = ctx.pieces.plate(side) if piece == "plate" else ctx.pieces.hub(side)
                clear = clear and _box_gap(sa, solid) > 1.0
        if clear:
            best = min(near.values(), key=lambda pc: pc.distance)
            return PairClearance(a, b, best.distance, best.point_a, best.point_b)
        return measure_pair(a, sa, b, sb, contact, inner_face=faces[side])
    return measure_pair(a, sa, b, sb, contact)


def _box_gap(sa, sb) -> float:
    """A lower bound of the distance of two shapes: the gap between their (enlarged) bounding boxes, mm."""
    ba, bb = sa.BoundingBox(), sb.BoundingBox()
    return max(bb.xmin - ba.xmax, ba.xmin - bb.xmax, bb.ymin - ba.ymax, ba.ymin - bb.ymax,
               bb.zmin - ba.zmax, ba.zmin - bb.zmax)
