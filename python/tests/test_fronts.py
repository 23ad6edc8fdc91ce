"""chute.analysis.fronts on synthetic profiles with known fronts."""
import unittest

import numpy as np

from chute.analysis.fronts import (breathing, drift_variance, front_speed, layer_top, plug_bottom, rest_time,
                          temperature_peak, trapped_front)

Z = np.arange(-0.75, 55.0, 0.5)  # bin centres, 0.5 d bins, the lowest inside the base


class FrontTest(unittest.TestCase):
    def test_layer_top_counts_from_the_base_without_gaps(self):
        mask = (Z >= 0) & (Z < 10.0)
        mask[Z > 20] = True          # a hot surface layer is not part of the base's layer
        self.assertEqual(layer_top(Z, mask), 10.0)
        self.assertEqual(layer_top(Z, ~mask), 0.0)   # the lowest bin in the pile is not in the layer

    def test_a_trapping_front_rising_at_a_known_speed_is_found(self):
        speed, h = 6.0, 50.0
        times = np.arange(0.25, 8.0, 0.25)
        fronts = []
        for t in times:
            position = speed * t
            # Trapped below the front, flowing above it, a fast surface.
            v = np.where(Z < position, 1e-3, 1.0) + np.where(Z > h - 2, 0.5, 0.0)
            fronts.append(trapped_front(Z, v, 0.01))
        f = front_speed(times, fronts, h)
        self.assertAlmostEqual(f.speed, speed, delta=0.1)   # bins of 0.5 d: the front moves in steps
        self.assertLess(f.error, 0.1)
        self.assertEqual(f.frames, int(np.sum((np.array(fronts) > 1.0) & (np.array(fronts) < 45.0))))

    def test_a_trapping_front_and_too_few_frames(self):
        v = np.where(Z < 12.0, 0.001, 1.0)
        self.assertEqual(trapped_front(Z, v, 0.01), 12.0)
        v_nan = v.copy()
        v_nan[(Z > 5.0) & (Z < 6.0)] = np.nan          # an empty bin counts as moving
        self.assertEqual(trapped_front(Z, v_nan, 0.01), 5.0)
        self.assertIsNone(front_speed([1.0, 2.0, 3.0], [0.5, 48.0, 50.0], 50.0))
        # Fronts on a line exactly still get the error their bins allow.
        exact = front_speed([0.25, 0.5, 0.75, 1.0], [10.0, 19.0, 28.0, 37.0], 50.0, resolution=0.5)
        self.assertAlmostEqual(exact.speed, 36.0)
        self.assertAlmostEqual(exact.error, 0.5 / 0.75)


class PlugAndPeakTest(unittest.TestCase):
    def test_a_melting_plug_and_a_travelling_heat_pulse(self):
        """Shear below a front rising at 30 d / tau, a plug above it; a pulse of
        T_x at the front and a hot surface layer, which the peak ignores."""
        h, speed = 50.0, 30.0
        times = np.arange(0.25, 1.6, 0.25)
        bottoms, peaks = [], []
        for t in times:
            front = speed * t
            v = np.where(Z < front, 0.2 * np.clip(Z, 0, None) / front, 0.2)
            tx = 1e-4 + 5e-4 * np.exp(-((Z - front) / 2.0) ** 2) + np.where(Z > h - 1.5, 1e-2, 0.0)
            bottoms.append(plug_bottom(Z, v, h, 0.2))
            peaks.append(temperature_peak(Z, tx, h))
        # v reaches 95 % of the plug's at 0.95 of the front: that point moves at 0.95 x the speed.
        self.assertAlmostEqual(front_speed(times, bottoms, h).speed, 0.95 * speed, delta=0.3)
        self.assertAlmostEqual(front_speed(times, peaks, h).speed, speed, delta=0.5)
        self.assertAlmostEqual(bottoms[0], 0.95 * 7.5, delta=0.5)   # the plug starts where v reaches 95 %
        self.assertEqual(plug_bottom(Z, 0.2 * np.clip(Z, 0, None) / h, h, 0.0), h)  # nothing moves: no plug
        self.assertEqual(plug_bottom(Z, np.full(Z.size, 0.2), h, 0.2), 0.0)       # all one plug


