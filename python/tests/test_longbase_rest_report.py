"""campaigns/longbase_rest_report.py: the long base from rest to rest. Its
verdict on the flow after the tilt follows the trace (steady when the
approach is over and flat, not reached when the run ends inside it), and the
rest before the tilt is set against the breathing pile's."""
import json
import pathlib
import sys
import tempfile
import unittest

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "campaigns"))

import longbase_rest_report as lr  # noqa: E402


def transient(point, relaxation, run_after_tilt, rest_ke, swing, seed=1, noise=0.2):
    """A transient summary: 10 tau at 0 deg with kinetic energy `rest_ke` and a
    height swing, then a mean v_x approaching 10 with time constant `relaxation`."""
    rng = np.random.default_rng(seed)
    change = 10.0
    t = np.arange(0.1, change + run_after_tilt + 1e-9, 0.1)
    after = t >= change
    v = np.where(after, 10.0 * (1.0 - np.exp(-(t - change) / relaxation)), 0.0)
    v = v + np.where(after, rng.normal(0.0, noise, t.size), 0.0)
    ke = np.where(after, 0.5 * v ** 2, rest_ke * (1.0 + 0.5 * np.sin(2 * np.pi * t / 2.0)))
    height = 50.0 + np.where(after, 0.0, 0.5 * swing * np.sin(2 * np.pi * t / 2.0))
    z = [0.25, 0.75, 1.25, 1.75]
    frame = [0.6, 0.6, 0.6, 0.6]
    return {"point": point, "change_time": change, "tilt_before": 0.0, "tilt_after": 24.0,
            "settings": {"base": "SLAB", "length_x": 200.0, "length_y": 10.0, "pile_count": 114592,
                         "accuracy": "fast", "time_step": 0.0025, "seed": 1},
            "samples_per_frame": 12, "wall_time": {"seconds": 600.0 * run_after_tilt / 100.0, "tau": run_after_tilt},
            "traces": {"time": t.tolist(), "kinetic_energy_per_particle": ke.tolist(),
                       "mean_velocity_x": v.tolist(), "height": height.tolist(),
                       "max_overlap_ratio": [0.01] * t.size},
            "profiles": {"z": z, "start_time": [9.0, 10.0], "end_time": [10.0, 11.0], "frames": [1, 1],
                         **{k: [frame, frame] for k in ("volume_fraction", "velocity_x", "temperature",
                                                         "temperature_x", "stress_ratio")}}}


class LongbaseRestTest(unittest.TestCase):
    def section(self, rest_run, breathing_run=None):
        with tempfile.TemporaryDirectory() as tmp:
            root = pathlib.Path(tmp)
            (root / "longbase_rest").mkdir()
            if rest_run is not None:
                (root / "longbase_rest" / "initiation-24.json").write_text(json.dumps(rest_run))
            if breathing_run is not None:
                (root / "longbase").mkdir()
                (root / "longbase" / "initiation-24.json").write_text(json.dumps(breathing_run))
            return lr.report(root)[0]

    def test_a_flow_whose_approach_is_over_and_flat_is_steady(self):
        # A fast approach: the test flags the tail of a slower one (5 % of its
        # distance left at three relaxation times) as a trend at these errors.
        sec = self.section(transient("initiation-24", relaxation=0.5, run_after_tilt=400.0, rest_ke=1e-6, swing=0.0))
        self.assertEqual(sec["template"], "longbase_rest")
        self.assertEqual(sec["values"]["verdict"], "steady")
        self.assertIn("T = 0", sec["values"]["stationarity"])

    def test_a_run_that_ends_inside_the_approach_has_not_reached_a_steady_flow(self):
        sec = self.section(transient("initiation-24", relaxation=300.0, run_after_tilt=400.0, rest_ke=1e-6, swing=0.0))
        self.assertEqual(sec["values"]["verdict"], "not reached")
        self.assertIn("the run reached 400 tau", sec["values"]["stationarity"])

    def test_the_rest_is_set_against_the_breathing_pile(self):
        rest = transient("initiation-24", relaxation=20.0, run_after_tilt=100.0, rest_ke=1e-6, swing=0.0)
        breathing = transient("initiation-24", relaxation=20.0, run_after_tilt=100.0, rest_ke=1e-2, swing=0.3)
        values = self.section(rest, breathing)["values"]
        self.assertIn("is at rest by the service's criterion", values["rest"])
        self.assertIn("takes the average down 10000 times", values["against_breathing"])
        values = self.section(breathing)["values"]
        self.assertIn("is not at rest", values["rest"])
        self.assertEqual(values["against_breathing"], "")

    def test_without_a_summary_the_section_says_how_to_make_one(self):
        self.assertEqual(self.section(None)["template"], "longbase_rest_not_run")


if __name__ == "__main__":
    unittest.main()
