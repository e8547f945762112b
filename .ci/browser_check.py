#!/usr/bin/env python3
"""Open pages of the built documentation site in headless Chromium and fail on what a reader would see broken.

Serves the site over HTTP from this process (as a web host would, so the theme's scripts run as they do
online), drives Chromium through the DevTools protocol and, for each page:

- fails on a console error, an uncaught exception, or a failed load (a missing stylesheet, script or image
  is logged as an error by the browser);
- fails when an image on the page did not load (``naturalWidth == 0``) or the page has no heading;
- saves a screenshot and fails when it is blank: one colour covering more than 99 % of the pixels.

Usage: ``python .ci/browser_check.py docs/_build/html OUT_DIR PAGE [PAGE ...]`` with pages relative to the site
(``index.html``). Needs Chromium (``chromium`` on PATH, Debian's package) and ``websocket-client``.
"""

from __future__ import annotations

import base64
import functools
import http.server
import json
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request
from pathlib import Path

import numpy as np
from matplotlib.image import imread

LOAD_TIMEOUT_S = 60
SETTLE_S = 1.5  # after the load event: the theme's scripts run, late errors arrive
BLANK_SHARE = 0.99


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args: object) -> None:
        pass


def _serve(root: Path) -> http.server.ThreadingHTTPServer:
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(_Quiet, directory=str(root)))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server


class DevTools:
    """One page target of a headless Chromium, spoken to over its DevTools websocket."""

    def __init__(self, chromium: str, profile: Path) -> None:
        self.proc = subprocess.Popen(
            [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--hide-scrollbars",
             "--remote-debugging-port=0", f"--user-data-dir={profile}", "--window-size=1280,1400", "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )  # fmt: skip
        port_file = profile / "DevToolsActivePort"
        deadline = time.monotonic() + LOAD_TIMEOUT_S
        while not port_file.exists() or not port_file.read_text().strip():
            if time.monotonic() > deadline or self.proc.poll() is not None:
                raise RuntimeError("Chromium did not open its DevTools port")
            time.sleep(0.1)
        port = int(port_file.read_text().split()[0])
        targets = json.load(urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=10))
        page = next(t for t in targets if t["type"] == "page")
        import websocket  # websocket-client

        self.ws = websocket.create_connection(page["webSocketDebuggerUrl"], timeout=LOAD_TIMEOUT_S,
                                              suppress_origin=True)  # fmt: skip
        self.next_id = 0
        self.events: list[dict] = []
        for domain in ("Page", "Runtime", "Log"):
            self.call(f"{domain}.enable")

    def call(self, method: str, **params: object) -> dict:
        self.next_id += 1
        self.ws.send(json.dumps({"id": self.next_id, "method": method, "params": params}))
        while True:
            message = json.loads(self.ws.recv())
            if message.get("id") == self.next_id:
                if "error" in message:
                    raise RuntimeError(f"{method}: {message['error']}")
                return message.get("result", {})
            self.events.append(message)

    def wait_for(self, event: str, timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if any(e.get("method") == event for e in self.events):
                return True
            self.ws.settimeout(max(0.05, deadline - time.monotonic()))
            try:
                self.events.append(json.loads(self.ws.recv()))
            except Exception:  # the timeout of one receive: keep waiting until the deadline
                pass
        return False

    def drain(self, seconds: float) -> None:
        self.wait_for("<none>", seconds)

    def close(self) -> None:
        try:
            self.ws.close()
        finally:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()


def _errors(events: list[dict]) -> list[str]:
    """The console errors, uncaught exceptions and failed loads among DevTools events."""
    found = []
    for e in events:
        method, params = e.get("method"), e.get("params", {})
        if method == "Runtime.exceptionThrown":
            details = params["exceptionDetails"]
            found.append("uncaught: " + details.get("exception", {}).get("description", details.get("text", "")))
        elif method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
            args = (str(a.get("value", a.get("description", ""))) for a in params["args"])
            found.append("console.error: " + " ".join(args))
        elif method == "Log.entryAdded" and params["entry"]["level"] == "error":
            entry = params["entry"]
            found.append(f"{entry['source']}: {entry['text']} {entry.get('url', '')}".strip())
    return found


def blank_share(png: Path) -> float:
    """The share of the screenshot's pixels that have its most common colour."""
    pixels = imread(png)[..., :3].reshape(-1, 3)
    _, counts = np.unique((pixels * 255).round().astype(np.uint8), axis=0, return_counts=True)
    return float(counts.max() / counts.sum())


def check_page(tools: DevTools, url: str, png: Path) -> list[str]:
    tools.events.clear()
    tools.call("Page.navigate", url=url)
    if not tools.wait_for("Page.loadEventFired", LOAD_TIMEOUT_S):
        return [f"no load event within {LOAD_TIMEOUT_S} s"]
    tools.drain(SETTLE_S)
    problems = _errors(tools.events)
    probe = tools.call("Runtime.evaluate", returnByValue=True, expression="""JSON.stringify({
        broken: Array.from(document.images).filter(i => !i.complete || i.naturalWidth === 0).map(i => i.src),
        images: document.images.length,
        heading: (document.querySelector('h1') || {}).textContent || ''})""")
    page = json.loads(probe["result"]["value"])
    problems += [f"image did not load: {src}" for src in page["broken"]]
    if not page["heading"].strip():
        problems.append("no h1 heading")
    shot = tools.call("Page.captureScreenshot", format="png")
    png.write_bytes(base64.b64decode(shot["data"]))
    share = blank_share(png)
    if share > BLANK_SHARE:
        problems.append(f"blank screenshot: {100 * share:.1f} % of the pixels are one colour")
    heading = page["heading"].strip().rstrip("#¶")[:50]
    print(f"{url}: {'ok' if not problems else 'FAILED'} (h1 {heading!r}, {page['images']} images, "
          f"{100 * (1 - share):.0f} % of the screenshot off the background) -> {png}")
    return problems


def main(argv: list[str]) -> int:
    if len(argv) < 3:
        print(__doc__)
        return 2
    site, out, pages = Path(argv[0]), Path(argv[1]), argv[2:]
    out.mkdir(parents=True, exist_ok=True)
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        print("chromium not found on PATH")
        return 1
    missing = [p for p in pages if not (site / p).is_file()]
    if missing:
        print("not in the site:", ", ".join(missing))
        return 1
    server = _serve(site)
    failed = 0
    with tempfile.TemporaryDirectory() as profile:
        tools = DevTools(chromium, Path(profile))
        try:
            for page in pages:
                url = f"http://127.0.0.1:{server.server_address[1]}/{page}"
                problems = check_page(tools, url, out / (page.replace("/", "_").removesuffix(".html") + ".png"))
                for problem in problems:
                    print("   ", problem)
                failed += bool(problems)
        finally:
            tools.close()
            server.shutdown()
    print(f"{len(pages) - failed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
