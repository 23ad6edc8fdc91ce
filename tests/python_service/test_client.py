"""chute.client against a real chuted: start held, subscribe and record,
schedule a tilt, release, read the stream and the recording back.

Needs CHUTE_BUILD_DIR (the build tree: server/chuted, client/chutectl and
python/chute/v1) and the Python package on PYTHONPATH (ctest sets both)."""
import os
import pathlib
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import numpy as np

from chute.client import Client, Gap, Message, ServerError, Subscription, Unreachable
from chute.recording import open_recording
from chute.v1 import run_pb2, stream_pb2

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))  # tests/: loopback_ports
from loopback_ports import free_port_pair  # noqa: E402

BUILD = pathlib.Path(os.environ.get("CHUTE_BUILD_DIR", "build")).resolve()
SCENE = {"length_x": 6, "length_y": 6, "pile_count": 150, "tilt_deg": 22, "accuracy": "fast",
         "trace_interval": 20, "profile": {"every": 20, "window": 200}}
TILT_AT = 200  # step of the scheduled tilt


class ClientAgainstChutedTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        port = free_port_pair()
        cls.commands, cls.stream = f"tcp://127.0.0.1:{port}", f"tcp://127.0.0.1:{port + 1}"
        cls.log = open(pathlib.Path(cls.tmp.name) / "chuted.log", "w")
        cls.server = subprocess.Popen([str(BUILD / "server" / "chuted"), "--commands", cls.commands, "--stream",
                                       cls.stream, "--run-dir", cls.tmp.name, "--threads", "1"], stderr=cls.log)
        cls.client = Client(cls.commands, timeout=10)
        for _ in range(100):
            try:
                cls.client.list()
                break
            except Unreachable:
                time.sleep(0.1)

    @classmethod
    def tearDownClass(cls):
        cls.client.close()
        cls.server.terminate()
        cls.server.wait(timeout=30)
        cls.log.close()
        cls.tmp.cleanup()

    def test_start_tilt_subscribe_record_and_read_back(self):
        c = self.client
        info = c.start(SCENE, run_time=3.0, hold_at_start=True, label="python-test")
        run = info.run_id
        self.assertEqual(info.label, "python-test")
        received = []
        reader = threading.Thread(target=lambda: received.extend(c.subscribe(run, timeout=60)))
        reader.start()
        out = pathlib.Path(self.tmp.name) / "python.h5"
        recorder = subprocess.Popen([str(BUILD / "client" / "chutectl"), "--commands", self.commands, "--stream",
                                     self.stream, "--quiet", "record", run, "-o", str(out)])
        # The run is held at its first step until the subscriber and the recorder are in.
        deadline = time.time() + 60
        while not c.status(run).held:
            self.assertLess(time.time(), deadline, "the run never reached its hold")
            time.sleep(0.1)
        time.sleep(1.0)
        self.assertEqual(c.tilt(run, 26.0, at_step=TILT_AT), TILT_AT)
        c.hold(run)  # no limit: the run goes on to its run_time
        reader.join(timeout=120)
        self.assertFalse(reader.is_alive())
        self.assertEqual(recorder.wait(timeout=60), 0)

        self.assertFalse([m for m in received if isinstance(m, Gap)], "a gap in the stream")
        messages = [m for m in received if isinstance(m, Message)]
        traces = [m for m in messages if m.kind == "trace"]
        self.assertGreater(len(traces), 10)
        sequences = [m.header.sequence for m in traces]
        self.assertEqual(sequences, list(range(sequences[0], sequences[0] + len(sequences))))
        tilts = [m.body for m in messages if m.kind == "command" and m.body.command.HasField("set_tilt")]
        self.assertEqual([(t.step, t.command.set_tilt.tilt_deg) for t in tilts], [(TILT_AT, 26.0)])
        self.assertEqual(messages[-1].kind, "status")
        self.assertEqual(messages[-1].body.event, messages[-1].body.FINISHED)
        self.assertEqual(c.status(run).phase, run_pb2.RUN_PHASE_FINISHED)
        self.assertIn(run, [r.run_id for r in c.list()])

        rec = open_recording(out)
        self.assertEqual([(c_.applied_step, c_.request["set_tilt"]["tilt_deg"]) for c_ in rec.commands
                          if c_.kind == "set_tilt"], [(TILT_AT, 26.0)])
        self.assertEqual(rec.tilt_at(TILT_AT * rec.time_step - 1e-6), 22.0)
        self.assertEqual(rec.tilt_at(TILT_AT * rec.time_step + 1e-6), 26.0)
        # The traces carry the tilt the run applied: 22 up to the command's step, 26 after.
        t, applied = rec.applied_tilts()
        steps_of = np.asarray(rec.traces["step"])
        np.testing.assert_array_equal(applied, np.where(steps_of <= TILT_AT, 22.0, 26.0))
        steps = {int(m.header.step): m.body.kinetic_energy_per_particle for m in traces}
        common = [s for s in rec.traces["step"] if int(s) in steps]
        self.assertGreater(len(common), 10)
        for s, ke in zip(rec.traces["step"], rec.traces["kinetic_energy_per_particle"]):
            if int(s) in steps:
                self.assertEqual(ke, steps[int(s)])   # the same bits through both readers

    def test_a_late_subscriber_starts_from_the_latest_and_misses_nothing_after(self):
        c = self.client
        run = c.start(SCENE, run_time=5.0).run_id
        deadline = time.time() + 60
        while c.status(run).step < 400:   # under way, with messages of each kind sent
            self.assertLess(time.time(), deadline, "the run did not get going")
            time.sleep(0.1)
        received = list(c.subscribe(run, ("trace", "status"), timeout=60))
        self.assertFalse([m for m in received if isinstance(m, Gap)], "a gap in the stream")
        traces = [m for m in received if isinstance(m, Message) and m.kind == "trace"]
        self.assertGreater(traces[0].header.sequence, 1)   # it joined late: the first is the latest, not number 1
        sequences = [m.header.sequence for m in traces]
        self.assertEqual(sequences, list(range(sequences[0], sequences[0] + len(sequences))))
        self.assertEqual(received[-1].body.event, received[-1].body.FINISHED)
        with self.assertRaises(ServerError) as e:
            c.subscribe("no-such-run")
        self.assertEqual(e.exception.field, "status.run_id")

    def test_a_run_with_snapshots_says_where_its_series_is_and_meshio_opens_it(self):
        import meshio
        c = self.client
        scene = dict(SCENE, snapshot_interval=100)
        run = c.start(scene, run_time=1.0).run_id
        deadline = time.time() + 120
        while c.status(run).phase != run_pb2.RUN_PHASE_FINISHED:
            self.assertLess(time.time(), deadline, "the run did not finish")
            time.sleep(0.2)
        series = pathlib.Path(c.status(run).snapshot_series)
        self.assertEqual(series.name, "snapshots.xmf")
        self.assertEqual(series.parent.name, run)              # in the run's directory
        reader = meshio.xdmf.TimeSeriesReader(str(series))
        points, _ = reader.read_points_cells()
        times = [reader.read_data(k)[0] for k in range(reader.num_steps)]
        dt = c.status(run).scene.time_step
        np.testing.assert_allclose(times, np.arange(0, 401, 100) * dt)   # steps 0, 100, ..., 400
        self.assertGreater(points.shape[0], SCENE["pile_count"])        # the base's spheres too
        no_snapshots = c.start(SCENE, run_time=0.1)
        self.assertEqual(no_snapshots.snapshot_series, "")

    def test_a_request_too_large_to_read_is_refused_at_once_naming_the_limit(self):
        started = time.monotonic()
        with self.assertRaises(ServerError) as e:
            self.client.pause("r" * (1 << 20))
        self.assertEqual(e.exception.field, "request")
        self.assertIn("more than max-request-bytes", str(e.exception))
        self.assertLess(time.monotonic() - started, 5.0)

    def test_refusals_name_the_field_and_a_dead_endpoint_says_what_to_start(self):
        with self.assertRaises(ServerError) as e:
            self.client.start({"pile_count": -5})
        self.assertEqual(e.exception.field, "start_run.scene.pile_count")
        with self.assertRaises(ServerError) as e:
            self.client.tilt("no-such-run", 20.0)
        self.assertIn("no-such-run", str(e.exception))
        with self.assertRaisesRegex(ValueError, "pile_cont"):
            self.client.start({"pile_cont": 5})
        with self.assertRaisesRegex(ValueError, "unknown stream kinds"):
            self.client.subscribe("run-1", ("traces",))
        port = free_port_pair()
        with Client(f"tcp://127.0.0.1:{port}", timeout=0.3) as dead:
            with self.assertRaisesRegex(Unreachable, rf"127.0.0.1:{port} within 0.3 s.*chuted --commands"):
                dead.list()


