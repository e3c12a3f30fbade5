"""The server's side of the kernel process: one build at a time, the newest wins, results kept a while.

:class:`Kernel` starts the process of :mod:`opener_cad.serve.kernel` (spawned: a fresh interpreter,
never a fork of the server, which runs threads) and hands each of its answers to the event loop.
:class:`Builds` is what the web application asks: ``await builds.build(design)`` returns the live
build's payload, or raises :class:`BuildSuperseded` when a newer request took its place, or
:class:`BuildFailed` with the one-line reason; ``await builds.build_folder(...)`` writes a build
folder. A process that dies (a crash in the CAD kernel) fails the jobs it had and is started again;
the server goes on.
"""

from __future__ import annotations

import asyncio
import collections
import itertools
import os
import threading
import time
from dataclasses import dataclass, field
from typing import Callable

from ..errors import OpenerError
from ..tolerances import DEFAULT_TOLERANCES, Tolerances

#: Live builds kept (payload and glTF), by design: a design visited again shows at once.
CACHE_SIZE = 4


class BuildSuperseded(OpenerError):
    """A newer change took this build's place."""

    def __init__(self):
        super().__init__("superseded by a newer change")


class BuildFailed(OpenerError):
    """The build failed; the message says why (the error of the build, or the kernel's end)."""


def design_key(design) -> tuple:
    """What a live build depends on: every value (the name only labels it)."""
    return tuple(design.values().values())


class Kernel:
    """The kernel process and its pipe; ``on_message(message)`` runs in the event loop for each answer, and
    ``on_exit(code)`` when the process ended without being asked to."""

    def __init__(self, loop: asyncio.AbstractEventLoop, deck, tolerances: Tolerances,
                 on_message: Callable[[tuple], None], on_exit: Callable[[int | None], None]):
        self.loop, self.deck, self.tolerances = loop, deck, tolerances
        self.on_message, self.on_exit = on_message, on_exit
        self.process = None
        self.conn = None
        self.stopping = False
        self.ready = False  # the process said it is warm (until then it holds nothing worth a clean stop)
        self.started_at = 0.0

    def start(self) -> None:
        import multiprocessing

        from .kernel import kernel_main

        ctx = multiprocessing.get_context("spawn")
        ours, theirs = ctx.Pipe()
        self.process = ctx.Process(target=kernel_main, args=(theirs, self.deck, self.tolerances, os.getpid()),
                                   name="opener-cad-kernel", daemon=True)
        self.started_at = time.perf_counter()
        self.process.start()
        theirs.close()
        self.conn = ours
        threading.Thread(target=self._read, args=(ours, self.process), name="kernel-reader", daemon=True).start()

    def _read(self, conn, process) -> None:
        while True:
            try:
                message = conn.recv()
            except (EOFError, OSError):
                break
            self.ready = self.ready or message[0] == "ready"
            if not self._post(self.on_message, message):
                break
        process.join()
        if not self.stopping:
            self._post(self.on_exit, process.exitcode)

    def _post(self, fn, arg) -> bool:
        """Run ``fn(arg)`` in the event loop; False once the loop is closed (the server stopped)."""
        try:
            self.loop.call_soon_threadsafe(fn, arg)
        except RuntimeError:
            return False
        return True

    def send(self, message: tuple) -> None:
        try:
            self.conn.send(message)
        except (OSError, ValueError):  # the process is gone: on_exit follows
            pass

    def stop(self, timeout: float = 10.0) -> None:
        """Ask the process to end, wait for it, kill it if it does not."""
        self.stopping = True
        if self.process is None:
            return
        self.send(("stop",))
        self.process.join(timeout if self.ready else 0.0)  # one still importing is killed at once
        if self.process.is_alive():
            self.process.kill()
            self.process.join()
        self.conn.close()


@dataclass
class _Job:
    id: int
    future: asyncio.Future
    key: tuple | None = None
    stage_listeners: list = field(default_factory=list)


