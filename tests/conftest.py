"""Shared fixtures: the default design built once per test session."""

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
