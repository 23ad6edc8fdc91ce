"""The gateway's side of chuted: commands through chute.client on a thread
of their own (its ZeroMQ socket stays in that thread; a slow or absent
server holds no page), and the stream read on the event loop with a SUB
socket of zmq.asyncio, subscribed only to the runs someone watches."""
import asyncio
import logging
import time
from concurrent.futures import ThreadPoolExecutor

import zmq
import zmq.asyncio

from chute.client import Client, Subscription
from chute.v1 import stream_pb2

log = logging.getLogger("chute.web")


class Commands:
    """chute.client.Client calls, one at a time, awaited from the event loop."""

    def __init__(self, endpoint, stream, curve, timeout):
        self.endpoint, self.stream, self.curve, self.timeout = endpoint, stream, curve, timeout
        self._executor = ThreadPoolExecutor(max_workers=1, thread_name_prefix="chuted-commands")
        self._client = None

    def _in_thread(self, name, args, kwargs):
        if self._client is None:
            self._client = Client(self.endpoint, self.stream, self.timeout, self.curve)
        return getattr(self._client, name)(*args, **kwargs)

    async def call(self, name, *args, **kwargs):
        """Client.<name>(*args, **kwargs); raises what it raises (ServerError, Unreachable)."""
        return await asyncio.get_running_loop().run_in_executor(self._executor, self._in_thread, name, args, kwargs)

    def close(self):
        def close_client():
            if self._client is not None:
                self._client.close()
        self._executor.submit(close_client)
        self._executor.shutdown(wait=True)


class StreamReader:
    """Reads chuted's stream and hands each message of a subscribed run to
    `on_message(run, message, received_ms)`, and the server's welcome (a new
    connection: a chuted started or restarted) to `on_welcome()`. ZeroMQ's
    receive queue is bounded (RCVHWM): when the gateway lags, ZeroMQ drops,
    and chuted never waits for it."""

    YIELD_EVERY = 64  # messages read before letting the pages' sends run

    def __init__(self, endpoint, curve, on_message, on_welcome):
        self.endpoint, self.on_message, self.on_welcome = endpoint, on_message, on_welcome
        self._context = zmq.asyncio.Context()
        self._socket = self._context.socket(zmq.SUB)
        self._socket.setsockopt(zmq.LINGER, 0)
        self._socket.setsockopt(zmq.RCVHWM, 1000)
        if curve is not None:
            curve.apply(self._socket)
        self._socket.setsockopt(zmq.SUBSCRIBE, Subscription.WELCOME)
        self._socket.connect(endpoint)
        self._runs = set()

    def subscribe(self, run):
        if run not in self._runs:
            self._runs.add(run)
            self._socket.setsockopt(zmq.SUBSCRIBE, f"{run}/".encode())

    def unsubscribe(self, run):
        if run in self._runs:
            self._runs.discard(run)
            self._socket.setsockopt(zmq.UNSUBSCRIBE, f"{run}/".encode())

    async def run(self):
        read = 0
        while True:
            frames = await self._socket.recv_multipart()
            received_ms = time.time() * 1000.0
            read += 1
            if read % self.YIELD_EVERY == 0:
                await asyncio.sleep(0)
            if frames == [Subscription.WELCOME]:
                self.on_welcome()
                continue
            if len(frames) != 2:
                continue
            run = frames[0].decode("utf-8", "replace").rpartition("/")[0]
            if run not in self._runs:  # a longer run id with a watched one as prefix
                continue
            m = stream_pb2.StreamMessage()
            try:
                m.ParseFromString(frames[1])
            except Exception:  # noqa: BLE001 - not a StreamMessage: skipped, as the clients do
                log.warning("a stream message of %s that does not parse: skipped", run)
                continue
            if m.WhichOneof("body"):
                self.on_message(run, m, received_ms)

    def close(self):
        self._socket.close(0)
        self._context.term()