class RestAndBreathingTest(unittest.TestCase):
    def test_rest_is_when_the_window_mean_velocity_is_small(self):
        t = np.arange(0.0, 60.0, 0.1)
        v = np.where(t < 30.0, 1.0 - t / 30.0, 0.0) + 1e-4 * np.sin(7 * t)
        v[(t > 10.0) & (t < 10.5)] = 1e-4               # a brief stall is not rest
        # The 5-tau window ending at t holds the ramp's last s = 35 - t tau, whose
        # mean is s^2 / (60 x 5): below 1e-3 from s = sqrt(0.3) on.
        self.assertAlmostEqual(rest_time(t, v, 1e-3, 5.0), 35.0 - np.sqrt(0.3), delta=0.15)
        self.assertIsNone(rest_time(t, np.ones_like(t), 1e-3, 5.0))
        self.assertIsNone(rest_time(t, np.where(t > 57.0, 0.0, 1.0), 1e-3, 5.0))  # too short before the end

    def test_an_arrested_pile_that_rings_is_at_rest_and_creep_is_not(self):
        t = np.arange(0.0, 100.0, 0.1)
        ring = 5e-3 * np.sin(2 * np.pi * t / 8.0)   # mean v_x of the long base after its cessation at 18 deg
        v = np.where(t < 30.0, 1.0 - t / 30.0, ring)
        rest = rest_time(t, v)                      # the shared 20-tau window
        self.assertIsNotNone(rest)
        self.assertGreater(rest, 45.0)              # the ramp's tail must leave the window first
        self.assertLess(rest, 60.0)
        self.assertIsNone(rest_time(t, np.where(t < 30.0, v, 2e-3 + ring)))  # creep at 2e-3

    def test_breathing_period_and_swing(self):
        t = np.arange(0.0, 12.0, 0.02)
        h = 50.2 + 0.1 * np.sin(2 * np.pi * t / 2.4)
        ke = 5e-3 * np.cos(2 * np.pi * t / 2.4) ** 2
        b = breathing(t, h, ke)
        self.assertAlmostEqual(b.period, 2.4, delta=0.1)   # the Fourier grid: 1 / 12 tau apart in frequency
        self.assertAlmostEqual(b.swing, 0.2, delta=1e-3)
        self.assertAlmostEqual(b.kinetic_max, 5e-3, delta=1e-5)
        self.assertIsNone(breathing(t[:100], h[:100], ke[:100]))


class DriftTest(unittest.TestCase):
    def test_a_frame_of_a_uniformly_accelerating_bin_holds_dv_squared_over_12(self):
        """Samples of one bin: thermal noise of variance 1e-4 about a mean that
        grows at 0.4 per tau; frames of 0.25 tau with 25 samples each. The
        frames' T_x less the drift variance is the thermal 1e-4."""
        rng = np.random.default_rng(3)
        frames, per, length, accel, thermal = 12, 25, 0.25, 0.4, 1e-4
        t = (np.arange(frames * per) + 0.5) * (length / per)
        samples = accel * t[:, None] + np.sqrt(thermal) * rng.standard_normal((t.size, 4000))
        blocks = samples.reshape(frames, per * 4000)
        v, tx = blocks.mean(axis=1), blocks.var(axis=1)
        self.assertGreater(tx.mean(), 5 * thermal)   # the drift dominates: (0.1)^2 / 12 = 8.3e-4
        corrected = tx - drift_variance(v[:, None])[:, 0]
        np.testing.assert_allclose(corrected, thermal, rtol=0.05)


if __name__ == "__main__":
    unittest.main()
