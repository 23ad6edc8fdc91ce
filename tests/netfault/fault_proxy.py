#!/usr/bin/python3
"""A faulty network in user space: a TCP proxy that delays, holds back,
resets and partitions the connections between clients and a server.

This machine's kernel has no sch_netem (tc netem is "unknown"), so the
faults are made here, at the level where TCP delivers them: TCP hands the
bytes over in order, so a lost or reordered segment reaches ZeroMQ only
as a delay (the retransmission) and a stall of what follows it. Each
chunk read from one side is

- delayed by DELAY ms plus a uniform jitter of +-JITTER ms;
- with probability LOSS, held back a further retransmission timeout
  (uniform in HOLD_MIN..HOLD_MAX ms), and what follows it waits behind it;
- with probability RESET, the connection is reset (both sides get RST).

Signals: SIGUSR1 starts a partition that black-holes both directions
without closing anything (nothing is read or written; new connections
are accepted and wait); SIGHUP starts one that drops every connection and
resets new ones; SIGUSR2 ends either. The counts of what was done go to
the --stats file (JSON) every second and at exit (SIGTERM, SIGINT).

    fault_proxy.py --map LISTEN_PORT:TARGET_PORT [--map ...] --stats FILE
                   [--delay-ms 200] [--jitter-ms 50] [--loss 0.10]
                   [--hold-ms 200:1000] [--reset 0.0002] [--seed 1]
"""
import argparse
import asyncio
import json
import os
import random
import signal
import socket
import struct
import sys
import time


class Faults:
    def __init__(self, args):
        self.delay = args.delay_ms / 1000.0
        self.jitter = args.jitter_ms / 1000.0
        self.loss = args.loss
        self.hold = tuple(x / 1000.0 for x in args.hold_ms)
        self.reset = args.reset
        self.random = random.Random(args.seed)
        self.open = asyncio.Event()  # set: no partition
        self.open.set()
        self.partition_kind = None
        self.partition_started = 0.0
        self.connections = set()
        self.counts = {
            "connections": 0,
            "chunks": 0,
            "bytes": 0,
            "delay_s_total": 0.0,
            "holds": 0,
            "hold_s_total": 0.0,
            "resets": 0,
            "dropped_by_partition": 0,
            "refused_by_partition": 0,
            "partitions": [],
        }

    def chunk_delay(self):
        """The delay of one chunk [s] and whether it was held back."""
        d = max(0.0, self.delay + self.random.uniform(-self.jitter, self.jitter))
        held = self.random.random() < self.loss
        if held:
            extra = self.random.uniform(*self.hold)
            self.counts["holds"] += 1
            self.counts["hold_s_total"] += extra
            d += extra
        self.counts["chunks"] += 1
        self.counts["delay_s_total"] += d
        return d

    def start_partition(self, kind):
        if self.partition_kind:
            return
        self.partition_kind = kind
        self.partition_started = time.monotonic()
        self.open.clear()
        if kind == "drop":
            for c in list(self.connections):
                c.abort()
                self.counts["dropped_by_partition"] += 1

    def end_partition(self):
        if not self.partition_kind:
            return
        length = time.monotonic() - self.partition_started
        self.counts["partitions"].append({"kind": self.partition_kind, "seconds": round(length, 3)})
        self.partition_kind = None
        self.open.set()


def reset_socket(writer):
    """Closes with RST (SO_LINGER 0), as a reset connection ends."""
    sock = writer.get_extra_info("socket")
    if sock is not None:
        try:
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
        except OSError:
            pass
    writer.close()


