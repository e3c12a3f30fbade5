"""The real ``opener-cad serve`` for the tests: started on a free port of 127.0.0.1, asked over HTTP and its
WebSocket, stopped with SIGINT as Ctrl-C stops it."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

CLI = str(Path(sys.executable).with_name("opener-cad"))


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Server:
    """A running ``opener-cad serve``: ``url``, ``proc``, ``lines`` (what it printed)."""

    def __init__(self, proc: subprocess.Popen, url: str, lines: list[str]):
        self.proc, self.url, self.lines = proc, url, lines

    def get(self, path: str) -> tuple[int, bytes]:
        try:
            with urllib.request.urlopen(self.url + path.lstrip("/"), timeout=300) as r:
                return r.status, r.read()
        except urllib.error.HTTPError as e:
            return e.code, e.read()

    def post(self, path: str, body) -> tuple[int, dict]:
        data = body if isinstance(body, bytes) else json.dumps(body).encode()
        request = urllib.request.Request(self.url + path.lstrip("/"), data=data,
                                         headers={"Content-Type": "application/json"})
        try:
            with urllib.request.urlopen(request, timeout=300) as r:
                return r.status, json.loads(r.read())
        except urllib.error.HTTPError as e:
            return e.code, json.loads(e.read())

    def state(self) -> dict:
        status, body = self.get("/api/state")
        assert status == 200
        return json.loads(body)

    def wait_ready(self, timeout: float = 900.0) -> dict:
        """Wait for the kernel process to be warm; its info."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            state = self.state()
            if state["kernel"] == "ready":
                return state["kernel_info"]
            time.sleep(0.2)
        raise AssertionError("the kernel did not get ready")


@contextlib.contextmanager
def running_server(*args: str, cwd: Path):
    """Start ``opener-cad serve ARGS --port <free>`` in ``cwd``; yield a :class:`Server`; stop it with SIGINT
    and check that it ended cleanly (exit 0, 'stopped', its kernel process gone)."""
    port = free_port()
    proc = subprocess.Popen([CLI, "serve", *args, "--port", str(port)], cwd=cwd, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    lines = []
    url = None
    while url is None:  # the address is the first line it prints; a server that fails ends instead
        line = proc.stdout.readline()
        if not line:
            raise AssertionError(f"opener-cad serve ended: {proc.wait()} {proc.stderr.read()}")
        lines.append(line)
        if line.startswith("opener-cad serve: http://"):
            url = line.split()[2]
    server = Server(proc, url, lines)
    kernel = None
    try:
        yield server
        kernel = server.state().get("kernel_info", {})
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            out, err = proc.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            proc.kill()
            out, err = proc.communicate()
        server.lines += out.splitlines(keepends=True)
        server.stderr = err
    assert proc.returncode == 0, err
    assert server.lines[-1].strip() == "opener-cad serve: stopped", server.lines
    for pid in (kernel or {}).get("pid"), (kernel or {}).get("helper_pid"):
        if pid:
            assert not _alive(pid), f"process {pid} still runs after the server stopped"


def _alive(pid: int) -> bool:
    for _ in range(50):
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return False
        with contextlib.suppress(OSError):
            if Path(f"/proc/{pid}/stat").read_text().split(") ")[1][0] == "Z":
                return False
        time.sleep(0.1)
    return True


async def ws_messages(url: str, messages: list[dict], until, timeout: float = 300.0, react=None):
    """Send ``messages`` on the page's WebSocket; collect what comes back until ``until(received)`` holds.
    ``react(received)``, after each message, may do something (edit a watched file) and return more
    messages to send."""
    import asyncio

    import aiohttp

    received = []
    async with aiohttp.ClientSession() as session:
        async with session.ws_connect(url.replace("http://", "ws://") + "ws") as ws:
            for m in messages:
                await ws.send_str(json.dumps(m))

            async def read():
                async for msg in ws:
                    received.append(json.loads(msg.data))
                    for more in (react(received) if react else None) or ():
                        await ws.send_str(json.dumps(more))
                    if until(received):
                        return

            await asyncio.wait_for(read(), timeout)
    return received
