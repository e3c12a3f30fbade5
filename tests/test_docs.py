"""The documentation runs as written and cites only files that exist.

Every ``opener-cad`` command of the README and of every page of docs/ runs in a temporary folder,
in document order, with the exit code the page states (tests/docs.py says how a page shows a
command); the figures a page quotes are the program's; and every repository path that the
README, the docs, the code or the rule decks cite exists.
"""

from __future__ import annotations

import json
import re

import pytest
from docs import PAGES, README, ROOT, code_lines, commands, page_text, section
from typer.testing import CliRunner

from opener_cad.cli import app

#: How a documented command is run here where running it as written would cost minutes: `doe bbd`
#: builds its 17 runs (tests/test_doe_bbd.py builds them); here it writes the run table only.
ADAPT = {("doe", "bbd"): ("--table-only",)}


def _repository_path(arg: str) -> str:
    """Paths into the repository (rules/..., soils/..., opener_cad/...) are read from it, whatever the folder."""
    return str(ROOT / arg) if arg.startswith(("rules/", "soils/", "opener_cad/")) and (ROOT / arg).exists() else arg


def _readme_wrote_what_it_says(folder):
    assert (folder / "outputs" / "default" / "report.json").is_file()
    wide = json.loads((folder / "outputs" / "wide" / "report.json").read_text())
    assert wide["params"]["disk_diameter"]["value"] == 381.0
    mine = json.loads((folder / "outputs" / "mydesign" / "report.json").read_text())
    assert mine["params"]["convergence_angle"]["value"] == 62.0 and mine["units"]["stl"] == "m"


def _dem_page_wrote_what_it_says(folder):
    deck = folder / "outputs" / "default" / "liggghts"
    assert (deck / "in.opener").is_file() and (deck / "README.md").is_file()
    assert (folder / "outputs" / "d360" / "disk_left.step").is_file()
    manifest = json.loads((folder / "outputs" / "d360" / "manifest.json").read_text())
    assert manifest["parts"][0]["motion"]["rolling_radius_mm"] == 180.0  # -D 360 reached the design
    assert (folder / "outputs" / "fine" / "disk_left.step").is_file()


def _review_page_wrote_what_it_says(folder):
    for build in ("default", "narrow"):
        assert (folder / "outputs" / build / "report.json").is_file()
        assert (folder / "outputs" / build / "review" / "index.html").is_file()
    narrow = json.loads((folder / "outputs" / "narrow" / "review" / "section.json").read_text())
    assert narrow["status"] == "fail" and "24 mm" not in narrow["label"]  # the clearance, not the thickness
    assert not (folder / "outputs" / "absent").exists()
    assert (folder / "study" / "review" / "index.html").is_file() and not (folder / "study" / "run_01").exists()


def _space_page_wrote_what_it_says(folder):
    for name in ("map", "map65", "map-strict", "map-thickness"):
        files = {p.name for p in (folder / "outputs" / name).iterdir()}
        assert {"clearance.png", "y1_analytic.png", "grid.csv", "grid.json"} <= files, name
    data = json.loads((folder / "outputs" / "map65" / "grid.json").read_text())
    assert data["fixed"] == {"convergence_angle": 65.0} and data["list"]["values"] == [18.0, 22.0]
    assert (folder / "outputs" / "sweep.csv").read_text().count("\n") == 501


#: What a page's commands must have written, checked after they ran.
WROTE = {"README.md": _readme_wrote_what_it_says, "dem.md": _dem_page_wrote_what_it_says,
         "review.md": _review_page_wrote_what_it_says, "space.md": _space_page_wrote_what_it_says}


def parse_only(args) -> None:
    """Parse a command line as the CLI would, down to its command's options, without running it: an
    unknown command or option or a missing argument raises click's UsageError (typer's own click)."""
    import typer

    cmd, name, rest = typer.main.get_command(app), "opener-cad", list(args)
    parent = None
    while hasattr(cmd, "resolve_command"):  # a group
        ctx = cmd.make_context(name, rest, parent=parent)
        protected = getattr(ctx, "_protected_args", None) or getattr(ctx, "protected_args", [])
        name, cmd, rest = cmd.resolve_command(ctx, list(protected) + list(ctx.args))
        parent = ctx
    cmd.make_context(name, rest, parent=parent)


