"""The live page of ``opener-cad serve`` in Debian's chromium (Playwright, WebGL on SwiftShader): it loads with
no console error and no failed or outside request; moving the φ slider changes b and the clearance as it
moves; letting go brings the exact verdicts (those of ``opener-cad check``) and a WebGL canvas that is not
blank (its pixels read back); "344 kg" in the D field shows the CLI's one-line error and builds nothing; Save
writes a design file that ``opener-cad build`` rebuilds to the same verdicts. Screenshots are kept as
artefacts (tests/browser_helpers.py)."""

from __future__ import annotations

import io
import json
import subprocess

import pytest

from browser_helpers import CHROMIUM, WEBGL_FLAGS, artefacts_folder, browser_or_skip, watch_problems
from serve_helpers import CLI, running_server
from test_serve import cli_error

pytestmark = pytest.mark.xdist_group("serve-browser")


@pytest.fixture(scope="module")
def page_and_server(tmp_path_factory):
    browser_or_skip()
    from playwright.sync_api import sync_playwright

    root = tmp_path_factory.mktemp("live")
    with running_server("--out", "out", cwd=root) as server, sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=WEBGL_FLAGS)
        page = browser.new_page(viewport={"width": 1500, "height": 1100})
        problems = watch_problems(page, lambda url: url.startswith(server.url) or url.startswith("ws://127.0.0.1")
                                  or url.startswith("data:"))
        page.goto(server.url, wait_until="load")
        yield page, server, root, problems
        browser.close()


def closed_text(page, key: str) -> str:
    return page.inner_text(f'#closed-table tr[data-key="{key}"] td.num')


def exact_built(page, timeout=300_000):
    """Wait for the exact build of the page's current design to be shown."""
    page.wait_for_function("""() => { const l = window.openerLive;
        return l.lastBuild && l.lastClosed && l.modelBuild === l.lastBuild.build_id
            && !document.getElementById('exact').classList.contains('stale')
            && Object.keys(l.lastClosed.values).every(k => l.lastBuild.values[k] === l.lastClosed.values[k]); }""",
                           timeout=timeout)


def test_the_live_page(page_and_server, tmp_path_factory):
    page, server, root, problems = page_and_server
    artefacts = artefacts_folder(tmp_path_factory)
    exact_built(page)
    b0, c0 = closed_text(page, "furrow.eq20_width"), closed_text(page, "clearance.seed_baffle.disk")
    assert b0 == "18.395 mm" and c0 == "5.3655 mm"

    # --- move the phi slider: b and the clearance change while it moves
    slider = page.locator("#s-disk_angle")
    box = slider.bounding_box()
    lo, hi = (float(slider.get_attribute(a)) for a in ("min", "max"))
    y = box["y"] + box["height"] / 2
    x_of = lambda v: box["x"] + 8 + (v - lo) / (hi - lo) * (box["width"] - 16)  # noqa: E731
    page.mouse.move(x_of(12.9), y)
    page.mouse.down()
    seen = set()
    for v in (13.4, 13.9, 14.4, 14.9, 15.4):
        page.mouse.move(x_of(v), y, steps=3)
        # the numbers shown are those of the slider's value now
        page.wait_for_function("""() => Math.abs(window.openerLive.lastClosed.values.disk_angle
                                                 - Number(document.querySelector('#s-disk_angle').value)) < 1e-9""")
        seen.add((closed_text(page, "furrow.eq20_width"), closed_text(page, "clearance.seed_baffle.disk")))
    building_while_moving = page.evaluate("() => window.openerLive.buildsDone")
    page.mouse.up()
    assert len(seen) >= 3 and all(b != b0 and c != c0 for b, c in seen), seen
    phi = page.evaluate("() => window.openerLive.lastClosed.values.disk_angle")
    assert 14.5 < phi < 16.5
    page.screenshot(path=str(artefacts / "serve-moving.png"), full_page=True)

    # --- letting go: the exact verdicts of opener-cad check, and the model drawn
    exact_built(page)
    assert page.evaluate("() => window.openerLive.buildsDone") > building_while_moving
    done = subprocess.run([CLI, "check", "--disk-angle", f"{phi} deg", "--format", "json"], capture_output=True,
                          text=True, cwd=root)
    expected = {r["id"]: r["status"] for r in json.loads(done.stdout)["rules"]}
    shown = dict(page.eval_on_selector_all("#rules tr[data-rule]", "rs => rs.map(r => [r.dataset.rule, r.dataset.status])"))
    assert shown == expected
    stats = page.evaluate("() => window.openerLive.pixels()")
    assert stats["nonBackground"] > 0.1 and stats["colours"] > 20, stats
    png = page.locator("#model-canvas").screenshot(path=str(artefacts / "serve-model.png"))
    from PIL import Image

    image = Image.open(io.BytesIO(png)).convert("RGB")
    assert len(set(image.resize((120, 90)).getdata())) > 50  # the screenshot, read apart from WebGL, is no blank
    assert "seed-baffle clearance" in page.inner_text("#viewer-note")

    # --- a bad value: the CLI's one line, inline, and nothing built
    builds = page.evaluate("() => window.openerLive.buildsDone")
    page.fill("#f-disk_diameter", "344 kg")
    page.press("#f-disk_diameter", "Enter")
    error = page.locator('.param[data-key="disk_diameter"] .error')
    error.wait_for(state="visible")
    assert error.inner_text() == cli_error("disk_diameter", "344 kg")
    page.screenshot(path=str(artefacts / "serve-bad-value.png"), full_page=True)
    page.wait_for_timeout(1000)
    assert page.evaluate("() => window.openerLive.buildsDone") == builds
    page.fill("#f-disk_diameter", "344 mm")
    page.press("#f-disk_diameter", "Enter")
    error.wait_for(state="hidden")
    exact_built(page)

    # --- Save: a design file that opener-cad build rebuilds to the same verdicts
    page.fill("#name", "from-page")
    page.click("#save")
    page.locator("#saved").wait_for()
    assert "out/from-page.toml" in page.inner_text("#saved")
    done = subprocess.run([CLI, "build", "out/from-page.toml", "--out", "rebuilt"], capture_output=True, text=True,
                          cwd=root)
    assert done.returncode == 0, done.stderr
    rebuilt = {r["id"]: (r["status"], r["value"]) for r in json.loads((root / "rebuilt" / "report.json").read_text())["rules"]}
    live = {r["id"]: (r["status"], r["value"]) for r in page.evaluate("() => window.openerLive.lastBuild.rules")}
    assert live.keys() == rebuilt.keys()
    for key, (status, value) in live.items():
        assert status == rebuilt[key][0], key
        assert value == pytest.approx(rebuilt[key][1], rel=1e-9, abs=1e-9) if value is not None else True
    page.screenshot(path=str(artefacts / "serve-page.png"), full_page=True)
    assert not problems, problems
