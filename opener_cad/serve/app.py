"""The web application of ``opener-cad serve`` (aiohttp): the page, its WebSocket, the API, the watched file.

Routes (docs/serve.md lists them with examples):

- ``GET /``: the page; ``/static/...``: its script and style; ``/vendor/...``: the JavaScript
  libraries packaged with it (``web/vendor/files.json``); ``/review.css``: the review page's style;
- ``GET /ws``: the page's live channel. The page sends ``{"type": "design", "seq", "values",
  "name", "map": {"x", "y"}, "build"}``; the server answers ``closed`` (the closed forms, or the
  CLI's one-line error and no build), ``map`` (when the map changed), and with ``build`` the states
  of the exact build (``running`` with its stage, ``done`` with the verdicts and the model's
  address, ``superseded``, ``failed``). It pushes ``file`` when the watched design file changes and
  ``kernel`` when the kernel process is ready or restarted;
- the API, JSON in and out, the same functions as the page's channel: ``GET /api/state``,
  ``POST /api/closed-forms``, ``/api/map``, ``/api/build`` (waits for the exact build),
  ``/api/save``, ``/api/build-folder``; ``GET /api/model/{id}.glb``; ``GET /files/{name}/{file}``
  (downloads of a build folder). A refused request is HTTP 400 with ``{"error": <the CLI's line>}``
  (404 for what is not there); the server goes on.
"""

from __future__ import annotations

import asyncio
import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from aiohttp import WSMsgType, web

from ..errors import OpenerError, ParameterError
from .builds import BuildFailed, Builds, BuildSuperseded
from .inputs import error_line, page_design, value_texts
from .live import DEFAULT_AXES, MapAxes, closed_form_view, colour_table, map_key, map_view, parameter_rows

#: The page's own files (web/), by URL name.
STATIC = {"app.js": "application/javascript", "viewer.js": "application/javascript",
          "plots.js": "application/javascript", "style.css": "text/css"}
LOOPBACK = ("127.0.0.1", "localhost", "::1")


@dataclass(frozen=True)
class ServeSettings:
    """Everything the server is started with, read and checked before it starts (opener_cad/cli/serve.py)."""

    load_design: Callable  # () -> Design: the base design (design file and options), read again on a change
    design: object  # the first base design
    watch: Path | None  # the design file watched, if one was given
    deck: object  # the rule deck (for the closed-form verdicts)
    deck_arg: object  # the deck the kernel checks with: None for the default deck, as the CLI
    mechanics: object  # the soil's constants (forces.model.MechanicsConstants), for the analytic Y1
    tolerances: object
    study: object  # serve.study.StudyModel or None
    out_dir: Path  # where Save and Build write
    host: str = "127.0.0.1"
    port: int = 8765


#: The page's files (package data of opener_cad.serve.web).
WEB = Path(__file__).resolve().parent / "web"