class Connection:
    def __init__(self, faults, client, target_port):
        self.faults = faults
        self.client = client
        self.target_port = target_port
        self.server = None
        self.closed = False

    def abort(self):
        if self.closed:
            return
        self.closed = True
        for _, w in (self.client, self.server or (None, None)):
            if w is not None:
                reset_socket(w)

    async def run(self):
        f = self.faults
        f.connections.add(self)
        try:
            if f.partition_kind == "drop":
                f.counts["refused_by_partition"] += 1
                self.abort()
                return
            await f.open.wait()  # a black-holed partition: the connection waits
            try:
                self.server = await asyncio.open_connection("127.0.0.1", self.target_port)
            except OSError:
                self.abort()
                return
            await asyncio.gather(self.pipe(self.client[0], self.server[1]), self.pipe(self.server[0], self.client[1]))
        finally:
            f.connections.discard(self)
            self.abort()

    async def pipe(self, reader, writer):
        """One direction: chunks go out in order, each at its delivery time."""
        f = self.faults
        queue = asyncio.Queue()
        last_due = 0.0

        async def deliver():
            while True:
                item = await queue.get()
                if item is None:
                    return
                due, data = item
                wait = due - time.monotonic()
                if wait > 0:
                    await asyncio.sleep(wait)
                await f.open.wait()
                if self.closed:
                    return
                writer.write(data)
                try:
                    await writer.drain()
                except (ConnectionError, OSError):
                    self.abort()
                    return

        sender = asyncio.ensure_future(deliver())
        try:
            while not self.closed:
                await f.open.wait()
                try:
                    data = await reader.read(65536)
                except (ConnectionError, OSError):
                    break
                if not data or self.closed:
                    break
                await f.open.wait()  # a chunk read as the partition began waits for its end
                f.counts["bytes"] += len(data)
                if f.random.random() < f.reset:
                    f.counts["resets"] += 1
                    self.abort()
                    break
                # In order, as TCP delivers: a held chunk holds back those after it.
                last_due = max(last_due, time.monotonic() + f.chunk_delay())
                queue.put_nowait((last_due, data))
        finally:
            queue.put_nowait(None)
            await sender
            self.abort()


async def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--map", action="append", required=True, help="LISTEN_PORT:TARGET_PORT on 127.0.0.1")
    parser.add_argument("--stats", required=True)
    parser.add_argument("--delay-ms", type=float, default=200)
    parser.add_argument("--jitter-ms", type=float, default=50)
    parser.add_argument("--loss", type=float, default=0.10)
    parser.add_argument("--hold-ms", type=lambda s: tuple(float(x) for x in s.split(":")), default=(200, 1000))
    parser.add_argument("--reset", type=float, default=0.0002)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    if len(args.hold_ms) != 2 or not 0 <= args.loss <= 1 or not 0 <= args.reset <= 1:
        parser.error("--hold-ms MIN:MAX, and --loss and --reset in [0, 1]")
    faults = Faults(args)
    loop = asyncio.get_running_loop()
    done = asyncio.Event()
    loop.add_signal_handler(signal.SIGUSR1, faults.start_partition, "black-hole")
    loop.add_signal_handler(signal.SIGHUP, faults.start_partition, "drop")
    loop.add_signal_handler(signal.SIGUSR2, faults.end_partition)
    loop.add_signal_handler(signal.SIGTERM, done.set)
    loop.add_signal_handler(signal.SIGINT, done.set)

    def accept(target):
        async def on_connect(reader, writer):
            faults.counts["connections"] += 1
            await Connection(faults, (reader, writer), target).run()

        return on_connect

    servers = []
    for m in args.map:
        try:
            listen, target = (int(x) for x in m.split(":"))
        except ValueError:
            parser.error("--map: expected LISTEN_PORT:TARGET_PORT, got " + m)
        servers.append(await asyncio.start_server(accept(target), "127.0.0.1", listen))

    def write_stats():
        c = dict(faults.counts)
        c["mean_delay_ms"] = round(1000 * c["delay_s_total"] / c["chunks"], 1) if c["chunks"] else 0
        c["partition_now"] = faults.partition_kind
        tmp = args.stats + ".tmp"
        with open(tmp, "w") as out:
            json.dump(c, out)
        os.replace(tmp, args.stats)

    print("fault_proxy: ready", flush=True)
    while not done.is_set():
        write_stats()
        try:
            await asyncio.wait_for(done.wait(), 1.0)
        except asyncio.TimeoutError:
            pass
    faults.end_partition()
    write_stats()
    for s in servers:
        s.close()


if __name__ == "__main__":
    try:
        asyncio.run(main())
    except KeyboardInterrupt:
        sys.exit(0)
