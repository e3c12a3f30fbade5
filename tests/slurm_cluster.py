"""The one-node Slurm cluster of ``.ci/slurm-up`` as a session fixture.

Without Slurm (or not root) the tests that use it skip, unless OPENER_CAD_REQUIRE_SLURM=1
(set by .ci/run), when they fail: CI must prove the Slurm path on a real cluster. The fixture
starts the cluster (``.ci/slurm-up``: installs Debian's slurm-wlm and munge when missing,
starts munged, slurmctld and slurmd, waits until the node is idle), points SLURM_CONF at it
for the session, and stops it afterwards with ``.ci/slurm-down``, unless it was up before.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
UP, DOWN = REPO / ".ci" / "slurm-up", REPO / ".ci" / "slurm-down"
DAEMONS = ("slurmctld", "slurmd", "sbatch", "squeue", "munged")


def _unavailable(reason: str) -> None:
    if os.environ.get("OPENER_CAD_REQUIRE_SLURM") == "1":
        pytest.fail(f"OPENER_CAD_REQUIRE_SLURM=1 but {reason}")
    pytest.skip(reason)


def _conf_dir() -> Path:
    return Path(os.environ.get("OPENER_CAD_SLURM_DIR", "/tmp/opener-cad-slurm"))


def _up_already() -> bool:
    conf = _conf_dir() / "slurm.conf"
    if not conf.is_file() or shutil.which("sinfo") is None:
        return False
    proc = subprocess.run(["sinfo", "-h", "-N", "-o", "%T"], capture_output=True, text=True, timeout=30,
                          env={**os.environ, "SLURM_CONF": str(conf)})
    return proc.returncode == 0 and proc.stdout.strip() in ("idle", "mixed", "allocated")


@pytest.fixture(scope="session")
def slurm_cluster():
    """SLURM_CONF of a running one-node cluster (this machine); sbatch and squeue use it."""
    if os.geteuid() != 0:
        _unavailable("the one-node Slurm cluster needs root (SlurmUser=root)")
    required = os.environ.get("OPENER_CAD_REQUIRE_SLURM") == "1"
    if not required and not all(shutil.which(d) for d in DAEMONS):
        _unavailable("Slurm is not installed (apt-get install slurm-wlm munge, or run .ci/slurm-up)")
    was_up = _up_already()
    proc = subprocess.run([str(UP)], capture_output=True, text=True, timeout=900)
    m = re.search(r"^export SLURM_CONF=(\S+)$", proc.stdout, re.M)
    if proc.returncode != 0 or m is None:
        pytest.fail(f".ci/slurm-up failed (exit {proc.returncode}): {proc.stderr.strip()[-2000:]}")
    old = os.environ.get("SLURM_CONF")
    os.environ["SLURM_CONF"] = m.group(1)
    try:
        yield m.group(1)
    finally:
        if old is None:
            os.environ.pop("SLURM_CONF", None)
        else:
            os.environ["SLURM_CONF"] = old
        if not was_up:
            subprocess.run([str(DOWN)], capture_output=True, timeout=120)
