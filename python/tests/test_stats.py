"""chute.analysis.stats against series whose answer is known analytically."""
import unittest

import numpy as np
from scipy.signal import lfilter

from chute.analysis.stats import block_average, combine, deviation, long_block_error


def ar1(a, n, rng):
    """x_t = a x_{t-1} + e_t, unit-variance noise: var x = 1 / (1 - a^2) and
    the statistical inefficiency is s = (1 + a) / (1 - a) exactly."""
    e = rng.standard_normal(n)
    x = np.empty(n)
    x[0] = e[0] / np.sqrt(1 - a * a)
    for t in range(1, n):
        x[t] = a * x[t - 1] + e[t]
    return x


class BlockAverageTest(unittest.TestCase):
    def test_white_noise_gives_the_naive_error(self):
        rng = np.random.default_rng(1)
        x = 3.0 + rng.standard_normal(1 << 14)
        r = block_average(x)
        self.assertAlmostEqual(r.mean, 3.0, delta=4 / np.sqrt(x.size))
        naive = x.std(ddof=1) / np.sqrt(x.size)
        self.assertLess(abs(r.error / naive - 1), 0.35)
        self.assertLess(r.inefficiency, 1.8)

    def test_correlated_series_gets_the_analytic_error_and_correlation_time(self):
        a, n = 0.9, 1 << 16
        exact_s = (1 + a) / (1 - a)  # 19
        ratios, inefficiencies = [], []
        for seed in range(8):
            x = ar1(a, n, np.random.default_rng(seed))
            r = block_average(x, dt=0.5)
            exact_error = np.sqrt(exact_s / (1 - a * a) / n)
            ratios.append(r.error / exact_error)
            inefficiencies.append(r.inefficiency)
            self.assertAlmostEqual(r.correlation_time, r.inefficiency * 0.5 / 2)
            # Within 4 of its own exact error of the mean.
            self.assertLess(abs(r.mean), 4 * exact_error)
        # The plateau is taken from above: never far below the exact error,
        # and not much above it.
        self.assertGreater(min(ratios), 0.85)
        self.assertLess(np.mean(ratios), 1.3)
        self.assertLess(abs(np.mean(inefficiencies) / exact_s - 1), 0.4)
        # The naive error would be sqrt(19) ~ 4.4 times too small.
        naive = x.std(ddof=1) / np.sqrt(n)
        self.assertGreater(r.error / naive, 3.5)

    def test_bad_series_are_refused_by_name(self):
        with self.assertRaisesRegex(ValueError, "need at least 32"):
            block_average(np.ones(10))
        with self.assertRaisesRegex(ValueError, "NaN"):
            block_average(np.r_[np.ones(40), np.nan])
        with self.assertRaisesRegex(ValueError, "1-D"):
            block_average(np.ones((40, 2)))

    def test_a_constant_series_has_no_error(self):
        r = block_average(np.full(64, 2.5))
        self.assertEqual(r.mean, 2.5)
        self.assertEqual(r.error, 0.0)


def ar1_fast(a, n, rng):
    """ar1's process by a recursive filter (the same recurrence, vectorised)."""
    e = rng.standard_normal(n)
    e[0] /= np.sqrt(1 - a * a)
    return lfilter([1.0], [1.0, -a], e)