class GapsTest(unittest.TestCase):
    def test_skipped_sequences_are_gaps_and_repeats_are_dropped(self):
        sub = Subscription.__new__(Subscription)  # no socket: only the bookkeeping
        sub._last, sub._done = {}, False

        def trace(seq, instance=7):
            m = stream_pb2.StreamMessage()
            m.header.sequence, m.header.server_instance = seq, instance
            m.trace.height = float(seq)
            return m.SerializeToString()

        seen = []
        for seq, instance in ((3, 7), (4, 7), (4, 7), (2, 7), (8, 7), (1, 9), (3, 9)):
            seen += sub._decode("trace", trace(seq, instance))
        described = [(type(x).__name__, x.first, x.last) if isinstance(x, Gap) else ("Message", x.header.sequence)
                     for x in seen]
        self.assertEqual(described, [("Message", 3), ("Message", 4), ("Gap", 5, 7), ("Message", 8),
                                     ("Message", 1), ("Gap", 2, 2), ("Message", 3)])
        self.assertFalse(sub._done)
        end = stream_pb2.StreamMessage()
        end.header.sequence, end.header.server_instance = 1, 9
        end.status.event = stream_pb2.RunStatus.STOPPED
        sub._decode("status", end.SerializeToString())
        self.assertTrue(sub._done)


if __name__ == "__main__":
    unittest.main()
