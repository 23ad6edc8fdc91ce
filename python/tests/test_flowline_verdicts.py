"""The flow-line section's use of the one stop rule (campaigns/flowline_report.py):
a point's bracket and height follow its verdicts' calls, a marginal
verdict's flip refits the line on copies (the points themselves are left as
they were), and a held stop test stands in for its 300-tau run."""
import copy
import json
import pathlib
import sys
import tempfile
import unittest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "campaigns"))

import flowline_report as fr  # noqa: E402

from chute.analysis import criteria  # noqa: E402
from chute.analysis.flowline import theta_r  # noqa: E402
from chute.analysis.stop_rule import stop_verdict  # noqa: E402

REST = criteria.REST_KINETIC_ENERGY
LINE = (20.0, 28.0, 8.0)  # theta_1, theta_2, l of the synthetic points


def stop_point(n, height, marginal_at=None):
    """Stop tests 1 deg apart around theta_r(height) of LINE: stopped below, flowing above;
    the test at `marginal_at` is within a factor of 3 of the rest level (on the stopped side)."""
    edge = float(theta_r(height, *LINE))
    runs = []
    for tilt in range(18, 30):
        ke = 0.01 * REST if tilt < edge else 100 * REST
        if tilt == marginal_at:
            ke = 0.5 * REST
        runs.append((float(tilt), height, stop_verdict(ke)))
    return fr.settle(fr.FlowPoint(n, "stop tests", runs=runs, seeds={1}))


class FlowLineVerdicts(unittest.TestCase):
    def points(self, marginal_at=None):
        heights = {300: 2.0, 700: 4.0, 1000: 6.0, 1500: 9.0, 2000: 12.0, 3000: 18.0}
        return {n: stop_point(n, h, marginal_at if n == 1000 else None) for n, h in heights.items()}

    def test_brackets_and_heights_follow_the_calls(self):
        stops = self.points()
        p = stops[1000]
        edge = float(theta_r(6.0, *LINE))
        self.assertLess(p.bracket.stopped, edge)
        self.assertGreater(p.bracket.flowing, edge)
        self.assertEqual(p.bracket.flowing - p.bracket.stopped, 1.0)
        self.assertEqual(p.height, 6.0)

    def test_a_flip_refits_on_copies_and_moves_the_bracket(self):
        stops = self.points(marginal_at=23)  # theta_r(6 d) of LINE is 23.9: 23 stopped, provisionally
        self.assertEqual((stops[1000].bracket.stopped, stops[1000].bracket.flowing), (23.0, 24.0))
        fit, _ = fr.flow_line_fit(fr.chosen_points({}, stops))
        flips = fr.marginal_flips({}, {n: [p] for n, p in stops.items()})
        self.assertEqual(len(flips), 1)
        f = flips[0]
        self.assertEqual((f.n, f.source, f.tilt, f.verdict.stopped), (1000, "stop tests, seed 1", 23.0, True))
        self.assertEqual((stops[1000].bracket.stopped, stops[1000].bracket.flowing), (23.0, 24.0),
                         "the flip works on copies")
        self.assertIsNotNone(f.fit)
        self.assertGreater(f.fit.chi2_per_dof, fit.chi2_per_dof,
                           "the flip takes one height's bracket off the line the others lie on")
        row = fr.flip_rows(flips, fit)[0]
        self.assertEqual(row[:3], [1000, "stop tests, seed 1", "23"])
        self.assertIn(f"({f.fit.theta_1 - fit.theta_1:+.2f})", row[5])
        d = f.fit.theta_1 - fit.theta_1
        self.assertIn(f"theta_1 by {d:+.2f} to {d:+.2f} deg", fr.flip_range_text(flips, fit))
        self.assertEqual(fr.flip_range_text([], fit), "")

    def test_a_decided_verdict_is_not_flipped(self):
        self.assertEqual(fr.marginal_flips({}, {n: [p] for n, p in self.points().items()}), [])

    def test_the_marginal_text_counts(self):
        self.assertIn("None of the 12", fr.marginal_text([], 12))
        stops = self.points(marginal_at=23)
        flips = fr.marginal_flips({}, {n: [p] for n, p in stops.items()})
        self.assertTrue(fr.marginal_text(flips, 72).startswith("1 of the 72"))



def stop_summary(n, seed, tilt, kinetic, height=3.0):
    """A stop test's summary: its kinetic energy per particle over the window, and its height."""
    return {"point": f"t{tilt}-n{n}-s{seed}", "settings": {"pile_count": n, "seed": seed}, "tilt_deg": float(tilt),
            "height": {"mean": height}, "kinetic_energy": {"mean": kinetic}, "state": "at_rest" if kinetic < REST else "steady",
            "simulated_time": 310.0}


