"""The real engines the tests drive: each found on PATH, or the test skipped, or failed when CI requires it.

.ci/run sets OPENER_CAD_REQUIRE_LIGGGHTS=1 after installing Debian's liggghts, so that there a missing
engine fails the tests that need it instead of skipping them.
"""

from __future__ import annotations

import os
import shutil

import pytest


def require_liggghts() -> str:
    """The path of the ``liggghts`` binary; skip the test without one (fail under OPENER_CAD_REQUIRE_LIGGGHTS=1)."""
    exe = shutil.which("liggghts")
    if exe is None:
        if os.environ.get("OPENER_CAD_REQUIRE_LIGGGHTS") == "1":
            pytest.fail("OPENER_CAD_REQUIRE_LIGGGHTS=1 but no 'liggghts' on PATH (apt-get install liggghts)")
        pytest.skip("LIGGGHTS is not installed (apt-get install liggghts)")
    return exe
