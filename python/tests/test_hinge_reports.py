"""Two verdicts of docs/reproduction.md that follow their numbers, each
tested both ways: whether the paper's setting changes a stop test's call
(campaigns/paper_checks_report.py), and whether route B's rheology scaled
by theta - theta_r collapses as the paper's Fig. 14 (campaigns/profiles_report.py)."""
import pathlib
import sys
import unittest
from types import SimpleNamespace

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "campaigns"))

import longbase_paper_report as lp  # noqa: E402
import longbase_report as lb  # noqa: E402
import paper_checks_report as pc  # noqa: E402
import profiles_report as pr  # noqa: E402


def stop_test(kinetic, n=300, tilt=22.0, time=1010.0, trend=0.0):
    return {"point": f"n{n}-t{tilt:g}", "settings": {"pile_count": n, "time_step": 1e-4, "skin": 0.05},
            "tilt_deg": tilt, "simulated_time": time, "kinetic_energy": {"mean": kinetic, "error": kinetic * 0.01},
            "kinetic_trend": trend}


class PaperChecks(unittest.TestCase):
    def test_the_same_call_at_both_settings_changes_no_conclusion(self):
        values = pc.section([stop_test(1e-9)], [stop_test(3e-4, time=310.0)], [stop_test(1e-12)])["values"]
        self.assertIn("Of these, 1 have the same call", values["differences"])
        self.assertIn("No conclusion of the flow line changes", values["differences"])
        self.assertEqual(values["rows"][0][:4], [300, "22", "marginal (provisionally flowing)", "stopped"])

    def test_calls_that_agree_while_one_is_marginal_are_said_to_be_provisional(self):
        # Held at `fast`: half the rest level, marginal (provisionally stopped); at `paper`: stopped.
        values = pc.section([stop_test(1e-9)], [stop_test(3e-4, time=310.0)], [stop_test(5e-5)])["values"]
        self.assertIn("Of these, 1 have the same call", values["differences"])
        self.assertIn("the agreement or the change there is of provisional calls", values["differences"])
        self.assertNotIn("No conclusion", values["differences"])

    def test_a_call_that_changes_is_named_with_both_verdicts(self):
        values = pc.section([stop_test(0.5)], [], [stop_test(1e-12)])["values"]
        self.assertIn("The call changes at N = 300 at 22 deg: stopped at `fast`, flowing at `paper`",
                      values["differences"])
        self.assertNotIn("No conclusion", values["differences"])

    def test_without_runs_at_the_paper_setting_the_section_says_so(self):
        self.assertEqual(pc.section([], [], [])["template"], "paper_checks_not_run")


def thick_flow(v, accuracy):
    est = lambda m: {"mean": m, "error": 0.01 * m}  # noqa: E731
    return {"point": "n6000-t24-s1", "settings": {"pile_count": 6000, "seed": 1, "accuracy": accuracy},
            "tilt_deg": 24.0, "window": [340.0, 1020.0], "height": est(28.5), "mean_velocity": est(v),
            "surface_velocity": est(1.7 * v), "bulk_volume_fraction": est(0.566), "kinetic_energy": est(0.5 * v * v)}


