"""A headless Chromium driven through the DevTools protocol over a pipe (``--remote-debugging-pipe``: JSON
messages, each ended by a NUL byte, on the browser's file descriptors 3 and 4). No socket, no network, no
extra package: the page's console messages, uncaught exceptions, every request it makes and its text are
collected for the tests."""

from __future__ import annotations

import fcntl
import json
import os
import selectors
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

CANDIDATES = ("chromium", "chromium-browser", "google-chrome", "chrome")
LOAD_TIMEOUT_S = 60.0


def find_chromium() -> str | None:
    for name in CANDIDATES:
        path = shutil.which(name)
        if path:
            return path
    return None


@dataclass
class PageVisit:
    text: str
    console: list[dict] = field(default_factory=list)  # Runtime.consoleAPICalled params
    exceptions: list[dict] = field(default_factory=list)  # Runtime.exceptionThrown params
    log_entries: list[dict] = field(default_factory=list)  # Log.entryAdded entries (network errors, CSP, ...)
    requests: list[str] = field(default_factory=list)  # every URL the page asked for
    images_ok: bool = False
    n_images: int = 0


class _Pipe:
    def __init__(self, proc: subprocess.Popen, to_browser: int, from_browser: int):
        self.proc, self.w, self.r = proc, to_browser, from_browser
        self.buf = b""
        self.next_id = 0
        self.events: list[dict] = []
        self.sel = selectors.DefaultSelector()
        self.sel.register(self.r, selectors.EVENT_READ)

    def _read_message(self, deadline: float) -> dict:
        while b"\0" not in self.buf:
            left = deadline - time.monotonic()
            if left <= 0 or not self.sel.select(left):
                raise TimeoutError("no answer from chromium")
            chunk = os.read(self.r, 1 << 16)
            if not chunk:
                raise RuntimeError(f"chromium closed the pipe (exit {self.proc.poll()})")
            self.buf += chunk
        raw, self.buf = self.buf.split(b"\0", 1)
        return json.loads(raw)

    def call(self, method: str, params: dict | None = None, session: str | None = None) -> dict:
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self.w, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + LOAD_TIMEOUT_S
        while True:
            m = self._read_message(deadline)
            if m.get("id") == self.next_id:
                if "error" in m:
                    raise RuntimeError(f"{method}: {m['error']}")
                return m.get("result", {})
            self.events.append(m)

    def wait_event(self, method: str, timeout_s: float = LOAD_TIMEOUT_S) -> dict:
        deadline = time.monotonic() + timeout_s
        for m in self.events:
            if m.get("method") == method:
                return m
        while True:
            m = self._read_message(deadline)
            self.events.append(m)
            if m.get("method") == method:
                return m


def visit(path: Path, chromium: str) -> PageVisit:
    """Opens the file in a fresh headless Chromium profile; returns what the page did and its text."""
    to_browser_r, to_browser_w = os.pipe()
    from_browser_r, from_browser_w = os.pipe()

    # the browser reads commands on fd 3 and writes answers on fd 4: the child's ends are copied above 9
    # (so that neither is 3 or 4 already) and bash moves them into place before it runs the browser
    child_r = fcntl.fcntl(to_browser_r, fcntl.F_DUPFD, 10)
    child_w = fcntl.fcntl(from_browser_w, fcntl.F_DUPFD, 10)
    for fd in (to_browser_r, from_browser_w):
        os.close(fd)
    wrapper = f'exec "$0" "$@" 3<&{child_r} 4>&{child_w} {child_r}<&- {child_w}>&-'

    with tempfile.TemporaryDirectory(prefix="deorbit-chromium-") as profile:
        args = [
            chromium, "--headless=new", "--remote-debugging-pipe", "--no-sandbox", "--disable-gpu",
            "--no-first-run", "--no-default-browser-check", "--disable-extensions", "--disable-sync",
            "--disable-background-networking", "--disable-component-update", "--metrics-recording-only",
            f"--user-data-dir={profile}", "about:blank",
        ]
        proc = subprocess.Popen(["bash", "-c", wrapper, *args], pass_fds=(child_r, child_w),
                                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(child_r)
        os.close(child_w)
        pipe = _Pipe(proc, to_browser_w, from_browser_r)
        try:
            target = pipe.call("Target.createTarget", {"url": "about:blank"})["targetId"]
            session = pipe.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
            for domain in ("Runtime", "Log", "Network", "Page"):
                pipe.call(f"{domain}.enable", session=session)
            pipe.events.clear()
            pipe.call("Page.navigate", {"url": path.resolve().as_uri()}, session=session)
            pipe.wait_event("Page.loadEventFired")
            text = pipe.call("Runtime.evaluate", {"expression": "document.body.innerText",
                                                  "returnByValue": True}, session=session)
            imgs = pipe.call("Runtime.evaluate", {
                "expression": "[document.images.length, Array.from(document.images).every("
                              "i => i.complete && i.naturalWidth > 0)]",
                "returnByValue": True}, session=session)
            pipe.call("Browser.close")
        finally:
            os.close(to_browser_w)
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
            os.close(from_browser_r)
    ev = pipe.events
    n_images, images_ok = imgs["result"]["value"]
    return PageVisit(
        text=text["result"]["value"],
        console=[m["params"] for m in ev if m.get("method") == "Runtime.consoleAPICalled"],
        exceptions=[m["params"] for m in ev if m.get("method") == "Runtime.exceptionThrown"],
        log_entries=[m["params"]["entry"] for m in ev if m.get("method") == "Log.entryAdded"],
        requests=[m["params"]["request"]["url"] for m in ev if m.get("method") == "Network.requestWillBeSent"],
        images_ok=bool(images_ok),
        n_images=int(n_images),
    )
