"""A headless Debian chromium driven over the Chrome DevTools Protocol (CDP), for the
monitor's browser tests: open a page, evaluate JavaScript in it, take a screenshot.

No WebDriver: chromium's own ``--remote-debugging-port`` and the ``websockets`` client
the project already depends on. ``Browser`` cleans up its process and profile folder.
"""

from __future__ import annotations

import base64
import contextlib
import json
import shutil
import subprocess
import tempfile
import time
import urllib.request
from pathlib import Path
from typing import Any

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


class Browser:
    """``with Browser(url) as b: b.evaluate("1 + 1")``."""

    def __init__(self, url: str, width: int = 1400, height: int = 900,
                 start_s: float = 60.0) -> None:
        if CHROMIUM is None:
            raise RuntimeError("chromium is not installed (scripts/system_tools.sh)")
        self.profile = Path(tempfile.mkdtemp(prefix="psp_chromium_"))
        self.proc = subprocess.Popen(
            [CHROMIUM, "--headless=new", "--no-sandbox", "--disable-gpu",
             "--no-first-run", "--no-default-browser-check", "--disable-extensions",
             "--remote-debugging-port=0", f"--user-data-dir={self.profile}",
             f"--window-size={width},{height}", url],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            start_new_session=True)
        self._id = 0
        try:
            port = self._port(start_s)
            deadline = time.monotonic() + start_s
            while True:
                pages = [t for t in json.loads(urllib.request.urlopen(
                    f"http://127.0.0.1:{port}/json", timeout=10).read()) if t["type"] == "page"]
                if pages or time.monotonic() > deadline:
                    break
                time.sleep(0.2)
            from websockets.sync.client import connect

            self.ws = connect(pages[0]["webSocketDebuggerUrl"], max_size=2**26)
        except BaseException:
            self.close()
            raise

    def _port(self, start_s: float) -> int:
        active = self.profile / "DevToolsActivePort"
        deadline = time.monotonic() + start_s
        while not active.exists() or not active.read_text().strip():
            if self.proc.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"chromium did not start (exit {self.proc.poll()})")
            time.sleep(0.1)
        return int(active.read_text().split()[0])

    def call(self, method: str, **params: Any) -> dict[str, Any]:
        self._id += 1
        self.ws.send(json.dumps({"id": self._id, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv(timeout=60))
            if msg.get("id") == self._id:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg["result"]

    def evaluate(self, expression: str) -> Any:
        """The value of ``expression`` in the page (JSON-able)."""
        result = self.call("Runtime.evaluate", expression=expression, returnByValue=True,
                           awaitPromise=True)
        if "exceptionDetails" in result:
            raise RuntimeError(f"{expression[:60]}: {result['exceptionDetails']}")
        return result["result"].get("value")

    def screenshot(self, path: Path) -> Path:
        data = self.call("Page.captureScreenshot", format="png")["data"]
        path.write_bytes(base64.b64decode(data))
        return path

    def close(self) -> None:
        ws = getattr(self, "ws", None)
        if ws is not None:
            with contextlib.suppress(Exception):  # the browser may be gone already
                ws.close()
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=10)
        shutil.rmtree(self.profile, ignore_errors=True)

    def __enter__(self) -> Browser:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


# What the page shows, read from the rendered document in one evaluation (consistent:
# the page's script cannot run in between): the cycle, score, state, the field's box on
# screen, and every player's and the ball's on-screen centre, in CSS pixels.
READ_PAGE = """(() => {
  const box = (e) => { const r = e.getBoundingClientRect();
                       return [r.left + r.width / 2, r.top + r.height / 2, r.width, r.height]; };
  const state = document.getElementById("state");
  const field = document.getElementById("field");
  if (!state || !field)  // the page still loading, or no hello from its server yet
    return {ready: false, state: state ? state.className : "", cycle: -1,
            stateText: state ? state.textContent : ""};
  const f = field.getBoundingClientRect();
  const players = {};
  for (const g of document.querySelectorAll("g.player")) {
    players[g.id] = box(g.querySelector("circle.body"));
  }
  const cycle = Number(document.getElementById("cycle").textContent);
  return {ready: true, cycle: Number.isFinite(cycle) ? cycle : -1,
          score: [Number(document.getElementById("score-left").textContent),
                  Number(document.getElementById("score-right").textContent)],
          state: state.className, stateText: state.textContent,
          plan: document.getElementById("plan").textContent,
          agree: document.getElementById("agree").textContent,
          field: [f.left, f.top, f.width, f.height],
          ball: box(document.getElementById("ball")), players: players};
})()"""


def on_screen(page: dict[str, Any], x: float, y: float, length: float, width: float
              ) -> tuple[float, float]:
    """Where world point (x, y) is drawn, from the field's box on screen: the pitch is
    ``length`` x ``width`` metres, +x to the right, +y up."""
    left, top, w, h = page["field"]
    return left + (x + length / 2) / length * w, top + (width / 2 - y) / width * h