class ThickFlowAtBothSettings(unittest.TestCase):
    steady = staticmethod(lambda campaign, s: "steady")

    def test_agreeing_settings_are_said_to_agree(self):
        text = pc.thick_flow_text([thick_flow(7.5, "paper")], [thick_flow(7.5, "fast")], self.steady)
        self.assertIn("agree within 2 sigma in every quantity", text)
        self.assertIn("| mean v_x [sqrt(g d)] | 7.5 ± 0.075 | 7.5 ± 0.075 | +0 (+0.0 %, +0.0 sigma) |", text)

    def test_a_difference_is_named_in_percent(self):
        text = pc.thick_flow_text([thick_flow(7.0, "paper")], [thick_flow(7.5, "fast")], self.steady)
        self.assertIn("differ by more than 2 sigma in mean v_x (+7.1 %)", text)
        self.assertNotIn("agree", text)

    def test_a_difference_within_the_spread_between_pours_is_not_laid_to_the_setting(self):
        pours = [dict(thick_flow(v, "fast"), point=f"n6000-t24-s{k}", settings={"pile_count": 6000, "seed": k,
                                                                                 "accuracy": "fast"})
                 for k, v in ((1, 7.5), (2, 7.1), (3, 7.9))]  # sd 0.4: two pours differ by 0.57
        within = pc.thick_flow_text([thick_flow(7.0, "paper")], pours, self.steady)
        self.assertIn("| +0.5 (+7.1 %, +4.9 sigma) | +0.9 |", within)
        self.assertIn("Within 2 of that in each: the pours' spread accounts for the differences, and no difference "
                      "the setting makes is shown.", within)
        beyond = pc.thick_flow_text([thick_flow(6.0, "paper")], pours, self.steady)
        self.assertIn("Beyond 2 of that in mean v_x", beyond)
        self.assertAlmostEqual(pc.pair_spread(pours, "mean_velocity"), 0.4 * 2 ** 0.5)
        self.assertIsNone(pc.pair_spread(pours[:1], "mean_velocity"), "one pour has no spread")

    def test_without_the_paper_run_the_text_says_how_to_make_it(self):
        self.assertIn("campaigns/run.sh froude_paper", pc.thick_flow_text([], [thick_flow(7.5, "fast")]))


def segment(tilt, start, length, kinetic_end, stop_time=None):
    return {"tilt": tilt, "start": start, "end": start + length, "height": 27.5, "kinetic_end": kinetic_end,
            "kinetic_error": 0.01 * kinetic_end, "kinetic_mean": kinetic_end, "kinetic_trend": -0.1,
            "stopped": stop_time is not None, "stop_time": stop_time, "samples": int(round(10 * length))}


def lowering(point, segments, time_step=2.5e-3, skin=0.25):
    return {"point": point, "settings": {"pile_count": 6000, "seed": 1, "time_step": time_step, "skin": skin},
            "segments": segments}


