"""Screenshots of the Yamcs web page for docs/operations.md (power and guidance parameters, live values).

Starts the ground station on free loopback ports, feeds it housekeeping from a stub spacecraft (the flight
router behind the UDP link; made-up but plausible values), sends one authenticated "set target" through
Yamcs, then renders the web interface with a headless Chromium driven over the DevTools protocol (the
``websocket-client`` package comes with ``yamcs-client``)::

    apt-get install chromium-headless-shell        # Debian 12 (or: apt-get install chromium)
    python scripts/yamcs_screenshot.py [--out docs/images]

Writes ``yamcs_power.png`` and ``yamcs_guidance.png``; stops Yamcs and the browser when done (about 30 s).
"""

from __future__ import annotations

import argparse
import base64
import json
import os
import shutil
import signal
import socket
import subprocess
import tempfile
import time
import urllib.request
from pathlib import Path

import websocket
from deorbit.fsw.commands import SetDeorbitTarget
from deorbit.fsw.housekeeping import AdcsHk, DeployerHk, GuidanceHk, NavigationHk, PowerHk
from deorbit.fsw.router import Router
from deorbit.fsw.udp_link import SpacecraftLink
from deorbit.ground.commands import GroundLink
from deorbit.ground.yamcs import GroundStation, StationPorts, YamcsOperator, free_port

KEY = b"screenshot-only-key-32-bytes...."
WINDOW = (1400, 560)
SETTLE_S = 6.0
"""Time for the single-page web app to load and subscribe to the live values."""
HOUR_S = 3600.0
DAY_S = 86_400.0
BROWSERS = ("chromium-headless-shell", "chromium", "google-chrome")


def _housekeeping(router_clock, target):
    now = router_clock()
    return [
        PowerHk(7.62, (4.81, 4.12, 0.21, 0.18, 2.96), 86.5),
        DeployerHk((1.85, 1.85, 1.84, 1.86), (412, 410, 415, 409), (3700, 3698, 3680, 3712), 0),
        AdcsHk((21350.0, -8120.5, 30211.0), (0.12, -0.05, 0.31), (0.0, 0.02, -0.01), (1200, 1180, 990)),
        NavigationHk(1, 9, (4_500_123.0, 1_200_456.0, 4_800_789.0), (-5123.4, 4567.8, 2345.6)),
        GuidanceHk(0, 12, 3, int(now + 1.5 * HOUR_S), 0.0731, *target, 33.9, -117.8, int(now + 9 * DAY_S)),
    ]


def _capture(pages: list[tuple[str, Path]]) -> None:
    browser = next((b for b in BROWSERS if shutil.which(b)), None)
    if browser is None:
        raise SystemExit(f"no headless browser found (tried {', '.join(BROWSERS)})")
    port = free_port()
    profile = tempfile.mkdtemp(prefix="deorbit-chromium-")  # a full Chromium refuses DevTools on its default one
    headless = [] if Path(browser).name == "chromium-headless-shell" else ["--headless"]  # a full one needs it
    proc = subprocess.Popen([browser, *headless, "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                             "--no-first-run", f"--user-data-dir={profile}",
                             f"--window-size={WINDOW[0]},{WINDOW[1]}", f"--remote-debugging-port={port}",
                             "about:blank"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)  # its own process group: the wrapper script's child too
    try:
        for _ in range(100):
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/json") as resp:
                    tabs = json.load(resp)
                break
            except OSError:
                time.sleep(0.2)
        else:
            raise SystemExit("the browser did not open its DevTools port")
        page = next(t for t in tabs if t["type"] == "page")
        ws = websocket.create_connection(page["webSocketDebuggerUrl"], timeout=30)
        counter = [0]

        def call(method: str, **params) -> dict:
            counter[0] += 1
            ws.send(json.dumps({"id": counter[0], "method": method, "params": params}))
            while True:
                msg = json.loads(ws.recv())
                if msg.get("id") == counter[0]:
                    return msg.get("result", {})

        call("Emulation.setDeviceMetricsOverride", width=WINDOW[0], height=WINDOW[1], deviceScaleFactor=1,
             mobile=False)
        for url, out in pages:
            call("Page.navigate", url=url)
            time.sleep(SETTLE_S)
            out.write_bytes(base64.b64decode(call("Page.captureScreenshot", format="png")["data"]))
            print(out)
        ws.close()
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=10)
        shutil.rmtree(profile, ignore_errors=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", default="docs/images", help="output folder (default docs/images)")
    out = Path(parser.parse_args().out)
    out.mkdir(parents=True, exist_ok=True)
    tc_port = free_port(socket.SOCK_DGRAM)
    with GroundStation(StationPorts(free_port(), free_port(socket.SOCK_DGRAM), tc_port)) as station:
        router = Router({1: KEY})
        target = [0.0, 0.0]
        router.register(SetDeorbitTarget, lambda c: target.__setitem__(slice(None), [c.latitude_deg, c.longitude_deg]))
        with SpacecraftLink(router, station.ports.tm, tc_port=tc_port,
                            housekeeping=lambda: _housekeeping(router.clock, target)):
            print(YamcsOperator(station.url).send(GroundLink(KEY).set_deorbit_target(34.05, -118.25)))
            time.sleep(2.0)
            context = "?c=d3__realtime&system=/D3/"
            _capture([(station.url + "telemetry/parameters" + context + "power", out / "yamcs_power.png"),
                      (station.url + "telemetry/parameters" + context + "guidance", out / "yamcs_guidance.png")])


if __name__ == "__main__":
    main()
