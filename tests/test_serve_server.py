"""The real ``opener-cad serve`` over HTTP and its WebSocket: bad input refused as the CLI refuses it, the live
build's verdicts and furrow widths those of ``opener-cad build``, Save and Build writing only inside --out, a
newer change superseding a build, the watched design file, a kernel that dies, and Ctrl-C (SIGINT) stopping
everything (tests/serve_helpers.py checks the stop after each server)."""

from __future__ import annotations

import asyncio
import io
import os
import json
import signal
import socket
import struct
import subprocess
import time
import zipfile

import pytest

from serve_helpers import CLI, free_port, running_server, ws_messages
from test_serve import BAD_VALUES, cli_error

pytestmark = pytest.mark.xdist_group("serve-server")


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    root = tmp_path_factory.mktemp("serve")
    from opener_cad.design import Design

    (root / "watched.toml").write_text(Design(name="watched", depth=42).to_toml())
    return root


@pytest.fixture(scope="module")
def server(folder):
    with running_server("watched.toml", "--out", "out", cwd=folder) as s:
        s.wait_ready()
        yield s


def cli(*args, cwd):
    return subprocess.run([CLI, *args], capture_output=True, text=True, cwd=cwd)


def report_rules(folder) -> dict:
    return {r["id"]: r for r in json.loads((folder / "report.json").read_text())["rules"]}


def assert_same_verdicts(live: list[dict], built: dict) -> None:
    """Every rule: the same status, the same value (to the last bits of OCCT's arithmetic), the same points."""
    assert [r["id"] for r in live] == list(built)
    for r in live:
        b = built[r["id"]]
        assert r["status"] == b["status"], r["id"]
        if b["value"] is None:
            assert r["value"] is None
        else:
            assert r["value"] == pytest.approx(b["value"], rel=1e-9, abs=1e-9), r["id"]
        points = [c for p in r.get("points_mm") or () for c in p]
        assert points == pytest.approx([c for p in b.get("points_mm") or () for c in p], abs=1e-9), r["id"]
        assert [f["text"] for f in r.get("fixes", [])] == [f["text"] for f in b.get("fixes", [])]


def test_the_server_prints_its_address_and_starts_from_the_design_file(server):
    state = server.state()
    assert server.url.startswith("http://127.0.0.1:") and "watching watched.toml" in server.lines[0]
    assert state["design"] == "watched" and state["texts"]["depth"] == "42 mm" and state["watch"] == "watched.toml"
    assert state["kernel_info"]["helper"] in (True, False)
    status, page = server.get("/")
    assert status == 200 and b'<script type="module" src="/static/app.js">' in page
    for path in ("/static/app.js", "/static/viewer.js", "/static/plots.js", "/static/style.css", "/review.css",
                 "/vendor/three/build/three.module.js", "/vendor/three/build/three.core.js",
                 "/vendor/three/examples/jsm/loaders/GLTFLoader.js"):
        assert server.get(path)[0] == 200, path
    for path in ("/static/../cli.py", "/vendor/three/package.json", "/api/model/999.glb", "/files/x/../../y"):
        assert server.get(path)[0] == 404, path


@pytest.mark.parametrize("key, value", BAD_VALUES)
def test_every_endpoint_refuses_a_bad_value_with_the_clis_line(server, folder, key, value):
    expected = cli_error(key, value).replace("(command line)", "(page)")
    for path in ("/api/closed-forms", "/api/map", "/api/build", "/api/save", "/api/build-folder"):
        status, body = server.post(path, {"values": {key: value}, "name": "bad"})
        assert status == 400 and body["error"] == expected and body["parameter"] == key, path
    assert not (folder / "out").exists()  # nothing written


def test_malformed_requests_are_refused_and_the_server_goes_on(server):
    status, body = server.post("/api/closed-forms", b"{not json")
    assert status == 400 and body["error"].startswith("opener-cad: error: the request's body is not JSON")
    assert server.post("/api/closed-forms", [1, 2])[0] == 400
    status, body = server.post("/api/map", {"values": {}, "map": {"x": "disk_angel", "y": "depth"}})
    assert status == 400 and "did you mean disk_angle" in body["error"]
    assert server.post("/api/closed-forms", {"values": {}})[0] == 200


