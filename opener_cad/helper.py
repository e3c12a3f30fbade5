"""A helper process for the second core: forked before the CAD kernel's first operation, it runs
calls in the order they are sent and hands their results back.

``opener-cad build`` and ``check`` spend about a third of their work on the exact measures of
the solids (OCCT distances and booleans) and on the furrow picture, none of which the meshes
need; :mod:`opener_cad.pipeline` sends them to a :class:`Helper` and meshes meanwhile.

Forking is safe only before the kernel has started threads: a child forked from a process
that has run an OCCT boolean can inherit one of its workers' locks held and hang (see
:mod:`opener_cad.doe.batch`). Importing OCP and CadQuery starts none. So a process may fork
a helper only when it says it has run no kernel operation yet (:func:`allow_fork`, which
``opener_cad.cli.main`` calls first thing), and only once: :meth:`Helper.start` returns None
otherwise, and the caller does the work itself. It returns None too when the process may run
on one core only (``taskset``, a cpuset): there the helper could only compete with its caller.

Nothing a helper does can change a result or an error message: a call that fails in the
helper (it raised, its result could not be sent, the helper died or stopped making
progress) is run again in the caller, which then raises or returns exactly what it would
have without a helper. The helper dies with its parent (``PR_SET_PDEATHSIG``), and the
parent reaps it when done, so neither a kill nor an error leaves a process behind.
"""

from __future__ import annotations

import os
import pickle
import select
import signal
import struct
import sys
from typing import Any, Callable

#: A helper whose CPU time has not moved for this long (s) while a result is awaited is stuck.
STUCK_SECONDS = 20.0

_fork_allowed = False


def allow_fork() -> None:
    """Let this process fork one helper: call it only where no CAD-kernel operation has run yet."""
    global _fork_allowed
    _fork_allowed = hasattr(os, "fork") and sys.platform.startswith("linux")


def usable_cores() -> int:
    """The cores this process may run on (its CPU affinity: ``taskset``, a cgroup's cpuset)."""
    return len(os.sched_getaffinity(0))


class Helper:
    """A forked child that runs ``fn(*args)`` calls in order (``fn`` a module-level function, the
    arguments and results picklable); :meth:`result` falls back to running a call here."""

    def __init__(self, pid: int, to_child: int, from_child: int):
        self.pid = pid
        self._to_child, self._from_child = to_child, from_child
        self._calls: list[tuple[Callable, tuple] | None] = []  # None: answered or discarded
        self._results: dict[int, tuple[bool, Any]] = {}
        self._discarded: set[int] = set()  # calls whose result is dropped when it comes
        self._broken = False

    @classmethod
    def start(cls) -> Helper | None:
        """Fork the helper now, or None when this process may not fork (see :func:`allow_fork`) or may
        run on one core only (a helper would then only add its own cost: the caller does the work)."""
        global _fork_allowed
        if not _fork_allowed:
            return None
        _fork_allowed = False
        if usable_cores() < 2:
            return None
        down_r, down_w = os.pipe()
        up_r, up_w = os.pipe()
        sys.stdout.flush()
        sys.stderr.flush()
        parent = os.getpid()
        pid = os.fork()
        if pid == 0:  # the helper
            code = 1
            try:
                os.close(down_w)
                os.close(up_r)
                die_with(parent)
                _serve(down_r, up_w)
                code = 0
            finally:
                os._exit(code)  # never the parent's clean-up, buffers or exit handlers
        os.close(down_r)
        os.close(up_w)
        return cls(pid, down_w, up_r)

    def submit(self, fn: Callable, *args) -> int:
        """Send ``fn(*args)`` to the helper; the call's number, for :meth:`result`."""
        call = len(self._calls)
        self._calls.append((fn, args))
        if not self._broken:
            try:
                _send(self._to_child, (call, fn, args))
            except (OSError, pickle.PicklingError, TypeError, AttributeError):
                self._break()
        return call

    def result(self, call: int):
        """The value of call ``call``: the helper's, or, if the helper could not give it, computed here."""
        while not self._broken and call not in self._results:
            message = self._receive()
            if message is None:
                self._break()
            elif message[0] in self._discarded:
                self._discarded.remove(message[0])
            else:
                self._results[message[0]] = message[1:]
        ok, value = self._results.pop(call, (False, None))
        fn, args = self._calls[call]
        self._calls[call] = None  # a long-lived helper (opener-cad serve) keeps no call's arguments
        return value if ok else fn(*args)

    def discard(self, call: int) -> None:
        """Forget call ``call``, whose caller no longer needs it: its result is dropped when it comes."""
        self._calls[call] = None
        if self._results.pop(call, None) is None and not self._broken:
            self._discarded.add(call)

    def close(self) -> None:
        """End the helper and reap it."""
        for fd in (self._to_child, self._from_child):
            try:
                os.close(fd)
            except OSError:
                pass
        self._to_child = self._from_child = -1
        if self.pid:
            try:
                os.kill(self.pid, signal.SIGKILL)
            except ProcessLookupError:  # pragma: no cover - it ended already
                pass
            os.waitpid(self.pid, 0)
            self.pid = 0

    def __enter__(self) -> Helper:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _break(self) -> None:
        self._broken = True
        self.close()

    def _receive(self):
        """The next (call, ok, value) from the helper, or None if it died or is stuck."""
        cpu, still = _cpu_ticks(self.pid), 0.0
        while True:
            ready, _, _ = select.select([self._from_child], [], [], 1.0)
            if ready:
                try:
                    return _read(self._from_child)
                except (OSError, EOFError, pickle.UnpicklingError, AttributeError, ImportError):
                    return None
            now = _cpu_ticks(self.pid)
            if now is None:
                return None
            still = still + 1.0 if now == cpu else 0.0
            cpu = now
            if still >= STUCK_SECONDS:
                return None


