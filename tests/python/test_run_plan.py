"""campaigns/run.py's plan: which points run, forks with their sources."""
import pathlib
import sys
import tomllib
import unittest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "campaigns"))

import run  # noqa: E402

CAMPAIGN = tomllib.loads('''
[campaign]
name = "c"
[[point]]
name = "flow"
protocol = "run 1 tau\\nstop"
[[grid]]
name = "stop-{tilt_deg}"
from = "flow"
vary = { tilt_deg = [18, 20] }
protocol = "run 1 tau\\nstop"
[[point]]
name = "deeper"
from = "stop-18"
protocol = "run 1 tau\\nstop"
''')


class PlanTest(unittest.TestCase):
    def test_a_fork_keeps_its_source_name_and_scene(self):
        points = run.expand(CAMPAIGN)
        self.assertEqual(list(points), ["flow", "deeper", "stop-18", "stop-20"])
        self.assertEqual(points["stop-20"]["from"], "flow")
        self.assertEqual(points["stop-20"]["scene"], {"tilt_deg": 20})

    def test_a_fork_to_run_brings_its_sources_at_any_depth(self):
        points = run.expand(CAMPAIGN)
        plan = run.with_sources({"deeper": points["deeper"]}, points)
        self.assertEqual(sorted(plan), ["deeper", "flow", "stop-18"])
        self.assertEqual(run.with_sources({"flow": points["flow"]}, points), {"flow": points["flow"]})

    def test_a_fork_of_an_unknown_point_is_refused(self):
        points = run.expand(CAMPAIGN)
        points["deeper"] = dict(points["deeper"], **{"from": "nowhere"})
        with self.assertRaisesRegex(SystemExit, "'nowhere'"):
            run.with_sources({"deeper": points["deeper"]}, points)


if __name__ == "__main__":
    unittest.main()
