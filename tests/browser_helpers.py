"""Debian's chromium, headless, driven by Playwright (which downloads no browser here), for the page tests.

Without chromium or Playwright the browser tests are skipped, unless OPENER_CAD_REQUIRE_BROWSER=1 (set by
.ci/run, which installs chromium): then they fail. Screenshots are kept as test artefacts in
$OPENER_CAD_TEST_ARTEFACTS (CI: outputs/ci-artefacts/) or else in the test's temporary folder.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

CHROMIUM = "/usr/bin/chromium"
#: Flags for a root session on a closed network (see docs/review.md): no sandbox, no GPU, and none of
#: the browser's own background connections.
FLAGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync"]
#: WebGL on the CPU (SwiftShader through ANGLE): recent Chromium falls back to it only when told to.
WEBGL_FLAGS = [f for f in FLAGS if f != "--disable-gpu"] + ["--use-angle=swiftshader", "--enable-unsafe-swiftshader"]


def browser_or_skip() -> None:
    required = os.environ.get("OPENER_CAD_REQUIRE_BROWSER") == "1"
    missing = []
    if not Path(CHROMIUM).is_file():
        missing.append(f"{CHROMIUM} (Debian package chromium)")
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        missing.append("the playwright Python package")
    if missing:
        if required:
            pytest.fail("browser tests required but missing: " + ", ".join(missing))
        pytest.skip("no browser: " + ", ".join(missing))


def artefacts_folder(tmp_path_factory) -> Path:
    where = os.environ.get("OPENER_CAD_TEST_ARTEFACTS")
    folder = Path(where) if where else tmp_path_factory.mktemp("artefacts")
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def watch_problems(page, allowed) -> list[str]:
    """Console errors, page errors, failed requests and requests to anywhere but ``allowed(url)`` (aborted),
    as they happen, into the list returned."""
    problems: list[str] = []
    page.on("console", lambda m: problems.append(f"console {m.type}: {m.text}") if m.type == "error" else None)
    page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
    page.on("requestfailed", lambda r: problems.append(f"failed request: {r.url} ({r.failure})"))

    def route(r):
        if allowed(r.request.url):
            r.continue_()
        else:
            problems.append(f"outside request: {r.request.url}")
            r.abort()

    page.route("**/*", route)
    return problems
