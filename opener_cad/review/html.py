"""Self-contained HTML pages (pure: text). No script, no network: every picture is a data URI.

:func:`page` is the shell (inline style sheet) shared by the design review and the
study report; :func:`design_page` is ``review/index.html`` of one design.
"""

from __future__ import annotations

import base64
from html import escape
from typing import Iterable, Mapping, Sequence

STATUS_ORDER = {"fail": 0, "skip": 2, "pass": 1}
SEVERITY_ORDER = {"error": 0, "warning": 1, "info": 2}

CSS = """
body { font-family: "DejaVu Sans", "Liberation Sans", Arial, sans-serif; margin: 0; color: #1d1d1f;
       background: #fafafa; font-size: 14px; line-height: 1.4; }
header { background: #263238; color: #fff; padding: 14px 24px; }
header h1 { margin: 0 0 4px 0; font-size: 22px; }
header p { margin: 2px 0; color: #cfd8dc; font-size: 13px; }
main { padding: 8px 24px 40px 24px; max-width: 1500px; }
section { margin-top: 22px; }
h2 { font-size: 18px; border-bottom: 2px solid #cfd8dc; padding-bottom: 3px; }
table { border-collapse: collapse; margin: 6px 0; background: #fff; }
th, td { border: 1px solid #d0d4d8; padding: 3px 8px; text-align: left; vertical-align: top; }
th { background: #eceff1; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
.badge { display: inline-block; padding: 1px 7px; border-radius: 9px; font-weight: bold; font-size: 12px; }
.fail { background: #ffebee; } .fail .badge { background: #c62828; color: #fff; }
.pass .badge { background: #2e7d32; color: #fff; } .skip .badge { background: #90a4ae; color: #fff; }
.summary { font-size: 15px; margin: 10px 0; padding: 10px 14px; background: #fff; border-left: 6px solid #2e7d32; }
.summary.bad { border-left-color: #c62828; }
.grid { display: flex; flex-wrap: wrap; gap: 14px; }
figure { margin: 0; background: #fff; border: 1px solid #d0d4d8; padding: 6px; }
figure img { display: block; max-width: 100%; height: auto; }
figcaption { font-size: 12px; color: #455a64; margin-top: 4px; max-width: 620px; }
.views figure img { width: 560px; }
.drawing img { width: 100%; max-width: 1400px; border: 1px solid #b0bec5; }
.swatch { display: inline-block; width: 14px; height: 14px; border: 1px solid #555; vertical-align: middle; }
code { font-size: 13px; }
.pt { white-space: nowrap; font-variant-numeric: tabular-nums; }
ul.fixes { margin: 2px 0 0 0; padding-left: 18px; }
.note { color: #546e7a; font-size: 12px; }
"""


def data_uri(data: bytes, mime: str) -> str:
    return f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"


def img(data: bytes, mime: str, alt: str, width: int | None = None, height: int | None = None,
        cls: str = "") -> str:
    size = (f' width="{width}"' if width else "") + (f' height="{height}"' if height else "")
    c = f' class="{cls}"' if cls else ""
    return f'<img src="{data_uri(data, mime)}" alt="{escape(alt)}"{size}{c}>'


def table(header: Sequence[str], rows: Iterable[Sequence[str]], row_attrs: Iterable[str] | None = None,
          numeric: Sequence[int] = (), table_id: str = "") -> str:
    """An HTML table; cells are HTML already (escape text before)."""
    tid = f' id="{table_id}"' if table_id else ""
    out = [f"<table{tid}><thead><tr>" + "".join(f"<th>{h}</th>" for h in header) + "</tr></thead><tbody>"]
    attrs = list(row_attrs) if row_attrs is not None else None
    for i, row in enumerate(rows):
        a = f" {attrs[i]}" if attrs else ""
        cells = "".join(f'<td class="num">{c}</td>' if j in numeric else f"<td>{c}</td>" for j, c in enumerate(row))
        out.append(f"<tr{a}>{cells}</tr>")
    out.append("</tbody></table>")
    return "\n".join(out)


def page(title: str, header_lines: Sequence[str], body: str) -> str:
    head = "".join(f"<p>{line}</p>" for line in header_lines)
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"><title>{escape(title)}</title>"
            f"<style>{CSS}</style></head>\n<body><header><h1>{escape(title)}</h1>{head}</header>\n"
            f"<main>\n{body}\n</main></body></html>\n")


