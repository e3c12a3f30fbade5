"""A scripted per-run command for ``doe simulate --command``: the executor's paths, failures included.

NOT a simulation. ``--command`` lets a user run any per-run command in place of ``dem run``; this one
does, on purpose, what the tests ask of it, which the real engine cannot be made to do on demand (fail,
publish a malformed result, wait). The same paths with the real ``dem run`` (LIGGGHTS, tiny bin) are
tests/test_doe_simulate_dem.py and the Slurm array test of tests/test_doe_slurm.py.

    python scripted_run.py RUN_DIR --np N [--run-id ID] [anything else, ignored]

It writes RUN_DIR/dem/<ID or 'scripted'>/result.json with the keys of ``dem run``'s (Y1 and its standard
error, Y2, the depths), published atomically (a temporary file, then a rename), with responses the
tests predict from the run's folder name: Y1 = 300 + 10 n N, Y2 = 90 + n / 10 % for run_NN = n. It
appends one line per call to STUDY/scripted_calls.txt: the run, --np, the launcher it was given
(OPENER_CAD_MPI_LAUNCHER), its working folder and the other arguments. Files in STUDY steer it:

* ``scripted_hold_<run>``: wait while it exists (at most 120 s), then go on;
* ``scripted_fail_<run>``: exit 1 without a result;
* ``scripted_bad_<run>``: publish a malformed result.json (Y1 not a number).
"""

from __future__ import annotations

import json
import os
import sys
import tempfile
import time
from pathlib import Path


def main(argv: list[str]) -> int:
    run_dir = Path(argv[0]).resolve()
    args = argv[1:]
    np_ = args[args.index("--np") + 1] if "--np" in args else "?"
    run_id = args[args.index("--run-id") + 1] if "--run-id" in args else "scripted"
    study, run = run_dir.parent, run_dir.name
    n = int(run.split("_")[-1])
    with open(study / "scripted_calls.txt", "a", encoding="utf-8") as fh:
        fh.write(json.dumps({"run": run, "np": np_, "pid": os.getpid(),
                             "launcher": os.environ.get("OPENER_CAD_MPI_LAUNCHER"), "cwd": os.getcwd(),
                             "args": args}) + "\n")
    hold = study / f"scripted_hold_{run}"
    start = time.monotonic()
    while hold.exists() and time.monotonic() - start < 120:
        time.sleep(0.05)
    if (study / f"scripted_fail_{run}").exists():
        print(f"scripted run: {run} fails as asked", file=sys.stderr)
        return 1
    y1 = 300.0 + 10 * n
    result = {
        "Y1_resistance_N": y1, "Y1_se_N": 1.5, "Y1_window_s": [0.4, 1.2],
        "Y2_stability_pct": 90.0 + n / 10, "furrow_depths_mm": [40.0] * 5, "furrow_depth_mean_mm": 40.0,
        "furrow_depth_S_mm": 0.0, "Fz_N": 120.0, "particles": 0, "engine": {"name": "scripted (no simulation)"},
    }
    if (study / f"scripted_bad_{run}").exists():
        result["Y1_resistance_N"] = "lots"
    out = run_dir / "dem" / run_id
    out.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=out, prefix=".result.", suffix=".tmp")
    with os.fdopen(fd, "w", encoding="utf-8") as fh:
        json.dump(result, fh, indent=2)
    os.replace(tmp, out / "result.json")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