def vendor_table() -> dict:
    """``web/vendor/files.json``: URL path -> packaged copy (an :class:`OpenerError` when it is missing)."""
    from .errors import WebAssetsError

    try:
        table = json.loads((WEB / "vendor" / "files.json").read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise WebAssetsError(str(WEB / "vendor"), exc.strerror if isinstance(exc, OSError) else str(exc)) from None
    for name in table["files"].values():
        if not (WEB / "vendor" / name).is_file():
            raise WebAssetsError(str(WEB / "vendor" / name), "missing")
    return table


class Client:
    """One page's WebSocket: its messages out in order, its map and its latest build."""

    def __init__(self, ws: web.WebSocketResponse):
        self.ws = ws
        self.outbox: asyncio.Queue = asyncio.Queue()
        self.map_key = None
        self.build_seq = 0
        self.writer = asyncio.create_task(self._write())

    def send(self, message: dict) -> None:
        self.outbox.put_nowait(message)

    async def _write(self) -> None:
        while True:
            message = await self.outbox.get()
            if message is None:
                return
            try:
                await self.ws.send_str(_dumps(message))
            except (ConnectionError, RuntimeError):
                return

    async def close(self) -> None:
        self.outbox.put_nowait(None)
        await self.writer


class LiveApp:
    """The server's state (the base design, the clients, the builds) and its routes."""

    def __init__(self, settings: ServeSettings):
        self.settings = settings
        self.base = settings.design
        self.file_error: str | None = None
        self.clients: set[Client] = set()
        self.builds = Builds(settings.deck_arg, settings.tolerances, on_state=self._kernel_state)
        self.study = settings.study
        self.vendor = vendor_table()
        self.index_html = (WEB / "index.html").read_bytes()
        self.colours = colour_table()
        self.started = time.time()
        self.web = web.Application(client_max_size=1 << 20)
        self.web.add_routes([
            web.get("/", self.page), web.get("/static/{name}", self.static), web.get("/vendor/{path:.+}", self.vendor_file),
            web.get("/review.css", self.review_css), web.get("/ws", self.websocket),
            web.get("/api/state", self.api_state), web.post("/api/closed-forms", self.api_closed_forms),
            web.post("/api/map", self.api_map), web.post("/api/build", self.api_build),
            web.post("/api/save", self.api_save), web.post("/api/build-folder", self.api_build_folder),
            web.get("/api/model/{id}.glb", self.api_model), web.get("/files/{name}/{file:.+}", self.files),
        ])

    # --- the state the page starts from

    def state(self) -> dict:
        s = self.settings
        return {
            "version": _version(), "design": self.base.name, "parameters": parameter_rows(self.base),
            "texts": value_texts(self.base), "deck": s.deck.name, "watch": str(s.watch) if s.watch else None,
            "file_error": self.file_error, "out_dir": str(s.out_dir), "study": self.study is not None,
            "kernel": self.builds.state, "kernel_info": self.builds.kernel_info,
            "map": {"x": DEFAULT_AXES.x, "y": DEFAULT_AXES.y}, "colours": self.colours,
            "mesh_deflection_mm": s.tolerances.mesh_deflection,
        }

    # --- the work, shared by the page's channel and the API

    def design_of(self, message: dict):
        return page_design(message.get("values", {}), self.base, message.get("name"))

    def closed(self, design) -> dict:
        view = closed_form_view(design, self.settings.deck, self.settings.mechanics)
        view["texts"] = value_texts(design)
        if self.study is not None:
            from .study import study_view

            view["study"] = study_view(self.study, design)
        return view

    @staticmethod
    def axes_of(message: dict) -> MapAxes:
        wanted = message.get("map") or {}
        if not isinstance(wanted, dict):
            raise ParameterError("map", wanted, "expected {\"x\": key, \"y\": key}")
        return MapAxes(str(wanted.get("x", DEFAULT_AXES.x)), str(wanted.get("y", DEFAULT_AXES.y))).check()

    async def save(self, message: dict) -> dict:
        from .files import save_design

        design = self.design_of(message)
        path = save_design(design, self.settings.out_dir, force=bool(message.get("force", False)))
        return {"path": str(path), "design": design.name, "text": design.to_toml()}

    async def build_folder(self, message: dict) -> dict:
        from .files import STL_ZIP, build_folder_target

        design = self.design_of(message)
        force = bool(message.get("force", False))
        target = build_folder_target(self.settings.out_dir, design.name, force)  # refused before any work
        info = await self.builds.build_folder(design, target, force)
        base = f"/files/{design.name}"
        return dict(info, step=f"{base}/opener.step", stl_zip=f"{base}/{STL_ZIP}", review=f"{base}/review/index.html",
                    report=f"{base}/report.json")

    # --- routes: the page and its files

    async def page(self, request: web.Request) -> web.Response:
        return web.Response(body=self.index_html, content_type="text/html", charset="utf-8",
                            headers={"Cache-Control": "no-cache"})

    async def static(self, request: web.Request) -> web.Response:
        name = request.match_info["name"]
        if name not in STATIC:
            raise web.HTTPNotFound(text=f"no file {name}")
        return web.Response(body=(WEB / name).read_bytes(), content_type=STATIC[name],
                            headers={"Cache-Control": "no-cache"})

    async def vendor_file(self, request: web.Request) -> web.Response:
        name = self.vendor["files"].get(request.match_info["path"])
        if name is None:
            raise web.HTTPNotFound(text=f"no packaged library file {request.match_info['path']}")
        return web.Response(body=(WEB / "vendor" / name).read_bytes(),
                            content_type="application/javascript", headers={"Cache-Control": "max-age=86400"})

    async def review_css(self, request: web.Request) -> web.Response:
        from ..review.html import CSS

        return web.Response(text=CSS, content_type="text/css")

    # --- the page's channel

    async def websocket(self, request: web.Request) -> web.WebSocketResponse:
        ws = web.WebSocketResponse(heartbeat=30.0, max_msg_size=1 << 20)
        await ws.prepare(request)
        client = Client(ws)
        self.clients.add(client)
        client.send({"type": "hello", **self.state()})
        try:
            async for msg in ws:
                if msg.type != WSMsgType.TEXT:
                    continue
                try:
                    message = json.loads(msg.data)
                    if not isinstance(message, dict):
                        raise ValueError("not an object")
                except ValueError as exc:
                    client.send({"type": "error", "error": error_line(f"a message that is not JSON ({exc})")})
                    continue
                if message.get("type") == "design":
                    self.on_design(client, message)
        finally:
            self.clients.discard(client)
            await client.close()
        return ws

    def on_design(self, client: Client, message: dict) -> None:
        started = time.perf_counter()
        seq = message.get("seq")
        try:
            design = self.design_of(message)
        except OpenerError as exc:
            client.send({"type": "closed", "seq": seq, "ok": False, "error": error_line(exc),
                         "parameter": getattr(exc, "parameter", None)})
            return
        view = self.closed(design)
        client.send({"type": "closed", "seq": seq, "ok": True, **view,
                     "server_ms": 1e3 * (time.perf_counter() - started)})
        try:
            axes = self.axes_of(message)
            key = map_key(design, axes)
            if key != client.map_key:
                client.map_key = key
                started = time.perf_counter()
                grid = map_view(design, axes, self.settings.deck)
                client.send({"type": "map", "seq": seq, "ok": True, **grid,
                             "server_ms": 1e3 * (time.perf_counter() - started)})
        except OpenerError as exc:
            client.map_key = None
            client.send({"type": "map", "seq": seq, "ok": False, "error": error_line(exc)})
        if message.get("build"):
            client.build_seq += 1
            asyncio.create_task(self.build_for(client, design, client.build_seq))

    async def build_for(self, client: Client, design, seq: int) -> None:
        def latest() -> bool:
            return client.build_seq == seq

        client.send({"type": "build", "state": "running", "seq": seq, "stage": "queued", "design": design.name})
        try:
            payload = await self.builds.build(
                design, on_stage=lambda stage: latest() and client.send(
                    {"type": "build", "state": "running", "seq": seq, "stage": stage}))
        except BuildSuperseded:
            client.send({"type": "build", "state": "superseded", "seq": seq})
        except BuildFailed as exc:
            client.send({"type": "build", "state": "failed", "seq": seq, "error": error_line(exc)})
        else:
            client.send({"type": "build", "state": "done", "seq": seq, "latest": latest(), **payload})

    def broadcast(self, message: dict) -> None:
        for client in list(self.clients):
            client.send(message)

    def _kernel_state(self, state: str) -> None:
        self.broadcast({"type": "kernel", "state": state, "info": self.builds.kernel_info})

    # --- the API

    async def _json(self, request: web.Request) -> dict:
        try:
            body = await request.json()
        except ValueError as exc:
            raise _bad(error_line(f"the request's body is not JSON ({exc})"))
        if not isinstance(body, dict):
            raise _bad(error_line("the request's body must be a JSON object"))
        return body

    async def api_state(self, request: web.Request) -> web.Response:
        return _ok(self.state())

    async def api_closed_forms(self, request: web.Request) -> web.Response:
        body = await self._json(request)
        return await _answer(lambda: self.closed(self.design_of(body)))

    async def api_map(self, request: web.Request) -> web.Response:
        body = await self._json(request)
        return await _answer(lambda: map_view(self.design_of(body), self.axes_of(body), self.settings.deck))

    async def api_build(self, request: web.Request) -> web.Response:
        body = await self._json(request)
        return await _answer(lambda: self.builds.build(self.design_of(body)))

    async def api_save(self, request: web.Request) -> web.Response:
        body = await self._json(request)
        return await _answer(lambda: self.save(body))

    async def api_build_folder(self, request: web.Request) -> web.Response:
        body = await self._json(request)
        return await _answer(lambda: self.build_folder(body))

    async def api_model(self, request: web.Request) -> web.Response:
        try:
            glb = self.builds.model(int(request.match_info["id"]))
        except ValueError:
            glb = None
        if glb is None:
            raise web.HTTPNotFound(text="no such model (the server keeps the latest builds' only)")
        return web.Response(body=glb, content_type="model/gltf-binary")

    async def files(self, request: web.Request) -> web.Response:
        from .files import download

        file = request.match_info["file"]
        try:
            data, kind, name = download(self.settings.out_dir, request.match_info["name"], file)
        except (OpenerError, OSError) as exc:
            raise web.HTTPNotFound(text=error_line(exc))
        disposition = "inline" if kind.startswith("text/html") or file.endswith(".png") else "attachment"
        return web.Response(body=data, content_type=kind.split(";")[0],
                            headers={"Content-Disposition": f'{disposition}; filename="{name}"'})

    # --- the watched design file

    async def watch(self, stop: asyncio.Event) -> None:
        """Read the design file again whenever it changes, and tell every page (a bad file: its error)."""
        from watchfiles import awatch

        path = Path(self.settings.watch).resolve()

        def ours(change, changed: str) -> bool:
            return Path(changed).resolve() == path

        async for _ in awatch(path.parent, watch_filter=ours, stop_event=stop, debounce=400, step=50):
            self.reload_design()

    def reload_design(self) -> None:
        try:
            design = self.settings.load_design()
        except OpenerError as exc:
            self.file_error = error_line(exc)
            self.broadcast({"type": "file", "ok": False, "error": self.file_error})
            return
        self.base, self.file_error = design, None
        self.broadcast({"type": "file", "ok": True, "design": design.name, "texts": value_texts(design),
                        "path": str(self.settings.watch)})


def _dumps(data) -> str:
    """JSON of a message or an answer: numpy numbers as numbers, NaN and infinities as null."""
    from ..rules.records import jsonable

    return json.dumps(jsonable(data), allow_nan=False)


def _ok(data: dict) -> web.Response:
    return web.json_response(data, dumps=_dumps)


def _error(exc: OpenerError) -> web.Response:
    """400 with the CLI's line (409 for a build a newer request superseded)."""
    return web.json_response({"error": error_line(exc), "parameter": getattr(exc, "parameter", None)},
                             status=409 if isinstance(exc, BuildSuperseded) else 400)


def _bad(message: str) -> web.HTTPBadRequest:
    return web.HTTPBadRequest(text=json.dumps({"error": message}), content_type="application/json")


async def _answer(compute: Callable) -> web.Response:
    """``compute()`` (a value, or an awaitable of one) as the answer; an :class:`OpenerError` as its line."""
    import inspect

    try:
        result = compute()
        return _ok(await result if inspect.isawaitable(result) else result)
    except OpenerError as exc:
        return _error(exc)


def _version() -> str:
    from .. import __version__

    return __version__


def url_of(host: str, port: int) -> str:
    """The page's address for a browser."""
    shown = "127.0.0.1" if host in ("", "0.0.0.0") else f"[{host}]" if ":" in host else host
    return f"http://{shown}:{port}/"


def run(settings: ServeSettings, on_ready: Callable[[str], None]) -> None:
    """Serve until SIGINT (Ctrl-C) or SIGTERM; ``on_ready(url)`` once the page can be loaded. A port that
    cannot be listened on is a :class:`ParameterError` naming ``--port``."""
    import gc

    gc.enable()  # the command line turns the collector off for one-shot commands; a server runs for hours
    gc.freeze()
    asyncio.run(_serve(settings, on_ready))


async def _serve(settings: ServeSettings, on_ready: Callable[[str], None]) -> None:
    import signal

    app = LiveApp(settings)
    loop = asyncio.get_running_loop()
    stop = asyncio.Event()
    runner = web.AppRunner(app.web, handle_signals=False, access_log=None)
    await runner.setup()
    site = web.TCPSite(runner, settings.host, settings.port)
    try:
        await site.start()
    except OSError as exc:
        await runner.cleanup()
        raise ParameterError("--port", settings.port, f"cannot listen on {settings.host}:{settings.port} "
                                                      f"({exc.strerror or exc})") from None
    app.builds.start()
    for sig in (signal.SIGINT, signal.SIGTERM):
        loop.add_signal_handler(sig, stop.set)
    port = runner.addresses[0][1]
    on_ready(url_of(settings.host, port))
    tasks = [asyncio.create_task(_first_build(app))]
    if settings.watch is not None:
        tasks.append(asyncio.create_task(app.watch(stop)))
    if settings.study is not None and settings.study.goals:
        tasks.append(asyncio.create_task(_search_optimum(app)))
    try:
        await stop.wait()
    finally:
        for sig in (signal.SIGINT, signal.SIGTERM):
            loop.remove_signal_handler(sig)
        for task in tasks:
            task.cancel()
        await asyncio.gather(*tasks, return_exceptions=True)
        for client in list(app.clients):
            await client.ws.close()
        await runner.cleanup()
        await loop.run_in_executor(None, app.builds.stop)


async def _first_build(app: LiveApp) -> None:
    """Build the base design at once, so that the first page finds its exact results ready."""
    try:
        await app.builds.build(app.base)
    except OpenerError:
        pass  # the page asks again and is told why


async def _search_optimum(app: LiveApp) -> None:
    """The study's optimum, searched in a process of its own (seconds of work that would slow the page)."""
    import dataclasses
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from .study import study_optimum

    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        optimum = await asyncio.get_running_loop().run_in_executor(pool, study_optimum, app.study.source)
    app.study = dataclasses.replace(app.study, optimum=optimum)
    app.broadcast({"type": "study", "ready": True})