def n(v, digits: int = 4) -> str:
    """A value for a table cell (report.md's way), escaped."""
    from ..report import cell_text

    return escape(cell_text(v, digits))


def ordered_verdicts(rules: Sequence[Mapping]) -> list[Mapping]:
    """Failures first (errors, then warnings, then info), then passes, then skipped; stable."""
    return sorted(rules, key=lambda r: (STATUS_ORDER.get(r["status"], 3), SEVERITY_ORDER.get(r["severity"], 3)))


def _point(p) -> str:
    return "(" + ", ".join(f"{c:.2f}" for c in p) + ")"


def verdict_rows(rules: Sequence[Mapping]):
    rows, attrs = [], []
    for r in ordered_verdicts(rules):
        pts = r.get("points_mm") or []
        where = "<br>".join(f'<span class="pt">{escape(_point(p))}</span>' for p in pts) if pts else ""
        parts = escape(", ".join(r.get("parts", [])))
        fixes = r.get("fixes") or []
        fix_html = ("<ul class=\"fixes\">" + "".join(f"<li>{escape(f['text'])}</li>" for f in fixes) + "</ul>"
                    if fixes else "")
        unit = r.get("unit") or ""
        value = n(r.get("value")) + (f" {escape(unit)}" if unit and r.get("value") is not None else "")
        rows.append([f'<span class="badge">{escape(r["status"])}</span>', f"<code>{escape(r['id'])}</code>",
                     escape(r.get("title", "")), escape(r["severity"]), value, escape(r.get("limit", "")),
                     escape(r.get("message", "")) + fix_html, parts, where])
        attrs.append(f'class="{escape(r["status"])}" data-rule="{escape(r["id"])}" data-status="{escape(r["status"])}"')
    return rows, attrs


def verdict_table(rules: Sequence[Mapping]) -> str:
    """The table of rule verdicts (report.json's ``rules``), failures first, each with its fixes and the
    two points it was measured between (the review page's, and the live page's of ``opener-cad serve``)."""
    rows, attrs = verdict_rows(rules)
    return table(["status", "rule", "title", "severity", "value", "limit", "message and fixes", "parts",
                  "measured between (mm)"], rows, attrs, numeric=(4,), table_id="rule-table")