class ThickFlowLineAtBothSettings(unittest.TestCase):
    short = lowering("thick-n6000", [segment(20.0, 770.0, 150.0, 0.6), segment(19.0, 920.0, 150.0, 1.8e-4)])
    fast_part = [segment(21.0, 620.0, 150.0, 4.6)]
    held = lowering("held-thick-n6000", fast_part + [segment(20.0, 770.0, 150.0, 0.6),
                                                      segment(19.0, 920.0, 1000.0, 0.0, stop_time=239.4)])

    def paper(self, kinetic_at_19, stop_time):
        return [lowering("lower-n6000", self.fast_part),
                lowering("paper-n6000", [segment(20.0, 770.0, 150.0, 0.7),
                                         segment(19.0, 920.0, 300.0, kinetic_at_19, stop_time)], 1e-4, 0.05)]

    def test_the_same_calls_leave_the_brackets_standing(self):
        text = pc.flowline_paper_text(self.paper(0.0, 260.0), [self.held], [self.short])
        self.assertIn("| 6000 | 19 | marginal (provisionally flowing) (150 tau; KE at end 0.00018) | stopped (1000 tau, "
                      "at rest after 239 tau; KE at end 0) | stopped (300 tau, at rest after 260 tau; KE at end 0) |",
                      text)
        self.assertIn("`paper`: dt = 0.0001 tau, skin 0.05 d", text)
        self.assertIn("lower-n6000's segments at 21-21 deg are held-thick-n6000's to every digit", text)
        self.assertIn("brackets at these heights stand at the paper's setting", text)
        self.assertNotIn("Marginal at the paper's setting", text)

    def test_brackets_resting_on_a_marginal_fast_call_are_not_said_to_stand(self):
        held = lowering("held-thick-n6000", self.fast_part + [segment(20.0, 770.0, 150.0, 2e-4),
                                                             segment(19.0, 920.0, 1000.0, 0.0, stop_time=239.4)])
        text = pc.flowline_paper_text(self.paper(0.0, 260.0), [held], [self.short])
        self.assertIn("the `fast` call it would confirm is not decided at N = 6000 at 20 deg (`fast` held is "
                      "marginal)", text)
        self.assertNotIn("stand at the paper's setting.", text)

    def test_a_call_that_changes_is_named(self):
        text = pc.flowline_paper_text(self.paper(5.0, None), [self.held], [self.short])
        self.assertIn("The call changes at the paper's setting at N = 6000 at 19 deg", text)

    def test_a_marginal_call_is_named_to_be_held_longer(self):
        runs = self.paper(2e-4, None)
        runs[1]["segments"][1]["still_time"] = 194.0
        text = pc.flowline_paper_text(runs, [self.held], [self.short])
        self.assertIn("still after 194 tau with its kinetic energy above the rest level (ringing)", text)
        self.assertIn("to be held longer there before the flow line's brackets at these heights can be said "
                      "to stand or move: N = 6000 at 19 deg (held 300 tau; provisionally flowing, where `fast` "
                      "held longer is stopped).", text)
        self.assertNotIn("The call changes", text)
        self.assertNotIn("stand at the paper's setting", text)

    def test_a_paper_pile_held_longer_gives_the_verdict(self):
        runs = self.paper(2e-4, None)
        runs.append(lowering("paper-n6000-held", [segment(19.0, 1220.0, 300.0, 1e-7, stop_time=120.0)], 1e-4, 0.05))
        text = pc.flowline_paper_text(runs, [self.held], [self.short])
        self.assertIn("| stopped (300 tau, at rest after 120 tau; KE at end 1e-07) |", text)
        self.assertIn("No decided call at the paper's setting differs", text)
        self.assertIn("The flow line's brackets at these heights stand at the paper's setting.", text)
        self.assertNotIn("Marginal at the paper's setting", text)
        runs[-1]["segments"][0].update(kinetic_end=2e-4, stopped=False, stop_time=None)
        self.assertIn("N = 6000 at 19 deg (held 600 tau; provisionally flowing",
                      pc.flowline_paper_text(runs, [self.held], [self.short]))

    def test_a_fast_part_with_other_bits_is_said_to_differ(self):
        runs = self.paper(0.0, 260.0)
        runs[0]["segments"] = [dict(self.fast_part[0], samples=1497)]  # fewer samples recorded: the same bits
        self.assertIn("are held-thick-n6000's to every digit", pc.flowline_paper_text(runs, [self.held], [self.short]))
        runs[0]["segments"] = [dict(self.fast_part[0], kinetic_end=4.7)]
        self.assertIn("differ from held-thick-n6000's", pc.flowline_paper_text(runs, [self.held], [self.short]))

    def test_without_the_paper_runs_the_text_says_how_to_make_them(self):
        self.assertIn("campaigns/run.sh flowline_paper", pc.flowline_paper_text([], [self.held], [self.short]))

    def twins(self, paper_end, fast_end, paper_mean=None):
        fast = segment(20.0, 770.0, 1020.0, fast_end)
        paper = dict(segment(20.0, 770.0, 1020.0, paper_end), kinetic_mean=paper_mean or paper_end)
        return [lowering("fast20-n6000", [fast]), lowering("paper20-n6000", [paper], 1e-4, 0.05)]

    def test_the_twins_at_20_deg_give_the_20_deg_calls_and_are_set_side_by_side(self):
        runs = self.paper(0.0, 260.0) + self.twins(0.2, 0.1, paper_mean=0.104)
        text = pc.flowline_paper_text(runs, [self.held], [self.short])
        # The 20 deg row takes the twins' 1020 tau in the held columns.
        self.assertIn("| 6000 | 20 | flowing (150 tau; KE at end 0.6) | flowing (1020 tau; KE at end 0.1) | flowing "
                      "(150 tau; KE at end 0.7) | flowing (1020 tau; KE at end 0.2) |", text)
        self.assertIn("The flow line's brackets at these heights stand at the paper's setting.", text)
        self.assertIn("| 6000 | `paper` | flowing (1020 tau; KE at end 0.2) | 0.104 ± 0.002 | 0.2 (2e+03) | -10 % |",
                      text)
        # 0.104 +- 0.002 against 0.1 +- 0.001: +0.004, +4 %, 1.8 sigma.
        self.assertIn("N = 6000: the same call (flowing at `paper`, flowing at `fast`); the mean kinetic energy over "
                      "the hold's last third differs by +0.004 (+4 %, +1.8 sigma of the block errors), the end value by a factor "
                      "2.00 (`paper` over `fast`).", text)
        # A marginal twin is held for its own length, not added to paper's.
        runs[-1]["segments"][0]["kinetic_end"] = 2e-4
        self.assertIn("N = 6000 at 20 deg (held 1020 tau)", pc.flowline_paper_text(runs, [self.held], [self.short]))

    def test_a_twin_that_stops_decides_the_20_deg_call(self):
        runs = self.paper(0.0, 260.0) + self.twins(0.2, 0.1)
        runs[-1]["segments"][0].update(kinetic_end=1e-6, stopped=True, stop_time=600.0)
        text = pc.flowline_paper_text(runs, [self.held], [self.short])
        self.assertIn("The call changes at the paper's setting at N = 6000 at 20 deg", text)
        self.assertIn("N = 6000: different calls (stopped at `paper`", text)

    def test_the_held20_pours_say_what_a_decided_call_would_take(self):
        held20 = lowering("held20-thick-n6000-s2", [segment(21.0, 620.0, 1000.0, 2.4), segment(20.0, 1620.0, 4020.0, 0.13),
                                                     segment(19.0, 5640.0, 1000.0, 0.0, stop_time=180.0)])
        text = pc.flowline_paper_text(self.paper(0.0, 260.0), [self.held, held20], [self.short])
        self.assertIn("not run yet", text)
        self.assertIn("flowline_held's held20 pours (1: held20-thick-n6000-s2) were held 4020 tau at 20 deg; 1 of "
                      "them did not come to rest there, ending at 1300 times the rest level.", text)
        held20["segments"][1].update(kinetic_end=0.0, stopped=True, stop_time=2500.0)
        text = pc.flowline_paper_text(self.paper(0.0, 260.0), [self.held, held20], [self.short])
        self.assertIn("0 of them did not come to rest there. All came to rest, the last 2500 tau into its hold.", text)
        self.assertEqual(pc.span_text([4020.0, 4020.2], ".0f"), "4020")
        self.assertEqual(pc.span_text([1291.0, 1728.0], ".0f"), "1291-1728")


