#!/usr/bin/python3
"""How fast chuted answers Status while it works, against the same server idle.

    PYTHONPATH=python:build/python /usr/bin/python3 bench/service_latency.py [--build-dir build]

Starts a private chuted on loopback and times Status round trips (a
DEALER, one request at a time) in three phases of the same server process:
idle; with a large pile being prepared (N = 60000) and a flowing run that
streams a profile frame and a trace every 10 steps; and with those plus a
subscriber that reads everything; then with a run streaming 19 MB profile
frames (91000 bins) to a subscriber. Prints the median, the 99th percentile
and the largest round trip of each phase and the ratio of the loaded
medians to the idle one. The target (issue 14): Status within 100 ms under
any load.
"""
import argparse
import pathlib
import socket
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np

from chute.client import Client, Unreachable

FLOWING = {"length_x": 20, "length_y": 10, "pile_count": 3000, "tilt_deg": 26, "accuracy": "fast",
           "trace_interval": 10, "profile": {"every": 10, "window": 10}}
# 91000 bins: every frame is a 19 MB message, one every 1000 steps.
LARGE_FRAMES = {"length_x": 8, "length_y": 6, "pile_count": 300, "base": "MONOLAYER", "accuracy": "fast",
                "preparation": {"settle_time": 0.5, "relax_time": 0.1},
                "profile": {"bin_width": 0.001, "height": 90, "every": 100, "window": 1000}}
PREPARING = {"length_x": 60, "length_y": 40, "pile_count": 60000, "tilt_deg": 0, "accuracy": "fast",
             "preparation": {"settle_time": 200, "settled_kinetic_energy": 1e-30}}


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def round_trips(client, run, count):
    times = []
    for _ in range(count):
        t0 = time.perf_counter()
        client.status(run)
        times.append(time.perf_counter() - t0)
    return np.array(times) * 1e3  # ms


def describe(name, ms, idle_median=None):
    ratio = f"  x{np.median(ms) / idle_median:.2f} of idle" if idle_median else ""
    print(f"{name:<44} median {np.median(ms):7.2f} ms  p99 {np.percentile(ms, 99):7.2f} ms  "
          f"max {ms.max():7.2f} ms{ratio}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build-dir", default="build")
    ap.add_argument("--count", type=int, default=300, help="round trips per phase")
    args = ap.parse_args()
    port = free_port()
    commands, stream = f"tcp://127.0.0.1:{port}", f"tcp://127.0.0.1:{free_port()}"
    with tempfile.TemporaryDirectory() as runs:
        server = subprocess.Popen([str(pathlib.Path(args.build_dir) / "server" / "chuted"), "--commands", commands,
                                   "--stream", stream, "--run-dir", runs, "--threads", "1", "--max-runs", "2"],
                                  stderr=subprocess.DEVNULL)
        try:
            with Client(commands, stream=stream, timeout=10) as c:
                for _ in range(100):
                    try:
                        c.list()
                        break
                    except Unreachable:
                        time.sleep(0.1)
                idle_run = c.start({"pile_count": 200, "length_x": 6, "length_y": 6, "accuracy": "fast"},
                                   hold_at_start=True).run_id
                time.sleep(2.0)
                idle = round_trips(c, idle_run, args.count)
                describe("idle (one held run)", idle)
                c.stop(idle_run)
                flowing = c.start(FLOWING).run_id
                big = c.start(PREPARING).run_id
                time.sleep(5.0)
                loaded = round_trips(c, big, args.count)
                describe("preparing 60000 + streaming every 10 steps", loaded, np.median(idle))
                received = [0]
                sub = c.subscribe(flowing, timeout=5)
                reader = threading.Thread(target=lambda: received.__setitem__(0, sum(1 for _ in sub)), daemon=True)
                reader.start()
                read = round_trips(c, big, args.count)
                describe("... and a subscriber reading it all", read, np.median(idle))
                worst = max(np.percentile(loaded, 99), np.percentile(read, 99))
                print(f"target: Status within 100 ms under load: p99 {worst:.2f} ms -> "
                      f"{'met' if worst < 100 else 'NOT met'}")
                c.stop(flowing)
                c.stop(big)
                reader.join(timeout=15)
                print(f"(the subscriber read {received[0]} messages)")
                large = c.start(LARGE_FRAMES).run_id
                frames = [0]
                large_sub = c.subscribe(large, kinds=("profile",), timeout=5)
                large_reader = threading.Thread(
                    target=lambda: frames.__setitem__(0, sum(1 for _ in large_sub)), daemon=True)
                large_reader.start()
                time.sleep(3.0)
                heavy = round_trips(c, large, args.count)
                describe("streaming 19 MB frames to a subscriber", heavy, np.median(idle))
                c.stop(large)
                large_reader.join(timeout=30)
                print(f"target: Status within 100 ms with 19 MB frames: p99 {np.percentile(heavy, 99):.2f} ms -> "
                      f"{'met' if np.percentile(heavy, 99) < 100 else 'NOT met'} "
                      f"(the subscriber read {frames[0]} frames)")
        finally:
            server.terminate()
            server.wait(timeout=60)
    return 0


if __name__ == "__main__":
    sys.exit(main())
