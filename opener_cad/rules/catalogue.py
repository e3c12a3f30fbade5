"""The catalogue of measures: every quantity a rule can read, with its kind and meaning (pure data).

A measure's key is what a deck's ``measure = "..."`` names. Its kind fixes the
unit of its value and of the limits a rule may put on it (see
:data:`opener_cad.units.KINDS`). The values are computed once per design by
:func:`opener_cad.rules.measures.compute_measures`.

Clearances are signed: a positive value is the smallest exact distance (OCCT)
between the two solids; a negative value is interference, minus the depth by
which one solid reaches into the other (the overlap volume is reported beside
it).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class MeasureSpec:
    key: str
    kind: str  # a key of opener_cad.units.KINDS
    description: str
    group: str


def _m(key, kind, group, description):
    return MeasureSpec(key, kind, description, group)


_SIDES = (("", "the nearer of the two {}s"), ("_left", "the left {}"), ("_right", "the right {}"))


def _clearances(part: str, other: str, what: str) -> list[MeasureSpec]:
    return [_m(f"clearance.{part}.{other}{suffix}", "length", "clearance",
               f"smallest distance from the {what} to {side.format(other)}"
               f"{' (its plate; the hubs are measured apart)' if other == 'disk' else ''} (exact, OCCT); "
               f"negative: interference depth")
            for suffix, side in _SIDES]


MEASURES: tuple[MeasureSpec, ...] = tuple([
    _m("factor.disk_diameter", "length", "factors", "disk diameter D"),
    _m("factor.disk_angle", "angle", "factors", "disk angle phi between the inner faces"),
    _m("factor.convergence_angle", "angle", "factors", "convergence angle beta"),
    _m("factor.depth", "length", "factors", "working depth h"),
    _m("seed_baffle.thickness", "length", "seed baffle", "width of the seed baffle across the gap"),
    *_clearances("seed_baffle", "disk", "seed baffle"),
    *_clearances("seed_baffle", "hub", "seed baffle"),
    _m("clearance.seed_baffle.closed_form", "length", "clearance",
       "closed form of the seed-baffle-to-disk clearance: min over the plate's corners of "
       "s sin(phi/2) - (t/2) cos(phi/2) (s: hinge distance, t: baffle thickness)"),
    _m("clearance.seed_baffle.closed_form_error", "length", "clearance",
       "|exact - closed form| of the seed-baffle-to-disk clearance; n/a where the closed form does not hold "
       "(nearest point off the disk's inner face)"),
    *_clearances("bracket", "disk", "bracket and its axles"),
    *_clearances("bracket", "hub", "bracket and its axles"),
    *_clearances("soil_baffle", "rim", "soil baffle"),
    _m("interference.volume", "volume", "interference",
       "total overlap volume of every pair of parts (exact boolean common, OCCT)"),
    _m("interference.pairs", "count", "interference", "number of pairs of parts that overlap"),
    _m("disks.contact_offset", "length", "interference",
       "how far from the convergence point m the two disks touch or come nearest (0: only at m)"),
    _m("height.m_above_surface", "length", "heights", "height of the convergence point m above the soil surface"),
    _m("height.m_above_bottom", "length", "heights", "height of m above the furrow bottom z = -h"),
    _m("height.seed_outlet_above_bottom", "length", "heights",
       "height of the seed baffle's lowest point (its outlet) above the furrow bottom"),
    _m("furrow.eq20_width", "length", "furrow", "seed-furrow width b = D(1 - cos beta) sin(phi/2), eq. 20"),
    _m("furrow.surface_width", "length", "furrow", "mesh width of the furrow at the soil surface z = 0"),
    _m("furrow.bottom_width", "length", "furrow", "mesh width of the furrow one profile step above the bottom"),
    _m("furrow.area", "area", "furrow", "furrow cross-section area (soil disturbance)"),
    _m("furrow.surface_to_eq20_ratio", "ratio", "furrow", "surface width over eq. 20's b"),
    _m("soil.parts_below_surface", "count", "soil", "number of parts that reach below the soil surface"),
    _m("soil.exposed_volume", "volume", "soil",
       "volume of parts other than the disks below z = 0 and outside the disks' shelter "
       "(the region between both inner faces and inside both rims)"),
    _m("soil.exposed_depth", "length", "soil",
       "how far below z = 0 the exposed volume reaches (0: nothing exposed)"),
    _m("mesh.defective_parts", "count", "mesh",
       "parts whose mesh is not valid (opener_cad.mesh.quality): not watertight, not consistently wound, "
       "not outward, degenerate or duplicate triangles, an angle below the limit, too many neighbours, a fold"),
    _m("mesh.degenerate_triangles", "count", "mesh", "triangles of zero area or repeated corners, all parts"),
    _m("mesh.max_triangles", "count", "mesh", "largest triangle count of one part's mesh"),
    _m("mesh.total_triangles", "count", "mesh", "triangle count of all parts' meshes"),
])

MEASURE_BY_KEY: dict[str, MeasureSpec] = {m.key: m for m in MEASURES}