def transient(point, scale=1.0, change=10.0, span=10.0, accuracy="fast", kinetic=None, n=114592, length=200.0):
    """A transient summary whose v_x grows as scale * (t - change) after its change."""
    t = np.round(np.arange(0.0, change + span + 1e-9, 0.1), 6)
    after = np.clip(t - change, 0.0, None)
    ke = kinetic if kinetic is not None else 1e-6 + 0.5 * (scale * after) ** 2
    return {"point": point, "change_time": change, "tilt_after": 24.0, "rest_kinetic_energy": 1e-4,
            "settings": {"pile_count": n, "length_x": length, "length_y": 10.0, "accuracy": accuracy,
                         "time_step": 2.5e-3 if accuracy == "fast" else 1e-4, "skin": 0.25 if accuracy == "fast" else 0.05},
            "traces": {"time": t.tolist(), "mean_velocity_x": (scale * after).tolist(),
                       "kinetic_energy_per_particle": np.broadcast_to(ke, t.shape).tolist(),
                       "height": np.full(t.shape, 50.0).tolist(), "max_overlap_ratio": np.full(t.shape, 1e-3).tolist()}}


class LongBaseAtBothSettings(unittest.TestCase):
    def test_the_tilt_is_tabulated_with_its_differences_and_its_source_checked(self):
        runs = [transient("tilt-fast", 1.02), transient("tilt-paper", 1.0, accuracy="paper")]
        text = lp.tilt_text(runs, initiation=transient("initiation-24", 1.02))
        self.assertIn("| 5 | 5.1 / 5 (+2.0 %) |", text)
        self.assertIn("Largest difference over these times: mean v_x 2.0 %", text)
        self.assertIn("to every digit the summaries keep", text)
        self.assertIn("differ from initiation-24's",
                      lp.tilt_text(runs, initiation=transient("initiation-24", 1.03)))

    def test_the_column_settles_below_the_rest_level_at_one_setting(self):
        runs = [transient("column-fast", kinetic=5e-5, n=11459, length=20.0),
                transient("column-paper", accuracy="paper", kinetic=3e-4, n=11459, length=20.0)]
        text = lp.settling_text(runs)
        self.assertIn("| column-paper | 11459 | 20 x 10 | `paper` | 0.0003 | 0.0003 | 0.0001 | 50.00 |", text)
        self.assertIn("The column settles to a height +0.00 % apart", text)
        self.assertIn("stays below the rest level (0.0001 m g d) at `fast`.", text)
        self.assertNotIn("The long base settles", text)
        runs += [transient("rest-fast", kinetic=5e-5), transient("rest-paper", accuracy="paper", kinetic=6e-5)]
        self.assertIn("The long base settles to a height +0.00 % apart at the two settings (50.00 and 50.00 d); its "
                      "kinetic energy over the last 5 tau stays below the rest level (0.0001 m g d) at `fast` and "
                      "`paper`.", lp.settling_text(runs))

    def test_without_the_runs_the_texts_say_how_to_make_them(self):
        self.assertIn("campaigns/run.sh longbase_paper", lp.tilt_text([transient("tilt-fast")]))
        self.assertIn("campaigns/run.sh longbase_paper", lp.settling_text([transient("rest-fast")]))


