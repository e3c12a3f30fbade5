"""Shared fixtures: the default design built once per test session; a built 2-run study; a bed cache."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

#: Designs at the corners and centre of the paper's ranges (D mm, phi deg, beta deg).
PAPER_CORNERS = [(320, 10, 55), (400, 20, 75), (320, 20, 75), (400, 10, 55), (360, 15, 65), (344, 12.9, 58.4)]


@pytest.fixture(scope="session")
def default_design():
    from opener_cad.design import Design

    return Design()


@pytest.fixture(scope="session")
def default_build(default_design):
    from opener_cad.build import build_design

    return build_design(default_design)


@pytest.fixture(scope="session")
def default_output(default_design, tmp_path_factory):
    """The default design written by build_to_folder into a temporary folder."""
    from opener_cad.pipeline import build_to_folder

    out = tmp_path_factory.mktemp("build") / "default"
    build_to_folder(default_design, out)
    return out


@pytest.fixture(scope="session")
def two_run_study_built(tmp_path_factory):
    """Runs 1 and 2 of Table 2 as a study of their own, built once per session (tests/dem_study.py);
    copy it before simulating."""
    from dem_study import make_two_run_study

    return make_two_run_study(tmp_path_factory.mktemp("two-run") / "study")


@pytest.fixture(scope="session")
def dem_beds(tmp_path_factory):
    """One bed cache for the session's `dem run`s (a bed is made once per bin, soil, seed and process grid)."""
    return tmp_path_factory.mktemp("dem-beds")