@pytest.mark.parametrize("bad, message", [(["doe", "simulat", "x"], "No such command"),
                                          (["doe", "simulate", "x", "--no-such-option"], "No such option"),
                                          (["doe", "simulate"], "Missing parameter: study")])
def test_a_long_command_is_parsed(bad, message):
    """The parser of costly commands ('# ... minutes') refuses what the CLI would refuse, passes a good one."""
    parse_only(["doe", "simulate", "studies/t2", "--jobs", "1", "--", "--steps", "10"])
    with pytest.raises(Exception, match=message) as exc:
        parse_only(bad)
    assert type(exc.value).__name__ in ("UsageError", "NoSuchOption", "MissingParameter")


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_every_documented_command_runs_with_its_exit_code(page, tmp_path, monkeypatch):
    from opener_cad.design import Design

    monkeypatch.chdir(tmp_path)
    (tmp_path / "design.toml").write_text(Design().to_toml())
    runner, done = CliRunner(), set()
    for command in commands(page_text(page)):
        if command.line in done:
            continue  # the same command shown twice runs once
        done.add(command.line)
        if command.costly:  # a DEM run: parsed down to its command's options, not run
            parse_only(command.args)
            continue
        args = [_repository_path(a) for a in command.args] + list(ADAPT.get(command.args[:2], ()))
        result = runner.invoke(app, args)
        assert result.exit_code == command.exit_code, (page.name, command.line, result.output)
        if command.redirect:
            (tmp_path / command.redirect).write_text(result.stdout)
    if page.name in WROTE:
        WROTE[page.name](tmp_path)


def test_the_pages_show_commands():
    """The harness finds the commands (a page whose commands it missed would pass unseen)."""
    counts = {p.name: len(commands(page_text(p))) for p in PAGES}
    assert counts["README.md"] >= 8 and counts["rules.md"] >= 8 and counts["dem.md"] >= 4
    assert [c.args[1] for c in commands(page_text(ROOT / "docs" / "study.md"))] == ["bbd", "fit", "optimize", "plot"]
    assert commands("```sh\nopener-cad check -D 410   # exit 1\n```")[0].exit_code == 1


def test_the_readme_design_file_loads(tmp_path):
    from opener_cad.design import load_design_file

    text = re.search(r"```toml\n(.*?)```", section(README, "Quick start"), flags=re.S).group(1)
    path = tmp_path / "example.toml"
    path.write_text(text)
    d = load_design_file(str(path))
    assert d.name == "wide-blade"
    assert d.disk_diameter == 381.0 and d.disk_angle == 14.0 and d.seed_baffle_thickness == 18.0


def test_the_readme_stays_short():
    assert len(README.read_bytes()) < 12 * 1024


def test_the_rules_page_lists_every_measure_and_every_default_rule():
    from opener_cad.rules import load_deck
    from opener_cad.rules.catalogue import MEASURE_BY_KEY

    doc = page_text(ROOT / "docs" / "rules.md")
    for key in MEASURE_BY_KEY:
        assert f"`{key}`" in doc, key
    for rule in load_deck().rules:
        assert f"`{rule.id}`" in doc or rule.id.startswith("furrow."), rule.id


def test_the_study_page_quotes_the_programs_optimum():
    """The region and chosen point quoted on docs/study.md are what optimize prints."""
    from opener_cad.doe.results import table3_path

    out = CliRunner().invoke(app, ["doe", "optimize", str(table3_path()), "--goal", "Y1=min",
                                   "--goal", "Y2=max", "--format", "json"]).output
    data = json.loads(out)
    text = " ".join(page_text(ROOT / "docs" / "study.md").split())
    b = data["region"]["bounds"]
    quoted = (f"D {b['disk_diameter']['low']:.1f}-{b['disk_diameter']['high']:.1f} mm, "
              f"φ {b['disk_angle']['low']:.2f}-{b['disk_angle']['high']:.2f}°, "
              f"β {b['convergence_angle']['low']:.2f}-{b['convergence_angle']['high']:.2f}°")
    assert quoted in text
    c = data["chosen"]
    chosen = (f"D {c['factors']['disk_diameter']['value']:.1f} mm, φ {c['factors']['disk_angle']['value']:.2f}°, "
              f"β {c['factors']['convergence_angle']['value']:.2f}°, {c['predictions']['Y1_resistance_N']:.2f} N, "
              f"{c['predictions']['Y2_stability_pct']:.2f} %")
    assert chosen in text


