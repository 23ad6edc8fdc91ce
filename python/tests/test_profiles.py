"""chute.analysis.profiles on synthetic profiles with known answers."""
import unittest

import numpy as np

from chute.analysis.profiles import (bagnold_velocity, bulk_constancy, fit_bagnold, fit_power_law, linearity, stress_ratio,
                            stress_ratio_deviation)


class BagnoldTest(unittest.TestCase):
    def test_recovers_the_exponent_with_an_honest_error(self):
        rng = np.random.default_rng(4)
        h = 30.0
        z = np.arange(0.25, h, 0.5)
        pulls = []
        for _ in range(200):
            sigma = np.full(z.size, 0.05)
            v = bagnold_velocity(z, h, 0.08) + sigma * rng.standard_normal(z.size)
            f = fit_bagnold(z, v, h, sigma)
            pulls.append((f.alpha - 1.5) / f.alpha_error)
        pulls = np.array(pulls)
        self.assertLess(abs(pulls.mean()), 0.25)
        self.assertAlmostEqual(pulls.std(), 1.0, delta=0.15)

    def test_tells_a_linear_profile_from_bagnold(self):
        h = 8.0
        z = np.arange(0.25, h, 0.5)
        linear = 0.3 * z
        f = fit_bagnold(z, linear + 1e-9 * np.sin(z), h)
        self.assertAlmostEqual(f.alpha, 1.0, delta=0.02)   # v = A [h - (h - z)] = A z
        self.assertGreater(linearity(z, linear, h), 0.9999)
        self.assertLess(linearity(z, bagnold_velocity(z, h, 0.1, 3.0), h), 0.99)

    def test_refuses_too_few_bins(self):
        with self.assertRaisesRegex(ValueError, "need 4"):
            fit_bagnold([1.0, 2.0, 3.0], [0.1, 0.2, 0.3], 10.0)


class BulkTest(unittest.TestCase):
    def test_constant_phi_passes_and_a_gradient_fails(self):
        rng = np.random.default_rng(8)
        h = 20.0
        z = np.arange(0.25, h, 0.5)
        err = np.full(z.size, 0.002)
        flat = 0.58 + err * rng.standard_normal(z.size)
        mean, chi2 = bulk_constancy(z, flat, err, h)
        self.assertAlmostEqual(mean, 0.58, delta=0.002)
        self.assertLess(chi2, 2.0)
        _, chi2 = bulk_constancy(z, flat + 0.002 * z, err, h)
        self.assertGreater(chi2, 5.0)   # a 0.024 rise over the bulk, 0.002 errors

    def test_the_stress_ratio_of_a_uniform_incline_flow_is_tan_theta(self):
        # sigma_zz = -rho g cos(theta) (h - z), sigma_xz = rho g sin(theta) (h - z): the momentum balance.
        h, tilt = 15.0, 24.0
        z = np.arange(0.25, 20.0, 0.5)
        depth = np.clip(h - z, 0.0, None)
        zz = -0.58 * np.cos(np.radians(tilt)) * depth
        xz = 0.58 * np.sin(np.radians(tilt)) * depth
        self.assertTrue(np.all(np.isnan(stress_ratio(xz, zz)[z > h])))
        np.testing.assert_allclose(stress_ratio_deviation(z, xz, zz, h, tilt), 0.0, atol=1e-12)


class PowerLawTest(unittest.TestCase):
    def test_recovers_the_exponent_with_an_honest_error(self):
        rng = np.random.default_rng(12)
        x = np.linspace(0.05, 0.5, 30)
        pulls = []
        for _ in range(300):
            y = 3.0 * x ** 2
            err = 0.03 * y
            f = fit_power_law(x, y + err * rng.standard_normal(x.size), err)
            pulls.append((f.exponent - 2.0) / f.exponent_error)
        pulls = np.array(pulls)
        self.assertLess(abs(pulls.mean()), 0.2)
        self.assertAlmostEqual(pulls.std(), 1.0, delta=0.12)

    def test_skips_points_that_have_no_logarithm_and_refuses_too_few(self):
        x = np.array([0.0, -1.0, 0.1, 0.2, 0.4, 0.8])
        f = fit_power_law(x, 2.0 * np.abs(x) ** 1.5)
        self.assertEqual(f.points, 4)
        self.assertAlmostEqual(f.exponent, 1.5, places=9)
        self.assertAlmostEqual(f.prefactor, 2.0, places=9)
        with self.assertRaisesRegex(ValueError, "need 3"):
            fit_power_law([0.1, 0.2, 0.0], [1.0, 2.0, 3.0])

