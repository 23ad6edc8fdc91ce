"""A Python client of chuted: every command of its command socket, and its
stream as an iterator of decoded messages that reports gaps.

    from chute.client import Client
    with Client("tcp://127.0.0.1:5555") as c:
        run = c.start({"preset": "standard", "pile_count": 1000}, run_time=20).run_id
        c.tilt(run, 26.0, rate=0.5)
        for m in c.subscribe(run, ("trace",), timeout=30):
            ...

Needs the schema compiled to Python (chute.v1, built by CMake into
<build>/python; put that folder on sys.path) and Debian's python3-zmq and
python3-protobuf. The stream endpoint defaults to the command port + 1, as
chuted's own defaults (5555 and 5556).

A server with CURVE keys (server/README.md, Authentication) takes
`curve=CurveKeys.from_files(server_pub, client_key)` (chute.curve_keys) on
both sockets.

A command the server refuses raises ServerError naming the field; a server
that does not answer within the timeout raises Unreachable naming the
endpoint, the timeout and how to start one.
"""
import random
import time
from dataclasses import dataclass

import zmq
from google.protobuf import json_format

from chute.v1 import commands_pb2, run_pb2, scene_pb2, stream_pb2

KINDS = ("trace", "profile", "status", "command")  # the stream's topics per run: <run>/<kind>
# The kind of each StreamMessage body, as in topics.
BODY_KINDS = {"trace": "trace", "profile": "profile", "status": "status", "applied_command": "command"}


class ClientError(Exception):
    """Base of the client's errors."""


class ServerError(ClientError):
    """The server refused a request; `field` names the offending field ("" when none)."""

    def __init__(self, field, reason):
        self.field, self.reason = field, reason
        super().__init__(f"server error: {field + ': ' if field else ''}{reason or 'request refused (no reason given)'}")


class Unreachable(ClientError):
    """Nobody answered at the endpoint within the timeout."""


def scene_message(scene):
    """A chute.v1.Scene from a Scene, a dict of its JSON fields (as in scene
    files: {"preset": "standard", "pile_count": 1000, "contact": {"mu": 0.4}})
    or None (the server's defaults). An unknown field raises ValueError."""
    if scene is None:
        return scene_pb2.Scene()
    if isinstance(scene, scene_pb2.Scene):
        return scene
    try:
        return json_format.ParseDict(scene, scene_pb2.Scene())
    except json_format.ParseError as e:
        raise ValueError(f"scene: {e}") from None


def stream_endpoint_of(commands):
    """The stream endpoint beside a command endpoint: the same host, port + 1."""
    host, _, port = commands.rpartition(":")
    if not port.isdigit():
        raise ValueError(f"commands endpoint {commands!r}: expected transport://host:port")
    return f"{host}:{int(port) + 1}"


@dataclass(frozen=True)
class Message:
    kind: str        # "trace", "profile", "status" or "command"
    message: object  # chute.v1.StreamMessage

    @property
    def header(self):
        return self.message.header

    @property
    def body(self):
        return getattr(self.message, self.message.WhichOneof("body"))


@dataclass(frozen=True)
class Gap:
    """Messages of one kind that the subscriber did not receive: sequence
    numbers first..last (inclusive) of the server process `server_instance`."""
    kind: str
    first: int
    last: int
    server_instance: int


