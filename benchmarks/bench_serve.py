"""Time opener-cad serve against the targets of issue 20 (docs/serve.md, "Figures measured").

1. **First paint**: the real ``opener-cad serve`` started in a fresh process; chromium (started before it,
   so that its own start-up is not counted) loads the page as soon as the server prints its address:
   the time from that moment to the page's first contentful paint. Target: under 1 s.
2. **Closed forms**: the page's own message over its WebSocket, N times with φ moving: the server's time
   from the message to the answer (it reports it), and the round trip; then in chromium, from a slider's
   input event to the page's new b on screen (MutationObserver on the table). Targets: under 50 ms server
   side, under 150 ms to the page's new numbers. The map's recomputation (a slider off its axes moving)
   is printed apart.
3. **Exact rebuilds on the warm kernel**: ``--builds`` (100) builds of distinct designs, one after the
   other through ``POST /api/build``; every fifth is the default design (the cache keeps four, so it is
   built again each time). The kernel's time per build (its payload's ``seconds``) and the request's,
   and the CPU time of the kernel process and its helper per build. Target: the default design under
   1.0 s. **Memory**: peak RSS (VmHWM) of the server, the kernel process and its helper, and their
   proportional set size together (PSS, shared pages counted once), after the first build and after
   the last; the growth per build is the slope of the kernel's RSS over the builds. Target: under
   800 MiB after 100 builds, no growth.

The machine's load average is printed at the start and the end: on a shared machine every wall time is
inflated by the other work, and the CPU times are the figures to compare.

    nice -n 19 python benchmarks/bench_serve.py [--builds 100] [--moves 40]
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

CLI = str(Path(sys.executable).with_name("opener-cad"))
CHROMIUM = "/usr/bin/chromium"
FLAGS = ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]
TICK = os.sysconf("SC_CLK_TCK")


def load() -> str:
    return " ".join(Path("/proc/loadavg").read_text().split()[:3])


def free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def status(pid: int) -> dict:
    """VmRSS, VmHWM (MiB), PSS (MiB) and CPU seconds of a process."""
    fields = dict(line.split(":", 1) for line in Path(f"/proc/{pid}/status").read_text().splitlines() if ":" in line)
    mib = lambda key: int(fields[key].split()[0]) / 1024  # noqa: E731
    pss = next(int(line.split()[1]) for line in Path(f"/proc/{pid}/smaps_rollup").read_text().splitlines()
               if line.startswith("Pss:")) / 1024
    stat = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return {"rss": mib("VmRSS"), "hwm": mib("VmHWM"), "pss": pss, "cpu": (int(stat[11]) + int(stat[12])) / TICK}


def request(url: str, body: dict | None = None):
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(url, data=data, headers={"Content-Type": "application/json"})
    with urllib.request.urlopen(req, timeout=600) as r:
        return json.loads(r.read())


def stats(values) -> str:
    values = sorted(values)
    p90 = values[min(len(values) - 1, int(round(0.9 * (len(values) - 1))))]
    return f"median {statistics.median(values):.3f}, min {values[0]:.3f}, p90 {p90:.3f}, max {values[-1]:.3f} (n = {len(values)})"


async def closed_forms(url: str, moves: int) -> tuple[list, list, list]:
    """(server ms, round-trip ms, map server ms) of the page's design message over the WebSocket."""
    import aiohttp

    server, trip, maps = [], [], []
    async with aiohttp.ClientSession() as session:
        async with session.ws_connect(url.replace("http://", "ws://") + "ws") as ws:
            await ws.receive()  # hello

            async def answered(kinds: set) -> None:
                while kinds:
                    kinds.discard(json.loads((await ws.receive()).data)["type"])

            # the first message draws the page's first map: wait for both answers before timing
            values = {"disk_angle": "11.95 deg", "depth": "34.8 mm"}
            await ws.send_str(json.dumps({"type": "design", "seq": -1, "values": values, "build": False,
                                          "map": {"x": "disk_angle", "y": "disk_diameter"}}))
            await answered({"closed", "map"})
            for i in range(moves):
                for key, value in (("disk_angle", f"{12.0 + 0.05 * i:.2f} deg"), ("depth", f"{35 + 0.2 * i:.1f} mm")):
                    values[key] = value  # φ on the map's axis moves the point; the depth redraws the map
                    started = time.perf_counter()
                    await ws.send_str(json.dumps({"type": "design", "seq": i, "values": values, "build": False,
                                                  "map": {"x": "disk_angle", "y": "disk_diameter"}}))
                    while True:
                        msg = json.loads((await ws.receive()).data)
                        if msg["type"] == "closed":
                            trip.append(1e3 * (time.perf_counter() - started))
                            server.append(msg["server_ms"])
                            if key == "disk_angle":
                                break  # phi is on the map's axis: no new map
                        elif msg["type"] == "map":
                            maps.append(msg["server_ms"])
                            break
    return server, trip, maps


BROWSER_MOVES = """async (moves) => {
  const slider = document.getElementById('s-disk_angle');
  const cell = () => document.querySelector('#closed-table tr[data-key="furrow.eq20_width"] td.num');
  const out = [];
  for (let i = 0; i < moves; i++) {
    await new Promise((r) => setTimeout(r, 60));
    const before = cell().textContent;
    const started = performance.now();
    const changed = new Promise((resolve) => {
      const obs = new MutationObserver(() => { if (cell() && cell().textContent !== before) { obs.disconnect(); resolve(); } });
      obs.observe(document.getElementById('closed-table'), { childList: true, subtree: true, characterData: true });
    });
    slider.value = String(12 + 0.1 * (i % 60) + 0.05);
    slider.dispatchEvent(new Event('input', { bubbles: true }));
    await changed;
    await new Promise((r) => requestAnimationFrame(() => r()));
    out.push(performance.now() - started);
  }
  return out;
}"""


