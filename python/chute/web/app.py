"""The gateway's HTTP side (aiohttp): the page and its bundle, the WebSocket
that streams a watched run and the runs table, the commands as POSTs.

Routes (every one needs the token; README.md beside this file says more):
    GET  /?token=T        sets the token cookie and redirects to /
    GET  /                the page (token cookie)
    GET  /static/...      the bundle (token cookie)
    GET  /ws?token=T      the WebSocket (same origin only)
    GET  /api/runs        the runs table as JSON (X-Chute-Token header)
    POST /api/command     {"run", "command": tilt|pause|resume|checkpoint|stop, "tilt_deg", "rate"}
"""
import asyncio
import json
import logging
from pathlib import Path

from aiohttp import WSCloseCode, WSMsgType, web

from chute.client import ServerError, Unreachable
from chute.web import frames
from chute.web.command_json import RUN_ID, command_call
from chute.web.guard import TOKEN_HEADER, LogLimit, RateLimit, RateLimits, same_origin, token_matches
from chute.web.hub import Hub
from chute.web.outbox import Outbox

log = logging.getLogger("chute.web")

MAX_REQUEST_BYTES = 16 * 1024     # a command's JSON is some 100 bytes
MAX_WS_MESSAGE_BYTES = 4 * 1024   # the page sends only "watch this run"
MAX_CONNECTIONS = 32
REQUESTS_PER_S, REQUEST_BURST = 50, 100       # per peer, every route
COMMANDS_PER_S, COMMAND_BURST = 5, 10         # per peer, on top
WS_MESSAGES_PER_S, WS_MESSAGE_BURST = 10, 20  # per connection
RUNS_POLL_S = 1.0
PLACEHOLDER = "__CHUTE_TOKEN__"


