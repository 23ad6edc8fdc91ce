"""campaigns/table_report.py's theta_max row on synthetic runs: each pour by
its longest run, the bracket above the highest steady tilt."""
import pathlib
import sys
import unittest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "campaigns"))
import table_report as tr  # noqa: E402


def run(n, tilt, seed, state, time=1020.0):
    return {"point": f"n{n}-t{tilt}-s{seed}-{time:g}", "settings": {"pile_count": n, "seed": seed},
            "tilt_deg": float(tilt), "state": state, "simulated_time": time}


class ThetaMax(unittest.TestCase):
    def test_a_pour_counts_by_its_longest_run(self):
        froude = {"points": [run(6000, 24, 1, "accelerating", 320.0)], "steady_runs": [run(6000, 24, 1, "steady")]}
        self.assertEqual([r["state"] for r in tr.longest_runs(froude)], ["steady"])

    def test_the_bracket_lies_above_the_highest_steady_tilt(self):
        runs = [run(6000, 20, 3, "accelerating"), run(6000, 24, 1, "steady"), run(6000, 25, 1, "steady"),
                run(6000, 25, 2, "accelerating"), run(6000, 26, 1, "accelerating"), run(2000, 24, 1, "steady")]
        self.assertEqual(tr.theta_max_brackets(runs), {2000: (24.0, None), 6000: (25.0, 26.0)})
        self.assertEqual(tr.mixed_tilts(runs), [(6000, 25.0)])

    def test_the_stationarity_test_decides_the_states_where_it_ran(self):
        runs = [run(6000, 24, 1, "steady"), run(6000, 25, 1, "steady"), run(6000, 26, 1, "steady")]
        tested = {runs[1]["point"]: "accelerating", runs[2]["point"]: "accelerating"}
        self.assertEqual(tr.theta_max_brackets(runs), {6000: (26.0, None)})
        self.assertEqual(tr.theta_max_brackets(runs, tested), {6000: (24.0, 25.0)})

    def test_a_tested_state_is_steady_only_by_the_test_and_accelerating_only_beyond_the_trend(self):
        from types import SimpleNamespace as NS
        import stationarity_report as sr

        def row(state, v="steady", ke="steady"):
            return {"state": state, "v_x": NS(steady=v == "steady"), "KE": NS(steady=ke == "steady")}
        self.assertEqual(sr.tested_state(row("steady")), "steady")
        self.assertEqual(sr.tested_state(row("accelerating")), "steady", "the test decides steady")
        self.assertEqual(sr.tested_state(row("steady", ke="trend")), "unsettled")
        self.assertEqual(sr.tested_state(row("steady", v="trend")), "unsettled")
        self.assertEqual(sr.tested_state(row("accelerating", v="trend")), "accelerating")
        self.assertEqual(sr.tested_state(row("decelerating", v="trend")), "decelerating")

class RouteA(unittest.TestCase):
    def test_pours_that_disagree_are_named(self):
        froude = {"points": [run(1000, 24, 1, "steady", 320.0)],
                  "steady_runs": [run(2000, 24, 1, "steady"), run(2000, 24, 2, "decelerating"),
                                  run(500, 24, 1, "at_rest")]}
        rows = tr.rows_of(None, [], froude, [], {})
        row = [r for r in rows if r.quantity == "route A: N flowing at 24 deg"][0]
        self.assertEqual(row.ours, "flows: 1000; at rest: 500; pours disagree: 2000")


def stop_test(n, seed, h, rests):
    return {"point": f"slab-t24-n{n}-s{seed}", "settings": {"pile_count": n, "seed": seed}, "tilt_deg": 24.0,
            "height": {"mean": h}, "kinetic_energy": {"mean": 1e-8 if rests else 0.5, "error": 1e-9},
            "state": "at_rest" if rests else "steady"}


