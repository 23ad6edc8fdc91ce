"""chute.analysis.stationarity against series whose answer is known: an approach of
known relaxation time with correlated noise, a drift, a run too short."""
import unittest

import numpy as np

from chute.analysis.stationarity import fit_approach, fit_trend, stationarity
from chute.analysis.stats import block_average

DT = 0.5  # tau between samples, as the campaign summaries keep the traces


def ar1_noise(n, correlation_time, sigma, rng):
    """Stationary AR(1) noise of standard deviation sigma and the given correlation time [tau]."""
    a = np.exp(-DT / correlation_time)
    e = rng.standard_normal(n) * sigma * np.sqrt(1 - a * a)
    x = np.empty(n)
    x[0] = rng.standard_normal() * sigma
    for k in range(1, n):
        x[k] = a * x[k - 1] + e[k]
    return x


def approach(duration, x_inf, amplitude, relaxation, sigma, rng, change=0.0):
    t = change + DT * np.arange(int(duration / DT))
    x = x_inf - amplitude * np.exp(-(t - change) / relaxation) + ar1_noise(t.size, 2.0, sigma, rng)
    return t, x


class StationarityTest(unittest.TestCase):
    def test_a_settled_approach_is_steady_from_three_relaxation_times_on(self):
        rng = np.random.default_rng(3)
        t, x = approach(1000.0, 6.0, 4.0, 25.0, 0.1, rng)
        s = stationarity(t, x, change_time=0.0)
        self.assertEqual(s.verdict, "steady")
        self.assertAlmostEqual(s.approach.relaxation_time, 25.0, delta=3.0)
        self.assertAlmostEqual(s.approach.x_inf, 6.0, delta=0.05)
        self.assertGreaterEqual(s.window[0], 3 * s.approach.relaxation_time)
        self.assertLess(abs(s.trend.z), 2.0)
        # A later start asked for by the caller is kept.
        self.assertEqual(stationarity(t, x, 0.0, window_start=400.0).window[0], 400.0)

    def test_false_alarms_are_rare_on_stationary_noise(self):
        rng = np.random.default_rng(11)
        trends = 0
        for _ in range(40):
            t, x = approach(600.0, 2.0, 0.0, 1.0, 0.1, rng)
            trends += stationarity(t, x, change_time=0.0, window_start=0.0).verdict == "trend"
        self.assertLessEqual(trends, 6)  # ~5 % expected at z = 2: 2 of 40

    def test_a_pile_still_approaching_is_not_reached_and_says_how_far_it_got(self):
        # froude.toml's thick piles: T ~ 150 tau, 300 tau after the change.
        rng = np.random.default_rng(5)
        t, x = approach(320.0, 8.0, 5.0, 150.0, 0.05, rng, change=20.0)
        s = stationarity(t, x, change_time=20.0, window_start=120.0)
        self.assertEqual(s.verdict, "not_reached")
        self.assertIsNone(s.trend)
        self.assertAlmostEqual(s.approach.relaxation_time, 150.0, delta=30.0)
        self.assertLess(abs(s.approach.x_inf - 8.0), max(3 * s.approach.x_inf_error, 0.3))
        self.assertGreater(s.settled_time, t[-1])
        # Its last two thirds, where froude.toml averaged: a trend.
        late = t >= 120.0
        self.assertGreater(fit_trend(t[late], x[late]).z, 2.0)

    def test_a_slow_drift_is_never_steady_and_its_slope_is_measured(self):
        rng = np.random.default_rng(8)
        t = DT * np.arange(2000)
        x = 3.0 + 0.0005 * t + ar1_noise(t.size, 2.0, 0.05, rng)  # +0.5 over 1000 tau, +15 %
        # A straight drift is an approach whose relaxation time is beyond the run.
        s = stationarity(t, x, change_time=0.0)
        self.assertEqual(s.verdict, "not_reached")
        self.assertGreater(s.settled_time, t[-1])
        trend = fit_trend(t, x)
        self.assertAlmostEqual(trend.slope, 0.0005, delta=0.0001)
        self.assertGreater(trend.z, 2.0)
        self.assertAlmostEqual(trend.relative_change, 0.5 / 3.25, delta=0.05)

    def test_a_slowing_pile_settles_as_well(self):
        rng = np.random.default_rng(9)
        t, x = approach(800.0, 1.0, -3.0, 40.0, 0.3, rng)
        s = stationarity(t, x, change_time=0.0)
        self.assertEqual(s.verdict, "steady")
        self.assertAlmostEqual(s.approach.relaxation_time, 40.0, delta=5.0)

    def test_a_quiet_pile_is_steady_only_once_its_remnant_is_below_the_error(self):
        # Fifteen times less noise than above: the 5 % of the approach left
        # after three relaxation times (0.15) biases the mean of a window
        # from 3 T on beyond its error in every pour, and the trend test
        # sees it in about half of them; from where the remnant is below the
        # error of the window's mean (about 7.5 T here), the pours are
        # steady but for the test's false alarms.
        biased = at_3t = steady = 0
        for seed in range(20):
            t, x = approach(800.0, 1.0, -3.0, 40.0, 0.02, np.random.default_rng(100 + seed))
            early = stationarity(t, x, 0.0, remnant_errors=np.inf)
            at_3t += early.verdict == "trend"
            window = block_average(x[t >= early.window[0]], dt=DT)
            biased += abs(window.mean - 1.0) > window.error
            s = stationarity(t, x, 0.0)
            steady += s.verdict == "steady"
            self.assertGreater(s.window[0], 6.0 * s.approach.relaxation_time)
        self.assertEqual(biased, 20)
        self.assertGreaterEqual(at_3t, 6)
        self.assertGreaterEqual(steady, 17)

    def test_stationary_noise_is_called_a_trend_at_the_tests_level(self):
        # AR(1) noise of correlation times 1-10 tau over windows like the
        # long pours' (1680 tau, 0.5-tau samples): a trend in about 4.6 % of
        # pours (z = 2), not more. The blocks' scatter alone, without their
        # autocorrelation, called one in 11-18 % here.
        rng = np.random.default_rng(7)
        n = int(1680.0 / DT)
        t = DT * np.arange(n)
        trends = tried = 0
        for correlation_time in (1.0, 2.0, 5.0, 10.0):
            for _ in range(150):
                x = 1.0 + ar1_noise(n, correlation_time, 0.01, rng)
                trend = fit_trend(t, x)
                tried += 1
                trends += trend is not None and trend.significant()
        self.assertLessEqual(trends / tried, 0.075)

    def test_a_window_of_few_effective_blocks_is_undecided_not_steady(self):
        # A slow oscillation (period 400 tau) over 1200 tau: no trend, but its
        # block means are so correlated that few effective blocks remain.
        from chute.analysis.criteria import MIN_EFFECTIVE_BLOCKS
        t = DT * np.arange(2400)
        x = 1.0 + 0.01 * np.sin(2 * np.pi * t / 400.0) + 0.002 * np.random.default_rng(2).standard_normal(t.size)
        s = stationarity(t, x, change_time=0.0, window_start=0.0)
        self.assertEqual(s.verdict, "undecided")
        self.assertFalse(s.trend.significant())
        self.assertLess(s.trend.effective_blocks, MIN_EFFECTIVE_BLOCKS)
        self.assertFalse(s.steady)

    def test_a_drift_of_the_noise_floor_is_found_more_often_than_not(self):
        # +0.8 % over 1680 tau in noise of 1 % with a correlation time of 5 tau.
        rng = np.random.default_rng(9)
        t = DT * np.arange(int(1680.0 / DT))
        found = sum(fit_trend(t, 1.0 + 0.008 * (t / t[-1] - 0.5) + ar1_noise(t.size, 5.0, 0.01, rng)).significant()
                    for _ in range(40))
        self.assertGreaterEqual(found, 28)

    def test_pure_approaches_of_any_relaxation_time_are_steady_once_settled(self):
        # v = 10 (1 - exp(-t / T)) with white noise 0.2, every 0.1 tau over
        # 400 tau. From 3 T on the remnant reads as a trend (T = 10: 10 of 10
        # pours, the window's mean 1.2 errors below 10); a pile whose remnant
        # stays above the error to the end has not reached its steady state.
        t = np.arange(0.0, 400.0, 0.1)
        for relaxation, least_steady, most_at_3t in ((1.0, 8, 10), (5.0, 8, 4), (10.0, 8, 1), (20.0, 8, 1)):
            steady = steady_at_3t = 0
            for seed in range(10):
                x = 10.0 * (1.0 - np.exp(-t / relaxation)) + np.random.default_rng(seed).normal(0.0, 0.2, t.size)
                steady += stationarity(t, x, 0.0).steady
                steady_at_3t += stationarity(t, x, 0.0, remnant_errors=np.inf).steady
            self.assertGreaterEqual(steady, least_steady, relaxation)
            self.assertLessEqual(steady_at_3t, most_at_3t, relaxation)
        x = 10.0 * (1.0 - np.exp(-t / 50.0)) + np.random.default_rng(0).normal(0.0, 0.2, t.size)
        self.assertEqual(stationarity(t, x, 0.0).verdict, "not_reached")

    def test_bad_input_is_refused_by_name(self):
        with self.assertRaisesRegex(ValueError, "NaN"):
            stationarity(np.arange(100.0), np.full(100, np.nan), 0.0)
        with self.assertRaisesRegex(ValueError, "one length"):
            stationarity(np.arange(100.0), np.zeros(99), 0.0)
        self.assertIsNone(fit_approach(np.arange(5.0), np.arange(5.0), 0.0))


if __name__ == "__main__":
    unittest.main()
