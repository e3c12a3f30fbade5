"""The build report: a dict for report.json and its Markdown rendering (pure, no files)."""

from __future__ import annotations

import datetime as _dt
from typing import TYPE_CHECKING

from . import __version__
from .design import PARAMETERS

if TYPE_CHECKING:
    from .build import BuildResult
    from .mesh.mass import MassProperties
    from .mesh.quality import MeshQuality
    from .rules import CheckResult

FRAME_TEXT = ("+x travel, +y left (seen from behind), +z up; z = 0 soil surface; y = 0 plane of symmetry; "
              "x = 0 through the inner-face centres; millimetres and degrees")

CONVENTIONS = [
    "Frame and construction of docs/frame.md (in the opener-cad repository).",
    "The working depth h places the lowest point of the disk solids (thickness and bevel included) at z = -h.",
    "The disk centres at x = 0 are the centres of the inner faces (the faces that touch at m).",
    "disk_normals are outward: from each disk's inner face into its body, away from the plane of symmetry.",
]


def geometry_section(layout) -> dict:
    f = layout.frame
    return {
        "frame": FRAME_TEXT,
        "convergence_point_mm": f.m.tolist(),
        "hinge_direction": f.hinge_direction.tolist(),
        "disk_centres_mm": [f.centre_left.tolist(), f.centre_right.tolist()],
        "disk_normals": [f.normal_left.tolist(), f.normal_right.tolist()],
        "axle_point_mm": f.axle_point.tolist(),
        "centre_gap_mm": f.centre_gap,
        "plan_angle_deg": f.plan_angle,
        "lean_angle_deg": f.lean_angle,
        "m_height_above_surface_mm": f.m_height_above_surface,
        "m_height_above_bottom_mm": f.m_height_above_bottom,
        "disk_lowest_z_mm": f.lowest_z,
        "disk_top_z_mm": f.top_z,
        "seed_outlet_z_mm": layout.seed_outlet_z,
        "flange_bottom_z_mm": layout.flange_bottom_z,
    }


def part_figures(mass: MassProperties, mesh, quality: MeshQuality) -> dict:
    """Exact (OCCT) and mesh figures of one part, and the mesh's verdict (:mod:`opener_cad.mesh.quality`)."""
    closed = quality.watertight and quality.winding_consistent
    return {
        "volume_mm3": mass.volume_mm3,
        "mass_kg": mass.mass_kg,
        "centre_of_mass_mm": mass.centre_of_mass_mm.tolist(),
        # a mesh's volume is meaningless unless it is closed and consistently wound
        "mesh_volume_mm3": float(mesh.volume) if closed else None,
        "triangles": quality.triangles,
        "watertight": quality.watertight,
        "winding_consistent": quality.winding_consistent,
        "outward_normals": quality.outward,
        "mesh_valid": quality.valid,
        "mesh_problems": list(quality.problems),
    }


def build_report(result: BuildResult, checks: CheckResult | None, files: dict) -> dict:
    """Everything report.json holds. ``files``: {role: file name}, with ``parts_stl``: {part: file name}."""
    design, tolerances = result.design, result.tolerances
    parts = {name: {"file": files["parts_stl"][name],
                    **part_figures(result.mass[name], result.meshes[name], result.quality[name])}
             for name in result.parts}
    report = {
        "tool": {"name": "opener-cad", "version": __version__},
        "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "design": design.name,
        "conventions": CONVENTIONS,
        "units": {"internal": "mm, deg", "stl": result.units, "step": "mm"},
        "tolerances": {"mesh_deflection_mm": tolerances.mesh_deflection,
                       "angular_deflection_rad": tolerances.angular_deflection,
                       "profile_step_mm": tolerances.profile_step},
        "params": design.to_report(),
        "geometry": geometry_section(result.parts.layout),
        "furrow": result.furrow.to_report(),
        "parts": parts,
        "files": files,
    }
    if checks is not None:
        report["rules"] = [v.to_dict() for v in checks.verdicts]
    from .workshop.bom import bom_of_parts

    report["bom"] = bom_of_parts(result.parts, {name: result.mass[name].mass_kg for name in result.parts})
    return report


def cell_text(v, digits: int = 4) -> str:
    """A value for a table cell of a report: '-' for none, yes/no, a float to ``digits`` digits."""
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.{digits}g}"
    return str(v)


