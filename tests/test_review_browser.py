"""The review pages in a real browser: Debian's chromium, headless, driven by Playwright (which downloads
no browser here). Each page loads with no console error and no failed or outside request, every image
decodes with a non-zero size, and the failing rule comes first. Screenshots are kept as test artefacts
in $OPENER_CAD_TEST_ARTEFACTS (CI: outputs/ci-artefacts/) or else in the test's temporary folder.

Without chromium or Playwright the tests are skipped, unless OPENER_CAD_REQUIRE_BROWSER=1 (set by
.ci/run, which installs chromium): then they fail.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from browser_helpers import CHROMIUM, FLAGS, artefacts_folder, browser_or_skip, watch_problems
from review_helpers import FAILING, make_study


@pytest.fixture(scope="module")
def browser():
    browser_or_skip()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=FLAGS)
        yield b
        b.close()


@pytest.fixture(scope="module")
def artefacts(tmp_path_factory) -> Path:
    return artefacts_folder(tmp_path_factory)


@pytest.fixture(scope="module")
def pages(tmp_path_factory):
    """``page(label)``: index.html of the default design, of the failing design or of a study, made on
    first use (so that a test worker makes only the pages its tests open)."""
    from opener_cad.design import Design
    from opener_cad.doe.report import write_study_report
    from opener_cad.pipeline import build_to_folder

    browser_or_skip()
    root = tmp_path_factory.mktemp("pages")
    made = {}

    def page(label: str) -> Path:
        if label not in made:
            if label == "study":
                review_dir, _ = write_study_report(make_study(root / "study", built_runs=("run_03",)))
            else:
                changes = {"default": {}, "seed-baffle-24mm": FAILING}[label]
                build_to_folder(Design().replace(**changes), root / label, review=True)
                review_dir = root / label / "review"
            made[label] = review_dir / "index.html"
        return made[label]

    return page


def open_page(browser, path: Path):
    """Load ``path``; returns (page, problems): console errors, page errors, failed or outside requests."""
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    problems = watch_problems(page, lambda url: url.split(":", 1)[0] in ("file", "data"))
    page.goto(path.as_uri(), wait_until="load")
    return page, problems


def check_images(page) -> int:
    decoded = page.evaluate("""async () => Promise.all(Array.from(document.images).map(async (img) => {
        let ok = true; try { await img.decode(); } catch (e) { ok = false; }
        return {src: img.src.slice(0, 40), ok, w: img.naturalWidth, h: img.naturalHeight, done: img.complete};
    }))""")
    assert decoded, "no image on the page"
    bad = [d for d in decoded if not (d["ok"] and d["done"] and d["w"] > 0 and d["h"] > 0)]
    assert not bad, bad
    return len(decoded)


@pytest.mark.parametrize("label, first_rule, first_status", [
    ("default", None, "pass"),
    ("seed-baffle-24mm", "seed_baffle.disk_clearance", "fail"),
])
def test_design_review_page(browser, pages, artefacts, label, first_rule, first_status):
    page, problems = open_page(browser, pages(label))
    try:
        n = check_images(page)
        assert n == 7  # four views, the section, the drawing, the furrow plot
        rows = page.eval_on_selector_all("#rule-table tbody tr",
                                         "rs => rs.map(r => [r.dataset.rule, r.dataset.status])")
        statuses = [s for _, s in rows]
        assert rows[0][1] == first_status
        if first_rule:
            assert rows[0][0] == first_rule
            # every failure before every pass
            assert statuses.index("pass") > max(i for i, s in enumerate(statuses) if s == "fail")
            assert first_rule in page.inner_text("#summary")
        else:
            assert "fail" not in statuses
        assert page.is_visible("#drawing img") and page.is_visible("#views img")
        shot = artefacts / f"review-{label}.png"
        page.screenshot(path=str(shot), full_page=True)
        assert shot.stat().st_size > 10000
        assert not problems, problems
    finally:
        page.close()


def test_study_report_page(browser, pages, artefacts):
    page, problems = open_page(browser, pages("study"))
    try:
        n = check_images(page)
        runs = page.eval_on_selector_all("figure.run", "fs => fs.length")
        assert runs == 17 and n == 17 + 12
        assert page.is_visible("#anova") and page.is_visible("#optimum-table")
        shot = artefacts / "study-report.png"
        page.screenshot(path=str(shot), full_page=True)
        assert shot.stat().st_size > 10000
        assert not problems, problems
    finally:
        page.close()