class StopTestPours(unittest.TestCase):
    def test_each_seed_is_a_pour_and_its_other_pours_enter_the_fit(self):
        # Seed 1 stops at 25 and flows at 26; seed 2 stops at 24 and flows at 25; seed 3 as seed 1,
        # from the three folders stop tests come from. A held run stands in for seed 2's test at 24 only.
        runs = {"stops": [(1, 25, 0.01), (1, 26, 100.0)], "seeds": [(2, 24, 0.01), (3, 24, 0.01)],
                "stops_pours": [(2, 25, 100.0), (3, 25, 0.01), (3, 26, 100.0)], "bases": [(1, 24, 0.01)]}
        with tempfile.TemporaryDirectory() as tmp:
            root = pathlib.Path(tmp)
            for folder, tests in runs.items():
                (root / folder).mkdir()
                for seed, tilt, ke in tests:
                    s = stop_summary(500, seed, tilt, ke * REST)
                    name = f"slab-t{tilt}-n500-s{seed}" if folder == "bases" else s["point"]
                    s["point"] = name
                    (root / folder / f"{name}.json").write_text(json.dumps(s))
            (root / "stops_held").mkdir()
            held = stop_summary(500, 2, 24, 0.02 * REST)
            held["simulated_time"] = 1010.0
            (root / "stops_held" / "held-t24-n500-s2.json").write_text(json.dumps(held))
            # A shorter held run of the same test (loaded after it by name) does not stand in.
            shorter = stop_summary(500, 2, 24, 0.5 * REST)
            shorter["simulated_time"] = 610.0
            (root / "stops_held" / "zz-held-t24-n500-s2.json").write_text(json.dumps(shorter))
            stop_pours = fr.stop_test_pours(root)
        self.assertEqual([min(p.seeds) for p in stop_pours[500]], [1, 2, 3])
        self.assertEqual([str(p.bracket) for p in stop_pours[500]], ["(25, 26] deg", "(24, 25] deg", "(25, 26] deg"])
        self.assertEqual([len(p.runs) for p in stop_pours[500]], [3, 2, 3])
        self.assertEqual([len(p.held) for p in stop_pours[500]], [0, 1, 0], "the held run is seed 2's")
        self.assertEqual(stop_pours[500][1].runs[0][2].verdict, "stopped")
        chosen = fr.chosen_points({}, fr.firsts(stop_pours))
        self.assertEqual(fr.more_pours(chosen, {}, stop_pours), stop_pours[500][1:])
        self.assertEqual(fr.fitted_points({}, stop_pours), stop_pours[500])
        self.assertEqual(fr.pours_text(stop_pours[500][0], stop_pours[500][1:]),
                         "(25, 26]; seed 2: (24, 25]; seed 3: (25, 26]")


def lowering_summary(n, seed, stop_below, height=10.0):
    """A lowering from 26 deg, 1 deg a segment: flowing down to stop_below + 1, at rest from stop_below on."""
    segments = [{"tilt": float(t), "height": height, "kinetic_end": 0.01 * REST if t <= stop_below else 100 * REST,
                 "stopped": t <= stop_below} for t in range(26, 17, -1)]
    return {"point": f"thick-n{n}-s{seed}", "settings": {"pile_count": n, "seed": seed}, "segments": segments}


