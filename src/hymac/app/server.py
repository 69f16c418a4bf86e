"""The local HTTP server of ``hymac design``: the page, its script and style (all shipped in
the package, nothing from the network) and a small JSON API over one
:class:`~hymac.app.session.DesignSession`.

Routes::

    GET  /                       the page
    GET  /static/<name>          app.js, app.css (a fixed list: no path from the request
                                 reaches the file system)
    GET  /api/design?motion=M    the design payload of motion M on the accepted rig
    POST /api/evaluate           {"motion", "edit": {"knots", "period", "constant_speed"},
                                  "preview": false}
                                 -> {"ok": true, "design": ...} or
                                    {"ok": false, "error": {"field", "message", ...}};
                                 "preview": true (a drag) answers only what the plots
                                 draw (DesignSession.evaluate); "seq": an edit older
                                 than one taken is answered {"superseded": true}; a
                                 Server-Timing header gives the compute and encoding in ms
    GET  /api/findings?motion=M[&revision=R]  warnings (as 'hymac analyse' prints them) and
                                 timed markers (of revision R only: else {"stale": true})
    GET  /api/sizing?motion=M[&revision=R]    the motors 'hymac size' chooses, each
                                 check's margin (as findings for a stale R)
    POST /api/simulate           {"motion", "arrangement"}: two cycles of the closed loop
    POST /api/drive-sizing       {"motion", "catalogue"}: AC servo + gearbox, induction motor
                                 + flywheel from a bundled drive catalogue (seconds)
    GET  /api/export-cam?motion=M&format=F[&slave=servo|slider][&arrangement=A]
                                 the cam table as 'hymac export-cam' writes it (a download)
    GET  /api/report.zip         the full 'hymac analyse' report as a zip (a download)
    GET  /api/toml               the accepted rig as TOML text (nothing written)
    POST /api/save               write the accepted rig to the session's save path
    POST /api/report             write the full 'hymac analyse' report into --save-to DIR/report

The server binds 127.0.0.1 only, answers only requests whose Host is that address (a
DNS-rebinding guard) and takes JSON bodies only with ``Content-Type: application/json``
(a cross-site form cannot send one without the browser asking first), of at most
1 MiB, nested at most as deep as TOML input (:data:`hymac.io.MAX_NESTING`) and holding
finite numbers only; any other body is answered 4xx naming the field, the value and the
constraint (:func:`hymac.io.parse_json`).
"""

from __future__ import annotations

import base64
import json
import re
import threading
import time
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources
from urllib.parse import parse_qs, urlsplit

import numpy as np

from hymac.app.samples import Samples
from hymac.app.session import DesignSession, EditRejected
from hymac.errors import HymacError, InputError
from hymac.io import parse_json

__all__ = ["DesignServer", "make_server"]

_STATIC = {"app.js": "text/javascript; charset=utf-8", "app.css": "text/css; charset=utf-8",
           "index.html": "text/html; charset=utf-8"}
_MAX_BODY = 1 << 20          # 1 MiB: far above any knot table


def _asset(name: str) -> bytes:
    return resources.files("hymac.app").joinpath("static", name).read_bytes()


