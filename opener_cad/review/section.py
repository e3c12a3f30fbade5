"""The close-up section across the disks at the seed baffle's tightest point (pure: a figure and a record).

The section plane holds the two points between which the design-rule checker
measured the binding seed-baffle clearance (the one with the least margin over
its limit), and the vertical: the clearance is seen in true length. The cut
faces are exact (each solid's common part with the plane, OCCT), filled in the
part's colour and outlined; the clearance is drawn between the checker's two
points, labelled with its value and the rule's limit, red when the rule fails.
The label drawn is also returned in :class:`SectionView.annotation` (written
beside the picture as ``section.json``), so that a test can hold it against
what ``opener-cad check`` reports.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

FAIL_RGB = "#c62828"
PASS_RGB = "#1b5e20"
#: Half-width (mm) of the close-up window at the least; it grows with the clearance.
MIN_HALF_WIDTH_MM = 32.0


@dataclass(frozen=True)
class SectionPlane:
    """A vertical plane; picture coordinates (u, v): v is z, u runs along ``u_axis`` (about +y)
    from the plane of symmetry (u = 0 where y = 0)."""

    origin: np.ndarray  # (3,) mm, on the plane, y = 0 and z = 0
    normal: np.ndarray  # unit (3,), horizontal
    u_axis: np.ndarray  # unit (3,), horizontal, towards +y: the picture's x axis
    v_axis: np.ndarray  # unit (3,) = +z: the picture's y axis

    def to_plane(self, points) -> np.ndarray:
        """(u, v) mm in the plane of frame points (n, 3)."""
        p = np.atleast_2d(np.asarray(points, dtype=float)) - self.origin
        return np.column_stack([p @ self.u_axis, p @ self.v_axis])

    def to_dict(self) -> dict:
        return {k: getattr(self, k).tolist() for k in ("origin", "normal", "u_axis", "v_axis")}


@dataclass(frozen=True)
class SectionView:
    figure: object  # matplotlib Figure
    annotation: dict  # what the picture says about the clearance (section.json)
    plane: SectionPlane


def binding_clearance(rules: Sequence[Mapping]) -> Mapping | None:
    """The seed-baffle clearance verdict (report.json record) with the least margin over its minimum."""
    found = [r for r in rules if str(r.get("measure", "")).startswith("clearance.seed_baffle.")
             and r.get("min") is not None and r.get("value") is not None and len(r.get("points_mm") or ()) == 2
             and r.get("status") in ("pass", "fail")]
    if not found:
        return None
    return min(found, key=lambda r: (r["value"] - r["min"], r["id"]))


def section_plane(p, q) -> SectionPlane:
    """The vertical plane through the points p and q (mm); across the travel when they coincide."""
    p, q = np.asarray(p, dtype=float), np.asarray(q, dtype=float)
    ez = np.array([0.0, 0.0, 1.0])
    n = np.cross(q - p, ez)
    if np.linalg.norm(n) < 1e-9 * max(1.0, np.linalg.norm(q - p)) or np.linalg.norm(q - p) < 1e-9:
        n = np.array([1.0, 0.0, 0.0])
    n = n / np.linalg.norm(n)
    u = np.cross(ez, n)
    if u[1] < 0:
        u, n = -u, -n
    mid = (p + q) / 2
    # u = 0 on the plane of symmetry, unless the plane runs nearly along it
    origin = mid - (mid[1] / u[1]) * u if abs(u[1]) > 0.3 else mid.copy()
    origin[2] = 0.0
    return SectionPlane(origin, n, u, ez)


def cut_faces(solid, plane: SectionPlane, size: float):
    """The exact faces where ``solid`` crosses ``plane`` (a list of CadQuery faces, maybe empty)."""
    import cadquery as cq

    sheet = cq.Face.makePlane(size, size, cq.Vector(*plane.origin), cq.Vector(*plane.normal))
    common = solid.intersect(sheet)
    return common.Faces()


def _edge_points(edge, deflection: float) -> np.ndarray:
    from OCP.BRepAdaptor import BRepAdaptor_Curve
    from OCP.GCPnts import GCPnts_TangentialDeflection

    curve = BRepAdaptor_Curve(edge.wrapped)
    disc = GCPnts_TangentialDeflection(curve, 0.1, deflection)
    pts = [disc.Value(i) for i in range(1, disc.NbPoints() + 1)]
    return np.array([[p.X(), p.Y(), p.Z()] for p in pts])


def limit_symbol(limit: str) -> str:
    """'>= 1.6 mm' -> '≥ 1.6 mm' (the deck's text, typeset)."""
    return limit.replace(">=", "≥").replace("<=", "≤")


def clearance_label(verdict: Mapping) -> str:
    """The words drawn beside the clearance: value, limit, and the verdict."""
    from ..units import format_quantity

    state = "FAILS" if verdict["status"] == "fail" else "passes"
    return (f"clearance {format_quantity(verdict['value'], 'length')}  "
            f"(limit {limit_symbol(verdict['limit'])}: {state})")


def _cut_polygons(solids, colours, plane: SectionPlane, size: float, tolerance: float):
    """[(colour, triangles (k, 3, 2), outlines [(m, 2), ...])] of every cut face, in plane coordinates."""
    out = []
    for name, solid in solids.items():
        for face in cut_faces(solid, plane, size):
            verts, tris = face.tessellate(tolerance, 0.1)
            v2 = plane.to_plane(np.array([v.toTuple() for v in verts]))
            outlines = [plane.to_plane(_edge_points(edge, tolerance)) for edge in face.Edges()]
            out.append((colours[name], v2[np.asarray(tris, dtype=int)], outlines))
    return out


def _draw_cuts(ax, cuts, lw: float = 0.8) -> None:
    from matplotlib.collections import LineCollection, PolyCollection

    for colour, polys, outlines in cuts:
        # the triangles' own edges in the face colour hide the seams between them
        ax.add_collection(PolyCollection(polys, facecolors=[colour], edgecolors=[colour], linewidths=0.3,
                                         zorder=1))
        ax.add_collection(LineCollection(outlines, colors="k", linewidths=lw, zorder=2))


def _draw_clearance(ax, a, b, colour: str, lw: float = 1.4) -> None:
    ax.annotate("", xy=tuple(b), xytext=tuple(a), zorder=5,
                arrowprops=dict(arrowstyle="<|-|>", color=colour, lw=lw, shrinkA=0, shrinkB=0,
                                mutation_scale=9))
    ax.plot([a[0], b[0]], [a[1], b[1]], "o", color=colour, ms=3, zorder=6)


def section_view(solids: Mapping[str, object], colours: Mapping[str, Sequence[float]], design,
                 verdict: Mapping | None, tolerance: float = 0.02, dpi: int = 110) -> SectionView:
    """The close-up section at ``verdict``'s two points (a report.json rule record); with no
    verdict, the section across the travel through the seed baffle's outlet, unannotated.

    The window spans both disks about the plane of symmetry; an inset magnifies the
    clearance itself."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    if verdict is not None:
        p, q = (np.asarray(x, dtype=float) for x in verdict["points_mm"])
    else:
        bb = solids["seed_baffle"].BoundingBox()
        p = q = np.array([(bb.xmin + bb.xmax) / 2, 0.0, bb.zmin + 5.0])
    plane = section_plane(p, q)
    a, b = plane.to_plane([p, q])
    gap = float(np.linalg.norm(q - p))
    reach = max(abs(a[0]), abs(b[0]))
    half_w = max(MIN_HALF_WIDTH_MM, reach + design.disk_thickness + 14.0)
    half_h = 0.72 * half_w
    mid = (a + b) / 2
    v_c = float(np.clip(mid[1], -design.depth + half_h - 6.0, mid[1] + half_h * 0.4))

    cuts = _cut_polygons(solids, colours, plane, 4.0 * design.disk_diameter, tolerance)
    fig = Figure(figsize=(7.6, 5.6), dpi=dpi)
    ax = fig.add_subplot(1, 1, 1)
    _draw_cuts(ax, cuts)
    for z, text in ((0.0, "soil surface z = 0"), (-design.depth, f"furrow bottom z = -{design.depth:g} mm")):
        if v_c - half_h < z < v_c + half_h:
            ax.axhline(z, color="#8d6e63", lw=0.8, ls="--", zorder=0)
            ax.text(half_w - 1, z + 0.6, text, fontsize=7, color="#5d4037", ha="right", zorder=3,
                    bbox=dict(boxstyle="square,pad=0.1", fc="white", ec="none", alpha=0.8))

    annotation = {"rule": None, "label": "", "plane": plane.to_dict()}
    title = f"Section at the seed baffle's outlet of '{design.name}' (no rule verdicts in this build)"
    if verdict is not None:
        fails = verdict["status"] == "fail"
        colour = FAIL_RGB if fails else PASS_RGB
        _draw_clearance(ax, a, b, colour)
        label = clearance_label(verdict)
        ax.annotate(label, xy=tuple(mid), xytext=(0.0, v_c + 0.78 * half_h), ha="center", va="center",
                    fontsize=9, color=colour, fontweight="bold", zorder=7,
                    bbox=dict(boxstyle="round,pad=0.3", fc="white", ec=colour, lw=0.8),
                    arrowprops=dict(arrowstyle="-", color=colour, lw=0.6))
        # the inset: the clearance magnified, in the lower part of the gap between the disks
        zoom = max(1.5 * gap, 1.0)
        inset = ax.inset_axes([0.36, 0.04, 0.28, 0.30])
        _draw_cuts(inset, cuts, lw=0.6)
        _draw_clearance(inset, a, b, colour, lw=1.2)
        inset.set_xlim(mid[0] - zoom, mid[0] + zoom)
        inset.set_ylim(mid[1] - zoom, mid[1] + zoom)
        inset.set_aspect("equal", adjustable="box")
        inset.tick_params(labelsize=6)
        inset.set_title("detail at the clearance", fontsize=7, pad=2)
        for side in inset.spines.values():
            side.set_edgecolor(colour)
        title = (f"Section at the seed baffle's tightest point of '{design.name}': "
                 f"rule {verdict['id']} ({verdict['severity']})")
        annotation = {"rule": verdict["id"], "title": verdict.get("title", ""), "severity": verdict["severity"],
                      "status": verdict["status"], "value_mm": float(verdict["value"]),
                      "limit": verdict["limit"], "label": label, "colour": colour,
                      "parts": list(verdict.get("parts", [])), "points_mm": [p.tolist(), q.tolist()],
                      "points_in_plane_mm": [a.tolist(), b.tolist()], "plane": plane.to_dict()}
    ax.set_xlim(-half_w, half_w)
    ax.set_ylim(v_c - half_h, v_c + half_h)
    ax.set_aspect("equal", adjustable="box")
    n = plane.normal
    ax.set_xlabel(f"across the travel [mm] (0 in the plane of symmetry; section plane normal "
                  f"({n[0]:.3f}, {n[1]:.3f}, {n[2]:.3f}))", fontsize=8)
    ax.set_ylabel("z [mm]", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.grid(True, lw=0.25, color="#bbbbbb", zorder=0)
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    return SectionView(fig, annotation, plane)