class Client:
    def __init__(self, commands="tcp://127.0.0.1:5555", stream=None, timeout=10.0, curve=None):
        if not timeout > 0:
            raise ValueError(f"timeout must be positive seconds, got {timeout!r}")
        self.commands, self.timeout, self.curve = commands, float(timeout), curve
        self.stream = stream or stream_endpoint_of(commands)
        self._context = zmq.Context()
        self._socket = self._context.socket(zmq.DEALER)
        self._socket.setsockopt(zmq.LINGER, 0)
        if curve is not None:
            curve.apply(self._socket)
        self._socket.connect(commands)
        self._next_id = random.randrange(1, 1 << 24) * 1000 + 1

    def close(self):
        self._socket.close(0)
        self._context.term()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # --- the command socket -------------------------------------------------

    def request(self, request):
        """Sends a chute.v1.Request and returns its chute.v1.Reply (ok or not)."""
        request.request_id = self._next_id
        self._next_id += 1
        if not self._socket.poll(int(self.timeout * 1000), zmq.POLLOUT):
            raise self._unreachable("no connection to the server at")
        self._socket.send_multipart([b"", request.SerializeToString()])
        while True:
            if not self._socket.poll(int(self.timeout * 1000), zmq.POLLIN):
                raise self._unreachable("no reply from the server at")
            frames = self._socket.recv_multipart()
            reply = commands_pb2.Reply()
            try:
                reply.ParseFromString(frames[-1])
            except Exception:  # noqa: BLE001 - not a Reply: skipped, as the C++ client does
                continue
            # Another id: an abandoned request's late reply. Id 0 on a refusal:
            # a frame the server could not read at all (commands.proto), this one.
            if reply.request_id == request.request_id or (reply.request_id == 0 and not reply.ok):
                return reply

    def call(self, request):
        """request(), raising ServerError when the reply is not ok."""
        reply = self.request(request)
        if not reply.ok:
            raise ServerError(reply.error.field, reply.error.reason)
        return reply

    def _unreachable(self, what):
        return Unreachable(f"{what} {self.commands} within {self.timeout:g} s (timeout); is chuted running? start it "
                           f"with: chuted --commands {self.commands}")

    @staticmethod
    def _when(request, at_step, at_time):
        if at_step is not None and at_time is not None:
            raise ValueError("give at_step or at_time, not both")
        if at_step is not None:
            request.at_step = int(at_step)
        if at_time is not None:
            request.at_time = float(at_time)
        return request

    def start(self, scene=None, run_time=None, hold_at_start=False, fork=None, at_step=None, checkpoint_file=None,
              lammps_data_file=None, label=""):
        """Starts a run and returns its chute.v1.RunInfo. `fork` names a run of
        this server to start from (its latest saved state at or before
        `at_step`); `checkpoint_file` and `lammps_data_file` are files on the
        server's machine. At most one origin."""
        if sum(x is not None for x in (fork, checkpoint_file, lammps_data_file)) > 1:
            raise ValueError("give at most one of fork, checkpoint_file and lammps_data_file")
        if at_step is not None and fork is None:
            raise ValueError("at_step is the step of a fork's source: give fork as well")
        s = commands_pb2.StartRun(scene=scene_message(scene), hold_at_start=hold_at_start, label=label)
        if run_time is not None:
            s.run_time = float(run_time)
        if fork is not None:
            s.fork.run_id = fork
            if at_step is not None:
                s.fork.at_step = int(at_step)
        if checkpoint_file is not None:
            s.checkpoint_file = str(checkpoint_file)
        if lammps_data_file is not None:
            s.lammps_data_file = str(lammps_data_file)
        return self.call(commands_pb2.Request(start_run=s)).runs[0]

    def tilt(self, run, tilt_deg, rate=None, at_step=None, at_time=None):
        """A step change of the tilt (or a ramp at `rate` deg / tau); returns the step it applies after."""
        t = commands_pb2.SetTilt(run_id=run, tilt_deg=float(tilt_deg))
        if rate is not None:
            t.ramp_rate_deg_per_tau = float(rate)
        return self.call(self._when(commands_pb2.Request(set_tilt=t), at_step, at_time)).effective_step

    def _simple(self, field, run, at_step=None, at_time=None):
        request = commands_pb2.Request()
        getattr(request, field).run_id = run
        return self.call(self._when(request, at_step, at_time)).effective_step

    def pause(self, run, at_step=None, at_time=None):
        return self._simple("pause", run, at_step, at_time)

    def resume(self, run, at_step=None, at_time=None):
        return self._simple("resume", run, at_step, at_time)

    def stop(self, run, at_step=None, at_time=None):
        return self._simple("stop", run, at_step, at_time)

    def checkpoint(self, run, at_step=None, at_time=None):
        return self._simple("checkpoint", run, at_step, at_time)

    def hold(self, run, step=None, until=None):
        """Lets the run go on up to `step` and keeps it there, or until the flow
        state `until` ("AT_REST", "STEADY", ...); neither: no limit."""
        h = commands_pb2.Hold(run_id=run)
        if step is not None:
            h.step = int(step)
        if until is not None:
            h.until_flow_state = run_pb2.FlowState.Value(f"FLOW_STATE_{until}")
        return self.call(commands_pb2.Request(hold=h)).effective_step

    def status(self, run):
        """The run's chute.v1.RunInfo."""
        return self.call(commands_pb2.Request(status=commands_pb2.Status(run_id=run))).runs[0]

    def list(self):
        """Every run's chute.v1.RunInfo."""
        return list(self.call(commands_pb2.Request(status=commands_pb2.Status())).runs)

    def shutdown(self):
        """Checkpoints every run and stops the server (a restarted one resumes them)."""
        self.call(commands_pb2.Request(shutdown=commands_pb2.Shutdown()))

    # --- the stream ---------------------------------------------------------

    def latest(self, run):
        """The run's newest stream message of each kind, as raw bytes
        (Status with latest; see stream.proto)."""
        request = commands_pb2.Request(status=commands_pb2.Status(run_id=run, latest=True))
        return list(self.call(request).latest_messages)

    def subscribe(self, run, kinds=KINDS, timeout=None, join=2.0):
        """A Subscription to the run's stream messages of `kinds`: iterate it for
        Message and Gap objects. It is connected when this returns: it waits
        up to `join` seconds for the server's welcome, then takes the latest
        message of each kind from a Status request (stream.proto), so that a
        run held at its start can be released afterwards without losing a
        message, and nobody else's stream is touched. The Subscription asks
        for the latest on a command socket of its own (ZeroMQ sockets are not
        for two threads), so it may be read in another thread than this
        client's."""
        def latest():
            with Client(self.commands, self.stream, self.timeout, self.curve) as own:
                return own.latest(run)
        return Subscription(self._context, self.stream, run, kinds, timeout, join, latest, self.curve)


