"""Tampered meshes get the same verdict from every part of the program that judges a mesh.

Each tampering breaks the seed baffle's mesh one way (a hole, a flipped triangle, the
whole winding inverted, a degenerate triangle, a sliver below the angle limit, a
duplicate triangle); the untouched mesh is the control. The mesher is swapped for one
that returns the tampered mesh, and the real build goes on from there: the report's part
figures (report.json), the ``mesh.valid`` rule, the manifest's mesh entry and
``opener-cad dem check`` on the written STL must all say valid for the control and
invalid for each tampering, and name the same problems.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from opener_cad.cli import app

PART = "seed_baffle"


def _hole(mesh):
    mesh.update_faces(np.arange(1, len(mesh.faces)))


def _flip_one(mesh):
    faces = mesh.faces.copy()
    faces[0] = faces[0, [0, 2, 1]]
    mesh.faces = faces


def _invert(mesh):
    mesh.faces = mesh.faces[:, ::-1].copy()


def _sliver(mesh):
    """Move the third corner of triangle 0 to 0.01 mm from the line of its first two corners
    (the mesh stays closed: every triangle at that vertex moves with it)."""
    a, b, c = mesh.faces[0]
    v = mesh.vertices.copy()
    ab = v[b] - v[a]
    foot = v[a] + ab * (np.dot(v[c] - v[a], ab) / np.dot(ab, ab))
    up = v[c] - foot
    v[c] = foot + up / np.linalg.norm(up) * 0.01
    mesh.vertices = v


def _degenerate(mesh):
    """Move the third corner of triangle 0 onto its first: the triangle has zero area."""
    a, _, c = mesh.faces[0]
    v = mesh.vertices.copy()
    v[c] = v[a]
    mesh.vertices = v


def _duplicate(mesh):
    mesh.faces = np.vstack([mesh.faces, mesh.faces[:1]])


TAMPERINGS = {
    "untouched": (lambda m: None, None),
    "a hole": (_hole, "not watertight"),
    "a flipped triangle": (_flip_one, "inconsistent winding"),
    "inverted winding": (_invert, "normals point inward"),
    "a degenerate triangle": (_degenerate, "zero-area triangles"),
    "a sliver below the angle limit": (_sliver, "with an angle below 0.5 deg"),
    "a duplicate triangle": (_duplicate, "duplicate triangles"),
}


@pytest.fixture(scope="module")
def runner():
    return CliRunner()


@pytest.mark.parametrize("name", list(TAMPERINGS))
def test_every_judge_agrees(name, default_build, tmp_path, monkeypatch, runner):
    import opener_cad.build as build
    from opener_cad.pipeline import build_to_folder

    tamper, problem = TAMPERINGS[name]
    meshes = {n: m.copy() for n, m in default_build.meshes.items()}
    tamper(meshes[PART])
    monkeypatch.setattr(build, "mesh_parts", lambda parts, tolerances, max_edge=None: meshes)
    monkeypatch.setattr("opener_cad.parts.build_parts", lambda design: default_build.parts)
    outputs = build_to_folder(default_build.design, tmp_path / "out")
    expect_valid = problem is None

    # the one verdict all of them read ...
    quality = outputs.result.quality[PART]
    assert quality.valid is expect_valid, quality.problems
    if problem:
        assert any(problem in p for p in quality.problems), quality.problems

    # ... the report's part figures ...
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    part = report["parts"][PART]
    assert part["mesh_valid"] is expect_valid
    assert part["mesh_problems"] == list(quality.problems)

    # ... the mesh.valid rule ...
    rule = next(r for r in report["rules"] if r["id"] == "mesh.valid")
    assert rule["status"] == ("pass" if expect_valid else "fail")
    assert rule.get("parts", []) == ([] if expect_valid else [PART])

    # ... the manifest ...
    manifest = json.loads((tmp_path / "out" / "manifest.json").read_text())
    entry = next(p for p in manifest["parts"] if p["name"] == PART)["mesh"]
    assert entry["valid"] is expect_valid
    assert entry["liggghts_checks"] == ("pass" if expect_valid else "; ".join(quality.problems))

    # ... and `opener-cad dem check` on the STL as written
    checked = runner.invoke(app, ["dem", "check", str(tmp_path / "out")])
    assert checked.exit_code == (0 if expect_valid else 1), checked.output
    line = next(line for line in checked.stdout.splitlines() if line.startswith(PART))
    assert line.endswith("pass") if expect_valid else ("FAIL: " + "; ".join(quality.problems)) in line

    # the other parts were not touched and stay valid everywhere
    others = [n for n in report["parts"] if n != PART]
    assert all(report["parts"][n]["mesh_valid"] for n in others)


def test_the_tamperings_break_what_they_say(default_build):
    """Each tampering is what its name says, judged independently of opener-cad (trimesh's own tests)."""
    for name, (tamper, problem) in TAMPERINGS.items():
        mesh = default_build.meshes[PART].copy()
        tamper(mesh)
        if name in ("a hole",):
            assert not mesh.is_watertight
        elif name in ("a flipped triangle",):
            assert mesh.is_watertight and not mesh.is_winding_consistent
        elif name == "inverted winding":
            assert mesh.is_winding_consistent and mesh.volume < 0
        elif name == "a degenerate triangle":
            assert mesh.area_faces[0] == 0
        elif name == "a sliver below the angle limit":
            assert 0 < np.degrees(mesh.face_angles[0].min()) < 0.5 and mesh.area_faces[0] > 1e-6
        elif name == "a duplicate triangle":
            assert len(mesh.faces) == len(default_build.meshes[PART].faces) + 1
        else:
            assert mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0