class Builds:
    """Builds on the warm kernel, for the web application (see the module docstring)."""

    def __init__(self, deck=None, tolerances: Tolerances = DEFAULT_TOLERANCES, on_state=None):
        self.deck, self.tolerances = deck, tolerances
        self.on_state = on_state or (lambda state: None)
        self.state = "starting"  # starting, ready, restarting, stopped
        self.kernel_info: dict = {}
        self._ids = itertools.count(1)
        self._jobs: dict[int, _Job] = {}
        self._running: _Job | None = None  # the live build sent last
        self._cache: collections.OrderedDict = collections.OrderedDict()  # key -> (payload, glb)
        self._models: dict[int, bytes] = {}  # build id -> glb, for the builds in the cache
        self.kernel: Kernel | None = None
        self.restarts = 0

    def start(self) -> None:
        loop = asyncio.get_running_loop()
        self.kernel = Kernel(loop, self.deck, self.tolerances, self._on_message, self._on_exit)
        self.kernel.start()

    def stop(self) -> None:
        self.state = "stopped"
        if self.kernel is not None:
            self.kernel.stop()
        for job in list(self._jobs.values()):
            if not job.future.done():
                job.future.set_exception(BuildFailed("the server is stopping"))
        self._jobs.clear()

    # --- requests

    async def build(self, design, on_stage: Callable[[str], None] | None = None) -> dict:
        """The live build of ``design`` (from the cache when it was built lately)."""
        key = design_key(design)
        if key in self._cache:
            self._cache.move_to_end(key)
            return self._cache[key][0]
        running = self._running
        if running is not None and running.key == key and not running.future.done():
            job = running  # the same design is being built: wait for it
        else:
            job = _Job(next(self._ids), asyncio.get_running_loop().create_future(), key)
            self._jobs[job.id] = job
            self._running = job
            self.kernel.send(("build", job.id, design))
        if on_stage is not None:
            job.stage_listeners.append(on_stage)
        return await asyncio.shield(job.future)

    async def build_folder(self, design, target, force: bool) -> dict:
        """Write a whole build folder with its review (after the live build that runs, if any)."""
        job = _Job(next(self._ids), asyncio.get_running_loop().create_future())
        self._jobs[job.id] = job
        self.kernel.send(("folder", job.id, design, target, force))
        return await asyncio.shield(job.future)

    def model(self, build_id: int) -> bytes | None:
        """The glTF of a live build still in the cache."""
        return self._models.get(build_id)

    @property
    def busy(self) -> bool:
        return any(not j.future.done() for j in self._jobs.values())

    # --- the kernel's answers

    def _on_message(self, message: tuple) -> None:
        kind = message[0]
        if kind == "ready":
            self.kernel_info = dict(message[1], start_seconds=time.perf_counter() - self.kernel.started_at)
            self._set_state("ready")
            return
        job = self._jobs.get(message[1])
        if job is None:
            return
        if kind == "stage":
            for listener in job.stage_listeners:
                listener(message[2])
            return
        del self._jobs[job.id]
        if self._running is job:
            self._running = None
        if job.future.done():
            return
        if kind == "done":
            payload = dict(message[2], build_id=job.id, model=f"/api/model/{job.id}.glb")
            self._remember(job.key, payload, message[3])
            job.future.set_result(payload)
        elif kind == "folder-done":
            job.future.set_result(message[2])
        elif kind == "superseded":
            job.future.set_exception(BuildSuperseded())
        else:  # failed, folder-failed
            job.future.set_exception(BuildFailed(message[2]))

    def _remember(self, key: tuple, payload: dict, glb: bytes) -> None:
        self._cache[key] = (payload, glb)
        self._models[payload["build_id"]] = glb
        while len(self._cache) > CACHE_SIZE:
            _, (old, _) = self._cache.popitem(last=False)
            self._models.pop(old["build_id"], None)

    def _on_exit(self, code: int | None) -> None:
        """The kernel process died: fail its jobs, start it again."""
        if self.state == "stopped":
            return
        reason = f"the kernel process ended (exit code {code}) during the build; it is started again"
        for job in list(self._jobs.values()):
            if not job.future.done():
                job.future.set_exception(BuildFailed(reason))
        self._jobs.clear()
        self._running = None
        self.restarts += 1
        self._set_state("restarting")
        self.start()

    def _set_state(self, state: str) -> None:
        self.state = state
        self.on_state(state)
