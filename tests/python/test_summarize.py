"""campaigns/summarize.py on synthetic recordings written as the service
writes them (HDF5: /scene JSON, /traces, /profiles, /commands)."""
import json
import pathlib
import sys
import tempfile
import unittest

import h5py
import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "campaigns"))

import summarize  # noqa: E402

DT = 2.5e-3


def write_recording(path, scene, t, ke, commands, profiles=None):
    with h5py.File(path, "w") as f:
        f["scene"] = json.dumps(scene)
        tr = f.create_group("traces")
        tr["time"] = t
        tr["kinetic_energy_per_particle"] = ke
        tr["height"] = np.full_like(t, 10.0)
        tr["mean_velocity_x"] = np.where(ke > 1e-4, 0.5, 0.0)
        c = f.create_group("commands")
        c["applied_step"] = np.array([round(at / DT) for at, _ in commands], dtype=np.int64)
        c["request"] = np.array([json.dumps(r).encode() for _, r in commands])
        if profiles:
            p = f.create_group("profiles")
            for k, v in profiles.items():
                p[k] = v


class OnsetSummaryTest(unittest.TestCase):
    def test_theta_m_is_where_bulk_motion_lasts(self):
        """Tilted to 15 deg at 5 tau, ramped at 0.05 deg / tau from 10 tau: a
        rattle (1e-3 for 1 tau) at 20 deg, bulk flow from 25 deg on."""
        t = np.arange(0.1, 400.0 + 1e-9, 0.1)
        tilt = np.where(t < 10.0, 15.0, np.minimum(15.0 + 0.05 * (t - 10.0), 34.0))
        ke = np.full_like(t, 1e-6)
        ke[(t >= 5.0) & (t < 11.0)] = 5e-3   # settling after the step to 15 deg, into the ramp's first tau
        ke[(tilt >= 20.0) & (tilt < 20.05)] = 2e-3
        ke[tilt >= 25.0] = 0.5
        scene = {"time_step": DT, "tilt_deg": 0.0, "pile_count": "1000", "seed": "1", "accuracy": "fast"}
        commands = [(5.0, {"set_tilt": {"tilt_deg": 15.0}}),
                    (10.0, {"set_tilt": {"tilt_deg": 34.0, "ramp_rate_deg_per_tau": 0.05}})]
        with tempfile.TemporaryDirectory() as tmp:
            path = pathlib.Path(tmp) / "onset.h5"
            write_recording(path, scene, t, ke, commands)
            s = summarize.onset_summary("n1000", str(path))
        self.assertAlmostEqual(s["ramp"]["start_tilt"], 15.0)
        self.assertAlmostEqual(s["ramp"]["rate_deg_per_tau"], 0.05)
        self.assertAlmostEqual(s["settled_on_ramp_tilt"], 15.05, delta=0.01)
        self.assertAlmostEqual(s["first_motion_tilt"], 20.0, delta=0.01)   # the rattle moves first
        self.assertAlmostEqual(s["theta_m"]["0.001"], 25.0, delta=0.01)    # but flow starts at 25
        self.assertAlmostEqual(s["theta_m"]["0.01"], 25.0, delta=0.01)
        self.assertEqual(s["static_height"], 10.0)
        self.assertEqual(s["settings"]["pile_count"], 1000)

    def test_a_run_without_a_ramp_is_refused(self):
        t = np.arange(0.1, 50.0, 0.1)
        with tempfile.TemporaryDirectory() as tmp:
            path = pathlib.Path(tmp) / "flat.h5"
            write_recording(path, {"time_step": DT, "tilt_deg": 20.0}, t, np.full_like(t, 1e-6),
                            [(5.0, {"set_tilt": {"tilt_deg": 22.0}})])
            with self.assertRaisesRegex(ValueError, "no tilt ramp"):
                summarize.onset_summary("p", str(path))


class SteadySummaryFileTest(unittest.TestCase):
    def recording(self, tmp, change_at):
        t = np.arange(0.1, 300.0 + 1e-9, 0.1)
        ke = np.where(t < change_at, 3.0, 0.2)
        commands = [(change_at, {"set_tilt": {"tilt_deg": 22.0}}), (300.0, {"stop": {}})]
        path = pathlib.Path(tmp) / "steady.h5"
        write_recording(path, {"time_step": DT, "tilt_deg": 30.0}, t, ke, commands)
        return str(path)

    def test_the_tilt_is_the_windows_and_the_energy_when_lowered_is_kept(self):
        with tempfile.TemporaryDirectory() as tmp:
            s = summarize.steady_point_summary("p", self.recording(tmp, 10.0))
        self.assertEqual(s["tilt_deg"], 22.0)
        self.assertEqual(s["start_tilt_deg"], 30.0)
        self.assertEqual(s["kinetic_energy_when_lowered"], 3.0)
        self.assertEqual(s["state"], "steady")

    def test_a_tilt_change_inside_the_window_is_refused(self):
        with tempfile.TemporaryDirectory() as tmp:
            with self.assertRaisesRegex(ValueError, "inside the averaging window"):
                summarize.steady_point_summary("p", self.recording(tmp, 150.0))


if __name__ == "__main__":
    unittest.main()
