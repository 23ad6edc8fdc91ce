"""chute.analysis.profile_average on synthetic profile frames with known answers."""
import unittest

import numpy as np

from chute.analysis.profile_average import average_profiles, bulk_stress_series, frame_stress_ratio, frames_in_blocks
from chute.recording import Recording

BIN = 0.5  # [d]


def incline_frames(rng, frames=200, frame_length=2.0, h=15.0, tilt=24.0, noise=0.01, correlation=0.8):
    """Frames of a uniform incline flow: the momentum balance's stresses
    (compression positive, as the engine counts), a Bagnold-like v_x, and
    AR(1) noise of a known correlation on v_x and phi."""
    z = np.arange(-0.75, h + 3.0, BIN)
    depth = np.clip(h - z, 0.0, None) * (z >= 0)
    phi_true = np.where((z >= 0) & (z <= h), 0.58, 0.0)
    v_true = np.where(z >= 0, 0.1 * (h ** 1.5 - depth ** 1.5), 0.0)
    shape = (frames, z.size)
    ar = np.zeros(shape)
    for k in range(1, frames):
        ar[k] = correlation * ar[k - 1] + np.sqrt(1 - correlation ** 2) * rng.standard_normal(z.size)
    zz = 0.58 * np.cos(np.radians(tilt)) * depth
    start = np.arange(frames) * frame_length
    pr = {
        "z": np.tile(z, (frames, 1)), "start_time": start, "end_time": start + frame_length,
        "volume_fraction": phi_true + noise * ar * (phi_true > 0),
        "velocity_x": v_true + noise * ar,
        "strain_rate": np.zeros(shape), "temperature": np.zeros(shape), "temperature_x": np.zeros(shape),
        "stress_contact_zz": np.tile(0.9 * zz, (frames, 1)), "stress_kinetic_zz": np.tile(0.1 * zz, (frames, 1)),
        "stress_contact_xz": np.tile(-0.9 * np.tan(np.radians(tilt)) * zz, (frames, 1)),
        "stress_kinetic_xz": np.tile(-0.1 * np.tan(np.radians(tilt)) * zz, (frames, 1)),
    }
    return Recording(path="synthetic.h5", scene={"time_step": 2.5e-3}, profiles=pr), z, v_true, phi_true


class AverageProfilesTest(unittest.TestCase):
    def test_means_and_errors_are_honest_for_correlated_frames(self):
        pulls = []
        for seed in range(40):
            # Frames as correlated as the flow rule's (2-tau frames, correlation
            # times of about 2 tau: an inefficiency of about 3).
            rec, z, v_true, _ = incline_frames(np.random.default_rng(seed), correlation=0.5)
            avg = average_profiles(rec, 0.0)
            inside = (z > 0) & (z < 15.0)
            pulls.append((avg.mean["velocity_x"][inside] - v_true[inside]) / avg.error["velocity_x"][inside])
        pulls = np.concatenate(pulls)
        self.assertLess(abs(pulls.mean()), 0.1)
        # Naive errors (no blocks) would give a width of 1.7.
        self.assertGreater(pulls.std(), 0.85)
        self.assertLess(pulls.std(), 1.2)

    def test_the_stress_ratio_is_tan_theta_inside_and_undefined_above(self):
        rec, z, _, _ = incline_frames(np.random.default_rng(1), tilt=22.0)
        avg = average_profiles(rec, 0.0)
        inside = (z > 0) & (z < 15.0)
        np.testing.assert_allclose(avg.mean["stress_ratio"][inside], np.tan(np.radians(22.0)), rtol=1e-12)
        self.assertTrue(np.all(np.isnan(avg.mean["stress_ratio"][z > 15.0])))
        self.assertTrue(np.all(np.isnan(frame_stress_ratio(rec.profiles)[:, z > 15.0])))
        # -sigma_xz, the whole of it: rho g sin(theta) (h - z) in phi units.
        np.testing.assert_allclose(avg.mean["shear_stress"][inside],
                                   0.58 * np.sin(np.radians(22.0)) * (15.0 - z[inside]), rtol=1e-12)

    def test_the_window_chooses_the_frames_and_too_few_are_refused(self):
        rec, _, _, _ = incline_frames(np.random.default_rng(2), frames=100)
        avg = average_profiles(rec, 100.0, 180.0)
        self.assertEqual(avg.frames, 40)
        self.assertEqual(avg.window, (100.0, 180.0))
        with self.assertRaisesRegex(ValueError, "31 profile frames"):
            average_profiles(rec, 0.0, 62.0)

    def test_bins_that_change_inside_the_window_are_refused(self):
        rec, _, _, _ = incline_frames(np.random.default_rng(3), frames=64)
        rec.profiles["z"][40] += 0.25
        with self.assertRaisesRegex(ValueError, "bins change"):
            average_profiles(rec, 0.0)
        rec, _, _, _ = incline_frames(np.random.default_rng(3), frames=64)
        rec.profiles["z"][40] = rec.profiles["z"][40][0] + 0.6 * np.arange(rec.profiles["z"][40].size)
        with self.assertRaisesRegex(ValueError, "bins change"):
            average_profiles(rec, 0.0)

    def test_frames_with_more_of_the_same_bins_share_one_grid(self):
        # As after a restart over a taller pile: the first 40 frames lack the
        # top 4 bins (NaN-padded, as the recording pads shorter frames).
        rec, z, v_true, _ = incline_frames(np.random.default_rng(6), frames=100)
        pr = rec.profiles
        for key in [k for k in pr if k not in ("start_time", "end_time")]:
            pr[key] = np.array(pr[key], dtype=float)
            pr[key][:40, -4:] = np.nan
        avg = average_profiles(rec, 0.0)
        np.testing.assert_array_equal(avg.z, z)
        whole = average_profiles(incline_frames(np.random.default_rng(6), frames=100)[0], 0.0)
        np.testing.assert_allclose(avg.mean["velocity_x"][:-4], whole.mean["velocity_x"][:-4], rtol=1e-12)
        top = rec.profiles["velocity_x"][40:, -4:]
        np.testing.assert_allclose(avg.mean["velocity_x"][-4:], top.mean(axis=0), rtol=1e-12)
        starts, _, _, zb, rows = frames_in_blocks(rec, [0.0, 80.0, 200.0], ("velocity_x",))
        np.testing.assert_array_equal(zb, z)
        self.assertTrue(np.all(np.isnan(rows["velocity_x"][0][-4:])))
        np.testing.assert_allclose(rows["velocity_x"][1][-4:], pr["velocity_x"][40:100, -4:].mean(axis=0))

    def test_as_dict_keeps_the_bins_up_to_top_and_nan_as_none(self):
        rec, z, _, _ = incline_frames(np.random.default_rng(4))
        d = average_profiles(rec, 0.0).as_dict(top=16.0)
        self.assertEqual(len(d["z"]), int(np.sum(z <= 16.0)))
        self.assertIsNone(d["mean"]["stress_ratio"][-1])   # above the pile
        self.assertEqual(d["frames"], 200)


