"""The reproduction report's template filling (campaigns/template.py) and its
verdict phrasings: a slot without a value, or a value without a slot, is an
error naming it; each verdict function's phrasing follows the numbers, both
ways; and the committed results file fills the committed templates into the
committed docs/reproduction.md."""
import json
import pathlib
import sys
import unittest
from types import SimpleNamespace

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "campaigns"))

import bases_report  # noqa: E402
import froude_report  # noqa: E402
import longbase_report  # noqa: E402
import profiles_report  # noqa: E402
import report  # noqa: E402
import stationarity_report  # noqa: E402
import table_report  # noqa: E402
from template import TemplateError, fill  # noqa: E402


class Filling(unittest.TestCase):
    def test_slots_take_their_numbers_with_their_format(self):
        self.assertEqual(fill("theta_1 = {theta_1:.2f} deg, {n_steady} steady", {"theta_1": 17.714, "n_steady": 9}),
                         "theta_1 = 17.71 deg, 9 steady")

    def test_a_missing_slot_is_an_error_naming_it(self):
        with self.assertRaisesRegex(TemplateError, r"no value for slot \{n_steady\}"):
            fill("{theta_1:.2f} and {n_steady}", {"theta_1": 1.0}, "flowline")

    def test_an_unused_value_is_an_error_naming_it(self):
        with self.assertRaisesRegex(TemplateError, r"never used, no slot \{theta_2\}"):
            fill("{theta_1:.2f}", {"theta_1": 1.0, "theta_2": 2.0})

    def test_a_value_the_format_cannot_take_names_its_slot(self):
        with self.assertRaisesRegex(TemplateError, r"\{level:g\}"):
            fill("KE > {level:g}", {"level": "1e-3"})

    def test_a_slot_needs_a_name(self):
        with self.assertRaises(TemplateError):
            fill("{} and {0}", {})

    def test_a_table_slot_gives_the_rows(self):
        self.assertEqual(fill("| a | b |\n|---|---|\n{rows}", {"rows": [[1, "x"], [2, "y"]]}),
                         "| a | b |\n|---|---|\n| 1 | x |\n| 2 | y |")

    def test_an_empty_paragraph_slot_leaves_no_blank_lines(self):
        self.assertEqual(fill("First.\n\n{optional}\n\nLast.", {"optional": ""}), "First.\n\nLast.")
        self.assertEqual(fill("First.\n\n{optional}\n\nLast.", {"optional": "Middle."}), "First.\n\nMiddle.\n\nLast.")


def thick(h, alpha, error, state="accelerating"):
    return {"h": h, "state": state, "bagnold": SimpleNamespace(alpha=alpha, alpha_error=error), "tilt": 24.0}


