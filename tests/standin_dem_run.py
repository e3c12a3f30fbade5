"""STAND-IN until dem run lands (issue 9): a per-run command that writes a result.json.

NOT a simulation. It stands where ``opener-cad dem run STUDY/run_NN --np N ...`` will stand, so
that the study's plumbing (local executor, Slurm array, collect) is tested end to end before the
real command exists. The integration replaces every use of it with the real ``dem run`` on a tiny
bin (each use is marked ``# STAND-IN until dem run lands (issue 9)``).

    python standin_dem_run.py RUN_DIR --np N [--run-id ID] [anything else, ignored]

It writes RUN_DIR/dem/<ID or 'standin'>/result.json in issue 9's format, published atomically
(a temporary file, then a rename), with made-up responses that the tests can predict from the
run's folder name: Y1 = 300 + 10 n N, Y2 = 90 + n / 10 % for run_NN = n. It appends one line per
call to STUDY/standin_calls.txt: the run, --np, the launcher it was given
(OPENER_CAD_MPI_LAUNCHER), its working folder and the other arguments. Files in STUDY steer it:

* ``standin_hold_<run>``: wait while it exists (at most 120 s), then go on;
* ``standin_fail_<run>``: exit 1 without a result;
* ``standin_bad_<run>``: publish a malformed result.json (Y1 not a number).
"""

# STAND-IN until dem run lands (issue 9)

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
    run_id = args[args.index("--run-id") + 1] if "--run-id" in args else "standin"
    study, run = run_dir.parent, run_dir.name
    n = int(run.split("_")[-1])
    with open(study / "standin_calls.txt", "a", encoding="utf-8") as fh:
        fh.write(json.dumps({"run": run, "np": np_, "pid": os.getpid(),
                             "launcher": os.environ.get("OPENER_CAD_MPI_LAUNCHER"), "cwd": os.getcwd(),
                             "args": args}) + "\n")
    hold = study / f"standin_hold_{run}"
    start = time.monotonic()
    while hold.exists() and time.monotonic() - start < 120:
        time.sleep(0.05)
    if (study / f"standin_fail_{run}").exists():
        print(f"stand-in: {run} fails as asked", file=sys.stderr)
        return 1
    y1 = 300.0 + 10 * n
    result = {
        "Y1_resistance_N": {"value": y1, "standard_error": 1.5, "window_s": [0.4, 1.2]},
        "Y2_stability_pct": {"value": 90.0 + n / 10, "depths_mm": [40.0] * 5, "mean_mm": 40.0, "S_mm": 0.0},
        "vertical_force_N": 120.0, "particles": 0, "engine": "stand-in (no simulation)", "seed": 0,
    }
    if (study / f"standin_bad_{run}").exists():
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
