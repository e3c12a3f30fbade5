"""The warm kernel: a process that imports CadQuery, OCP and trimesh once and builds designs on request.

The server spawns it (:class:`opener_cad.serve.builds.Kernel`) when it starts. It imports the
libraries, forks a :class:`~opener_cad.helper.Helper` for the second core before its first kernel
operation (the one moment a fork is safe, see opener_cad/helper.py), having frozen the garbage
collector's view of everything imported first (:func:`gc.freeze`: neither process's collector walks
the million-odd objects of OCP, VTK and scipy after every build, nor writes to the pages the fork
shares), and says it is ready. Then it runs the
jobs of its pipe one at a time:

- ``("build", id, design)``: the live build (:func:`live_build`). Between its stages it reads the
  pipe, and a newer build waiting there supersedes it: the build is dropped (``("superseded", id)``)
  and the newer one starts;
- ``("folder", id, design, target, force)``: a whole build folder with its review, through
  :func:`opener_cad.pipeline.build_to_folder`, as ``opener-cad build --review`` writes it;
- ``("stop",)``: end (so does a closed pipe, and the server's death: ``PR_SET_PDEATHSIG``).

Its answers: ``("ready", info)``, ``("stage", id, name)``, ``("done", id, payload, glb)``,
``("superseded", id)``, ``("failed", id, message)``, ``("folder-done", id, info)`` and
``("folder-failed", id, message)``. A job that fails is answered with its error's text (the server
makes it the CLI's one line); the process goes on with the next.

**The live build** is ``opener-cad check``'s work (:func:`opener_cad.pipeline.check_in_memory`)
plus the glTF: the parts, their DEM-quality meshes, the meshes' verdicts, the masses, the furrow
sliced from the meshes, every measure and every verdict with its fixes, and ``opener.glb`` as the
review makes it. The helper builds the parts too, meshes :data:`HELPER_PARTS` and takes the exact
measures of the solids meanwhile. What it leaves out is what only the files need: writing the STL,
OBJ and STEP files, ``manifest.json``, the report, ``furrow.png`` and the review's renders, section
and drawing. So its verdicts and furrow widths are those ``opener-cad build`` reports for the design.
"""

from __future__ import annotations

import collections
import time
from dataclasses import dataclass

from ..tolerances import DEFAULT_TOLERANCES, Tolerances

#: The parts the helper meshes while this process meshes the others (as opener-cad check's helper does,
#: opener_cad/pipeline.py): about a fifth of the meshing, which evens out the two processes' work.
HELPER_PARTS = ("disk_right",)
#: The libraries imported at start, before the helper is forked (both processes then have them).
WARM_LIBRARIES = ("OCP", "cadquery", "trimesh", "scipy.spatial", "opener_cad.pipeline", "opener_cad.review.gltf",
                  "opener_cad.review.html", "opener_cad.mesh.remesh", "opener_cad.rules.fixes")


class Superseded(Exception):
    """A newer build waits: the running one is dropped."""


class Stop(Exception):
    """The server asked the kernel process to end."""


class Inbox:
    """The jobs the server sent, read from the pipe as they come."""

    def __init__(self, conn):
        self.conn = conn
        self.jobs: collections.deque = collections.deque()

    def fetch(self, block: bool = False) -> None:
        """Read every message waiting (with ``block``: wait for one when none is queued)."""
        if block and not self.jobs:
            self.jobs.append(self.conn.recv())
        while self.conn.poll():
            self.jobs.append(self.conn.recv())

    def next_job(self) -> tuple:
        """The next job; of several builds waiting only the newest is kept (the others are superseded)."""
        self.fetch(block=True)
        builds = [job for job in self.jobs if job[0] == "build"]
        for old in builds[:-1]:
            self.jobs.remove(old)
            self.conn.send(("superseded", old[1]))
        return self.jobs.popleft()

    def check(self) -> None:
        """Between two stages of a build: raise :class:`Superseded` when a newer build waits, :class:`Stop`
        when the server asked to stop."""
        self.fetch()
        kinds = {job[0] for job in self.jobs}
        if "stop" in kinds:
            raise Stop()
        if "build" in kinds:
            raise Superseded()


@dataclass
class LiveBuild:
    """One design built on the warm kernel: what the page shows (JSON data) and the glTF model."""

    payload: dict
    glb: bytes


def _helper_work(design, tolerances: Tolerances, names: tuple[str, ...]):
    """The helper's share of a live build: ``({name: (vertices, faces)}, SolidMeasures)`` of ``design``."""
    from ..mesh.remesh import dem_mesh, mesh_arrays
    from ..parts import build_parts
    from ..rules import solid_measures

    parts = build_parts(design)
    meshes = {name: mesh_arrays(dem_mesh(parts[name], tolerances)) for name in names}
    return meshes, solid_measures(design, parts, tolerances)