def die_with(parent: int) -> None:
    """Ask the kernel to kill this process when its parent dies; exit at once if it is gone already."""
    import ctypes

    signal.signal(signal.SIGINT, signal.SIG_DFL)
    pr_set_pdeathsig = 1
    ctypes.CDLL(None, use_errno=True).prctl(pr_set_pdeathsig, int(signal.SIGKILL), 0, 0, 0)
    if os.getppid() != parent:
        os._exit(1)


def _serve(inbox: int, outbox: int) -> None:
    """The helper's loop: run each call received, send back (call, ok, value), until the parent closes."""
    while True:
        try:
            call, fn, args = _read(inbox)
        except EOFError:
            return
        try:
            reply = pickle.dumps((call, True, fn(*args)), protocol=pickle.HIGHEST_PROTOCOL)
        except Exception:  # the parent runs it again and meets the same error itself
            reply = pickle.dumps((call, False, None), protocol=pickle.HIGHEST_PROTOCOL)
        _write(outbox, reply)


_HEADER = struct.Struct("!Q")


def _send(fd: int, obj) -> None:
    _write(fd, pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL))


def _write(fd: int, data: bytes) -> None:
    view = memoryview(_HEADER.pack(len(data)) + data)
    while view:
        view = view[os.write(fd, view):]


def _read(fd: int):
    (size,) = _HEADER.unpack(_read_exactly(fd, _HEADER.size))
    return pickle.loads(_read_exactly(fd, size))


def _read_exactly(fd: int, size: int) -> bytes:
    chunks, left = [], size
    while left:
        chunk = os.read(fd, min(left, 1 << 20))
        if not chunk:
            raise EOFError
        chunks.append(chunk)
        left -= len(chunk)
    return b"".join(chunks)


def _cpu_ticks(pid: int) -> int | None:
    """User + system CPU time of process ``pid`` in clock ticks, or None if it is gone (or a zombie)."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as fh:
            fields = fh.read().rsplit(b")", 1)[1].split()
    except OSError:
        return None
    if fields[0] in (b"Z", b"X"):
        return None
    return int(fields[11]) + int(fields[12])