def report_markdown(report: dict) -> str:
    """report.json rendered for people."""
    from .workshop.bom import HEADINGS as BOM_HEADINGS, bom_rows_text

    out = [f"# Opener design `{report['design']}`", "",
           f"opener-cad {report['tool']['version']}, {report['created']}. Frame: {report['geometry']['frame']}.", ""]
    out += ["## Parameters", "", "| parameter | value | unit | description |", "|---|---:|---|---|"]
    for p in PARAMETERS:
        v = report["params"][p.key]
        out.append(f"| `{p.key}` | {v['value']:.6g} | {v['unit']} | {p.description} |")
    g = report["geometry"]
    out += ["", "## Geometry (closed form)", "", "| figure | value |", "|---|---|",
            f"| convergence point m | ({', '.join(f'{c:.3f}' for c in g['convergence_point_mm'])}) mm |",
            f"| m above the soil surface | {g['m_height_above_surface_mm']:.2f} mm |",
            f"| m above the furrow bottom | {g['m_height_above_bottom_mm']:.2f} mm |",
            f"| gap between inner faces at the centres, D sin(phi/2) | {g['centre_gap_mm']:.2f} mm |",
            f"| plan-view angle of each disk | {g['plan_angle_deg']:.3f} deg |",
            f"| lean of each disk from vertical | {g['lean_angle_deg']:.3f} deg |",
            f"| left disk centre | ({', '.join(f'{c:.3f}' for c in g['disk_centres_mm'][0])}) mm |",
            f"| left disk outward normal | ({', '.join(f'{c:.5f}' for c in g['disk_normals'][0])}) |"]
    fr = report["furrow"]
    out += ["", "## Seed furrow", "",
            "| eq. 20 b | mesh width at surface (z = 0) | ratio | width just above bottom | cross-section area |",
            "|---:|---:|---:|---:|---:|",
            f"| {fr['eq20_width_mm']:.2f} mm | {fr['surface_width_mm']:.2f} mm | {fr['surface_to_eq20_ratio']:.2f} "
            f"| {fr['bottom_width_mm']:.2f} mm | {fr['area_mm2']:.1f} mm² |", "",
            "eq. 20, b = D(1 - cos beta) sin(phi/2), is the gap between the inner-face rim points beta away "
            "from m; the mesh width is outer face to outer face of every part at that height. They are "
            "reported side by side and not expected to agree.", ""]
    out += ["## Parts", "", "| part | file | volume | mass | triangles | watertight | outward normals | valid mesh |",
            "|---|---|---:|---:|---:|---|---|---|"]
    for name, p in report["parts"].items():
        valid = "yes" if p["mesh_valid"] else "no: " + "; ".join(p["mesh_problems"])
        out.append(f"| {name} | `{p['file']}` | {p['volume_mm3']:.0f} mm³ | {p['mass_kg']:.3f} kg | "
                   f"{p['triangles']} | {cell_text(p['watertight'])} | {cell_text(p['outward_normals'])} | {valid} |")
    if "rules" in report:
        out += ["", "## Design rules", "", "| rule | severity | status | value | limit | message |",
                "|---|---|---|---:|---|---|"]
        for r in report["rules"]:
            out.append(f"| {r['id']} | {r['severity']} | {r['status']} | {cell_text(r['value'])} {r.get('unit', '')} "
                       f"| {r.get('limit', '')} | {r.get('message', '')} |")
        failed = [r for r in report["rules"] if r["status"] == "fail"]
        if failed:
            out += ["", "Failed rules, where they were measured and what would make them pass:", ""]
        for r in failed:
            pts = r.get("points_mm")
            where = (" between (" + "), (".join(", ".join(f"{c:.2f}" for c in p) for p in pts) + ") mm"
                     if pts and len(pts) == 2 else "")
            parts = f" ({', '.join(r['parts'])})" if r.get("parts") else ""
            out.append(f"- `{r['id']}`{parts}{where}: {r.get('message', '')}")
            for f in r.get("fixes", []):
                out.append(f"  - fix: {f['text']}")
    if report.get("bom"):
        out += ["", "## Bill of materials", "", "| " + " | ".join(BOM_HEADINGS) + " |",
                "|---:|---|---:|---|---|---:|---:|---|---|"]
        out += ["| " + " | ".join(cells) + " |" for cells in bom_rows_text(report["bom"])]
        out += ["", "Masses exact (OCCT, steel 7865 kg/m³, as the parts above); inferred rows are what the holes "
                    "and the bore imply (`opener-cad workshop`, docs/workshop.md)."]
    out += ["", "## Conventions", ""] + [f"- {c}" for c in report["conventions"]]
    return "\n".join(out) + "\n"
