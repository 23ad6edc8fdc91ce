"""The flow rule's points from their pours (campaigns/froude_report.py): a
pour counts by its longest run and only when that run passes the
stationarity test; the pours of one N and tilt combine to their mean, with
the larger of the propagated errors and their scatter."""
import json
import math
import pathlib
import sys
import tempfile
import unittest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "campaigns"))

import froude_report as fr  # noqa: E402
import report_common  # noqa: E402


def run(point, seed, time, v, error=0.01, n=4500, tilt=21.0):
    est = {"mean": v, "error": error}
    return {"point": point, "settings": {"pile_count": n, "seed": seed}, "tilt_deg": tilt, "simulated_time": time,
            "height": {"mean": 20.0, "error": 0.01}, "surface_velocity": est, "mean_velocity": est}


class FroudePours(unittest.TestCase):
    def test_a_pour_counts_by_its_longest_run_when_that_passes(self):
        runs = [run("short-s1", 1, 320.0, 1.0), run("long-s1", 1, 1020.0, 1.0), run("long-s2", 2, 1020.0, 1.2)]
        pours = fr.steady_pours(runs, {"short-s1": True, "long-s1": False, "long-s2": True})
        self.assertEqual([r["point"] for r in pours[(4500, 21.0)]], ["long-s2"],
                         "seed 1's 300 tau pass, but its 1000 tau (the same pour, longer) do not")
        self.assertEqual(fr.steady_pours(runs, {}), {}, "untested runs are not steady")

    def test_pours_combine_to_their_mean_with_their_scatter(self):
        runs = [run("a", 1, 1020.0, 1.0), run("b", 2, 1020.0, 1.2)]
        p = fr.pooled(4500, 21.0, runs)
        self.assertEqual(p["pours"], 2)
        self.assertAlmostEqual(p["surface_velocity"]["mean"], 1.1)
        scatter = math.sqrt(((1.0 - 1.1) ** 2 + (1.2 - 1.1) ** 2) / 1) / math.sqrt(2)
        self.assertAlmostEqual(p["surface_velocity"]["error"], scatter)
        agreeing = fr.pooled(4500, 21.0, [run("a", 1, 1020.0, 1.0, 0.05), run("b", 2, 1020.0, 1.0, 0.05)])
        self.assertAlmostEqual(agreeing["surface_velocity"]["error"], math.sqrt(2 * 0.05 ** 2) / 2,
                               msg="pours that agree keep their propagated error")
        self.assertIsNone(p["bulk_volume_fraction"], "a key a summary lacks is not pooled")
        with_phi = [dict(r, bulk_volume_fraction={"mean": phi, "error": 0.001}) for r, phi in zip(runs, (0.57, 0.58))]
        self.assertAlmostEqual(fr.pooled(4500, 21.0, with_phi)["bulk_volume_fraction"]["mean"], 0.575)

    def test_a_pour_run_longer_in_froude_long_replaces_its_froude_steady_run(self):
        results = pathlib.Path(tempfile.mkdtemp())
        for campaign, summaries in (("froude_steady", [run("n4500-t21-s1", 1, 1020.0, 1.0),
                                                       run("n4500-t21-s2", 2, 1020.0, 1.1)]),
                                    ("froude_long", [run("n4500-t21-s1-long", 1, 2520.0, 1.05)])):
            (results / campaign).mkdir()
            for s in summaries:
                (results / campaign / f"{s['point']}.json").write_text(json.dumps(s))
        runs = report_common.steady_flow_runs(results)
        self.assertEqual([s["point"] for s in runs], ["n4500-t21-s1-long", "n4500-t21-s2"])
        self.assertEqual(report_common.steady_flow_runs(results / "none"), [], "no campaign run yet: no runs")


def traced(point, seed, slow, error=0.01, window=(840.0, 2520.0), block=0.5):
    """A run whose summary keeps a 0.5-tau trace of mean v_x: white noise of
    the given block `error` over the window, plus a square wave of 250-tau
    half periods of amplitude `slow` (a correlation its block error misses)."""
    import numpy as np
    t = np.arange(0.0, window[1], block)
    rng = np.random.default_rng(seed)
    samples = int((window[1] - window[0]) / block)
    x = 1.0 + error * np.sqrt(samples) * rng.standard_normal(t.size) + slow * np.sign(np.sin(np.pi * (t - window[0] + 0.25) / 250.0))
    r = run(point, seed, window[1], float(x[t >= window[0]].mean()), error)
    r["window"] = list(window)
    r["trace"] = {"block": block, "start_time": t.tolist(), "mean_velocity_x": x.tolist()}
    return r


class LongBlockWidening(unittest.TestCase):
    def test_a_pour_with_a_slow_mode_is_widened_one_without_is_not(self):
        quiet, slow = traced("quiet", 1, 0.0), traced("slow", 2, 0.05)
        self.assertAlmostEqual(fr.long_block_factor(quiet), 1.0, delta=0.5)
        # Six long blocks alternating by +-0.05: their mean's error is ~0.05 / sqrt(6), 2 x the block error.
        self.assertGreater(fr.long_block_factor(slow), 1.6)
        self.assertIsNone(fr.long_block_factor(run("untraced", 3, 1020.0, 1.0)), "no trace: no factor")

    def test_a_run_without_a_trace_takes_the_largest_factor(self):
        pours = {(4500, 21.0): [traced("slow", 2, 0.05), run("untraced", 3, 1020.0, 1.0)]}
        wide, factors = fr.widened_pours(pours)
        slow_factor = factors["slow"]
        self.assertIsNone(factors["untraced"])
        for r in wide[(4500, 21.0)]:
            for key in fr.WIDENED:
                self.assertAlmostEqual(r[key]["error"], 0.01 * slow_factor)
        self.assertEqual(pours[(4500, 21.0)][1]["mean_velocity"]["error"], 0.01, "the pours given are not changed")

class ErrorSource(unittest.TestCase):
    def test_the_larger_of_the_pours_spread_and_a_pours_own_error_is_named(self):
        self.assertIn("the spread between pours, not a pour's own error bar", fr.error_setter_text([6.9, 2.0, 0.8]))
        self.assertIn("as large as the spread between pours", fr.error_setter_text([0.7, 1.0, 0.9]))
        self.assertIn("larger than the spread between pours (median ratio 0.30)", fr.error_setter_text([0.3, 0.2, 0.9]))
        self.assertIn("no point has two pours", fr.error_setter_text([]))

    def test_which_error_sets_betas_is_said_by_their_sizes(self):
        from types import SimpleNamespace
        fits = {"surface": SimpleNamespace(error=0.0136), "mean": SimpleNamespace(error=0.0092)}
        even = fr.error_source_text(fits, {"surface": (0.0132, 0.97), "mean": (0.0071, 0.97)})
        self.assertIn("about equally", even, "0.0132 against 0.0136 and 0.0071 against 0.0092")
        line = fr.error_source_text(fits, {"surface": (0.05, 0.97), "mean": (0.04, 0.97)})
        self.assertIn("the flow line's uncertainty (its fit's theta_1, theta_2 and l: the flow-line section), not the "
                      "velocities', sets beta's", line)
        errors = fr.error_source_text(fits, {"surface": (0.002, 0.97), "mean": (0.001, 0.97)})
        self.assertIn("the velocities' errors, not the flow line's uncertainty", errors)


if __name__ == "__main__":
    unittest.main()