class Gateway:
    def __init__(self, token, static_dir, commands, reader_factory, port_name):
        self.token, self.static_dir, self.commands = token, Path(static_dir), commands
        self.cookie = f"chute-web-token-{port_name}"  # cookies ignore ports: one name per gateway
        self.reader_factory = reader_factory
        self.hub = None              # made at startup: its ZeroMQ socket belongs to the server's event loop
        self.connections = set()     # the open WebSockets' Outboxes
        self.sockets = set()         # the open WebSockets
        self.runs_text = None        # the latest runs table sent
        self.request_limits = RateLimits(REQUESTS_PER_S, REQUEST_BURST)
        self.command_limits = RateLimits(COMMANDS_PER_S, COMMAND_BURST)
        self.refusals = LogLimit(log)
        self._tasks = []

    # --- the app ------------------------------------------------------------

    def make_app(self):
        app = web.Application(client_max_size=MAX_REQUEST_BYTES, middlewares=[self._guard])
        app.router.add_get("/", self.page)
        app.router.add_get("/ws", self.websocket)
        app.router.add_get("/api/runs", self.api_runs)
        app.router.add_post("/api/command", self.api_command)
        app.router.add_get("/static/{name}", self.static)
        app.on_startup.append(self._start)
        app.on_shutdown.append(self._close_websockets)
        app.on_cleanup.append(self._stop)
        return app

    async def _start(self, app):
        loop = asyncio.get_running_loop()
        self.hub = Hub(self.commands, self.reader_factory)
        self._tasks = [loop.create_task(self.hub.reader.run()), loop.create_task(self._poll_runs())]

    async def _close_websockets(self, app):
        # Or the shutdown would wait for every open page to hang up.
        for ws in list(self.sockets):
            await ws.close(code=WSCloseCode.GOING_AWAY, message=b"chute-web is stopping")

    async def _stop(self, app):
        for t in self._tasks:
            t.cancel()
        await asyncio.gather(*self._tasks, return_exceptions=True)
        self.hub.reader.close()
        self.commands.close()

    @web.middleware
    async def _guard(self, request, handler):
        if not self.request_limits.allow(request.remote):
            return self._refuse(request, 429, "too many requests")
        return await handler(request)

    def _refuse(self, request, status, why):
        self.refusals.refused(f"refused {request.remote} {request.method} {request.path}: {why}")
        return web.Response(status=status, text=f"chute-web: {why}\n")

    def _token_of(self, request, *places):
        given = {"query": request.query.get("token"), "header": request.headers.get(TOKEN_HEADER),
                 "cookie": request.cookies.get(self.cookie)}
        return any(token_matches(self.token, given[p]) for p in places)

    # --- the page -----------------------------------------------------------

    async def page(self, request):
        if self._token_of(request, "query"):
            # The token leaves the address bar (and the history) for a cookie
            # only this site gets, as Jupyter does.
            response = web.HTTPSeeOther("/")
            response.set_cookie(self.cookie, self.token, httponly=True, samesite="Strict", path="/")
            raise response
        if not self._token_of(request, "cookie"):
            return self._refuse(request, 403, "a token is needed: open the URL chute-web printed (.../?token=...)")
        html = (self.static_dir / "index.html").read_text(encoding="utf-8").replace(PLACEHOLDER, self.token)
        return web.Response(text=html, content_type="text/html", headers=self._page_headers())

    async def static(self, request):
        if not self._token_of(request, "cookie", "query"):
            return self._refuse(request, 403, "a token is needed")
        name = request.match_info["name"]
        path = self.static_dir / name
        if "/" in name or name.startswith(".") or name == "index.html" or not path.is_file():
            return self._refuse(request, 404, "no such file")
        return web.FileResponse(path, headers=self._page_headers())

    @staticmethod
    def _page_headers():
        # Nothing from elsewhere: the bundle is all the page loads or talks to.
        return {"Content-Security-Policy": "default-src 'self'; connect-src 'self'; img-src 'self' data:; "
                                           "style-src 'self' 'unsafe-inline'; frame-ancestors 'none'",
                "X-Content-Type-Options": "nosniff", "Referrer-Policy": "no-referrer", "Cache-Control": "no-store"}

    # --- the stream ---------------------------------------------------------

    async def websocket(self, request):
        if not self._token_of(request, "query"):
            return self._refuse(request, 403, "a token is needed")
        if not same_origin(request):
            return self._refuse(request, 403, f"cross-origin WebSocket refused (Origin {request.headers['Origin']})")
        if len(self.connections) >= MAX_CONNECTIONS:
            return self._refuse(request, 503, f"at most {MAX_CONNECTIONS} connections")
        ws = web.WebSocketResponse(heartbeat=15.0, max_msg_size=MAX_WS_MESSAGE_BYTES)
        await ws.prepare(request)
        self.sockets.add(ws)
        outbox = Outbox(ws.send_str)
        self.connections.add(outbox)
        pump = asyncio.get_running_loop().create_task(outbox.pump())
        outbox.put("hello", json.dumps({"type": "hello", "commands": self.commands.endpoint}))
        if self.runs_text:
            outbox.put("runs", self.runs_text)
        watched, limit = None, RateLimit(WS_MESSAGES_PER_S, WS_MESSAGE_BURST)
        try:
            async for msg in ws:
                if msg.type != WSMsgType.TEXT:
                    continue
                if not limit.allow():
                    outbox.put("error", json.dumps({"type": "error", "reason": "too many messages: ignored"}))
                    continue
                try:
                    wanted = json.loads(msg.data)
                    run = wanted.get("run") if wanted.get("type") == "watch" else False
                except (ValueError, AttributeError):
                    run = False
                if run is False or (run is not None and not (isinstance(run, str) and RUN_ID.fullmatch(run))):
                    outbox.put("error", json.dumps({"type": "error", "reason": "expected {type: watch, run: ID}"}))
                    continue
                if watched:
                    self.hub.unwatch(watched, outbox)
                watched = run
                if run:
                    self.hub.watch(run, outbox)
        finally:
            if watched:
                self.hub.unwatch(watched, outbox)
            self.connections.discard(outbox)
            self.sockets.discard(ws)
            pump.cancel()
        return ws

    async def _poll_runs(self):
        """The runs table, every RUNS_POLL_S while a page is open."""
        while True:
            await asyncio.sleep(RUNS_POLL_S)
            if not self.connections:
                continue
            try:
                runs = await self.commands.call("list")
                table = {"type": "runs", "reachable": True, "runs": [frames.run_info(r) for r in runs]}
            except Unreachable as e:
                table = {"type": "runs", "reachable": False, "error": str(e), "runs": []}
            except ServerError as e:
                table = {"type": "runs", "reachable": True, "error": str(e), "runs": []}
            self.runs_text = json.dumps(table, separators=(",", ":"))
            for outbox in list(self.connections):
                outbox.put("runs", self.runs_text)

    # --- commands -----------------------------------------------------------

    async def api_runs(self, request):
        if not self._token_of(request, "header"):
            return self._refuse(request, 403, "a token is needed (header X-Chute-Token)")
        try:
            runs = await self.commands.call("list")
        except Unreachable as e:
            return web.json_response({"ok": False, "reason": str(e)}, status=502)
        return web.json_response({"ok": True, "runs": [frames.run_info(r) for r in runs]})

    async def api_command(self, request):
        # The header, not the cookie: a form of another site cannot set it.
        if not self._token_of(request, "header"):
            return self._refuse(request, 403, "a token is needed (header X-Chute-Token)")
        if not same_origin(request):
            return self._refuse(request, 403, f"cross-origin command refused (Origin {request.headers['Origin']})")
        if not self.command_limits.allow(request.remote):
            return self._refuse(request, 429, "too many commands")
        try:
            body = await request.json()
            run, name, call = command_call(body)
        except web.HTTPRequestEntityTooLarge:
            return self._refuse(request, 413, f"a command is at most {MAX_REQUEST_BYTES} bytes")
        except (ValueError, TypeError, AttributeError) as e:
            return web.json_response({"ok": False, "field": "", "reason": f"bad command: {e}"}, status=400)
        try:
            step = await self.commands.call(*call)
        except ServerError as e:
            log.info("command %s of run %s from %s refused: %s", name, run, request.remote, e)
            return web.json_response({"ok": False, "field": e.field, "reason": e.reason})
        except Unreachable as e:
            return web.json_response({"ok": False, "field": "", "reason": str(e)}, status=502)
        log.info("command %s of run %s from %s: applies after step %s", name, run, request.remote, step)
        return web.json_response({"ok": True, "effective_step": step})