class HStop(unittest.TestCase):
    def test_the_bracket_over_pours(self):
        slab = [stop_test(500, 1, 2.7, True), stop_test(700, 1, 3.7, True), stop_test(1000, 1, 5.1, False)]
        pours = [stop_test(700, 2, 3.6, True), stop_test(1000, 2, 5.0, False), dict(stop_test(700, 2, 3.6, True),
                                                                                   tilt_deg=22.0)]
        row = [r for r in tr.rows_of(None, [], {}, [], {"slab": {24.0: slab}}, pours)
               if r.quantity == "h_stop(24 deg) [d]"][0]
        self.assertEqual(row.ours, "(3.60-3.70, 5.00-5.10] over 2 pours (the brackets' ends from pour to pour; "
                                   "seed 1: (3.70, 5.10] (bracket))")
        self.assertEqual(len(row.points), 5)  # the 22-deg test is not a 24-deg pour
        alone = [r for r in tr.rows_of(None, [], {}, [], {"slab": {24.0: slab}}) if r.quantity == "h_stop(24 deg) [d]"]
        self.assertEqual(alone[0].ours, "(3.70, 5.10] (bracket)")


class PoursColumn(unittest.TestCase):
    def test_the_flow_lines_pours_are_counted_per_height(self):
        from report_common import pours_text

        def s(n, tilt, seed):
            return {"settings": {"pile_count": n, "seed": seed}, "tilt_deg": tilt}
        # A height's three pours: its lowerings (from 26 deg) and stop tests at two tilts, one seed each there.
        points = [s(2000, 26, 1), s(2000, 26, 2), s(2000, 26, 3), s(2000, 22, 1), s(2000, 23, 2)]
        self.assertEqual(pours_text(points), "1-3", "by setting (N, tilt)")
        self.assertEqual(pours_text(points, by_height=True), "3")
        self.assertEqual(pours_text(points + [s(3000, 24, 1)], by_height=True), "1-3")


class HStopSentence(unittest.TestCase):
    def test_the_fits_h_stop_is_stated_beside_the_bracket(self):
        from types import SimpleNamespace

        fit = SimpleNamespace(theta_1=19.6, theta_2=28.5, length=8.5, errors=lambda: (0.2, 0.4, 0.6),
                              h_stop=lambda theta: 4.5, h_stop_error=lambda theta: 0.2)
        text = tr.conclusions(fit, {}, {})["h_stop"]
        target = tr.PAPER_H_STOP_24
        self.assertIn(f"h_stop(24 deg) = 4.50 ± 0.20 d: {4.5 - target:+.2f} d from the paper's", text)
        self.assertIn(f"{(4.5 - target) / 0.2:+.1f} sigma", text)
        self.assertEqual(tr.conclusions(None, {}, {})["h_stop"], "", "no fit, no bracket: nothing to say")


class Readings(unittest.TestCase):
    def test_faster_or_slower_follows_the_sign_and_close_only_within_the_agreement_level(self):
        self.assertEqual(tr.evidence_text(1.0, 5.0, 2.0, 10.0), "", "the surface velocity is nearer: no reading")
        near = tr.evidence_text(4.0, 30.0, 1.0, 8.0)
        self.assertIn("close to the depth average", near)
        self.assertIn("flows are faster", near)
        self.assertIn("flows are slower", tr.evidence_text(-4.0, -30.0, -1.0, -8.0))
        beyond = tr.evidence_text(4.0, 30.0, 2.4, 18.0)
        self.assertNotIn("close to the depth average", beyond)
        self.assertIn("neither velocity alone", beyond)

    def test_a_steady_row_with_failing_or_untested_flows_is_named(self):
        from report_common import Row
        points = tuple({"point": p} for p in ("a", "b", "c"))
        row = Row("h", "1", "2", "x", points=points, steady_claim=True)
        self.assertIn("Every value", tr.transient_text([row], {"a": True, "b": True, "c": True}))
        self.assertIn("1 of 3 of its tested flows fail it", tr.transient_text([row], {"a": True, "b": True, "c": False}))
        self.assertIn("all 3 of its flows fail it", tr.transient_text([row], {"a": False, "b": False, "c": False}))
        self.assertIn("1 of its 3 flows not tested", tr.transient_text([row], {"a": True, "b": True}))
        self.assertIn("Every value", tr.transient_text([Row("h", "1", "2", "x", points=points)], {}),
                      "a row not built on steady flows is not weighed")


if __name__ == "__main__":
    unittest.main()