def main() -> None:
    sys.stdout.reconfigure(line_buffering=True)
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--builds", type=int, default=100)
    parser.add_argument("--moves", type=int, default=40)
    args = parser.parse_args()
    from playwright.sync_api import sync_playwright

    print(f"load average at the start: {load()} (2 cores); nice {os.nice(0)}")
    tmp = Path(tempfile.mkdtemp(prefix="bench-serve-"))
    port = free_port()
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=FLAGS)
        page = browser.new_page(viewport={"width": 1500, "height": 1100})
        started = time.perf_counter()
        proc = subprocess.Popen([CLI, "serve", "--port", str(port), "--out", str(tmp / "out")], stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, cwd=tmp)
        line = proc.stdout.readline()
        up = time.perf_counter()
        url = line.split()[2]
        page.goto(url, wait_until="commit")
        goto = time.perf_counter()
        page.wait_for_function("() => performance.getEntriesByName('first-contentful-paint').length > 0")
        fcp = page.evaluate("() => performance.getEntriesByName('first-contentful-paint')[0].startTime") / 1e3
        print(f"\n1. server up {up - started:.2f} s after the command started; first contentful paint "
              f"{goto - up + fcp:.3f} s after it was up (navigation started {goto - up:.3f} s after, paint "
              f"{fcp:.3f} s into it) -- target < 1 s")
        try:
            while request(url + "api/state")["kernel"] != "ready":
                time.sleep(0.1)
            info = request(url + "api/state")["kernel_info"]
            print(f"   kernel process warm {info['start_seconds']:.2f} s after the server started (imports "
                  f"{info['seconds']:.2f} s); helper on the second core: {info['helper']}")
            page.wait_for_function("() => window.openerLive && window.openerLive.buildsDone > 0", timeout=600_000)

            # in a thread of its own: Playwright's sync API runs an event loop in this one
            with ThreadPoolExecutor(1) as pool:
                server_ms, trip_ms, map_ms = pool.submit(asyncio.run, closed_forms(url, args.moves)).result()
            print(f"\n2. closed forms, server side (ms): {stats(server_ms)} -- target < 50 ms")
            print(f"   round trip over the WebSocket (ms): {stats(trip_ms)}")
            print(f"   the map recomputed (a parameter off its axes moved), server side (ms): {stats(map_ms)}")
            browser_ms = page.evaluate(BROWSER_MOVES, args.moves)
            print(f"   in chromium, slider input to the new b on the page (ms): {stats(browser_ms)} -- target < 150 ms")

            kernel, helper = info["pid"], info["helper_pid"]
            procs = {"server": proc.pid, "kernel": kernel} | ({"helper": helper} if helper else {})
            first = {name: status(pid) for name, pid in procs.items()}
            default, other, trips, rss, stages = [], [], [], [], {}
            for i in range(args.builds):
                values = {} if i % 5 == 0 else {"disk_angle": f"{12.0 + 0.01 * i:.2f} deg"}
                t = time.perf_counter()
                payload = request(url + "api/build", {"values": values})
                trips.append(time.perf_counter() - t)
                (default if not values else other).append(payload["seconds"])
                if not values:
                    for stage, seconds in payload["stages"].items():
                        stages.setdefault(stage, []).append(seconds)
                rss.append(status(kernel)["rss"])
                if (i + 1) % 10 == 0:  # progress, so that a run cut short still tells something
                    cpu_now = {name: status(pid)["cpu"] - first[name]["cpu"] for name, pid in procs.items()}
                    print(f"   ... {i + 1} builds: last {payload['seconds']:.2f} s, kernel RSS {rss[-1]:.0f} MiB, CPU so "
                          f"far " + ", ".join(f"{k} {v:.1f} s" for k, v in cpu_now.items()) + f"; load {load()}",
                          flush=True)
            last = {name: status(pid) for name, pid in procs.items()}
            cpu = {name: (last[name]["cpu"] - first[name]["cpu"]) / args.builds for name in procs}
            print(f"\n3. exact rebuilds on the warm kernel ({args.builds}, distinct designs, one at a time):")
            print(f"   the default design, the kernel's time (s): {stats(default)} -- target < 1.0 s")
            print("   its stages, median (s): " + ", ".join(f"{k} {statistics.median(v):.3f}" for k, v in stages.items())
                  + " (measures: waiting for the helper's measures and its mesh of the right disk)")
            print(f"   the others, the kernel's time (s): {stats(other)}")
            print(f"   the request's time (s): {stats(trips)}")
            print("   CPU per build (s): " + ", ".join(f"{name} {c:.3f}" for name, c in cpu.items()))
            n = len(rss)
            xs = range(n)
            mx, my = (n - 1) / 2, sum(rss) / n
            slope = sum((x - mx) * (y - my) for x, y in zip(xs, rss)) / sum((x - mx) ** 2 for x in xs)
            print(f"   kernel RSS over the builds: first {rss[0]:.0f} MiB, last {rss[-1]:.0f} MiB, slope "
                  f"{1024 * slope:+.0f} KiB per build")
            for label, snap in (("after the first build", first), (f"after {args.builds} more", last)):
                print(f"   memory {label}: " + ", ".join(f"{k} RSS {v['rss']:.0f} (peak {v['hwm']:.0f})"
                                                    for k, v in snap.items())
                      + f" MiB; PSS of all {sum(v['pss'] for v in snap.values()):.0f} MiB -- target < 800 MiB")
        finally:
            proc.send_signal(signal.SIGINT)
            proc.wait(60)
            browser.close()
    print(f"\nload average at the end: {load()}")


if __name__ == "__main__":
    main()