def route_b_pile(tilt, rate_scale):
    """A pile whose strain rate is rate_scale (-sigma_xz)^1.5 through its bulk."""
    z = np.linspace(0.25, 27.75, 56)
    stress = 0.4 * (28.0 - z)
    rate = rate_scale * stress ** 1.5
    return {"tilt": tilt, "h": 28.0, "state": "steady", "z": z,
            "mean": {"shear_stress": stress, "strain_rate": rate}, "error": {"strain_rate": 0.01 * rate}}


FLAT = SimpleNamespace(theta_1=19.5, theta_2=19.5 + 1e-9, length=7.0)  # theta_r = 19.5 deg at every height


def route_a_pour(n, h, alpha, p, state="steady", seed=1):
    return {"point": f"n{n}-t24-s{seed}", "n": n, "h": h, "tilt": 24.0, "state": state,
            "bagnold": SimpleNamespace(alpha=alpha, alpha_error=0.01),
            "tx_exponent": SimpleNamespace(exponent=p, exponent_error=0.01)}


class RouteAPours(unittest.TestCase):
    def test_each_height_gets_the_pours_mean_and_spread(self):
        pours = [route_a_pour(4500, 21.0 + 0.1 * k, 1.2 + 0.03 * k, 1.85, seed=k) for k in (-1, 0, 1)]
        pours += [route_a_pour(8000, 38.0, 1.5 + 0.02 * k, 1.98 + 0.01 * k, seed=k) for k in (-1, 0, 1)]
        pours += [route_a_pour(2000, 9.5, 1.0, 1.0), dict(route_a_pour(6000, 28.0, 1.3, 1.9), tilt=22.0)]  # thin; not 24 deg
        steady = {"n4500-t24-s0": True, "n8000-t24-s-1": True, "n8000-t24-s1": True}
        ra = pr.route_a_pours(pours, steady)
        self.assertEqual([g["n"] for g in ra], [4500, 8000])
        self.assertEqual([g["steady"] for g in ra], [1, 2])
        self.assertAlmostEqual(ra[0]["alpha"][0], 1.2)
        self.assertAlmostEqual(ra[0]["alpha"][1], 0.03 / np.sqrt(3.0))   # the pours' scatter, above the propagated 0.006
        text = pr.route_a_pours_text(ra)
        # Pours that agree keep their propagated error (0.01 / sqrt(3)), as stats.combine pools them.
        self.assertIn("| 4500 | 21.0 | 3 | 1 | steady | 1.200 ± 0.017 (-17.3 sigma) | 1.850 ± 0.006 (-26.0 sigma) |",
                      text)
        self.assertIn("Alpha grows with h; it is 3/2 within 2 sigma of the pooled error at h = 38 d (2 of 3 pours "
                      "steady). 3 of these 6 pours pass the stationarity test", text)
        every = {p["point"]: True for p in pours}
        self.assertIn("All 3 pours pass", pr.route_a_pours_text(pr.route_a_pours(pours[3:6], every)))
        rows = pr.table_rows([], [], {}, ra, {p["point"]: {"settings": {"pile_count": p["n"], "seed": p["point"][-1]},
                                                            "tilt_deg": 24.0} for p in pours})
        self.assertIn("1.20 ± 0.02 (h = 21); 1.50 ± 0.01 (h = 38)", rows[0].ours)
        self.assertIn("3 of 6 pours steady by the stationarity test", rows[0].ours)
        self.assertEqual(rows[0].source, "froude_steady, froude_long (route A)")

    def test_stress_ratios_pool_the_pours_that_pass_stationarity(self):
        def rec(point, n, tilt, deviation):
            tan = np.tan(np.radians(tilt))
            return {"point": point, "n": n, "tilt": tilt, "stress": {"mean_ratio": tan + deviation, "tan": tan,
                                                                     "error": 0.0002}}
        records = [rec("a", 4500, 21.0, 0.001), rec("b", 4500, 21.0, 0.003), rec("c", 4500, 21.0, 0.5),
                   rec("d", 6000, 22.0, -0.001)]
        pooled = pr.stress_pours(records, {"a": True, "b": True, "c": False, "d": True})
        (n0, t0, (m0, e0), rs0), (n1, t1, (m1, e1), rs1) = pooled
        self.assertEqual((n0, t0, len(rs0)), (4500, 21.0, 2))      # c does not pass: left out
        self.assertAlmostEqual(m0, 0.002)
        self.assertAlmostEqual(e0, 0.001)                           # the two pours' standard error
        self.assertAlmostEqual(m1, -0.001)
        # One pour: the spread between pours pooled over the points with two (here 0.001 and 0.003:
        # a standard deviation of 0.0014), not its own 0.0002 alone.
        self.assertAlmostEqual(e1, np.std([0.001, 0.003], ddof=1))

    def test_nothing_thick_at_24_deg(self):
        self.assertEqual(pr.route_a_pours([route_a_pour(2000, 9.5, 1.0, 1.0)]), [])
        self.assertIn("Not made", pr.route_a_pours_text([]))