class BulkStressSeriesTest(unittest.TestCase):
    def test_the_bulk_mean_of_the_momentum_balance(self):
        rec, z, _, _ = incline_frames(np.random.default_rng(2), frames=10, h=15.0, tilt=24.0)
        ends, shear, normal = bulk_stress_series(rec, 15.0)
        np.testing.assert_allclose(ends, 2.0 * np.arange(1, 11))
        # The bulk bins' centres run 3.75-11.25 d: a mean depth of 7.5 d under a 15 d pile.
        np.testing.assert_allclose(normal, 0.58 * np.cos(np.radians(24.0)) * 7.5, rtol=1e-12)
        np.testing.assert_allclose(shear, np.tan(np.radians(24.0)) * normal, rtol=1e-12)

    def test_no_bulk_bin_is_refused(self):
        rec, _, _, _ = incline_frames(np.random.default_rng(2), frames=3)
        with self.assertRaisesRegex(ValueError, "no frame has a bin in the bulk"):
            bulk_stress_series(rec, 400.0)


class FramesInBlocksTest(unittest.TestCase):
    def test_blocks_average_their_frames_and_empty_blocks_are_left_out(self):
        rec, z, _, _ = incline_frames(np.random.default_rng(5), frames=20, frame_length=0.25)
        edges = [0.0, 0.25, 0.5, 1.0, 2.0, 3.0, 10.0, 20.0]
        starts, ends, counts, zb, rows = frames_in_blocks(rec, edges, ("velocity_x",))
        np.testing.assert_array_equal(zb, z)
        np.testing.assert_array_equal(counts, [1, 1, 2, 4, 4, 8])   # [10, 20] holds no frame
        np.testing.assert_allclose(starts, [0.0, 0.25, 0.5, 1.0, 2.0, 3.0])
        np.testing.assert_allclose(ends, [0.25, 0.5, 1.0, 2.0, 3.0, 5.0])
        v = rec.profiles["velocity_x"]
        np.testing.assert_allclose(rows["velocity_x"][2], v[2:4].mean(axis=0))
        np.testing.assert_allclose(rows["velocity_x"][5], v[12:20].mean(axis=0))
        self.assertTrue(np.all(np.isnan(rows["stress_ratio"][:, z > 15.0])))


if __name__ == "__main__":
    unittest.main()