def live_build(design, deck=None, tolerances: Tolerances = DEFAULT_TOLERANCES, helper=None,
               check=lambda: None, stage=lambda name: None) -> LiveBuild:
    """Build ``design`` and judge it against ``deck`` (None: the default deck), with ``helper`` (a
    :class:`~opener_cad.helper.Helper` or None) on the second core. ``check()`` is called between stages
    (it may raise :class:`Superseded`), ``stage(name)`` as each begins."""
    from ..build import build_result
    from ..mesh.remesh import dem_mesh, mesh_from_arrays
    from ..parts import PART_COLOURS, PART_NAMES, build_parts
    from ..report import part_figures
    from ..review.gltf import glb_bytes, to_gltf_frame
    from ..review.html import verdict_table
    from ..rules import check_build_measured, solid_measures

    started = time.perf_counter()
    times: dict[str, float] = {}

    def timed(name: str):
        now = time.perf_counter()
        times[name] = now
        stage(name)

    on_helper = HELPER_PARTS if helper is not None else ()
    call = helper.submit(_helper_work, design, tolerances, on_helper) if helper is not None else None
    try:
        timed("kernel")
        parts = build_parts(design)
        check()
        timed("meshing")
        meshes = {}
        for name, solid in parts.items():
            if name not in on_helper:
                meshes[name] = dem_mesh(solid, tolerances)
                check()
        timed("measures")
        if call is not None:
            helper_meshes, solid = helper.result(call)
            call = None
        else:  # one core: the measures here, on the parts built above
            helper_meshes, solid = {}, solid_measures(design, parts, tolerances)
    except BaseException:
        if call is not None:
            helper.discard(call)
        raise
    meshes.update({name: mesh_from_arrays(*arrays) for name, arrays in helper_meshes.items()})
    check()
    timed("verdicts")
    result = build_result(design, parts, {name: meshes[name] for name in PART_NAMES}, tolerances)
    checks = check_build_measured(result, solid, deck)
    timed("model")
    glb = glb_bytes(result.meshes, PART_COLOURS, name=design.name)
    ended = time.perf_counter()
    rules = [v.to_dict() for v in checks.verdicts]
    markers = [{"rule": r["id"], "status": r["status"], "value": r["value"], "unit": r["unit"],
                "points_gltf": to_gltf_frame(r["points_mm"]).tolist(), "points_mm": r["points_mm"]}
               for r in rules if r["measure"].startswith("clearance.") and len(r.get("points_mm") or ()) == 2]
    marks = sorted(times.items(), key=lambda item: item[1]) + [("end", ended)]
    payload = {
        "design": design.name, "values": design.values(), "deck": checks.deck_name,
        "seconds": ended - started,
        "stages": {name: marks[i + 1][1] - t for i, (name, t) in enumerate(marks[:-1])},
        "helper": helper is not None,
        "summary": checks.to_dict()["summary"], "rules": rules, "rules_html": verdict_table(rules),
        "furrow": result.furrow.to_report(),
        "parts": {name: {**part_figures(result.mass[name], result.meshes[name], result.quality[name]),
                         "colour": list(PART_COLOURS[name])} for name in PART_NAMES},
        "markers": markers,
    }
    return LiveBuild(payload, glb)


def kernel_main(conn, deck, tolerances: Tolerances, server_pid: int) -> None:
    """The kernel process: warm up, then run jobs until told to stop (see the module docstring)."""
    import gc
    import importlib
    import os
    import signal

    from ..helper import Helper, allow_fork, die_with

    os.setpgrp()  # the terminal's Ctrl-C goes to the server, which stops this process in order
    die_with(server_pid)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    started = time.perf_counter()
    for name in WARM_LIBRARIES:
        importlib.import_module(name)
    gc.freeze()  # before the fork, so that neither process's collector writes to the pages they share
    allow_fork()
    helper = Helper.start()  # before any kernel operation: see opener_cad/helper.py
    conn.send(("ready", {"seconds": time.perf_counter() - started, "helper": helper is not None,
                         "pid": os.getpid(), "helper_pid": helper.pid if helper is not None else None}))
    inbox = Inbox(conn)
    try:
        _serve(inbox, conn, deck, tolerances, helper)
    except (Stop, EOFError, OSError):
        pass
    finally:
        if helper is not None:
            helper.close()


def _serve(inbox: Inbox, conn, deck, tolerances: Tolerances, helper) -> None:
    import gc

    while True:
        job = inbox.next_job()
        if job[0] == "stop":
            return
        if job[0] == "build":
            _run_build(inbox, conn, job[1], job[2], deck, tolerances, helper)
        elif job[0] == "folder":
            _run_folder(conn, *job[1:], deck=deck, tolerances=tolerances)
        if not inbox.jobs:
            gc.collect()  # while idle: what a build left in cycles (the imports are frozen, see kernel_main)


def _run_build(inbox: Inbox, conn, build_id: int, design, deck, tolerances: Tolerances, helper) -> None:
    from ..errors import OpenerError

    try:
        built = live_build(design, deck, tolerances, helper, inbox.check,
                           lambda name: conn.send(("stage", build_id, name)))
    except Superseded:
        conn.send(("superseded", build_id))
    except Stop:
        raise
    except OpenerError as exc:
        conn.send(("failed", build_id, str(exc)))
    except Exception as exc:  # a bug or a kernel failure: said, and the next job runs
        conn.send(("failed", build_id, f"internal error in the build: {type(exc).__name__}: {exc}"))
    else:
        conn.send(("done", build_id, built.payload, built.glb))


def _run_folder(conn, job_id: int, design, target, force: bool, deck, tolerances: Tolerances) -> None:
    from ..errors import OpenerError
    from ..pipeline import build_to_folder

    started = time.perf_counter()
    try:
        outputs = build_to_folder(design, target, force=force, tolerances=tolerances,
                                  rules=True if deck is None else deck, review=True)
    except OpenerError as exc:
        conn.send(("folder-failed", job_id, str(exc)))
    except Exception as exc:  # e.g. no EGL for the review's renders: said, and the next job runs
        conn.send(("folder-failed", job_id, f"{target}: the build failed: {type(exc).__name__}: {exc}"))
    else:
        summary = outputs.checks.to_dict()["summary"] if outputs.checks is not None else None
        conn.send(("folder-done", job_id, {"folder": str(target), "design": design.name, "summary": summary,
                                           "seconds": time.perf_counter() - started}))
