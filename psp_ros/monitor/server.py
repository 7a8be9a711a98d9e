"""The monitor's web server (the ``websockets`` library): ``/`` is the page (one HTML
file, psp_ros/monitor/page.html, nothing fetched from elsewhere), ``/ws`` a WebSocket.

On ``/ws`` the page gets a ``hello`` (the pitch, the source) and then, every 1/fps s,
the feed's newest frame when it changed. A frame is computed when it is sent: a page
that draws slowly, or a browser that stops reading, only gets fewer frames; nothing
queues up, and the feed (the match) never waits for it. A recording's page sends its
controls (play, pause, speed, seek) on the same socket.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
from collections.abc import Callable
from importlib import resources
from typing import Any

from psp_ros.monitor.frames import pitch_record
from psp_ros.sim.geometry import Pitch

PAGE = "page.html"


def page_text() -> str:
    return resources.files("psp_ros.monitor").joinpath(PAGE).read_text(encoding="utf-8")


class MonitorServer:
    """Serves ``feed`` (LiveFeed or RecordingFeed: ``snapshot()``, and ``control(msg)``
    for a recording) to every page that connects."""

    def __init__(self, feed: Any, pitch: Pitch, fps: float = 30.0) -> None:
        self.feed = feed
        self.fps = fps
        self.clients = 0
        self._hello = json.dumps({"type": "hello", "pitch": pitch_record(pitch),
                                  "source": "recording" if hasattr(feed, "control")
                                  else "live"})
        self._page = page_text()

    def _http(self, connection: Any, request: Any) -> Any:
        if request.path.split("?")[0] == "/ws":
            return None  # the WebSocket handshake goes on
        if request.path.split("?")[0] not in ("/", "/index.html"):
            return connection.respond(404, "not found: the monitor is at /\n")
        response = connection.respond(200, self._page)
        del response.headers["Content-Type"]
        response.headers["Content-Type"] = "text/html; charset=utf-8"
        response.headers["Cache-Control"] = "no-store"
        return response

    async def _client(self, ws: Any) -> None:
        from websockets.exceptions import ConnectionClosed

        self.clients += 1
        reader = asyncio.create_task(self._controls(ws))
        try:
            await ws.send(self._hello)
            last = None
            # Until the connection closes: the reader ends then, also when no frame is
            # being sent (the picture has not changed), so a stopping server never
            # waits for this loop.
            while not reader.done():
                text = json.dumps(self.feed.snapshot())
                if text != last:
                    await ws.send(text)
                    last = text
                await asyncio.sleep(1.0 / self.fps)
        except ConnectionClosed:
            pass  # the browser went away: nothing else to do
        finally:
            reader.cancel()
            with contextlib.suppress(BaseException):
                await reader
            self.clients -= 1

    async def _controls(self, ws: Any) -> None:
        from websockets.exceptions import ConnectionClosed

        control = getattr(self.feed, "control", None)
        with contextlib.suppress(ConnectionClosed):
            async for message in ws:
                try:
                    msg = json.loads(message)
                except ValueError:
                    continue
                if control is not None and isinstance(msg, dict):
                    control(msg)

    async def serve(self, host: str, port: int, ready: Callable[[str], None],
                    stop: asyncio.Event) -> None:
        """Serve until ``stop`` is set; ``ready(url)`` once listening (OSError: the
        port is taken, or the host is not an address of this machine)."""
        import logging

        from websockets.asyncio.server import serve

        # A connection that never sends a request (a browser's speculative one, a port
        # scan) fails its handshake: websockets logs that with a traceback, and there
        # is nothing to do about it. Only what would stop the server is said.
        quiet = logging.getLogger("psp_ros.monitor.websockets")
        quiet.setLevel(logging.CRITICAL)
        async with serve(self._client, host, port, process_request=self._http,
                         max_size=2**16, ping_interval=20, ping_timeout=20,
                         logger=quiet) as server:
            bound = server.sockets[0].getsockname()
            ready(f"http://{host if ':' not in host else f'[{host}]'}:{bound[1]}/")
            await stop.wait()
