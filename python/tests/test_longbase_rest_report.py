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


def layered(point, t, v, blocks, change):
    """A transient summary of a 50 d pile whose v_x grows linearly with height
    to its surface value, that value following v(t) (mean v_x = v / 2)."""
    z = np.arange(0.25, 50.0, 0.5)
    ends = np.arange(change + 5.0, change + blocks * 5.0 + 1e-9, 5.0)
    surface = np.interp(ends - 2.5, t, 2.0 * v)
    rows = [(s * z / 50.0).tolist() for s in surface]
    filled = [[0.6] * z.size] * ends.size
    return {"point": point, "change_time": change, "tilt_before": None, "tilt_after": 18.0,
            "rest_kinetic_energy": 1e-4,
            "settings": {"base": "SLAB", "length_x": 200.0, "length_y": 10.0, "pile_count": 114592,
                         "accuracy": "fast", "time_step": 0.0025, "seed": 1},
            "samples_per_frame": 12, "wall_time": None,
            "traces": {"time": t.tolist(), "kinetic_energy_per_particle": (0.5 * v ** 2).tolist(),
                       "mean_velocity_x": v.tolist(), "height": [50.0] * t.size,
                       "max_overlap_ratio": [0.01] * t.size},
            "profiles": {"z": z.tolist(), "start_time": (ends - 5.0).tolist(), "end_time": ends.tolist(),
                         "frames": [5] * ends.size, "velocity_x": rows, "volume_fraction": filled,
                         "temperature": filled, "temperature_x": filled, "stress_ratio": filled}}


class LongbaseRestTest(unittest.TestCase):
    def section(self, rest_run, breathing_run=None, later=()):
        with tempfile.TemporaryDirectory() as tmp:
            root = pathlib.Path(tmp)
            (root / "longbase_rest").mkdir()
            if rest_run is not None:
                (root / "longbase_rest" / "initiation-24.json").write_text(json.dumps(rest_run))
            for s in later:
                (root / "longbase_rest" / f"{s['point']}.json").write_text(json.dumps(s))
            if breathing_run is not None:
                (root / "longbase").mkdir()
                (root / "longbase" / "initiation-24.json").write_text(json.dumps(breathing_run))
            section = lr.report(root, root)[0]
            self.figures = sorted(p.name for p in root.glob("*.png"))
            return section

    def test_a_cessation_that_comes_to_rest_says_when_and_draws_its_profiles(self):
        init = transient("initiation-24", relaxation=20.0, run_after_tilt=100.0, rest_ke=1e-6, swing=0.0)
        t = np.arange(110.0, 1110.0 + 1e-9, 0.5)
        flow = layered("flow-24", t, np.full(t.size, 10.0), blocks=200, change=110.0)
        t = np.arange(1110.0, 1410.0 + 1e-9, 0.5)
        stopping = layered("cessation-18", t, np.maximum(0.0, 10.0 * (1.0 - (t - 1110.0) / 200.0)), blocks=60,
                           change=1110.0)
        values = self.section(init, later=(flow, stopping))["values"]
        text = values["cessations"]
        # Stopped at 200 tau; at rest at the end of the first still window: the 20 tau
        # before it hold the ramp's last s tau, mean 0.05 s^2 / 40 < 1e-3 from s = 0.89 on.
        self.assertIn("| cessation-18 | 18 | 219.0 |", text)
        self.assertIn("comes to rest", text)
        self.assertIn("cessation-18 ran 300 tau after the change", text)
        self.assertIn("at rest by both criteria", text)
        self.assertIn("sqrt(g d) on average (below the still speed, 0.001)", text)
        # Nothing flows, but the kinetic energy stays above the rest level: a ringing pile.
        breathing = dict(stopping, traces=dict(stopping["traces"], kinetic_energy_per_particle=[3e-3] * t.size))
        text = self.section(init, later=(flow, breathing))["values"]["cessations"]
        self.assertIn("still, so at rest, while the kinetic energy stays above the rest level", text)
        # Creeping at 2e-3 with a kinetic energy below the rest level.
        creeping = dict(stopping, traces=dict(stopping["traces"], mean_velocity_x=[2e-3] * t.size,
                                              kinetic_energy_per_particle=[2e-6] * t.size))
        text = self.section(init, later=(flow, creeping))["values"]["cessations"]
        self.assertIn("at rest by its kinetic energy", text)
        self.assertIn("+2.0e-03 sqrt(g d) on average (not below the still speed, 0.001)", text)
        self.assertIn("Not run yet: cessation-20, cessation-22.", values["not_run"])
        self.assertEqual(self.figures, ["longbase_rest_cessation.png", "longbase_rest_cessation_traces.png"])

    def test_no_cessation_no_subsection(self):
        init = transient("initiation-24", relaxation=20.0, run_after_tilt=100.0, rest_ke=1e-6, swing=0.0)
        self.assertEqual(self.section(init)["values"]["cessations"], "")
        self.assertEqual(self.figures, [])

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

    def test_what_running_on_would_cost_follows_the_run_s_speed(self):
        from types import SimpleNamespace as NS
        result = NS(verdict="not_reached", approach=NS(x_inf=21.0), settled_time=3000.0)
        # 1900 tau to the settling, a window of half the settling time after it: 3400 tau at 10 s per tau.
        text = lr.run_on_text(result, 1100.0, 20.0, 10.0)
        self.assertIn("about 3400 tau more, would take about 9.4 h", text)
        self.assertIn("about 5.0 % faster", text)  # (21 - 20) / 20
        slowing = NS(verdict="not_reached", approach=NS(x_inf=19.0), settled_time=3000.0)
        self.assertIn("about 5.0 % slower", lr.run_on_text(slowing, 1100.0, 20.0, 10.0))
        self.assertEqual(lr.run_on_text(NS(verdict="steady", approach=NS(x_inf=21.0), settled_time=3000.0),
                                        1100.0, 20.0, 10.0), "")
        self.assertEqual(lr.run_on_text(result, 1100.0, 20.0, None), "", "no measured speed, no estimate")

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