def test_the_space_page_quotes_the_programs_figures():
    """The default map's feasible shares, the clearance methods of the 300 designs of
    tests/test_space_closed_forms.py, and the default design's closed-form furrow widths."""
    from opener_cad import closed_forms as cf
    from opener_cad.design import PARAMETERS, Design
    from opener_cad.design_arrays import design_arrays
    from opener_cad.space import jobs
    from opener_cad.space.evaluate import figures_of

    text = " ".join(page_text(ROOT / "docs" / "space.md").split())
    grid = jobs.compute_map(jobs.map_inputs("disk_angle", "disk_diameter", out="unused"))
    shares = [100 * float((grid.feasible[i] == 1).mean()) for i in range(3)]
    assert (f"holds on {shares[0]:.1f} % of the paper's box for a 16 mm baffle, {shares[1]:.1f} % for 20 mm and "
            f"{shares[2]:.1f} % for 24 mm") in text
    import numpy as np

    rng = np.random.default_rng(2024)  # as random_allowed(12000, 2024) of the test
    vals = {p.key: rng.uniform(p.low, p.high, 12000) for p in PARAMETERS}
    da = design_arrays(vals)
    idx = np.nonzero(cf.buildable(da))[0][:300]
    counts = np.bincount(cf.seed_baffle_clearance(design_arrays({k: v[idx] for k, v in vals.items()})).method,
                         minlength=4)
    assert "methods corner {}, rim {}, interference {}, unknown {}".format(*counts) in text
    figs = figures_of(design_arrays(Design().values()))
    assert f"{float(figs['furrow.surface_width']):.3f} against" in text
    assert f"{float(figs['furrow.bottom_width']):.3f} against" in text


def test_the_forces_page_quotes_the_programs_comparison_with_table3():
    """Range, correlation and main effects of the analytic Y1 over Table 3's runs, and the components at the
    paper's optimum, as docs/forces.md quotes them."""
    import csv

    import numpy as np

    from opener_cad.design import Design
    from opener_cad.design_arrays import design_arrays
    from opener_cad.doe.results import table3_path
    from opener_cad.forces.model import analytic_y1, force_report, mechanics

    with open(table3_path(), newline="") as fh:
        rows = list(csv.DictReader(fh))
    factors = {k: np.array([float(r[c]) for r in rows]) for k, c in
               (("disk_diameter", "D_mm"), ("disk_angle", "phi_deg"), ("convergence_angle", "beta_deg"))}
    paper = np.array([float(r["Y1_resistance_N"]) for r in rows])
    k = mechanics()
    y = analytic_y1(design_arrays(factors), k)
    text = " ".join(page_text(ROOT / "docs" / "forces.md").split())
    assert f"spans {y.min():.1f}–{y.max():.1f} N against the paper's {paper.min():.1f}–{paper.max():.1f} N" in text
    assert f"r = {np.corrcoef(y, paper)[0, 1]:.2f}" in text

    def effect(v, x):
        return v[x == x.max()].mean() - v[x == x.min()].mean()

    for name, x in zip(("D", "φ", "β"), factors.values()):
        assert f"{name} {effect(y, x):+.1f} N (" in text and f"{effect(paper, x):+.1f} N)" in text, name
        assert np.sign(effect(y, x)) == np.sign(effect(paper, x))
    c = force_report(Design(), k).components
    assert (f"P {c['cutting_force']:.1f} N, F_Y {c['displacement_resistance']:.1f} N and f1 {c['face_slip']:.1f} N "
            f"per disk, f2 {c['edge_slip']:.1f} N, Y1 {c['Y1_resistance']:.1f} N") in text


def test_the_study_page_levels_file_loads(tmp_path):
    from opener_cad.doe.levels import TABLE2, load_levels

    block = re.search(r"```toml\n(.*?)```", page_text(ROOT / "docs" / "study.md"), flags=re.S).group(1)
    p = tmp_path / "levels.toml"
    p.write_text("\n".join(line.strip() for line in block.splitlines()) + "\n")
    lv = load_levels(p)
    assert [f.levels for f in lv.factors] == [f.levels for f in TABLE2.factors]
    assert lv.base.depth == 40


# ----------------------------------------------------------------------------
# every cited path exists

