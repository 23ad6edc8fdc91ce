"""campaigns/run.py's plan: which points run, forks with their sources, and
the campaign file it writes for them. The points come from chutectl's own
reading of the campaign file (`chutectl campaign plan --json`, tested with
chutectl, and end to end by tests/campaign_driver.sh); here they are given
in the shape run.planned_points returns."""
import json
import lzma
import pathlib
import sys
import tempfile
import tomllib
import unittest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "campaigns"))

import run  # noqa: E402

POINTS = {
    "flow": {"scene": {"preset": "standard", "pile_count": "800"}, "protocol": "run 1 tau\nstop\n"},
    "stop-18": {"scene": {"tilt_deg": 18}, "protocol": "run 1 tau\nstop\n", "from": "flow"},
    "stop-20": {"scene": {"tilt_deg": 20}, "protocol": "run 1 tau\nstop\n", "from": "flow", "from_step": 400},
    "deeper": {"scene": {}, "protocol": "run 1 tau\nstop\n", "from": "stop-18", "run_time": 2.5},
}


FAKE_CHUTECTL = """#!/bin/sh
# A stand-in for chutectl: `list` prints the runs below, `stop RUN` is logged.
for a in "$@"; do last=$a; done
case " $* " in
  *" list "*) cat "$(dirname "$0")/runs.jsonl" ;;
  *" stop "*) echo "$last" >> "$(dirname "$0")/stopped" ;;
esac
"""


class OrphanTest(unittest.TestCase):
    def test_live_runs_of_points_no_longer_planned_are_stopped(self):
        runs = [{"run_id": "run-1", "label": "c/done", "phase": "RUN_PHASE_RUNNING"},      # summarised: an orphan
                {"run_id": "run-2", "label": "c/todo", "phase": "RUN_PHASE_QUEUED"},       # planned: kept
                {"run_id": "run-3", "label": "c/old", "phase": "RUN_PHASE_STOPPED"},       # ended already
                {"run_id": "run-4", "label": "other/done", "phase": "RUN_PHASE_PAUSED"},   # another campaign's
                {"run_id": "run-5", "phase": "RUN_PHASE_RUNNING"}]                         # no label
        with tempfile.TemporaryDirectory() as d:
            client = pathlib.Path(d) / "client"
            client.mkdir()
            (client / "chutectl").write_text(FAKE_CHUTECTL)
            (client / "chutectl").chmod(0o755)
            (client / "runs.jsonl").write_text("".join(json.dumps(r) + "\n" for r in runs))
            self.assertEqual(run.stop_orphans(pathlib.Path(d), 5999, "c", {"todo": {}}), ["done"])
            self.assertEqual((client / "stopped").read_text(), "run-1\n")


class ResumePortTest(unittest.TestCase):
    def test_points_running_on_another_port_are_named(self):
        state = {"points": [
            {"name": "a", "status": "RUNNING", "commands": "tcp://127.0.0.1:5691"},   # elsewhere: named
            {"name": "b", "status": "RUNNING", "commands": "tcp://127.0.0.1:5711"},   # this server
            {"name": "c", "status": "DONE", "commands": "tcp://127.0.0.1:5691"},      # ended
            {"name": "d", "status": "RUNNING", "commands": "tcp://127.0.0.1:5691"},   # not planned
            {"name": "e", "status": "PENDING"}]}                                       # not yet assigned
        with tempfile.TemporaryDirectory() as d:
            path = pathlib.Path(d) / "campaign-state.json"
            self.assertEqual(run.running_elsewhere(path, "tcp://127.0.0.1:5711", {"a": {}}), {})  # no state yet
            path.write_text(json.dumps(state))
            self.assertEqual(run.running_elsewhere(path, "tcp://127.0.0.1:5711", {"a": {}, "b": {}, "c": {}, "e": {}}),
                             {"a": "tcp://127.0.0.1:5691"})


    def test_a_point_failed_for_an_unreachable_server_is_not_a_run_that_failed(self):
        self.assertTrue(run.server_unreachable(
            "line 1: no reply from the server at tcp://127.0.0.1:5691 within 10 s (--timeout); is chuted running? "
            "start it with: chuted --commands tcp://127.0.0.1:5691"))
        self.assertFalse(run.server_unreachable("the run failed: overlap 0.2 of the diameter exceeds max_overlap_fraction"))


