"""campaigns/run.py's plan: which points run, forks with their sources, and
the campaign file it writes for them. The points come from chutectl's own
reading of the campaign file (`chutectl campaign plan --json`, tested with
chutectl, and end to end by tests/campaign_driver.sh); here they are given
in the shape run.planned_points returns."""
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


if __name__ == "__main__":
    unittest.main()