def design_page(source, images: Mapping[str, bytes], captions: Mapping[str, str], section_note: str,
                drawing_svg: bytes, drawing_info: str, links: Mapping[str, str]) -> str:
    """``review/index.html`` of one design.

    ``images``: PNG bytes of the views ('iso', 'front', 'side', 'top'), 'section' and 'furrow';
    ``links``: {label: relative path} of the files beside the page (PDF, glTF, STEP, ...)."""
    from ..design import PARAMETERS
    from ..parts import PART_COLOURS

    report = source.report
    d = source.design
    rules = source.rules
    failed = [r for r in ordered_verdicts(rules) if r["status"] == "fail"]
    errors = [r for r in failed if r["severity"] == "error"]
    body = []

    # --- summary: failures first
    if not rules:
        summary = "<div class=\"summary\">No design rules were checked in this build.</div>"
    elif failed:
        items = "".join(f"<li><code>{escape(r['id'])}</code> ({escape(r['severity'])}): {escape(r['message'])}</li>"
                        for r in failed)
        summary = (f"<div class=\"summary bad\" id=\"summary\"><b>{len(failed)} of {len(rules)} rules fail</b> "
                   f"({len(errors)} of severity error):<ul>{items}</ul></div>")
    else:
        summary = f"<div class=\"summary\" id=\"summary\"><b>All {len(rules)} rules pass.</b></div>"
    link_html = " · ".join(f'<a href="{escape(href)}">{escape(label)}</a>' for label, href in links.items())
    body.append(f"<section id=\"overview\">{summary}<p>Files: {link_html}</p></section>")

    # --- views
    figs = []
    for key in ("iso", "front", "side", "top"):
        figs.append(f"<figure>{img(images[key], 'image/png', captions[key])}"
                    f"<figcaption>{escape(captions[key])}</figcaption></figure>")
    figs.append(f"<figure>{img(images['section'], 'image/png', 'section at the seed baffle')}"
                f"<figcaption>{escape(section_note)}</figcaption></figure>")
    body.append("<section id=\"views\" class=\"views\"><h2>Views</h2><div class=\"grid\">" + "".join(figs)
                + "</div><p class=\"note\">Orthographic renderings of the placed meshes, each part in its STEP "
                  "colour; the scale bar holds for lengths square to the line of sight.</p></section>")

    # --- rule verdicts
    if rules:
        body.append("<section id=\"rules\"><h2>Design rules (failures first)</h2>" + verdict_table(rules)
                    + "</section>")

    # --- drawing
    body.append(f"<section id=\"drawing\" class=\"drawing\"><h2>Drawing</h2>"
                f"{img(drawing_svg, 'image/svg+xml', 'dimensioned drawing')}"
                f"<p class=\"note\">{escape(drawing_info)}</p></section>")

    # --- furrow
    fr = report["furrow"]
    frows = [["eq. 20: b = D (1 − cos β) sin(φ/2)", f"{fr['eq20_width_mm']:.2f} mm"],
             ["mesh width at the soil surface (z = 0)", f"{fr['surface_width_mm']:.2f} mm"],
             ["ratio surface width / b", f"{fr['surface_to_eq20_ratio']:.3f}"],
             ["mesh width just above the bottom", f"{fr['bottom_width_mm']:.2f} mm"],
             ["cross-section area", f"{fr['area_mm2']:.1f} mm²"]]
    body.append("<section id=\"furrow\"><h2>Seed furrow</h2><div class=\"grid\">"
                f"<figure>{img(images['furrow'], 'image/png', 'furrow profile')}"
                "<figcaption>The swept cross-section w(z) from slices of the placed meshes, with eq. 20's b at "
                "the bottom.</figcaption></figure><div>"
                + table(["figure", "value"], frows, numeric=(1,), table_id="furrow-table")
                + "<p class=\"note\">eq. 20 is the gap between the inner-face rim points β away from m; the mesh "
                  "width runs outer face to outer face of every part. They are reported side by side and not "
                  "expected to agree.</p></div></div></section>")

    # --- parameters
    prow = []
    for p in PARAMETERS:
        v = report["params"][p.key]
        prow.append([f"<code>{escape(p.key)}</code>", f"{v['value']:.6g} {escape(v['unit'])}",
                     escape(p.group), escape(p.description)])
    body.append("<section id=\"parameters\"><h2>Parameters</h2>"
                + table(["parameter", "value", "group", "description"], prow, numeric=(1,), table_id="param-table")
                + "</section>")

    # --- parts
    rows = []
    for name, p in report["parts"].items():
        r, g, b = (int(round(255 * c)) for c in PART_COLOURS.get(name, (0.5, 0.5, 0.5)))
        rows.append([f'<span class="swatch" style="background: rgb({r}, {g}, {b})"></span> {escape(name)}',
                     f"<code>{escape(p['file'])}</code>", f"{p['volume_mm3']:.0f} mm³", f"{p['mass_kg']:.3f} kg",
                     n(p.get("mesh_volume_mm3"), 7) + " mm³", str(p["triangles"]), n(p["watertight"]),
                     n(p["outward_normals"])])
    body.append("<section id=\"parts\"><h2>Parts</h2>"
                + table(["part", "file", "volume (exact)", "mass", "mesh volume", "triangles", "watertight",
                         "outward normals"], rows, numeric=(2, 3, 4, 5), table_id="part-table")
                + "<p class=\"note\">Volumes and masses from OCCT on the exact solids (steel, "
                  "7865 kg/m³); the meshes are the exported STL files.</p></section>")

    if report.get("bom"):
        from ..workshop.bom import HEADINGS, bom_rows_text

        cells = [[escape(c) for c in row] for row in bom_rows_text(report["bom"])]
        body.append("<section id=\"bom\"><h2>Bill of materials</h2>"
                    + table(list(HEADINGS), cells, numeric=(0, 2, 5, 6), table_id="bom-table")
                    + "<p class=\"note\">Masses exact, as the parts above; inferred rows are what the flange's "
                      "holes (ISO 273) and the disks' bores imply. Drawings, cutting files and bom.csv: "
                      "<code>opener-cad workshop</code>.</p></section>")

    g = report["geometry"]
    header = [f"D {d.disk_diameter:g} mm, φ {d.disk_angle:g}°, β {d.convergence_angle:g}°, "
              f"h {d.depth:g} mm · opener-cad {escape(str(report['tool']['version']))} · built "
              f"{escape(str(report['created']))}",
              f"Frame: {escape(g['frame'])}"]
    return page(f"Design review: {d.name}", header, "\n".join(body))