class PlanTest(unittest.TestCase):
    def test_a_fork_to_run_brings_its_sources_at_any_depth_in_the_campaigns_order(self):
        plan = run.with_sources({"deeper": POINTS["deeper"]}, POINTS)
        self.assertEqual(list(plan), ["flow", "stop-18", "deeper"])
        self.assertEqual(run.with_sources({"flow": POINTS["flow"]}, POINTS), {"flow": POINTS["flow"]})

    def test_a_fork_of_an_unknown_point_is_refused(self):
        points = dict(POINTS, deeper=dict(POINTS["deeper"], **{"from": "nowhere"}))
        with self.assertRaisesRegex(SystemExit, "'nowhere'"):
            run.with_sources({"deeper": points["deeper"]}, points)

    def test_the_plan_file_holds_each_point_whole(self):
        with tempfile.TemporaryDirectory() as d:
            path = pathlib.Path(d) / "plan.toml"
            run.write_plan(path, "c", pathlib.Path(d) / "out", POINTS)
            written = tomllib.loads(path.read_text())
        self.assertEqual(written["campaign"], {"name": "c", "output": str(pathlib.Path(d) / "out")})
        self.assertNotIn("defaults", written)
        back = {p.pop("name"): p for p in written["point"]}
        self.assertEqual(list(back), list(POINTS))
        for name, recipe in POINTS.items():
            self.assertEqual(back[name]["scene"], recipe["scene"])
            self.assertEqual(back[name]["protocol"], recipe["protocol"])
            self.assertEqual({k: back[name][k] for k in ("from", "from_step", "run_time") if k in back[name]},
                             {k: recipe[k] for k in ("from", "from_step", "run_time") if k in recipe})


class StatesTest(unittest.TestCase):
    """A point that starts from a committed state (from_state): the .xz is
    unpacked beside it, checked against the sha256 its README records."""

    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.states = pathlib.Path(self.dir.name) / "states"
        (self.states / "c").mkdir(parents=True)
        self.data = b"a checkpoint's bytes" * 1000
        (self.states / "c" / "flow.h5.xz").write_bytes(lzma.compress(self.data))
        digest = run.hashlib.sha256(self.data).hexdigest()
        (self.states / "README.md").write_text(f"sha256 of c/flow.h5 (uncompressed): {digest}\n")
        self.point = {"stop": {"protocol": "stop\n", "from_state": str(self.states / "c" / "flow.h5")}}

    def tearDown(self):
        self.dir.cleanup()

    def test_a_committed_state_is_unpacked_and_a_damaged_copy_replaced(self):
        run.unpack_states(self.point, self.states)
        self.assertEqual((self.states / "c" / "flow.h5").read_bytes(), self.data)
        (self.states / "c" / "flow.h5").write_bytes(b"damaged")
        run.unpack_states(self.point, self.states)
        self.assertEqual((self.states / "c" / "flow.h5").read_bytes(), self.data)
        self.assertTrue((self.states / "c" / "flow.h5.xz").exists())

    def test_a_state_whose_bits_are_not_the_recorded_ones_is_refused(self):
        (self.states / "README.md").write_text("sha256 of c/flow.h5 (uncompressed): " + "0" * 64 + "\n")
        with self.assertRaisesRegex(SystemExit, "records 0000"):
            run.unpack_states(self.point, self.states)
        (self.states / "README.md").write_text("no sums\n")
        with self.assertRaisesRegex(SystemExit, "no sha256 of c/flow.h5"):
            run.unpack_states(self.point, self.states)

    def test_a_missing_state_is_refused_by_name(self):
        missing = {"stop": {"protocol": "stop\n", "from_state": str(self.states / "c" / "gone.h5")}}
        with self.assertRaisesRegex(SystemExit, "point stop: from_state .*gone.h5: no such file"):
            run.unpack_states(missing, self.states)


if __name__ == "__main__":
    unittest.main()