class Subscription:
    """A run's stream messages of some kinds, as Message, in the order they
    come, with a Gap before a message whose sequence number skips some (a
    slow reader, a restarted server). Iteration ends when the run ends (a
    FINISHED, STOPPED or FAILED status, when "status" is among the kinds) or
    when nothing comes for `timeout` seconds (None: waits)."""

    ENDED = (stream_pb2.RunStatus.FINISHED, stream_pb2.RunStatus.STOPPED, stream_pb2.RunStatus.FAILED)

    WELCOME = b"!welcome"  # what the server sends to every new connection (stream.proto)

    def __init__(self, context, endpoint, run, kinds, timeout, join, fetch_latest, curve=None):
        bad = [k for k in kinds if k not in KINDS]
        if bad:
            raise ValueError(f"unknown stream kinds {bad} (expected some of {', '.join(KINDS)})")
        self.run, self.timeout = run, timeout
        self._socket = context.socket(zmq.SUB)
        self._socket.setsockopt(zmq.LINGER, 0)
        if curve is not None:
            curve.apply(self._socket)
        self._socket.connect(endpoint)
        for k in kinds:
            self._socket.setsockopt(zmq.SUBSCRIBE, f"{run}/{k}".encode())
        self._socket.setsockopt(zmq.SUBSCRIBE, self.WELCOME)
        self._last = {}      # kind -> (server instance, sequence)
        self._pending = []   # what to yield before reading on
        self._done = False
        deadline = time.monotonic() + join
        while time.monotonic() < deadline:
            live = self._receive(max(0.0, deadline - time.monotonic()))
            if live is None or live is self.WELCOME:
                break
            self._pending.append(live)
        wanted = set(kinds)
        latest = []
        for body in fetch_latest():
            m = stream_pb2.StreamMessage()
            m.ParseFromString(body)
            kind = BODY_KINDS.get(m.WhichOneof("body"))
            if kind in wanted:
                latest.append((m.header.step, kind == "status", kind, body))
        # In the order they were sent: by step, a status after the others of
        # its step (a FINISHED comes last, and ends the iteration).
        self._pending = [(kind, body) for *_, kind, body in sorted(latest)] + self._pending

    def _receive(self, wait):
        """The next (kind, body) of this run within `wait` seconds (None: for
        ever), WELCOME for the server's welcome, or None."""
        while True:
            if not self._socket.poll(None if wait is None else int(wait * 1000)):
                return None
            frames = self._socket.recv_multipart()
            if frames == [self.WELCOME]:
                return self.WELCOME
            if len(frames) != 2:
                continue
            topic, body = frames
            if topic.decode().rpartition("/")[0] == self.run:  # not a longer run id with this prefix
                return topic.decode().rpartition("/")[2], body

    def __iter__(self):
        return self

    def __next__(self):
        while True:
            if self._pending:
                item = self._pending.pop(0)
                if isinstance(item, (Message, Gap)):
                    return item
                out = self._decode(*item)
                if out:
                    self._pending = out[1:] + self._pending
                    return out[0]
                continue
            if self._done:
                self.close()
                raise StopIteration
            got = self._receive(self.timeout)
            if got is self.WELCOME:
                continue  # a reconnection (a restarted server) says hello again
            if got is None:
                self.close()
                raise StopIteration
            self._pending.append(got)

    def _decode(self, kind, body):
        """[Gap?, Message] for a new message; [] for one already seen."""
        m = stream_pb2.StreamMessage()
        m.ParseFromString(body)
        h = m.header
        instance, previous = self._last.get(kind, (h.server_instance, 0))
        if instance != h.server_instance:
            previous = 0  # a restarted server counts from 1 again
        if h.sequence <= previous:
            return []  # already seen (a cached message sent again)
        out = [Gap(kind, previous + 1, h.sequence - 1, h.server_instance)] if previous and h.sequence > previous + 1 \
            else []
        self._last[kind] = (h.server_instance, h.sequence)
        if kind == "status" and m.status.event in self.ENDED:
            self._done = True
        return out + [Message(kind, m)]

    def close(self):
        self._socket.close(0)


def to_dict(message):
    """A protobuf message as a dict of its proto3 JSON fields."""
    return json_format.MessageToDict(message, preserving_proto_field_name=True)
