"""Serving the viewer on 127.0.0.1: a finished trace (`bnc view`) or a running one
(`bnc run --view`), with the standard library's threaded HTTP server.

A live run hands every record to `LiveViewer.write` (it is a `trace.TraceSink`, beside the
trace file); the records are kept, and each browser connected to ``/events`` is sent all
of them from the first as server-sent events, then each new one as it comes, then an
``end`` event when the run is over.  The run never waits for a browser: `write` appends
under a lock and wakes the senders, so closing or stalling the page cannot slow or stop
the run, and the trace file written beside is the same as without a viewer.
"""

from __future__ import annotations

import json
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any, Callable, Mapping

HOST = "127.0.0.1"


class _Server(ThreadingHTTPServer):
    daemon_threads = True
    allow_reuse_address = True


class PageServer:
    """Serves ``page()`` at ``/`` and, when ``events`` is given, the event stream."""

    def __init__(self, page: Callable[[], str], port: int = 0, events: "LiveViewer | None" = None):
        owner = self

        class Handler(BaseHTTPRequestHandler):
            def do_GET(self) -> None:       # noqa: N802 (the standard library's name)
                if self.path in ("/", "/index.html"):
                    body = owner.page().encode("utf-8")
                    self.send_response(200)
                    self.send_header("Content-Type", "text/html; charset=utf-8")
                    self.send_header("Content-Length", str(len(body)))
                    self.send_header("Cache-Control", "no-store")
                    self.end_headers()
                    self.wfile.write(body)
                elif self.path == "/events" and owner.events is not None:
                    self.send_response(200)
                    self.send_header("Content-Type", "text/event-stream")
                    self.send_header("Cache-Control", "no-store")
                    self.end_headers()
                    try:
                        owner.events.send_events(self.wfile)
                    except (BrokenPipeError, ConnectionResetError):
                        pass                    # the page was closed: the run goes on
                else:
                    self.send_error(404)

            def log_message(self, format: str, *args: Any) -> None:
                pass

        self.page = page
        self.events = events
        self.server = _Server((HOST, port), Handler)
        self.url = f"http://{HOST}:{self.server.server_address[1]}/"
        self.thread = threading.Thread(target=self.server.serve_forever, name="bnc-view", daemon=True)
        self.thread.start()

    def close(self) -> None:
        self.server.shutdown()
        self.server.server_close()

    def wait(self) -> None:
        """Serve until Ctrl-C, then stop."""
        try:
            while True:
                time.sleep(0.2)
        except KeyboardInterrupt:
            pass
        finally:
            self.close()


class LiveViewer:
    """A trace sink that serves the viewer and streams the records to it."""

    def __init__(self, port: int = 0):
        self.records: list[dict[str, Any]] = []
        self.ended = False
        self._changed = threading.Condition()
        self._server = PageServer(self._page, port, self)
        self.url = self._server.url

    def _page(self) -> str:
        from bndsl.runtime.viewer.page import live_page

        with self._changed:
            while not self.records and not self.ended:
                self._changed.wait(0.5)
            header = self.records[0] if self.records else None
        if header is None or header.get("record") != "header":
            return "<!DOCTYPE html><title>bndsl viewer</title><p>the run wrote no header</p>"
        return live_page(header, "/events")

    def write(self, record: Mapping[str, Any]) -> None:
        with self._changed:
            self.records.append(dict(record))
            self._changed.notify_all()

    def flush(self) -> None:
        pass

    def finish(self) -> None:
        """The run is over: senders send what is left and an ``end`` event."""
        with self._changed:
            self.ended = True
            self._changed.notify_all()

    def send_events(self, out) -> None:
        sent = 0
        while True:
            with self._changed:
                while sent >= len(self.records) and not self.ended:
                    self._changed.wait(1.0)
                batch = self.records[sent:]
                ended = self.ended
            chunk = "".join(f"data: {json.dumps(r, allow_nan=False)}\n\n" for r in batch)
            if batch:
                out.write(chunk.encode("utf-8"))
                out.flush()
                sent += len(batch)
            if ended and sent >= len(self.records):
                out.write(b"event: end\ndata: {}\n\n")
                out.flush()
                return

    def serve_until_interrupted(self) -> None:
        """After the run: keep the page up (it has every tick) until Ctrl-C."""
        import sys

        self.finish()
        print(f"viewer: the run is over; still serving {self.url} (Ctrl-C stops)", file=sys.stderr, flush=True)
        self._server.wait()

    def close(self) -> None:
        self.finish()
        self._server.close()