class RouteBCollapse(unittest.TestCase):
    def test_rates_proportional_to_theta_minus_theta_r_collapse_and_the_closest_departs(self):
        piles = [route_b_pile(t, 0.01 * (t - 19.5)) for t in (26.0, 24.0, 22.0)] + [route_b_pile(20.0, 0.02)]
        rb = pr.route_b_rheology(piles, FLAT)
        self.assertLess(rb["far_spread"], 1e-6)
        self.assertIn("the same holds here", pr.route_b_rheology_text(rb))

    def test_rates_that_do_not_scale_are_not_called_a_collapse(self):
        piles = [route_b_pile(t, 0.01) for t in (26.0, 24.0, 22.0)] + [route_b_pile(20.0, 0.02)]
        rb = pr.route_b_rheology(piles, FLAT)
        self.assertGreater(rb["far_spread"], 0.3)
        self.assertIn("that is not what these numbers show", pr.route_b_rheology_text(rb))

    def test_without_a_flow_line_there_is_no_scaling(self):
        self.assertIsNone(pr.route_b_rheology([route_b_pile(24.0, 0.01)] * 3, None))
        self.assertIn("not made", pr.route_b_rheology_text(None))
        self.assertIn("Not made", pr.route_b_pours_text(None, 0))

    def test_pours_give_each_tilt_an_error_and_the_closest_departs_in_sigma(self):
        # Three pours a tilt scattering by +-1 % about a rate proportional to theta - theta_r,
        # and a closest tilt at twice that rate.
        piles = [route_b_pile(t, 0.01 * (t - 19.5) * (1.0 + 0.01 * k)) for t in (26.0, 24.0, 22.0) for k in (-1, 0, 1)]
        piles += [route_b_pile(20.0, 0.02 * (1.0 + 0.01 * k)) for k in (-1, 0, 1)]
        rp = pr.route_b_pours(piles, FLAT)
        self.assertEqual([t["pours"] for t in rp["tilts"]], [3, 3, 3, 3])
        far_mean = rp["far_mean"]
        self.assertLess(rp["far_spread"], 1e-6)
        # Each tilt's error: the +-1 % pours' standard error, 1 % / sqrt(3) of the rate.
        self.assertAlmostEqual(rp["tilts"][0]["error"] / far_mean, 0.01 / np.sqrt(3.0), delta=1e-6)
        closest = rp["tilts"][-1]
        self.assertAlmostEqual(closest["scaled"] / far_mean, 4.0, delta=1e-6)  # 0.02 / 0.5 over 0.01
        self.assertGreater(closest["departure"], 100.0)
        text = pr.route_b_pours_text(rp, len(piles))
        self.assertIn("| 20 | 0.50 | 3 |", text)
        self.assertIn("the closest departs beyond its error", text)

    def test_pours_that_resolve_a_trend_say_the_collapse_is_not_within_the_errors(self):
        piles = [route_b_pile(t, 0.01 * (t - 19.5) * (1.0 + 0.01 * (t - 24.0) + 0.001 * k))
                 for t in (26.0, 24.0, 22.0) for k in (-1, 0, 1)]
        text = pr.route_b_pours_text(pr.route_b_pours(piles, FLAT), len(piles))
        self.assertIn("the scaled rate rising with the tilt all the way", text)
        self.assertIn("not tested here", text)



class LongBaseReadings(unittest.TestCase):
    def test_each_cessation_tilt_is_set_against_theta_r_on_both_sides(self):
        self.assertIn("18 deg is below it", lb.against_theta_r_text(18.0, 19.6, 0.2))
        self.assertIn("20 deg is above it", lb.against_theta_r_text(20.0, 19.6, 0.2))
        self.assertIn("19.7 deg is within its error", lb.against_theta_r_text(19.7, 19.6, 0.2))

    def test_the_packing_fraction_says_dilated_only_when_it_fell(self):
        self.assertEqual(lb.dilation_text(0.58, 0.60), "dilated by 0.0200")
        self.assertEqual(lb.dilation_text(0.61, 0.60), "no dilation: denser by 0.0100")
        self.assertIn("no packing fraction", lb.dilation_text(0.58, float("nan")))


if __name__ == "__main__":
    unittest.main()