def test_the_live_build_gives_the_verdicts_and_furrow_widths_of_opener_cad_build(server, folder):
    status, live = server.post("/api/build", {"values": {"disk_angle": "14 deg", "seed_baffle_thickness": "21 mm"}})
    assert status == 200, live
    done = cli("build", "watched.toml", "--disk-angle", "14 deg", "--seed-baffle-thickness", "21 mm", "--out",
               "cli-build", cwd=folder)
    assert done.returncode == 0, done.stderr
    assert_same_verdicts(live["rules"], report_rules(folder / "cli-build"))
    report = json.loads((folder / "cli-build" / "report.json").read_text())
    for key in ("eq20_width_mm", "surface_width_mm", "bottom_width_mm", "area_mm2"):
        assert live["furrow"][key] == report["furrow"][key], key
    for name, part in report["parts"].items():
        assert live["parts"][name]["triangles"] == part["triangles"]
        assert live["parts"][name]["mass_kg"] == pytest.approx(part["mass_kg"], rel=1e-12)
    # the model: binary glTF, one node per part
    status, glb = server.get(live["model"])
    magic, version, length = struct.unpack("<4sII", glb[:12])
    assert status == 200 and magic == b"glTF" and version == 2 and length == len(glb)
    chunk = struct.unpack("<I", glb[12:16])[0]
    nodes = {n["name"] for n in json.loads(glb[20:20 + chunk])["nodes"]}
    assert nodes == set(report["parts"])
    seed = next(m for m in live["markers"] if m["rule"] == "seed_baffle.disk_clearance")
    x, y, z = seed["points_mm"][0]
    assert seed["points_gltf"][0] == pytest.approx([y / 1000, z / 1000, x / 1000])  # docs/review.md's frame
    assert set(live["stages"]) == {"kernel", "meshing", "measures", "verdicts", "model"}
    assert 0 < sum(live["stages"].values()) <= live["seconds"] + 1e-6


def test_save_writes_a_design_file_that_build_rebuilds_to_the_same_report(server, folder):
    values = {"disk_diameter": "13.9 in", "disk_angle": "12 deg", "seed_baffle_thickness": "24 mm"}
    status, saved = server.post("/api/save", {"values": values, "name": "saved"})
    assert status == 200 and saved["path"] == "out/saved.toml"
    assert (folder / "out" / "saved.toml").read_text() == saved["text"]
    status, again = server.post("/api/save", {"values": values, "name": "saved"})
    assert status == 400 and again["error"] == "opener-cad: error: out/saved.toml exists already: pass --force to " \
                                               "overwrite it"
    assert server.post("/api/save", {"values": values, "name": "saved", "force": True})[0] == 200
    status, live = server.post("/api/build", {"values": values, "name": "saved"})
    assert status == 200
    done = cli("build", "out/saved.toml", "--out", "rebuilt", cwd=folder)
    assert done.returncode == 0, done.stderr
    assert_same_verdicts(live["rules"], report_rules(folder / "rebuilt"))
    assert (folder / "rebuilt" / "design.toml").read_text() == saved["text"]
    assert any(r["status"] == "fail" and r.get("fixes") for r in live["rules"])  # 24 mm does not fit: fixes


def test_build_writes_a_whole_build_folder_and_offers_its_step_and_stls(server, folder):
    status, built = server.post("/api/build-folder", {"values": {"disk_angle": "13 deg"}, "name": "folder1"})
    assert status == 200, built
    target = folder / "out" / "folder1"
    assert (target / "review" / "index.html").is_file() and (target / "report.json").is_file()
    assert not list((folder / "out").glob(".*partial*"))
    status, step = server.get(built["step"])
    assert status == 200 and step == (target / "opener.step").read_bytes()
    status, data = server.get(built["stl_zip"])
    archive = zipfile.ZipFile(io.BytesIO(data))
    assert sorted(archive.namelist()) == sorted(p.name for p in target.glob("*.stl")) and len(archive.namelist()) == 5
    assert all(archive.read(p.name) == p.read_bytes() for p in target.glob("*.stl"))
    assert server.get(built["review"])[0] == 200 and server.get(f"/files/folder1/report.json")[0] == 200
    status, again = server.post("/api/build-folder", {"values": {}, "name": "folder1"})
    assert status == 400 and "exists already" in again["error"]
    for name in ("../..", "../escape", "/etc/x"):
        status, body = server.post("/api/build-folder", {"values": {}, "name": name})
        assert status == 400 and body["parameter"] == "name"
        assert server.post("/api/save", {"values": {}, "name": name})[0] == 400
    assert sorted(p.name for p in folder.iterdir()) == ["cli-build", "out", "rebuilt", "watched.toml"]


