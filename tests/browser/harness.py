"""A real chuted on free loopback ports with a temporary run directory, a
short small run on it, and chute-web in front of it, for the browser tests.

Needs CHUTE_BUILD_DIR (the build tree: server/chuted, python/chute/v1 and
the page's bundle in python/chute/web/static) and the Python package on
PYTHONPATH (ctest sets both)."""
import os
import re
import subprocess
import sys
import time
from pathlib import Path

from chute.client import Client, Unreachable

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # tests/: loopback_ports
from loopback_ports import free_port, free_port_pair  # noqa: E402,F401  (test_dashboard takes free_port from here)

BUILD = Path(os.environ.get("CHUTE_BUILD_DIR", "build")).resolve()
STATIC = BUILD / "python" / "chute" / "web" / "static"
# 150 particles at the fast preset: some 100 tau a second on one core, a
# profile frame every 2000 steps (5 tau, some 20 a second), a trace sample
# every 100. Long enough for every test; stopped at the end.
SCENE = {"length_x": 6, "length_y": 6, "pile_count": 150, "tilt_deg": 22, "accuracy": "fast",
         "trace_interval": 100, "profile": {"every": 20, "window": 2000}}
RUN_TIME = 1e6


class Chuted:
    def __init__(self, run_dir, port=None):
        self.run_dir, self.port = Path(run_dir), port or free_port_pair()
        self.commands, self.stream = f"tcp://127.0.0.1:{self.port}", f"tcp://127.0.0.1:{self.port + 1}"
        self.start()

    def start(self):
        self.log = open(self.run_dir / "chuted.log", "a")
        self.process = subprocess.Popen([str(BUILD / "server" / "chuted"), "--commands", self.commands, "--stream",
                                         self.stream, "--run-dir", str(self.run_dir), "--threads", "1"],
                                        stderr=self.log)
        with Client(self.commands, timeout=2) as c:
            for _ in range(100):
                try:
                    c.list()
                    return
                except Unreachable:
                    time.sleep(0.1)
        raise RuntimeError(f"chuted did not answer (see {self.log.name})")

    def stop(self):
        self.process.terminate()  # checkpoints its runs: a restart resumes them
        self.process.wait(timeout=60)
        self.log.close()


class Gateway:
    """chute-web as a person starts it; `url` is the URL it prints."""

    def __init__(self, chuted, log_path, port=0, token_file=None):
        self.log_path = log_path
        args = [sys.executable, "-m", "chute.web", "--commands", chuted.commands, "--port", str(port)]
        if token_file:
            args += ["--token-file", str(token_file)]
        self.log = open(log_path, "a")
        self.process = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=self.log, text=True)
        first, second = self.process.stdout.readline(), self.process.stdout.readline()
        found = re.search(r"(http://[^\s]+)/\?token=(\w+)", first + second)
        if not found:
            self.stop()
            raise RuntimeError(f"chute-web printed no URL: {first + second!r} (see {log_path})")
        self.base, self.token = found.group(1), found.group(2)
        self.url = f"{self.base}/?token={self.token}"

    def stop(self):
        self.process.terminate()
        self.process.wait(timeout=30)
        self.process.stdout.close()
        self.log.close()
