"""The one stop rule (chute.analysis.stop_rule): each branch, the flip of a
marginal verdict, and the trend's standard error against a least-squares
fit of a series whose noise is known."""
import math
import unittest

import numpy as np

from chute.analysis import criteria
from chute.analysis.stop_rule import FLOWING, MARGINAL, STOPPED, stop_verdict, trend_z

REST = criteria.REST_KINETIC_ENERGY


class StopRuleTest(unittest.TestCase):
    def test_far_below_the_rest_level_is_stopped_when_it_showed_it(self):
        v = stop_verdict(0.1 * REST)
        self.assertEqual((v.verdict, v.stopped), (STOPPED, True))
        late = stop_verdict(0.1 * REST, came_to_rest=False)
        self.assertEqual((late.verdict, late.stopped), (MARGINAL, True))
        self.assertIn("too late", late.reason)

    def test_within_the_factor_either_side_is_marginal_on_its_side(self):
        f = criteria.MARGINAL_FACTOR
        below, above = stop_verdict(0.5 * REST), stop_verdict(1.8 * REST)
        self.assertEqual((below.verdict, below.stopped), (MARGINAL, True))
        self.assertEqual((above.verdict, above.stopped), (MARGINAL, False))
        self.assertEqual(stop_verdict(1.01 * REST / f).verdict, MARGINAL)
        self.assertEqual(stop_verdict(0.99 * REST / f).verdict, STOPPED)
        self.assertEqual(stop_verdict(0.99 * REST * f).verdict, MARGINAL)
        self.assertEqual(stop_verdict(1.01 * REST * f).verdict, FLOWING)
        falling = stop_verdict(1.8 * REST, trend=-2.0)
        self.assertEqual((falling.verdict, falling.stopped), (MARGINAL, True))
        self.assertIn("decelerating", falling.reason)

    def test_a_deceleration_far_above_rest_is_marginal_flowing_and_says_its_significance(self):
        ke = 500 * REST
        significant = stop_verdict(ke, trend=-1.0, kinetic_error=0.01 * ke)
        self.assertEqual((significant.verdict, significant.stopped), (MARGINAL, False))
        self.assertNotIn("noise", significant.reason)
        noisy = stop_verdict(ke, trend=-1.0, kinetic_error=1.0 * ke)
        self.assertEqual((noisy.verdict, noisy.stopped), (MARGINAL, False))
        self.assertIn("within its noise", noisy.reason)
        unknown = stop_verdict(ke, trend=-1.0)
        self.assertEqual((unknown.verdict, unknown.stopped), (MARGINAL, False))
        mild = stop_verdict(ke, trend=-0.5 * criteria.TREND, kinetic_error=0.01 * ke)
        self.assertEqual(mild.verdict, FLOWING)
        rising = stop_verdict(ke, trend=+2.0, kinetic_error=0.01 * ke)
        self.assertEqual(rising.verdict, FLOWING)

    def test_only_a_marginal_verdict_flips(self):
        v = stop_verdict(0.5 * REST)
        self.assertFalse(v.flipped().stopped)
        self.assertIn("flipped", v.flipped().reason)
        with self.assertRaises(ValueError):
            stop_verdict(10 * REST * criteria.MARGINAL_FACTOR).flipped()

    def test_bad_kinetic_energy_is_refused(self):
        for bad in (-1.0, float("nan"), float("inf")):
            with self.assertRaises(ValueError):
                stop_verdict(bad)

    def test_the_changes_error_is_sqrt12_times_the_means(self):
        # White noise about a slope: the least-squares change over the window
        # scattered over many series against trend_z's estimate from the mean's error.
        rng = np.random.default_rng(7)
        n, sigma, mean = 400, 0.3, 2.0
        t = np.linspace(0.0, 1.0, n)
        changes = []
        for _ in range(2000):
            y = mean + sigma * rng.standard_normal(n)
            changes.append(np.polyfit(t, y, 1)[0] * (t[-1] - t[0]))
        measured = float(np.std(changes))
        mean_error = sigma / math.sqrt(n)
        predicted = math.sqrt(12.0) * mean_error
        self.assertAlmostEqual(measured / predicted, 1.0, delta=0.05)
        # and so a change of 3 predicted errors is 3 sigma
        self.assertAlmostEqual(trend_z(-3 * predicted / mean, mean, mean_error), -3.0, places=9)
        self.assertIsNone(trend_z(-0.5, mean, 0.0))



class SeriesVerdictTest(unittest.TestCase):
    """The rule at the end of a run's kinetic-energy series (stop_rule.series_verdict)."""
    t = np.arange(0.0, 200.0, 0.5)

    def verdict(self, ke):
        from chute.analysis.stop_rule import series_verdict
        return series_verdict(self.t, ke, window=40.0)

    def test_a_level_series_is_judged_by_its_level(self):
        self.assertEqual(self.verdict(np.full_like(self.t, 10 * REST)).verdict, FLOWING)
        self.assertEqual(self.verdict(np.full_like(self.t, 0.01 * REST)).verdict, STOPPED)
        ringing = self.verdict(np.full_like(self.t, 2 * REST))
        self.assertEqual((ringing.verdict, ringing.stopped), (MARGINAL, False))

    def test_a_pile_still_falling_is_marginal(self):
        # From 1e3 times the rest level down to 60 times it over the last 40 tau: decelerating, far above rest.
        v = self.verdict(1e3 * REST * np.exp(-(self.t - 160.0).clip(0.0) / 14.0))
        self.assertEqual((v.verdict, v.stopped), (MARGINAL, False))
        self.assertIn("decelerating", v.reason)

    def test_rest_not_held_for_the_last_min_rest_is_too_late_to_show(self):
        quiet = np.full_like(self.t, 0.01 * REST)
        self.assertEqual(self.verdict(quiet).verdict, STOPPED)
        # One burst above the rest level 7 tau before the end: the window's mean is still far below it.
        burst = np.where((self.t >= 192.0) & (self.t < 193.0), 2 * REST, quiet)
        v = self.verdict(burst)
        self.assertEqual((v.verdict, v.stopped), (MARGINAL, True))
        self.assertIn("too late", v.reason)
        early = np.where((self.t >= 180.0) & (self.t < 181.0), 2 * REST, quiet)
        self.assertEqual(self.verdict(early).verdict, STOPPED, "a burst before the last MIN_REST tau does not count")

    def test_bad_series_are_refused(self):
        from chute.analysis.stop_rule import series_verdict
        with self.assertRaises(ValueError):
            series_verdict([0.0, 1.0], [1.0, 1.0], 10.0)
        with self.assertRaises(ValueError):
            series_verdict(self.t, self.t[:-1], 10.0)
        with self.assertRaises(ValueError):
            series_verdict(self.t, np.full_like(self.t, np.nan), 10.0)


if __name__ == "__main__":
    unittest.main()
