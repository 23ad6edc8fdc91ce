"""When each profile frame left chuted, as near as a subscriber of chuted's
own stream (no gateway between) sees it: the wall clock at its receipt, by
the frame's sequence number. On one machine, against the page's drawing
times, that gives the latency from chuted to the page."""
import threading
import time

import zmq

from chute.v1 import stream_pb2


class FrameClock:
    def __init__(self, stream_endpoint, run_id):
        self.received = {}  # sequence -> wall clock [ms]
        self._stop = threading.Event()
        self._context = zmq.Context()
        self._socket = self._context.socket(zmq.SUB)
        self._socket.setsockopt(zmq.LINGER, 0)
        self._socket.setsockopt_string(zmq.SUBSCRIBE, f"{run_id}/profile")
        self._socket.connect(stream_endpoint)
        self._run = run_id
        self._thread = threading.Thread(target=self._listen, daemon=True)
        self._thread.start()

    def _listen(self):
        poller = zmq.Poller()
        poller.register(self._socket, zmq.POLLIN)
        while not self._stop.is_set():
            if not poller.poll(100):
                continue
            frames = self._socket.recv_multipart()
            now = time.time() * 1000.0
            if len(frames) != 2 or frames[0].decode() != f"{self._run}/profile":
                continue
            m = stream_pb2.StreamMessage()
            m.ParseFromString(frames[1])
            self.received[m.header.sequence] = now

    def close(self):
        self._stop.set()
        self._thread.join(timeout=5)
        self._socket.close()
        self._context.term()
