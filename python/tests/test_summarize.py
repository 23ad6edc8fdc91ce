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


def write_recording(path, scene, t, ke, commands, profiles=None, height=None):
    with h5py.File(path, "w") as f:
        f["scene"] = json.dumps(scene)
        tr = f.create_group("traces")
        tr["time"] = t
        tr["kinetic_energy_per_particle"] = ke
        tr["height"] = np.full_like(t, 10.0) if height is None else height
        tr["mean_velocity_x"] = np.where(ke > 1e-4, 0.5, 0.0)
        tr["max_overlap_ratio"] = np.full_like(t, 0.01)
        tr["mobile_count"] = np.full(t.shape, 400, dtype=np.uint64)
        tr["contact_count"] = np.full(t.shape, 600, dtype=np.uint64)
        c = f.create_group("commands")
        c["applied_step"] = np.array([round(at / DT) for at, _ in commands], dtype=np.int64)
        c["request"] = np.array([json.dumps(r).encode() for _, r in commands])
        # Two wall seconds per tau of simulated time.
        c["wall_time_unix_ns"] = np.array([1_700_000_000_000_000_000 + int(2e9 * at) for at, _ in commands],
                                          dtype=np.int64)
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

    def test_a_flowed_pile_takes_the_last_ramp_and_the_rest_before_it(self):
        """onset_flowed.toml: flowing at 30 deg (dilated, h = 12), ramped down
        to 0 at 0.5 deg / tau, at rest (h = 10) at 15 deg, then ramped up from
        130 tau: the ramp is the last one, the static height the rest's."""
        t = np.arange(0.1, 500.0 + 1e-9, 0.1)
        tilt = np.where(t < 130.0, 15.0, np.minimum(15.0 + 0.05 * (t - 130.0), 34.0))
        ke = np.where(t < 80.0, 0.3, 1e-6)
        ke[tilt >= 26.0] = 0.5
        height = np.where(t < 80.0, 12.0, 10.0)
        scene = {"time_step": DT, "tilt_deg": 0.0, "pile_count": "1000", "seed": "1", "accuracy": "fast"}
        commands = [(5.0, {"set_tilt": {"tilt_deg": 30.0}}),
                    (15.0, {"set_tilt": {"tilt_deg": 0.0, "ramp_rate_deg_per_tau": 0.5}}),
                    (125.0, {"set_tilt": {"tilt_deg": 15.0}}),
                    (130.0, {"set_tilt": {"tilt_deg": 34.0, "ramp_rate_deg_per_tau": 0.05}})]
        with tempfile.TemporaryDirectory() as tmp:
            path = pathlib.Path(tmp) / "flowed.h5"
            write_recording(path, scene, t, ke, commands, height=height)
            s = summarize.onset_summary("flowed-n1000", str(path))
        self.assertAlmostEqual(s["ramp"]["start_time"], 130.0)
        self.assertAlmostEqual(s["ramp"]["rate_deg_per_tau"], 0.05)
        self.assertEqual(s["static_height"], 10.0)
        self.assertAlmostEqual(s["theta_m"]["0.001"], 26.0, delta=0.01)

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


def profile_frames(t_end, frame, bins=20, value=None):
    """Frames of `frame` tau up to t_end as the service writes them (start and
    end are the first and last samples' times), with stresses of a pile at
    24 deg below z = 8 d; velocity_x of frame k is `value(k)` (else k)."""
    starts = np.arange(0.0, t_end - 1e-9, frame)
    z = np.arange(bins) * 0.5 + 0.25
    depth = np.clip(8.0 - z, 0.0, None)
    n = starts.size
    vx = np.array([np.full(bins, (value or float)(k)) for k in range(n)])
    tile = lambda row: np.tile(row, (n, 1))  # noqa: E731
    return {"start_time": starts + 0.01, "end_time": starts + frame, "z": tile(z), "samples": np.full(n, 25),
            "volume_fraction": tile(np.where(z < 8.0, 0.58, 0.0)), "velocity_x": vx,
            "temperature": np.zeros((n, bins)), "temperature_x": np.zeros((n, bins)),
            "strain_rate": np.zeros((n, bins)),
            "stress_contact_zz": tile(depth), "stress_kinetic_zz": tile(0.0 * depth),
            "stress_contact_xz": tile(-np.tan(np.radians(24.0)) * depth), "stress_kinetic_xz": tile(0.0 * depth)}


class ProfilesSummaryTest(unittest.TestCase):
    def test_the_steady_summary_gains_the_windows_profiles_and_the_traces(self):
        t = np.arange(0.1, 300.0 + 1e-9, 0.1)
        with tempfile.TemporaryDirectory() as tmp:
            path = pathlib.Path(tmp) / "p.h5"
            write_recording(path, {"time_step": DT, "tilt_deg": 24.0}, t, np.full_like(t, 0.3), [],
                            profile_frames(300.0, 2.0))
            s = summarize.profiles_point_summary("p", str(path))
        p = s["profile"]
        self.assertEqual(p["frame_length"], 2.0)
        self.assertEqual(p["frames"], 100)            # the frames inside [100, 300] tau
        self.assertEqual(len(p["z"]), 20)             # every bin lies below h + 3 = 13 d
        # velocity_x of frame k is k, and the window [100, 300] tau holds frames 50-149.
        self.assertAlmostEqual(p["mean"]["velocity_x"][0], 99.5)
        self.assertAlmostEqual(p["mean"]["stress_ratio"][0], np.tan(np.radians(24.0)))
        self.assertIsNone(p["mean"]["stress_ratio"][-1])  # above the pile: no normal stress
        tr = s["trace"]
        self.assertEqual(tr["block"], 0.5)
        self.assertEqual(len(tr["start_time"]), 600)
        self.assertAlmostEqual(tr["kinetic_energy_per_particle"][3], 0.3)
        self.assertEqual(tr["height"][5], 10.0)
        self.assertEqual(tr["contacts_per_particle"][7], 1.5)  # 600 touching pairs of 400 particles
        phi = s["bulk_volume_fraction_frames"]
        self.assertEqual(len(phi["end_time"]), 150)
        self.assertEqual(phi["mean"][0], 0.58)  # every bulk bin of a 10 d pile lies below 8 d