class LoweringPours(unittest.TestCase):
    def test_each_pour_is_a_point_and_a_held_run_stands_in_for_its_own_pour_only(self):
        with tempfile.TemporaryDirectory() as tmp:
            root = pathlib.Path(tmp)
            for folder in ("flowline", "flowline_held"):
                (root / folder).mkdir()
            for seed, stop in ((1, 19), (2, 18), (3, 19)):
                (root / "flowline" / f"thick-n7000-s{seed}.json").write_text(json.dumps(lowering_summary(7000, seed, stop)))
            # The held run of seed 1's pour stops one degree higher.
            (root / "flowline_held" / "held-n7000.json").write_text(json.dumps(lowering_summary(7000, 1, 20)))
            pours = fr.lowering_pours(root)
        self.assertEqual([min(p.seeds) for p in pours[7000]], [1, 2, 3])
        self.assertEqual([str(p.bracket) for p in pours[7000]], ["(20, 21] deg", "(18, 19] deg", "(19, 20] deg"])
        chosen = [pours[7000][0]]
        self.assertEqual(fr.more_pours(chosen, pours), pours[7000][1:])
        self.assertEqual(fr.pours_text(pours[7000][0], pours[7000][1:]), "(20, 21]; seed 2: (18, 19]; seed 3: (19, 20]")
        self.assertIn("Up to 3 seeds per height", fr.error_basis(pours[7000]))
        self.assertEqual(fr.fitted_points(pours, {}), pours[7000])
        self.assertIn("One seed per height", fr.error_basis(chosen))

    @staticmethod
    def seed_1_pours_with_held(*held):
        """lowering_pours over seed 1's N = 7000 lowering (at rest from 19 deg) and `held` lowerings of it."""
        with tempfile.TemporaryDirectory() as tmp:
            root = pathlib.Path(tmp)
            for folder in ("flowline", "flowline_held"):
                (root / folder).mkdir()
            (root / "flowline" / "thick-n7000.json").write_text(json.dumps(lowering_summary(7000, 1, 19)))
            for name, s in held:
                (root / "flowline_held" / f"{name}.json").write_text(json.dumps(s))
            return fr.lowering_pours(root)

    def test_of_two_held_lowerings_of_a_pour_the_longer_stands_in(self):
        short, long = lowering_summary(7000, 1, 20), lowering_summary(7000, 1, 21)
        short["simulated_time"], long["simulated_time"] = 2920.0, 4790.0
        pours = self.seed_1_pours_with_held(("b-short", short), ("a-long", long))
        self.assertEqual(str(pours[7000][0].bracket), "(21, 22] deg")

    def test_a_pour_held_at_20_deg_until_at_rest_stands_in_though_shorter(self):
        held21, held20 = lowering_summary(7000, 1, 19), lowering_summary(7000, 1, 20)
        held21.update(point="held21-thick-n7000-s1", simulated_time=4620.0)
        held20.update(point="held20-thick-n7000-s1", simulated_time=3900.0)
        pours = self.seed_1_pours_with_held(*((s["point"], s) for s in (held21, held20)))
        self.assertEqual(str(pours[7000][0].bracket), "(20, 21] deg")
        self.assertEqual(fr.held_rank({"point": "held-thick-n6000"}), 0)
        self.assertEqual(fr.held_rank({"point": "thick-n6000"}), -1)

    def test_every_pours_marginal_verdict_is_flipped_with_the_fit_over_every_pour(self):
        # Five heights, three pours each; seed 2's pour at N = 7000 has a marginal call at 19 deg.
        stops_at = {3000: 22, 5000: 20, 7000: 19, 9000: 18, 12000: 18}
        heights = {3000: 4.0, 5000: 6.0, 7000: 8.0, 9000: 10.0, 12000: 14.0}
        with tempfile.TemporaryDirectory() as tmp:
            root = pathlib.Path(tmp)
            (root / "flowline").mkdir()
            for n, stop in stops_at.items():
                for seed in (1, 2, 3):
                    s = lowering_summary(n, seed, stop - (seed == 3), heights[n])
                    if n == 7000 and seed == 2:
                        marginal = next(seg for seg in s["segments"] if seg["tilt"] == 19.0)
                        marginal["kinetic_end"] = 0.5 * REST  # within the factor of the rest level
                    (root / "flowline" / f"thick-n{n}-s{seed}.json").write_text(json.dumps(s))
            pours = fr.lowering_pours(root)
        self.assertTrue(pours[7000][1].runs[7][2].marginal)
        flips = fr.marginal_flips(pours, {})
        self.assertEqual([(f.n, f.source, f.tilt) for f in flips], [(7000, "lowering, seed 2", 19.0)])
        # The refit is the fit over every pour with that one call flipped, and works on copies.
        flipped = copy.deepcopy(pours)
        tilt, height, verdict = flipped[7000][1].runs[7]
        flipped[7000][1].runs[7] = (tilt, height, verdict.flipped())
        fr.settle(flipped[7000][1])
        want, _ = fr.flow_line_fit(fr.fitted_points(flipped, {}))
        self.assertEqual(len(fr.fitted_points(pours, {})), 15)
        self.assertAlmostEqual(flips[0].fit.theta_1, want.theta_1, places=12)
        # Provisionally stopped at 19 deg; flipped, it flows there and stops at 18.
        self.assertEqual((verdict.stopped, str(pours[7000][1].bracket)), (True, "(19, 20] deg"))
        self.assertEqual(str(flipped[7000][1].bracket), "(18, 19] deg")


if __name__ == "__main__":
    unittest.main()