#: A path into the repository: it starts with one of its top-level folders.
_CITED = re.compile(r"(?<![\w./<>-])((?:docs|opener_cad|rules|soils|tests|benchmarks|\.ci)/(?:[\w./-]*[\w/])?)")
CITING = ([README] + PAGES[1:] + sorted((ROOT / "opener_cad").rglob("*.py")) + sorted((ROOT / "rules").rglob("*.toml"))
          + sorted((ROOT / "soils").rglob("*.toml"))
          + sorted((ROOT / "benchmarks").glob("*.py")) + [ROOT / "Makefile", ROOT / "pyproject.toml"])


def cited_paths(text: str) -> set[str]:
    return {m.group(1).rstrip(".") for m in _CITED.finditer(text)}


def test_the_citation_reader_sees_citations():
    assert cited_paths("see `docs/frame.md`, opener_cad/mesh/quality.py and rules/.") == {
        "docs/frame.md", "opener_cad/mesh/quality.py", "rules/"}
    assert cited_paths("outputs/default/manifest.json and a/docs/x.md") == set()


@pytest.mark.parametrize("path", CITING, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_cited_path_exists(path):
    missing = sorted(p for p in cited_paths(path.read_text(encoding="utf-8")) if not (ROOT / p).exists())
    assert not missing, f"{path.relative_to(ROOT)} cites {missing}"
    assert "geometry.md" not in path.read_text(encoding="utf-8"), "cite docs/frame.md, the project's own page"


def test_the_docs_pages_are_linked_from_the_readme():
    readme = page_text(README)
    for page in PAGES[1:]:
        assert f"`docs/{page.name}`" in readme, page.name


def test_code_blocks_are_found():
    assert code_lines("    opener-cad x\n```sh\nopener-cad y\n```\nprose\n") == ["opener-cad x", "opener-cad y"]


def _bench_study():
    import importlib.util

    spec = importlib.util.spec_from_file_location("bench_study", ROOT / "benchmarks" / "bench_study.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_open_study_page_shows_the_commands_its_script_runs():
    """docs/open-study.md's study commands are those benchmarks/bench_study.py runs (same study folder,
    one run at a time on 2 MPI processes, dem run's own defaults)."""
    page = [c.line for c in commands(section(ROOT / "docs" / "open-study.md", "Reproduce"))]
    assert page == _bench_study().command_lines("outputs/open-study", 2, 1, "")


def test_the_open_study_page_quotes_its_run_table():
    """Every open result quoted on docs/open-study.md is the committed run table's, beside Table 3's row of
    the same levels; with all 17 runs, the correlation and main effects are derived again here."""
    import csv

    import numpy as np

    from opener_cad.doe.results import table3_path

    results = ROOT / "docs" / "open-study-results.csv"
    text = page_text(ROOT / "docs" / "open-study.md")
    with open(results, newline="") as fh:
        mine = list(csv.DictReader(fh))
    with open(table3_path(), newline="") as fh:
        paper = list(csv.DictReader(fh))
    key = ("D_mm", "phi_deg", "beta_deg")
    left = list(paper)
    pairs = []
    for row in mine:
        match = next(p for p in left if all(float(p[k]) == float(row[k]) for k in key))
        left.remove(match)
        pairs.append((row, match))
        if row["Y1_resistance_N"]:
            assert (f"| {row['run']} | {float(row['D_mm']):g} | {float(row['phi_deg']):g} | "
                    f"{float(row['beta_deg']):g} | {float(row['Y1_resistance_N']):.1f} | "
                    f"{float(match['Y1_resistance_N']):.1f} | {float(row['Y2_stability_pct']):.2f} | ") in text
    if not all(r["Y1_resistance_N"] for r in mine):
        return
    for response, short in (("Y1_resistance_N", "Y1"), ("Y2_stability_pct", "Y2")):
        a = np.array([float(o[response]) for o, _ in pairs])
        b = np.array([float(p[response]) for _, p in pairs])
        assert f"| {short}: Pearson r, open against Table 3 | {np.corrcoef(a, b)[0, 1]:.2f} |" in text
        for sym, col in zip(("D", "φ", "β"), key):
            x = np.array([float(o[col]) for o, _ in pairs])
            hi, lo = x == x.max(), x == x.min()
            quoted = f"main effect of {sym} ("
            line = next(ln for ln in text.splitlines() if ln.startswith(f"| {short}: {quoted}"))
            assert f"| {a[hi].mean() - a[lo].mean():+.1f} | {b[hi].mean() - b[lo].mean():+.1f} |" in line
