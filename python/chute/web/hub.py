"""The runs that pages watch: per run, the latest message of each kind and a
bounded history (traces, applied commands, status events) kept from the
moment the gateway first watched it, so that a page that joins late gets
the latest frame and the recent traces at once. One subscription to
chuted per watched run, however many pages watch it; kept for LINGER_S
after the last page leaves, so a page that reconnects finds its history."""
import asyncio
import json
import logging
import time
from collections import deque

from chute.client import ClientError
from chute.v1 import stream_pb2

from chute.web import frames
from chute.web.outbox import RARE_KINDS

log = logging.getLogger("chute.web")

TRACE_HISTORY = 4000   # trace samples kept per run
COMMAND_HISTORY = 200
STATUS_HISTORY = 100
LINGER_S = 120.0


class RunFeed:
    def __init__(self, run):
        self.run = run
        self.latest = {}       # kind -> JSON text of its newest message
        self.last = {}         # kind -> (server instance, sequence) of its newest
        self.traces = deque(maxlen=TRACE_HISTORY)   # [time, step, seq, ke, vx, tilt]
        self.commands = deque(maxlen=COMMAND_HISTORY)
        self.statuses = deque(maxlen=STATUS_HISTORY)
        self.watchers = set()
        self.linger = None     # the timer that drops this feed once nobody watches

    def take(self, message, received_ms, cached=False):
        """The page's JSON of a new message, or None for one already seen
        (the latest from Status again, or a live one it covered)."""
        kind, d = frames.stream_message(message, received_ms)
        instance, seq = d["instance"], d["seq"]
        seen = self.last.get(kind)
        if seen and seen[0] == instance and seq <= seen[1]:
            return None
        self.last[kind] = (instance, seq)
        if cached:
            d["cached"] = True  # sent before the gateway was listening: not a latency sample
        if kind == "trace":
            b = d["body"]
            self.traces.append([d["time"], d["step"], seq, b["ke"], b["vx"], b["tilt_deg"]])
        elif kind == "command":
            self.commands.append(d)
        elif kind == "status":
            self.statuses.append(d)
        text = json.dumps(d, separators=(",", ":"))
        self.latest[kind] = text
        return kind, text

    def history(self):
        return json.dumps({"type": "history", "run": self.run, "traces": list(self.traces),
                           "commands": list(self.commands), "statuses": list(self.statuses)},
                          separators=(",", ":"))


class Hub:
    def __init__(self, commands, reader_factory):
        self.commands = commands
        self.feeds = {}
        self.reader = reader_factory(self._on_message, self._on_welcome)

    def watch(self, run, outbox):
        """`outbox` gets the run's history and latest messages now, and its stream from now on."""
        feed = self.feeds.get(run)
        if feed is None:
            feed = self.feeds[run] = RunFeed(run)
            self.reader.subscribe(run)
            asyncio.get_running_loop().create_task(self._fetch_latest(feed))
        if feed.linger is not None:
            feed.linger.cancel()
            feed.linger = None
        feed.watchers.add(outbox)
        outbox.put(("history", run), feed.history())
        for kind, text in feed.latest.items():
            if kind not in RARE_KINDS:  # the history holds those
                outbox.put((run, kind), text)

    def unwatch(self, run, outbox):
        feed = self.feeds.get(run)
        if feed is None:
            return
        feed.watchers.discard(outbox)
        if not feed.watchers and feed.linger is None:
            feed.linger = asyncio.get_running_loop().call_later(LINGER_S, self._drop, run)

    def _drop(self, run):
        feed = self.feeds.get(run)
        if feed is not None and not feed.watchers:
            del self.feeds[run]
            self.reader.unsubscribe(run)

    def _deliver(self, feed, taken):
        if taken is None:
            return
        kind, text = taken
        for outbox in feed.watchers:
            outbox.put((feed.run, kind), text, rare=kind in RARE_KINDS)

    def _on_message(self, run, message, received_ms):
        feed = self.feeds.get(run)
        if feed is not None:
            self._deliver(feed, feed.take(message, received_ms))

    def _on_welcome(self):
        # A new connection to chuted (started, restarted): what it published
        # while we were not connected comes from Status {latest}.
        for feed in list(self.feeds.values()):
            asyncio.get_running_loop().create_task(self._fetch_latest(feed))

    async def _fetch_latest(self, feed):
        try:
            bodies = await self.commands.call("latest", feed.run)
        except ClientError as e:
            log.warning("the latest messages of run %s: %s", feed.run, e)
            return
        now = time.time() * 1000.0
        messages = []
        for body in bodies:
            m = stream_pb2.StreamMessage()
            m.ParseFromString(body)
            if m.WhichOneof("body"):
                messages.append(m)
        # In the order they were sent: by step, a status after the others of its step.
        messages.sort(key=lambda m: (m.header.step, m.WhichOneof("body") == "status"))
        for m in messages:
            self._deliver(feed, feed.take(m, now, cached=True))