def test_a_newer_change_supersedes_a_build_still_running(server):
    def design(seq, phi):
        return {"type": "design", "seq": seq, "values": {"disk_angle": phi}, "build": True, "map": {}}

    def finished(received):
        return any(m["type"] == "build" and m["seq"] == 2 and m["state"] in ("done", "failed") for m in received)

    received = asyncio.run(ws_messages(server.url, [design(1, "15.5 deg"), design(2, "16.5 deg")], finished))
    builds = [m for m in received if m["type"] == "build"]
    first = [m["state"] for m in builds if m["seq"] == 1]
    assert first[-1] == "superseded", first
    done = next(m for m in builds if m["seq"] == 2 and m["state"] == "done")
    assert done["values"]["disk_angle"] == 16.5 and done["latest"]
    closed = [m for m in received if m["type"] == "closed"]
    assert [m["seq"] for m in closed] == [1, 2] and all(m["ok"] for m in closed)
    assert {m["type"] for m in received} >= {"hello", "closed", "map", "build"}


def test_saving_the_watched_file_updates_the_page(server, folder):
    path = folder / "watched.toml"
    original = path.read_text()
    edits = iter([original.replace('disk_angle = "12.9 deg"', 'disk_angle = "15 deg"'),
                  original + "disk_angel = 3\n"])

    def react(received):
        if received[-1]["type"] in ("hello", "file"):
            text = next(edits, None)
            if text is not None:
                time.sleep(0.2)
                path.write_text(text)

    def until(received):
        return sum(m["type"] == "file" for m in received) == 2

    try:
        received = asyncio.run(ws_messages(server.url, [], until, timeout=60, react=react))
    finally:
        path.write_text(original)
    good, bad = [m for m in received if m["type"] == "file"]
    assert good["ok"] and good["texts"]["disk_angle"] == "15 deg" and good["texts"]["depth"] == "42 mm"
    path.write_text(original + "disk_angel = 3\n")
    try:
        expected = cli("check", "watched.toml", cwd=folder).stderr.strip()  # the CLI's line for the same file
    finally:
        path.write_text(original)
    assert not bad["ok"] and bad["error"] == expected and "did you mean disk_angle" in expected


def test_a_kernel_that_dies_is_started_again_and_the_server_goes_on(server):
    before = server.state()["kernel_info"]
    os.kill(before["pid"], signal.SIGKILL)
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline:
        info = server.state()
        if info["kernel"] == "ready" and info["kernel_info"]["pid"] != before["pid"]:
            break
        time.sleep(0.2)
    else:
        raise AssertionError("the kernel was not started again")
    status, live = server.post("/api/build", {"values": {"disk_angle": "11 deg"}})
    assert status == 200 and live["values"]["disk_angle"] == 11.0


def test_a_port_in_use_is_one_line_and_another_host_is_warned_of(tmp_path):
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        done = subprocess.run([CLI, "serve", "--port", str(port), "--host", "localhost"], capture_output=True,
                              text=True, cwd=tmp_path, timeout=300)
        assert done.returncode == 2 and done.stderr.count("\n") == 1
        assert done.stderr.startswith(f"opener-cad: error: --port = {port}: cannot listen on localhost:{port}")
        done = subprocess.run([CLI, "serve", "--port", str(port), "--host", "0.0.0.0"], capture_output=True,
                              text=True, cwd=tmp_path, timeout=300)
        assert done.stderr.splitlines()[0] == ("opener-cad: warning: --host 0.0.0.0: the page has no authentication; "
                                               "anyone who reaches this address can build designs and write into "
                                               "outputs")
    port = str(free_port())  # never listened on: each is refused before
    for args, message in ((["--port", "70000"], "--port = 70000: allowed is 0 to 65535"),
                          (["--rules", "nodeck", "--port", port], "nodeck"),
                          (["--study", "none.csv", "--port", port], "none.csv"),
                          (["-D", "344 kg", "--port", port], "disk_diameter = 344 kg: wrong unit")):
        done = subprocess.run([CLI, "serve", *args], capture_output=True, text=True, cwd=tmp_path, timeout=300)
        assert done.returncode == 2 and message in done.stderr and done.stderr.count("\n") == 1, done.stderr
    assert list(tmp_path.iterdir()) == []
