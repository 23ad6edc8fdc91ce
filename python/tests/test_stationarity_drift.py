"""campaigns/stationarity_report.py's look at what moves while a long
pour drifts: the long-block check of a mean's error bar and the co-movement
of two series, on series whose correlations are known by construction."""
import pathlib
import sys
import tempfile
import unittest

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "campaigns"))
import stationarity_report as sr  # noqa: E402

DT = 0.5  # [tau], the summaries' trace blocks


def ar1(rng, n, correlation_time, dt=DT):
    """A unit-variance AR(1) series of the given correlation time [tau]."""
    a = np.exp(-dt / correlation_time)
    x = np.empty(n)
    x[0] = rng.normal()
    noise = rng.normal(size=n) * np.sqrt(1.0 - a * a)
    for k in range(1, n):
        x[k] = a * x[k - 1] + noise[k]
    return x


class LongBlockRatioTest(unittest.TestCase):
    def ratios(self, slow_amplitude, slope=0.0, pours=40):
        rng = np.random.default_rng(3)
        t = np.arange(0.0, 3000.0, DT)  # 12 long blocks of 250 tau
        out = []
        for _ in range(pours):
            x = ar1(rng, t.size, 5.0) + slow_amplitude * ar1(rng, t.size, 300.0) + slope * t
            ratio, blocks = sr.long_block_ratio(t, x, DT)
            self.assertEqual(blocks, 12)
            out.append(ratio)
        return np.array(out)

    def test_near_one_when_the_block_averaging_sees_every_correlation(self):
        # A 5-tau correlation: the block averaging's largest blocks (1/16 of the window) are far longer.
        self.assertAlmostEqual(float(np.median(self.ratios(0.0))), 1.0, delta=0.15)

    def test_a_trend_does_not_count(self):
        # 0.1 per 100 tau: 3 times the fast part's amplitude over the window.
        self.assertAlmostEqual(float(np.median(self.ratios(0.0, slope=1e-3))), 1.0, delta=0.15)

    def test_above_one_when_a_slow_correlation_escapes_it(self):
        # A 300-tau component as strong as the fast one: longer than the block
        # averaging's largest blocks (128 tau), it dominates the long means.
        self.assertGreater(float(np.median(self.ratios(1.0))), 1.15)

    def test_too_few_long_blocks_give_none(self):
        t = np.arange(0.0, 900.0, DT)
        self.assertEqual(sr.long_block_ratio(t, np.sin(t), DT), (None, 3))


class ComovementTest(unittest.TestCase):
    def test_the_correlation_of_the_block_means(self):
        rng = np.random.default_rng(5)
        t = np.arange(0.0, 1000.0, DT)
        a = ar1(rng, t.size, 30.0)
        self.assertAlmostEqual(sr.comovement(t, a, 2.0 * a + 1.0, DT), 1.0)
        self.assertAlmostEqual(sr.comovement(t, a, -a, DT), -1.0)
        self.assertLess(abs(sr.comovement(t, a, ar1(rng, t.size, 30.0), DT)), 0.4)


def averages(v, error):
    """A steady summary's four time averages: v_x = v, its surface twice it, h = 10 v, phi = 0.56."""
    return {key: {"mean": m, "error": error} for key, m in
            (("mean_velocity", v), ("surface_velocity", 2.0 * v), ("height", 10.0 * v), ("bulk_volume_fraction", 0.56))}


class LongerRowsTest(unittest.TestCase):
    def test_each_long_pour_against_its_short_run(self):
        runs = {"froude_steady": [], "froude_long": []}
        for campaign, point, v, error, window in (("froude_steady", "n6000-t24-s1", 4.0, 0.03, [340, 1020]),
                                                  ("froude_steady", "n6000-t24-s2", 4.0, 0.03, [340, 1020]),
                                                  ("froude_long", "n6000-t24-s1-long", 4.1, 0.04, [840, 2520])):
            runs[campaign].append({"point": point, "state": "steady", "window": window, **averages(v, error)})
        rows = sr.longer_rows(runs["froude_steady"], runs["froude_long"])
        # Only the pour run longer: each average 2.5 % above the short run's, over errors of 0.03 and
        # 0.04 (0.05 combined): v_x 0.1 (2 sigma), its surface 0.2 (4), h 1.0 (20); phi unmoved.
        self.assertEqual(rows, [["n6000-t24-s1-long", "340-1020", "840-2520", "+2.50 % (+2.0 sigma)",
                                 "+2.50 % (+4.0 sigma)", "+2.50 % (+20.0 sigma)", "+0.00 % (+0.0 sigma)"]])


class DriftFigureTest(unittest.TestCase):
    def test_drawn_only_from_pours_that_keep_the_contacts(self):
        t = np.arange(0.0, 1500.0, DT)
        trace = {"block": DT, "start_time": list(t), "mean_velocity_x": list(5.0 + 0.01 * np.sin(t / 100.0))}
        without = {"point": "a", "state": "steady", "tilt_deg": 24.0, "trace": trace}
        with_contacts = {"point": "b", "state": "steady", "tilt_deg": 24.0,
                         "trace": dict(trace, contacts_per_particle=list(1.0 - 0.002 * np.sin(t / 100.0)))}
        with tempfile.TemporaryDirectory() as tmp:
            path = pathlib.Path(tmp) / "long_pours.png"
            self.assertFalse(sr.drift_figure([without], path))
            self.assertFalse(path.exists())
            self.assertTrue(sr.drift_figure([without, with_contacts], path))
            self.assertGreater(path.stat().st_size, 1000)



class LongRatiosText(unittest.TestCase):
    def test_the_error_bars_are_said_short_only_when_the_median_ratio_is_above_one(self):
        self.assertIn("can be short by about that factor", sr.long_ratios_text([0.9, 1.4, 1.8]))
        self.assertIn("the block errors caught the slow correlations", sr.long_ratios_text([0.7, 0.9, 1.2]))
        self.assertEqual(sr.long_ratios_text([]), "no point holds four long blocks yet")

    def test_the_run_ends_name_the_commonest_and_the_others_by_n(self):
        def run(n, end):
            return {"simulated_time": end, "settings": {"pile_count": n}}
        runs = [run(2000, 2520.0), run(3000, 2520.0), run(8000, 3020.0)]
        self.assertEqual(sr.run_ends_text(runs), "2520 tau (3020 for N = 8000)")
        self.assertEqual(sr.run_ends_text(runs[:2]), "2520 tau")


if __name__ == "__main__":
    unittest.main()