def pack(obj):
    """``obj`` for JSON with every :class:`~hymac.app.session.Samples` list as
    ``{"f64": base64 of its little-endian float64 bytes}`` (exact, and an order of magnitude
    less work than decimal text for both ends; the page decodes it into an array, a
    non-finite sample into null as before), or ``{"f32": ...}`` of float32 bytes for
    samples made with ``wire="f32"`` (a drag's preview)."""
    if isinstance(obj, Samples):
        wire = getattr(obj, "wire", "f64")
        dtype = "<f4" if wire == "f32" else "<f8"
        return {wire: base64.b64encode(np.ascontiguousarray(obj.array, dtype).tobytes()).decode()}
    if isinstance(obj, dict):
        return {k: pack(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [pack(v) for v in obj]
    return obj


def _error_json(exc: BaseException) -> dict:
    err = getattr(exc, "error", exc)
    return {"field": getattr(err, "field", None), "value": repr(getattr(err, "value", None)),
            "constraint": getattr(err, "constraint", None), "message": str(err)}


class _Handler(BaseHTTPRequestHandler):
    server: "DesignServer"
    protocol_version = "HTTP/1.1"
    # TCP_NODELAY: an answer is written as its headers then its body; with Nagle's
    # algorithm the body waited for the browser's delayed ACK of the headers on a
    # kept-alive connection (~40 ms on Linux, measured: round trips of compute + 40 ms)
    disable_nagle_algorithm = True

    def log_message(self, format, *args):        # noqa: A002 - quiet unless asked
        if self.server.verbose:
            super().log_message(format, *args)

    # -------------------------------------------------------------- plumbing
    def _send(self, status: int, body: bytes, ctype: str, timing: str | None = None) -> None:
        self.send_response(status)
        self.send_header("Content-Type", ctype)
        if timing:
            self.send_header("Server-Timing", timing)
        if self.close_connection:
            self.send_header("Connection", "close")
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        self.send_header("Content-Security-Policy",
                         "default-src 'self'; img-src 'self' data:; connect-src 'self'")
        self.end_headers()
        self.wfile.write(body)

    def _download(self, name: str, content: bytes, ctype: str) -> None:
        """A file for the browser to save (nothing is kept on the server's disk)."""
        name = re.sub(r"[^A-Za-z0-9_.-]+", "-", name).strip("-") or "download"
        self.send_response(200)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(content)))
        self.send_header("Content-Disposition", f'attachment; filename="{name}"')
        self.send_header("Cache-Control", "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        self.end_headers()
        self.wfile.write(content)

    def _json(self, obj: dict, status: int = 200, started: float | None = None) -> None:
        """``obj`` as JSON; with ``started`` (a :func:`time.perf_counter` reading when the
        request's work began) a ``Server-Timing`` header gives the compute and the
        encoding in ms (the page's and the benchmark's split of a round trip)."""
        t1 = time.perf_counter()
        body = json.dumps(pack(obj), allow_nan=False).encode()
        timing = None
        if started is not None:
            t2 = time.perf_counter()
            timing = (f"compute;dur={(t1 - started) * 1e3:.2f}, "
                      f"encode;dur={(t2 - t1) * 1e3:.2f}")
        self._send(status, body, "application/json", timing)

    def _host_ok(self) -> bool:
        host = self.headers.get("Host", "")
        return host in self.server.allowed_hosts

    def _body(self) -> dict | None:
        """The request's JSON object, or None once a 4xx answer naming the field, the value
        and the constraint is sent: a body of another type (415), without a whole-number
        Content-Length (411) or larger than :data:`_MAX_BODY` (413; not read), not JSON,
        nested deeper than :data:`hymac.io.MAX_NESTING`, holding NaN or infinity, or not
        an object (400; :func:`hymac.io.parse_json`)."""
        if self.headers.get("Content-Type", "").split(";")[0].strip() != "application/json":
            self._json({"ok": False, "error": {"message": "a JSON body is required"}}, 415)
            return None
        length = self.headers.get("Content-Length", "0")
        if not re.fullmatch(r"[0-9]{1,20}", length.strip()):
            return self._refuse(411, InputError("Content-Length", length,
                                                "must be the body's size in bytes, 0-9"))
        n = int(length)
        if n > _MAX_BODY:
            return self._refuse(413, InputError("body", f"{n:,} bytes", f"must be at most "
                                                f"{_MAX_BODY:,} bytes (1 MiB, far above any "
                                                "knot table)"))
        try:
            body = parse_json("body", self.rfile.read(n) or b"{}")
        except InputError as exc:
            return self._refuse(400, exc, read=True)
        if not isinstance(body, dict):
            return self._refuse(400, InputError("body", type(body).__name__,
                                                "must be a JSON object"), read=True)
        return body

    def _refuse(self, status: int, exc: InputError, read: bool = False) -> None:
        """A 4xx answer with ``exc``'s field, value and constraint; the connection is
        closed after it unless the body was ``read`` (else its unread bytes would be taken
        for the next request)."""
        if not read:
            self.close_connection = True
        self._json({"ok": False, "error": _error_json(exc)}, status)
        return None

    # -------------------------------------------------------------- routes
    def do_GET(self) -> None:  # noqa: N802 - http.server's name
        if not self._host_ok():
            return self._send(HTTPStatus.FORBIDDEN, b"forbidden host", "text/plain")
        url = urlsplit(self.path)
        query = parse_qs(url.query)
        session = self.server.session
        try:
            if url.path in ("/", "/index.html"):
                return self._send(200, _asset("index.html"), _STATIC["index.html"])
            if url.path.startswith("/static/"):
                name = url.path[len("/static/"):]
                if name not in _STATIC:
                    return self._send(404, b"not found", "text/plain")
                return self._send(200, _asset(name), _STATIC[name])
            motion = query.get("motion", [""])[0] or session.motion_names()[0]
            asked = query.get("revision", [""])[0]
            if (url.path in ("/api/findings", "/api/sizing") and asked
                    and asked != str(session.revision)):
                # asked for a design already replaced (a newer edit came): not computed
                return self._json({"ok": True, "stale": True, "revision": session.revision})
            if url.path == "/api/design":
                return self._json({"ok": True, "design": session.evaluate(motion)})
            if url.path == "/api/findings":
                return self._json({"ok": True, "findings": session.findings(motion)})
            if url.path == "/api/sizing":
                return self._json({"ok": True, "sizing": session.sizing(motion)})
            if url.path in ("/api/export-cam", "/api/report.zip"):
                if url.path == "/api/export-cam":
                    name, content, ctype = session.export_cam_bytes(
                        motion, query.get("format", ["csv"])[0],
                        query.get("slave", ["servo"])[0], query.get("arrangement", ["hybrid"])[0])
                else:
                    name, content, ctype = session.report_zip()
                return self._download(name, content, ctype)
            if url.path == "/api/toml":
                return self._send(200, session.toml_text().encode(), "text/plain; charset=utf-8")
            if url.path == "/favicon.ico":
                return self._send(204, b"", "image/x-icon")
            return self._send(404, b"not found", "text/plain")
        except HymacError as exc:
            return self._json({"ok": False, "error": _error_json(exc)}, 400)
        except ConnectionError:
            return None                   # the page went away (a reload, a new motion)
        except Exception as exc:  # noqa: BLE001 - the page shows it; the server goes on
            return self._internal(exc)

    def _internal(self, exc: Exception) -> None:
        """An unexpected error: a 500 with the message (as the CLI's 'internal error')."""
        message = f"internal error: {type(exc).__name__}: {exc}"
        if self.server.verbose:
            import traceback
            traceback.print_exc()
        return self._json({"ok": False, "error": {"field": None, "message": message}}, 500)

    def do_POST(self) -> None:  # noqa: N802
        if not self._host_ok():
            return self._send(HTTPStatus.FORBIDDEN, b"forbidden host", "text/plain")
        body = self._body()
        if body is None:
            return None
        session = self.server.session
        path = urlsplit(self.path).path
        try:
            if path == "/api/evaluate":
                started = time.perf_counter()
                edit = body.get("edit") or {}
                if not isinstance(edit, dict):
                    raise InputError("edit", edit, "must be a JSON object")
                design = session.evaluate(body.get("motion"), edit,
                                          preview=body.get("preview", False),
                                          seq=body.get("seq"))
                return self._json({"ok": True, "design": design}, started=started)
            if path == "/api/simulate":
                arrangement = body.get("arrangement", "hybrid")
                return self._json({"ok": True, "simulation": session.simulate(body.get("motion"),
                                                                              arrangement)})
            if path == "/api/drive-sizing":
                return self._json({"ok": True, "drive_sizing": session.drive_sizing(
                    body.get("motion"), body.get("catalogue"))})
            if path == "/api/save":
                written = session.save()
                return self._json({"ok": True, "path": str(written)})
            if path == "/api/report":
                written = session.write_report()
                return self._json({"ok": True, "path": str(written)})
            return self._send(404, b"not found", "text/plain")
        except EditRejected as exc:
            return self._json({"ok": False, "error": _error_json(exc)}, 200)
        except HymacError as exc:
            return self._json({"ok": False, "error": _error_json(exc)}, 400)
        except ConnectionError:
            return None                   # the page went away (a reload, a new motion)
        except Exception as exc:  # noqa: BLE001
            return self._internal(exc)


class DesignServer(ThreadingHTTPServer):
    """A :class:`ThreadingHTTPServer` on 127.0.0.1 serving one session.

    Parameters
    ----------
    session : DesignSession
    port : int
        0 picks a free port.
    """

    daemon_threads = True

    def __init__(self, session: DesignSession, port: int = 0, verbose: bool = False):
        super().__init__(("127.0.0.1", port), _Handler)
        self.session, self.verbose = session, verbose
        port = self.server_address[1]
        self.allowed_hosts = {f"127.0.0.1:{port}", f"localhost:{port}"}

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.server_address[1]}/"

    def warm_up(self) -> threading.Thread:
        """Load the compiled simulation engine in a daemon thread (a first simulation in a
        process loads numba's cache, about a second or two; after it two cycles take tens
        of milliseconds), so that the page's first 'simulate' answers at once.  A motion
        that cannot be simulated is skipped: its error is the user's to see on request."""
        def run():
            for motion in self.session.motion_names():
                try:
                    self.session.simulate(motion)
                    return
                except HymacError:
                    continue
        thread = threading.Thread(target=run, name="hymac-design-warm-up", daemon=True)
        thread.start()
        return thread

    def start_background(self) -> threading.Thread:
        """Serve in a daemon thread (for tests and benchmarks); stop with :meth:`shutdown`."""
        thread = threading.Thread(target=self.serve_forever, name="hymac-design", daemon=True)
        thread.start()
        return thread


def make_server(config=None, port: int = 0, save_path=None, verbose: bool = False,
                export_dir=None) -> DesignServer:
    """A server on ``config`` (None: the bundled thesis rig) that may write only
    ``save_path`` and, on request, a report into ``export_dir/report``."""
    if not isinstance(port, int) or isinstance(port, bool) or not 0 <= port <= 65535:
        raise InputError("--port", port, "must be a whole number 0..65535 (0: a free port)")
    session = DesignSession.from_file(config, save_path=save_path, export_dir=export_dir)
    try:
        return DesignServer(session, port, verbose)
    except OSError as exc:
        raise InputError("--port", port, f"cannot listen on 127.0.0.1:{port} ({exc.strerror})") from None
