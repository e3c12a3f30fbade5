"""The build folder: files, report.json against independent computations, STL and STEP round trips."""

import json
import struct

import numpy as np
import pytest
import trimesh
from kernel_helpers import exact_bounds
from oracles import disk_volume, placed_left_disk

from opener_cad.build import build_design
from opener_cad.pipeline import build_outputs, build_to_folder, write_outputs
from opener_cad.design import PARAMETERS, Design
from opener_cad.errors import OutputExistsError
from opener_cad.exporters.step import read_assembly_step
from opener_cad.parts import PART_COLOURS, PART_NAMES

STEEL = 7865.0  # kg/m^3, paper Table 1

EXPECTED_FILES = {f"{n}.stl" for n in PART_NAMES} | {"opener.step", "furrow.png", "report.json", "report.md",
                                                     "design.toml"}


def load_report(out):
    return json.loads((out / "report.json").read_text())


def test_folder_holds_every_file(default_output):
    names = {p.name for p in default_output.iterdir()}
    assert EXPECTED_FILES <= names
    assert not [n for n in names if n.startswith(".")], "no temporary files left behind"
    png = (default_output / "furrow.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"


def test_report_keys_and_params(default_output, default_design):
    r = load_report(default_output)
    assert set(r["params"]) == {p.key for p in PARAMETERS}
    for p in PARAMETERS:
        assert r["params"][p.key] == {"value": getattr(default_design, p.key), "unit": p.unit}
    for key in ("convergence_point_mm", "disk_centres_mm", "disk_normals"):
        assert key in r["geometry"]
    for key in ("eq20_width_mm", "surface_width_mm", "bottom_width_mm", "area_mm2", "profile_mm"):
        assert key in r["furrow"]
    assert set(r["parts"]) == set(PART_NAMES)
    for name, part in r["parts"].items():
        assert set(part) >= {"file", "volume_mm3", "mass_kg", "triangles", "watertight"}
        assert part["file"] == f"{name}.stl"


def test_report_geometry_agrees_with_an_independent_construction(default_output, default_design):
    r = load_report(default_output)
    c, n, m, _ = placed_left_disk(default_design, n=4000)
    sag = default_design.radius * (1 - np.cos(np.pi / 4000))
    g = r["geometry"]
    assert np.allclose(g["convergence_point_mm"], m, atol=sag + 1e-9)
    left, right = (np.array(v) for v in g["disk_centres_mm"])
    assert np.allclose(left, c, atol=sag + 1e-9)
    assert np.allclose(right, c * [1, -1, 1], atol=sag + 1e-9)
    nl, nr = (np.array(v) for v in g["disk_normals"])
    assert np.allclose(nl, n, atol=1e-12) and np.allclose(nr, n * [1, -1, 1], atol=1e-12)
    assert nl[1] > 0 > nr[1]  # outward: away from the plane of symmetry
    D, phi, beta = default_design.disk_diameter, default_design.disk_angle, default_design.convergence_angle
    b = D * (1 - np.cos(np.radians(beta))) * np.sin(np.radians(phi) / 2)
    assert r["furrow"]["eq20_width_mm"] == pytest.approx(b, rel=1e-12)


def test_report_parts_agree_with_the_files_and_the_kernel(default_output, default_design):
    r = load_report(default_output)
    for name, part in r["parts"].items():
        mesh = trimesh.load(default_output / part["file"], file_type="stl")
        assert len(mesh.faces) == part["triangles"]
        assert mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0
        assert part["watertight"] is True
        assert part["mass_kg"] == pytest.approx(part["volume_mm3"] * 1e-9 * STEEL, rel=1e-12)
        assert abs(mesh.volume - part["volume_mm3"]) <= mesh.area * 0.05
    expected = disk_volume(default_design)
    assert r["parts"]["disk_left"]["volume_mm3"] == pytest.approx(expected, rel=1e-9)
    assert r["parts"]["disk_right"]["volume_mm3"] == pytest.approx(expected, rel=1e-9)


def test_binary_stl_header_and_normals(default_output):
    for name in PART_NAMES:
        data = (default_output / f"{name}.stl").read_bytes()
        assert not data[:80].lower().startswith(b"solid")
        (count,) = struct.unpack("<I", data[80:84])
        assert len(data) == 84 + 50 * count
        rec = np.frombuffer(data[84:], dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
        cross = np.cross(rec["v"][:, 1] - rec["v"][:, 0], rec["v"][:, 2] - rec["v"][:, 0])
        cross /= np.linalg.norm(cross, axis=1, keepdims=True)
        assert np.allclose(rec["n"], cross, atol=1e-4)


def test_step_round_trip_names_colours_volumes(default_output, default_build):
    back = read_assembly_step(default_output / "opener.step")
    assert set(back) == set(PART_NAMES)
    for name in PART_NAMES:
        original = default_build.parts[name]
        assert back[name].isValid()
        assert back[name].Volume() == pytest.approx(original.Volume(), rel=1e-7)
        assert exact_bounds(back[name]) == pytest.approx(exact_bounds(original), abs=1e-6)
    import cadquery as cq

    assy = cq.Assembly.importStep(str(default_output / "opener.step"))
    colours = {name: child.color.toTuple()[:3] for name, child in assy.traverse() if child.color is not None}
    for name in PART_NAMES:
        assert colours[name] == pytest.approx(PART_COLOURS[name], abs=1e-3)
    assert "SI_UNIT(.MILLI.,.METRE.)" in (default_output / "opener.step").read_text()


def test_units_m_scales_the_stl(tmp_path, default_design, default_output):
    out = tmp_path / "metres"
    build_to_folder(default_design, out, units="m")
    for name in PART_NAMES:
        mm = trimesh.load(default_output / f"{name}.stl", file_type="stl")
        m = trimesh.load(out / f"{name}.stl", file_type="stl")
        assert np.allclose(m.bounds * 1000, mm.bounds, atol=1e-3)
    assert load_report(out)["units"]["stl"] == "m"


def test_existing_output_is_not_overwritten_without_force(tmp_path, default_design, default_build):
    out = tmp_path / "d"
    write_outputs(build_outputs(default_design), out)
    before = (out / "report.json").read_bytes()
    with pytest.raises(OutputExistsError):
        build_to_folder(default_design, out)
    assert (out / "report.json").read_bytes() == before
    report = build_to_folder(default_design.replace(disk_angle=15.0), out, force=True).report
    assert report["params"]["disk_angle"]["value"] == 15.0
    assert load_report(out)["params"]["disk_angle"]["value"] == 15.0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d"]


def test_a_failed_write_leaves_nothing(tmp_path, default_design, monkeypatch):
    import opener_cad.exporters.png as png

    outputs = build_outputs(default_design)

    def broken(figure, dpi=None):
        raise RuntimeError("disk full")

    monkeypatch.setattr(png, "png_bytes", broken)  # furrow.png, written after the meshes and STEP
    with pytest.raises(RuntimeError):
        write_outputs(outputs, tmp_path / "new")
    assert list(tmp_path.iterdir()) == []
    # and an existing folder survives a failed forced rebuild untouched
    monkeypatch.undo()
    write_outputs(outputs, tmp_path / "old")
    before = sorted((p.name, p.read_bytes()) for p in (tmp_path / "old").iterdir())
    monkeypatch.setattr(png, "png_bytes", broken)
    with pytest.raises(RuntimeError):
        write_outputs(outputs, tmp_path / "old", force=True)
    assert sorted((p.name, p.read_bytes()) for p in (tmp_path / "old").iterdir()) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["old"]


def test_design_toml_in_the_folder_rebuilds_the_same_design(default_output, default_design):
    from opener_cad.design import load_design_file

    assert load_design_file(str(default_output / "design.toml")) == default_design


def test_report_markdown_mentions_both_widths(default_output):
    md = (default_output / "report.md").read_text()
    r = load_report(default_output)
    assert f"{r['furrow']['eq20_width_mm']:.2f} mm" in md
    assert f"{r['furrow']['surface_width_mm']:.2f} mm" in md


def test_build_design_is_pure(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    build_design(Design(disk_angle=14.0))
    assert list(tmp_path.iterdir()) == []