class LongBlockErrorTest(unittest.TestCase):
    def test_agrees_with_block_averaging_when_every_correlation_is_short(self):
        a, n = 0.9, 1 << 15
        exact = np.sqrt((1 + a) / (1 - a) / (1 - a * a) / n)
        ratios = []
        for seed in range(24):
            error, blocks = long_block_error(ar1_fast(a, n, np.random.default_rng(seed)), n // 8)
            self.assertEqual(blocks, 8)
            ratios.append(error / exact)
        # Eight blocks scatter by ~27 % each: their mean over 24 series is
        # within ~6 % of the exact error (less c4(8) ~ 0.96, their bias).
        self.assertLess(abs(np.mean(ratios) - 0.96), 0.12)

    def test_catches_a_correlation_slower_than_block_averagings_largest_blocks(self):
        # A fast AR(1) plus a slow one whose correlation time (n / 20
        # samples) is about the largest blocks that still leave 16 of them:
        # block_average falls well short of the exact error, six long blocks less so.
        n, fast, slow = 1 << 14, 0.5, 1 - 20.0 / (1 << 14)
        exact = np.sqrt(((1 + fast) / (1 - fast) / (1 - fast ** 2)
                         + 0.05 * (1 + slow) / (1 - slow) / (1 - slow ** 2)) / n)
        short, long = [], []
        for seed in range(40):
            rng = np.random.default_rng(100 + seed)
            x = ar1_fast(fast, n, rng) + np.sqrt(0.05) * ar1_fast(slow, n, rng)
            short.append(block_average(x).error / exact)
            long.append(long_block_error(x, n // 6)[0] / exact)
        # Measured: 0.60 and 0.74 of the exact error; their ratio 1.21 +- 0.04.
        self.assertLess(np.mean(short), 0.7)
        self.assertGreater(np.mean(np.array(long) / np.array(short)), 1.1)
        self.assertLess(np.mean(long), 1.0)  # still short: only independent pours bound it

    def test_about_the_line_a_trend_does_not_count(self):
        t = np.arange(4000, dtype=float)
        error, blocks = long_block_error(5.0 + 0.01 * t, 500, about_line=True)
        self.assertEqual(blocks, 8)
        self.assertLess(error, 1e-9)
        self.assertGreater(long_block_error(5.0 + 0.01 * t, 500)[0], 1.0)  # about the mean it does

    def test_too_few_blocks_and_bad_input(self):
        self.assertEqual(long_block_error(np.ones(30), 10), (None, 3))
        with self.assertRaisesRegex(ValueError, "block of 0"):
            long_block_error(np.ones(30), 0)
        with self.assertRaisesRegex(ValueError, "finite 1-D"):
            long_block_error(np.r_[np.ones(30), np.nan], 5)


class DeviationTest(unittest.TestCase):
    def test_states_a_difference_in_error_units_and_percent(self):
        difference, sigmas, percent = deviation(10.3, 0.3, 10.0, 0.4)
        self.assertAlmostEqual(difference, 0.3)
        self.assertAlmostEqual(sigmas, 0.6)
        self.assertAlmostEqual(percent, 3.0)

    def test_combine_widens_for_seeds_that_disagree(self):
        from chute.analysis.stats import BlockAverage
        agree = [BlockAverage(1.0, 0.1, 1, 1, 100, ()), BlockAverage(1.02, 0.1, 1, 1, 100, ())]
        mean, error = combine(agree)
        self.assertAlmostEqual(mean, 1.01)
        self.assertAlmostEqual(error, np.sqrt(0.02) / 2)
        disagree = [BlockAverage(1.0, 0.01, 1, 1, 100, ()), BlockAverage(2.0, 0.01, 1, 1, 100, ())]
        self.assertAlmostEqual(combine(disagree)[1], 0.5)

    def test_a_known_spread_between_pours_bounds_the_error_of_few(self):
        from chute.analysis.stats import BlockAverage
        one = [BlockAverage(1.0, 0.01, 1, 1, 100, ())]
        self.assertAlmostEqual(combine(one)[1], 0.01)
        self.assertAlmostEqual(combine(one, spread=0.2)[1], 0.2)
        two = one + [BlockAverage(1.0, 0.01, 1, 1, 100, ())]
        self.assertAlmostEqual(combine(two, spread=0.2)[1], 0.2 / np.sqrt(2))
        self.assertAlmostEqual(combine(two, spread=0.001)[1], np.sqrt(2e-4) / 2, msg="a small spread changes nothing")
        with self.assertRaises(ValueError):
            combine(one, spread=float("nan"))

    def test_pooled_spread_is_the_within_group_deviation(self):
        from chute.analysis.stats import pooled_spread
        # Groups of different means and the same spread; a single value adds nothing.
        groups = [[1.0, 3.0], [10.0, 12.0, 14.0], [7.0]]
        sd, dof = pooled_spread(groups)
        self.assertEqual(dof, 3)
        self.assertAlmostEqual(sd, np.sqrt((2.0 + 8.0) / 3))
        rng = np.random.default_rng(4)
        many = [list(m + 0.5 * rng.standard_normal(3)) for m in rng.uniform(0, 100, 400)]
        self.assertAlmostEqual(pooled_spread(many)[0], 0.5, delta=0.03, msg="the group means do not enter")
        self.assertEqual(pooled_spread([[1.0], [2.0]]), (None, 0))


if __name__ == "__main__":
    unittest.main()