class SweepSummaryTest(unittest.TestCase):
    def test_the_traces_in_blocks_and_the_bulk_stress_with_each_frames_tilts(self):
        t = np.arange(0.1, 300.0 + 1e-9, 0.1)
        frames = profile_frames(300.0, 2.0)
        frames["min_tilt_deg"] = np.full(frames["end_time"].size, 15.0)
        frames["max_tilt_deg"] = np.full(frames["end_time"].size, 15.1)
        ramp = [(10.0, {"set_tilt": {"tilt_deg": 25.0, "ramp_rate_deg_per_tau": 0.05}})]
        with tempfile.TemporaryDirectory() as tmp:
            path = pathlib.Path(tmp) / "w.h5"
            write_recording(path, {"time_step": DT, "tilt_deg": 15.0}, t, np.full_like(t, 0.3), ramp, frames)
            s = summarize.sweep_summary("w", str(path))
        tr = s["trace"]
        self.assertEqual(len(tr["start_time"]), 600)
        for key in ("tilt_deg", "kinetic_energy_per_particle", "mean_velocity_x", "height"):
            self.assertEqual(len(tr[key]), 600, key)
        # The block starting at 50.1 tau: 40 tau into the ramp at 0.05 deg per tau.
        self.assertAlmostEqual(tr["tilt_deg"][100], 15.0 + 0.05 * (50.35 - 10.0), delta=0.01)
        bs = s["bulk_stress"]
        # The pile's height 10 d: its bulk bins 2.75-7.25 d, 8 d of stress depth: mean depth 3 d.
        self.assertAlmostEqual(bs["normal"][0], 3.0, places=4)
        self.assertAlmostEqual(bs["shear"][0] / bs["normal"][0], np.tan(np.radians(24.0)), places=4)
        self.assertEqual((bs["min_tilt_deg"][0], bs["max_tilt_deg"][0]), (15.0, 15.1))


class TransientSummaryTest(unittest.TestCase):
    def test_frames_near_the_change_are_kept_and_later_ones_grouped(self):
        t = np.arange(0.01, 40.0 + 1e-9, 0.01)
        commands = [(4.0, {"set_tilt": {"tilt_deg": 24.0}}), (40.0, {"stop": {}})]
        with tempfile.TemporaryDirectory() as tmp:
            path = pathlib.Path(tmp) / "t.h5"
            write_recording(path, {"time_step": DT, "tilt_deg": 0.0}, t, np.full_like(t, 0.01), commands,
                            profile_frames(40.0, 0.25))
            s = summarize.transient_summary("p", str(path))
        self.assertEqual((s["change_time"], s["tilt_before"], s["tilt_after"]), (4.0, 0.0, 24.0))
        p = s["profiles"]
        # 2 tau before to 10 tau after the change in 0.25-tau frames (48), then
        # 5-tau blocks of 20 frames up to 40 tau: [14, 19], ..., [34, 39], and a last one short.
        self.assertEqual(p["frames"][:48], [1] * 48)
        self.assertEqual(p["frames"][48:], [20, 20, 20, 20, 20, 4])
        self.assertAlmostEqual(p["start_time"][0], 2.01)
        self.assertAlmostEqual(p["velocity_x"][0][0], 8.0)              # frame 8 starts at 2 tau
        self.assertAlmostEqual(p["velocity_x"][48][0], np.mean(np.arange(56, 76)))
        self.assertEqual(s["samples_per_frame"], 25)
        self.assertEqual(s["wall_time"], {"seconds": 72.0, "tau": 36.0})   # commands at 4 and 40 tau
        self.assertEqual(len(s["traces"]["time"]), 400)

    def test_a_fork_changes_its_tilt_at_its_start(self):
        t = np.arange(100.01, 120.0 + 1e-9, 0.01)
        frames = profile_frames(20.0, 0.25)
        frames["start_time"] = frames["start_time"] + 100.0
        frames["end_time"] = frames["end_time"] + 100.0
        with tempfile.TemporaryDirectory() as tmp:
            path = pathlib.Path(tmp) / "f.h5"
            write_recording(path, {"time_step": DT, "tilt_deg": 18.0}, t, np.full_like(t, 0.01), [], frames)
            s = summarize.transient_summary("p", str(path))
        self.assertAlmostEqual(s["change_time"], 100.01)
        self.assertIsNone(s["tilt_before"])
        self.assertEqual(s["tilt_after"], 18.0)


if __name__ == "__main__":
    unittest.main()
