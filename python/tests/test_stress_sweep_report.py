"""campaigns/stress_sweep_report.py (Fig. 16 swept slowly) on a synthetic
sweep whose start, stop and stress ratios are known by construction."""
import pathlib
import sys
import tempfile
import unittest
from types import SimpleNamespace

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "campaigns"))
import stress_sweep_report as sw  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from report_sections import section_of  # noqa: E402


def tilt_at(t):
    """Made: 30 deg until 20 tau, 0 deg until 100 tau; then 15 deg until 105, up at 0.02 deg per tau to 25,
    back down to 15."""
    return np.where(t < 20.0, 30.0, np.where(t < 100.0, 0.0, np.where(t < 105.0, 15.0, np.where(
        t < 605.0, 15.0 + 0.02 * (t - 105.0), np.maximum(15.0, 25.0 - 0.02 * (t - 605.0))))))


def sweep_summary(onset=22.0, stop=19.0, static_up=-0.01, static_down=0.005):
    t = np.arange(0.0, 1110.0, 0.5)
    tilt = tilt_at(t)
    up, down = t <= 605.0, t > 605.0
    flowing = (up & (tilt >= onset)) | (down & (tilt > stop))
    ke = np.where(flowing, 0.5, 1e-6)
    v = np.where(flowing, 1.0, 0.0)
    ends = np.arange(2.0, 1110.0, 2.0)
    frame_tilt = tilt_at(ends - 1.0)
    f_up, f_down = ends <= 605.0, ends > 605.0
    f_flowing = (f_up & (frame_tilt >= onset)) | (f_down & (frame_tilt > stop))
    offset = np.where(f_flowing, 0.0, np.where(f_up, static_up, static_down))
    normal = np.full(ends.size, 5.0)
    shear = normal * (np.tan(np.radians(frame_tilt)) + offset)
    return {"point": "sweep-n2000", "settings": {"pile_count": 2000, "seed": 1}, "rest_kinetic_energy": 1e-4,
            "height": 9.5, "trace": {"block": 0.5, "start_time": t.tolist(), "tilt_deg": tilt.tolist(),
                                     "kinetic_energy_per_particle": ke.tolist(), "mean_velocity_x": v.tolist()},
            "bulk_stress": {"end_time": ends.tolist(), "shear": shear.tolist(), "normal": normal.tolist(),
                            "min_tilt_deg": (frame_tilt - 0.02).tolist(), "max_tilt_deg": (frame_tilt + 0.02).tolist()}}


class StressSweepTest(unittest.TestCase):
    def report(self, summaries):
        (section, _), figures = section_of(sw, summaries)
        self.figure = "stress_sweep.png" in figures
        return section

    def test_start_stop_and_each_branchs_departure_from_tan_theta(self):
        w = sw.Sweep(sweep_summary())
        self.assertEqual((w.low, w.top), (15.0, 25.0))
        self.assertAlmostEqual(w.start_time, 105.0)  # the last sample at 15 deg
        self.assertAlmostEqual(w.onset, 22.0, delta=0.011)  # 0.5-tau samples: 0.01 deg apart
        self.assertAlmostEqual(w.stop, 19.0, delta=0.011)
        for (up, moving), offset in (((True, False), -0.01), ((True, True), 0.0), ((False, True), 0.0),
                                     ((False, False), 0.005)):
            d = sw.departure(w, w.branch(up, moving))
            self.assertAlmostEqual(d[0], offset, delta=1e-3, msg=(up, moving))
        section = self.report([sweep_summary()])
        self.assertTrue(self.figure)
        text = section["values"]["findings"]
        self.assertIn("flow starts at 22.00 deg on the way up and stops at 19.00 deg on the way down, 3.00 deg "
                      "lower", text)
        self.assertIn("static on the way up -0.0100", text)
        self.assertRegex(text, r"flowing on the way up [+-]0\.0000 \(tan theta within the frames' scatter\)")

    def test_the_stop_beside_the_flow_lines_theta_r(self):
        flat = SimpleNamespace(theta_1=19.5, theta_2=19.5 + 1e-9, length=7.0)  # theta_r = 19.5 deg at every height
        text = sw.findings([sw.Sweep(sweep_summary())], flat)
        self.assertIn("(our flow line's theta_r at h = 9.5 d: 19.50 deg, -0.50 deg)", text)
        ramped = {(2000, 1): {"theta_m": {"0.001": 22.4}, "ramp": {"rate_deg_per_tau": 0.05}}}
        text = sw.findings([sw.Sweep(sweep_summary())], None, ramped)
        self.assertIn("flow starts at 22.00 deg on the way up (the same pour ramped at 0.05 deg per tau, "
                      "onset_flowed.toml: 22.40 deg) and stops", text)

    def test_a_pile_that_never_starts_or_never_stops(self):
        self.assertIn("did not start to flow", sw.findings([sw.Sweep(sweep_summary(onset=40.0))]))
        text = sw.findings([sw.Sweep(sweep_summary(stop=10.0))])
        self.assertIn("still flows at 15 deg at the end of the way down", text)

    def test_nothing_run(self):
        with tempfile.TemporaryDirectory() as tmp:
            self.assertEqual(sw.report(pathlib.Path(tmp), pathlib.Path(tmp))[0]["template"], "stress_sweep_not_run")


if __name__ == "__main__":
    unittest.main()