class Verdicts(unittest.TestCase):
    def test_states_count_the_steady_flows(self):
        self.assertEqual(profiles_report.states_text([thick(21, 1.2, 0.1), thick(28, 1.4, 0.1)]),
                         "None of them is steady: all of them are still accelerating over the window.")
        self.assertEqual(profiles_report.states_text([thick(21, 1.2, 0.1, "steady"), thick(28, 1.4, 0.1)]),
                         "1 of them is steady, 1 still accelerating over the window.")

    def test_alpha_grows_or_not_and_reaches_three_halves_or_not(self):
        said = profiles_report.alpha_text([thick(21, 1.2, 0.05), thick(28, 1.3, 0.05)])
        self.assertTrue(said.startswith("alpha grows with h and reaches 1.5 within 2 sigma in none of them"), said)
        said = profiles_report.alpha_text([thick(21, 1.5, 0.05), thick(28, 1.3, 0.05)])
        self.assertTrue(said.startswith("alpha does not grow steadily with h and reaches 1.5 within 2 sigma only "
                                        "at h = 21 d"), said)

    def test_the_steady_thick_flows_are_bagnold_or_not(self):
        self.assertIn("there the profile is not Bagnold", profiles_report.steady_bagnold_text([thick(28, 1.0, 0.05)]))
        self.assertIn("there the profile is Bagnold:", profiles_report.steady_bagnold_text([thick(28, 1.52, 0.05)]))
        self.assertEqual(profiles_report.steady_bagnold_text([]), "")

    def test_the_steady_thick_flows_are_near_theta_r_only_within_the_margin(self):
        from chute.analysis.flowline import theta_r
        fit = SimpleNamespace(theta_1=19.6, theta_2=28.5, length=8.5)
        at_rest_tilt = float(theta_r(28.0, fit.theta_1, fit.theta_2, fit.length))

        def flow(above):
            return dict(thick(28, 1.5, 0.05, "steady"), tilt=at_rest_tilt + above)
        self.assertIn("(all near theta_r", profiles_report.steady_bagnold_text([flow(0.5)], fit))
        self.assertIn("(none near theta_r", profiles_report.steady_bagnold_text([flow(1.5)], fit))
        self.assertIn("(1 of 2 near theta_r", profiles_report.steady_bagnold_text([flow(0.5), flow(1.5)], fit))
        self.assertNotIn("theta_r", profiles_report.steady_bagnold_text([flow(0.5)]), "no flow line: no claim")

    def test_dilatancy_holds_or_not(self):
        def at(tilt, phi):
            return {"tilt": tilt, "phi": (phi, 1.0)}
        self.assertTrue(profiles_report.dilatancy_text([at(20, 0.59), at(22, 0.58)]).startswith(
            "Bulk phi falls with the tilt"))
        self.assertTrue(profiles_report.dilatancy_text([at(20, 0.58), at(22, 0.59)]).startswith(
            "Bulk phi does not fall steadily"))

    def test_the_square_holds_within_the_errors_or_not(self):
        def p(exponent, error):
            return {"tx_exponent": SimpleNamespace(exponent=exponent, exponent_error=error)}
        self.assertIn("not equal to it within our errors", profiles_report.square_text([p(1.8, 0.02), p(1.9, 0.02)]))
        self.assertIn(", equal to it within our errors", profiles_report.square_text([p(1.99, 0.02), p(2.01, 0.02)]))
        self.assertIn("in 1 of 2", profiles_report.square_text([p(1.99, 0.02), p(1.8, 0.02)]))
        self.assertIn("1.80-1.99, 0.5-10.0 sigma from 2: at most 10 % from the paper's square",
                      profiles_report.square_text([p(1.99, 0.02), p(1.8, 0.02)]))

    def test_a_steady_flows_drift_is_set_beside_its_deviation(self):
        def flow(deviation, drift):
            return {"stress": {"mean_ratio": 0.4 + deviation, "tan": 0.4}, "inertia": (drift, 0.0)}
        self.assertEqual(profiles_report.drift_share_text(flow(-0.0016, -0.0009)),
                         "its slow drift would give -a / (g cos theta) = -0.0009 against the -0.0016 measured, "
                         "56% of it")
        self.assertTrue(profiles_report.drift_share_text(flow(-0.0016, 0.0004)).endswith(", the other sign"))

    def test_accelerating_flows_below_tan_theta_or_not(self):
        def r(dev):
            return {"stress": {"mean_ratio": 0.4 + dev, "tan": 0.4}}
        self.assertIn("lies below tan theta,", profiles_report.below_text([r(-0.01), r(-0.02)]))
        self.assertIn("lies below tan theta in 1 of them", profiles_report.below_text([r(-0.01), r(0.02)]))

    def test_a_base_brings_the_speed_down_to_the_rule_or_none_does(self):
        self.assertTrue(table_report.base_verdict([("slab", 2.2, 3.0), ("mono", 1.7, 2.5)]).startswith(
            "None of the 2 base constructions"))
        self.assertTrue(table_report.base_verdict([("slab", 2.2, 3.0), ("mono", 0.7, 0.9)]).startswith(
            "1 of the 2 base constructions where it still flows after 300 tau (the base study: one pour each, not "
            "tested for stationarity) bring it down"))

    def test_a_flow_that_came_to_rest_when_run_longer_says_so(self):
        s = {"settings": {"pile_count": 2000}, "tilt_deg": 21.0}
        rest = lambda t: {"state": "at_rest", "simulated_time": t}  # noqa: E731
        later = {(2000, 21.0): [rest(2520.0), rest(2520.0), rest(1020.0)]}
        self.assertEqual(profiles_report.later_text(s, later),
                         "; run longer (3 pours, to 2520 tau), every pour came to rest")
        later[(2000, 21.0)].append({"state": "steady", "simulated_time": 2520.0})
        self.assertEqual(profiles_report.later_text(s, later), "", "one pour still flows: nothing to add")
        self.assertEqual(profiles_report.later_text(s, None), "")

    def test_the_base_moves_h_stop_more_than_the_speed_or_about_as_much(self):
        scored = [(0.0, "slab", 2.0, 3.0, True), (0.0, "mono", 4.0, 5.0, True)]
        self.assertIn("so the base moves h_stop 20.0 times as much as the speed",
                      bases_report.speeds_text(scored, [("slab", 2.0, 3.0), ("mono", 2.1, 3.1)]))
        self.assertIn("about as much as h_stop",
                      bases_report.speeds_text(scored, [("slab", 1.0, 3.0), ("mono", 2.0, 3.1)]))
        self.assertIn("so the base moves the speed 2.5 times as much as h_stop",
                      bases_report.speeds_text(scored, [("slab", 1.0, 3.0), ("mono", 3.5, 3.1)]))

    def test_what_the_piles_above_theta_2_did(self):
        fit = SimpleNamespace(theta_2=27.0)
        self.assertEqual(froude_report.above_theta_2_text([{"tilt_deg": 24.0, "state": "steady"}], fit),
                         "no pile of this grid was tilted that far")
        self.assertEqual(froude_report.above_theta_2_text([{"tilt_deg": 28.0, "state": "accelerating"}], fit),
                         "all 1 piles measured there flow")
        self.assertIn("came to rest", froude_report.above_theta_2_text([{"tilt_deg": 28.0, "state": "at_rest"}], fit))

    def test_the_points_called_steady_that_fail(self):
        self.assertEqual(stationarity_report.not_passing_text([]), "none fails the test")
        self.assertEqual(stationarity_report.not_passing_text([("froude", "n1"), ("froude", "n2"), ("long", "n1")]),
                         "3 do not pass (froude 2, long 1; the table shows which)")
        self.assertEqual(stationarity_report.not_passing_text([("froude", "n1")]),
                         "1 does not pass (froude 1; the table shows which)")

    def test_the_settled_pile_at_rest_or_not(self):
        self.assertIn("is not at rest", longbase_report.at_rest_text(1e-2))
        self.assertIn("pile is at rest", longbase_report.at_rest_text(1e-6))


class CommittedDocument(unittest.TestCase):
    def test_the_results_file_fills_the_templates_into_the_document(self):
        computed = json.loads((ROOT / "docs" / "reproduction" / "results.json").read_text())
        self.assertEqual(report.document(computed), (ROOT / "docs" / "reproduction.md").read_text())


if __name__ == "__main__":
    unittest.main()
