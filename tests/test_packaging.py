"""The package metadata lists every subpackage and data folder, ships the rule decks and the soils, and builds
without a warning."""

import re
import shutil
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CONFIG = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]


def test_every_subpackage_and_data_folder_is_listed_in_pyproject():
    listed = set(CONFIG["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "opener_cad").rglob("__init__.py")}
    assert found <= listed, sorted(found - listed)
    # folders that hold data files are packages too (else setuptools warns that they are not listed)
    data = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "opener_cad").rglob("*")
            if p.is_file() and p.suffix in (".csv", ".toml")}
    assert data <= listed, sorted(data - listed)
    assert CONFIG["package-dir"]["opener_cad.decks"] == "rules"
    assert CONFIG["package-dir"]["opener_cad.soils"] == "soils"
    assert "*.toml" in CONFIG["package-data"]["opener_cad.soils"]
    assert (ROOT / "soils" / "default.toml").is_file()
    assert "*.toml" in CONFIG["package-data"]["opener_cad.decks"]
    assert "*.toml" in CONFIG["package-data"]["opener_cad.decks.examples"]
    assert (ROOT / "rules" / "default.toml").is_file()


#: Modules the package imports that come with a declared dependency rather than as one of their own:
#: the CAD kernel's bindings and VTK with CadQuery (which pins them), click inside typer.
BROUGHT_BY = {"OCP": "cadquery", "vtkmodules": "cadquery", "click": "typer"}


def test_every_library_the_package_imports_is_a_declared_dependency():
    """An import of a library that is installed only as another one's dependency (contourpy through
    matplotlib) breaks when that one stops needing it: each must be declared in pyproject.toml."""
    import ast

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    declared = {re.split(r"[\s<>=!~\[;]", d, maxsplit=1)[0].lower() for d in project["dependencies"]}
    imported = set()
    for path in (ROOT / "opener_cad").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                imported |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                imported.add(node.module.split(".")[0])
    third_party = imported - set(sys.stdlib_module_names) - {"opener_cad"}
    undeclared = {m for m in third_party if BROUGHT_BY.get(m, m).lower() not in declared}
    assert not undeclared, sorted(undeclared)
    assert set(BROUGHT_BY.values()) <= declared


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """(wheel, pip's output): the wheel built the way `pip install .` builds it, from a copy of the sources
    (setuptools writes build/ and *.egg-info beside the sources it builds; not into the checkout)."""
    src = tmp_path_factory.mktemp("src")
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, src / name)
    for name in ("opener_cad", "rules", "soils"):
        shutil.copytree(ROOT / name, src / name, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    out = tmp_path_factory.mktemp("wheel")
    done = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-w", str(out), str(src)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    (wheel,) = out.glob("opener_cad-*.whl")
    return wheel, done.stdout + done.stderr


def test_the_wheel_builds_without_a_warning_and_holds_the_decks_and_data(built):
    wheel, output = built
    # pip's own note about a package index of this machine's pip configuration is not the package's
    warnings = [line for line in output.splitlines() if "warn" in line.lower()
                and not re.search(r"WARNING: Location '.*' is ignored", line)]
    assert not warnings, "\n".join(warnings)
    names = set(zipfile.ZipFile(wheel).namelist())
    expected = {"opener_cad/decks/default.toml", "opener_cad/decks/examples/strict.toml",
                "opener_cad/soils/default.toml",
                "opener_cad/data/bbd_table3.csv", "opener_cad/cli/__main__.py", "opener_cad/mesh/remesh.py",
                # the live page of opener-cad serve and its JavaScript (copied by tools/web_assets.py, docs/serve.md)
                "opener_cad/serve/web/index.html", "opener_cad/serve/web/app.js", "opener_cad/serve/web/style.css",
                "opener_cad/serve/web/vendor/files.json", "opener_cad/serve/web/vendor/three__build__three.module.js",
                "opener_cad/serve/web/vendor/three__LICENSE.txt"}
    assert expected <= names, sorted(expected - names)
    modules = {str(p.relative_to(ROOT)) for p in (ROOT / "opener_cad").rglob("*.py")}
    assert modules <= names, sorted(modules - names)


def test_an_installed_copy_finds_its_rule_decks_soils_and_data(built, tmp_path):
    """Installed from the wheel (no checkout beside it), the package reads the decks, the soils and Table 3 it
    ships."""
    wheel, _ = built
    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(target), str(wheel)],
                   check=True, capture_output=True)
    code = ("import opener_cad, sys; from opener_cad.rules import load_deck; from opener_cad.rules.deck import DECK_DIR;"
            "from opener_cad.doe.results import table3_path;"
            "from opener_cad.soil import SOIL_DIR; from opener_cad.forces.model import mechanics;"
            "k = mechanics('default');"
            "print(opener_cad.__file__, DECK_DIR, len(load_deck().rules), len(load_deck(DECK_DIR / 'examples' / 'strict.toml').rules),"
            " table3_path().is_file(), SOIL_DIR, k.soil.path, k.c)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path,
                          env={"PYTHONPATH": str(target), "PATH": "/usr/bin:/bin"})
    assert done.returncode == 0, done.stderr
    module, deck_dir, rules, strict, table3, soil_dir, soil, cohesion = done.stdout.split()
    assert module.startswith(str(target)) and deck_dir.startswith(str(target))
    assert int(rules) >= 20 and int(strict) >= 20 and table3 == "True"
    assert soil_dir.startswith(str(target)) and soil == f"{soil_dir}/default.toml" and float(cohesion) == 15000.0
