"""chute.analysis.flowline on synthetic data whose answer is known."""
import unittest

import numpy as np

from chute.analysis.flowline import (Bracket, fit_flow_line, fit_froude, froude_number, h_stop, onset_tilt,
                                     rest_from, stop_bracket, stop_time, theta_r)

# The paper's fit (Silbert et al. 2003): theta_1 = 19.6, theta_2 = 28.5, l = 8.5 d.
PAPER = (19.6, 28.5, 8.5)


class FlowLineFormulaTest(unittest.TestCase):
    def test_h_stop_inverts_theta_r(self):
        for h in (1.0, 4.5, 6.3, 20.0, 40.0):
            self.assertAlmostEqual(float(h_stop(theta_r(h, *PAPER), *PAPER)), h, places=9)

    def test_the_papers_h_stop_at_24_degrees(self):
        # 8.5 ln((tan 28.5 - tan 19.6) / (tan 24 - tan 19.6)) = 6.3 d, as docs/physics.md quotes.
        self.assertAlmostEqual(float(h_stop(24.0, *PAPER)), 6.30, delta=0.01)

    def test_limits(self):
        self.assertEqual(float(h_stop(19.0, *PAPER)), np.inf)   # below theta_1 every pile stops
        self.assertEqual(float(h_stop(29.0, *PAPER)), 0.0)      # above theta_2 none does
        self.assertAlmostEqual(float(theta_r(0.0, *PAPER)), 28.5, places=9)
        self.assertAlmostEqual(float(theta_r(1e4, *PAPER)), 19.6, places=9)


class StopBracketTest(unittest.TestCase):
    def test_brackets_between_the_highest_stop_and_the_lowest_flow(self):
        b = stop_bracket([(24, False), (23, False), (22, True), (21, True)])
        self.assertEqual((b.stopped, b.flowing), (22.0, 23.0))
        self.assertAlmostEqual(b.middle, 22.5)
        self.assertAlmostEqual(b.error, 1 / np.sqrt(12))

    def test_refuses_what_is_not_a_bracket(self):
        with self.assertRaisesRegex(ValueError, "no tilt stopped"):
            stop_bracket([(24, False), (23, False)])
        with self.assertRaisesRegex(ValueError, "stopped at every tilt"):
            stop_bracket([(20, True)])
        with self.assertRaisesRegex(ValueError, "stopped at 23 deg but flowed at 22"):
            stop_bracket([(24, False), (23, True), (22, False), (21, True)])


class StopTimeAndOnsetTest(unittest.TestCase):
    def test_stop_time_is_where_the_energy_stays_below_rest(self):
        t = np.arange(0.0, 10.0, 0.1)
        ke = np.exp(-t)                      # crosses 1e-4 at t = ln 1e4 = 9.21
        ke[20] = 0.0                         # a dip early on is not a stop
        self.assertAlmostEqual(stop_time(t, ke), 9.3, places=9)
        self.assertIsNone(stop_time(t, np.ones_like(t)))
        self.assertEqual(stop_time(t, np.zeros_like(t)), 0.0)

    def test_rest_from_counts_a_ringing_pile_at_rest_from_when_it_stopped(self):
        t = np.arange(0.0, 200.0, 0.5)
        flowing = t < 60.0
        ring = 5e-3 * np.sin(2 * np.pi * t / 8.0)
        v = np.where(flowing, 1.0, ring)
        ke = np.where(flowing, 0.5, 3e-4)     # rings above the rest level after the stop
        self.assertIsNone(stop_time(t, ke))   # the kinetic energy alone never calls it stopped
        # Still over every 20-tau window that starts at 60 tau or later (ringing
        # means at most 6.4e-4), and over none that holds a flowing sample.
        self.assertEqual(rest_from(t, ke, v), 60.0)
        self.assertIsNone(rest_from(t, ke, np.where(flowing, 1.0, 2e-3 + ring)))   # creep is not rest
        self.assertEqual(rest_from(t, np.where(flowing, 0.5, 1e-6), v), 60.0)       # below the rest level
        with self.assertRaisesRegex(ValueError, "differ"):
            rest_from(t, ke, v[1:])

    def test_onset_needs_sustained_motion(self):
        tilt = np.linspace(20.0, 30.0, 101)
        ke = np.where(tilt >= 25.05, 1e-2, 1e-6)
        ke[30] = 1e-2                        # a rattle at 23 deg
        self.assertAlmostEqual(onset_tilt(tilt, ke), 25.1, places=9)
        self.assertIsNone(onset_tilt(tilt, np.full_like(tilt, 1e-6)))
        with self.assertRaises(ValueError):
            onset_tilt(tilt, ke[:-1])


class FitFlowLineTest(unittest.TestCase):
    def brackets_from(self, heights, params, width, rng):
        """Stop brackets of the given width around the true theta_r, placed at random."""
        out = []
        for h in heights:
            true = float(theta_r(h, *params))
            low = true - width * rng.uniform(0.0, 1.0)
            out.append(Bracket(low, low + width))
        return out

    def test_recovers_the_parameters_within_the_intervals(self):
        rng = np.random.default_rng(3)
        heights = np.array([2, 3, 4, 6, 8, 10, 13, 16, 20, 25, 30, 40], dtype=float)
        covered = 0
        trials = 40
        for _ in range(trials):
            fit = fit_flow_line(heights, self.brackets_from(heights, PAPER, 0.5, rng))
            inside = [lo <= p <= hi for (lo, hi), p in zip(fit.interval, PAPER)]
            covered += all(inside)
        # 95 % intervals for each of three parameters: most trials cover all three.
        self.assertGreaterEqual(covered, int(0.75 * trials))
        fit = fit_flow_line(heights, self.brackets_from(heights, PAPER, 0.2, rng))
        self.assertAlmostEqual(fit.theta_1, 19.6, delta=0.4)
        self.assertAlmostEqual(fit.theta_2, 28.5, delta=0.8)
        self.assertAlmostEqual(fit.length, 8.5, delta=1.5)
        self.assertAlmostEqual(float(fit.h_stop(24.0)), 6.3, delta=3 * fit.h_stop_error(24.0) + 0.05)

    def test_theta_r_error_against_the_analytic_gradient(self):
        from chute.analysis.flowline import FlowLine
        cov = np.diag([0.2 ** 2, 0.5 ** 2, 1.0 ** 2])
        line = FlowLine(19.6, 28.5, 8.5, cov, ((0, 0),) * 3, 1.0)
        for h in (1.0, 8.5, 40.0):
            # theta_r(h) = atan(tan t1 + (tan t2 - tan t1) exp(-h / l)), in degrees.
            t1, t2 = np.radians(19.6), np.radians(28.5)
            e = np.exp(-h / 8.5)
            tan_r = np.tan(t1) + (np.tan(t2) - np.tan(t1)) * e
            d = np.degrees(1.0 / (1.0 + tan_r ** 2))  # d theta_r / d tan_r, in degrees
            sec2 = lambda t: 1.0 / np.cos(t) ** 2  # noqa: E731
            grad = np.array([d * sec2(t1) * (1 - e) * np.radians(1.0), d * sec2(t2) * e * np.radians(1.0),
                             d * (np.tan(t2) - np.tan(t1)) * e * h / 8.5 ** 2])
            self.assertAlmostEqual(line.theta_r_error(h), float(np.sqrt(grad @ cov @ grad)), places=6)
        self.assertAlmostEqual(line.theta_r(1e3), 19.6, places=6)

    def test_refuses_too_few_points(self):
        with self.assertRaisesRegex(ValueError, "need at least 4"):
            fit_flow_line([5, 10, 20], [Bracket(22, 23), Bracket(21, 22), Bracket(20, 21)])
        with self.assertRaisesRegex(ValueError, "3 heights but 2 brackets"):
            fit_flow_line([5, 10, 20], [Bracket(22, 23), Bracket(21, 22)])


class FroudeTest(unittest.TestCase):
    def test_recovers_beta_with_an_honest_error(self):
        rng = np.random.default_rng(5)
        beta = 0.147
        pulls = []
        for _ in range(200):
            h = rng.uniform(8.0, 40.0, 15)
            hs = rng.uniform(3.0, 8.0, 15)
            sigma = 0.02
            fr = beta * h / hs + sigma * rng.standard_normal(15)
            fit = fit_froude(h, hs, fr, np.full(15, sigma))
            pulls.append((fit.beta - beta) / fit.error)
        pulls = np.array(pulls)
        self.assertLess(abs(pulls.mean()), 0.25)
        self.assertAlmostEqual(pulls.std(), 1.0, delta=0.15)   # the error bar is the scatter

    def test_uncertain_h_stop_weighs_little_and_the_error_stays_honest(self):
        rng = np.random.default_rng(9)
        beta = 0.147
        plain, weighted, pulls = [], [], []
        for _ in range(300):
            h = rng.uniform(8.0, 40.0, 12)
            hs_true = rng.uniform(3.0, 8.0, 12)
            hs_err = np.where(np.arange(12) < 3, 0.5 * hs_true, 0.02 * hs_true)  # three barely known
            hs = np.maximum(hs_true + hs_err * rng.standard_normal(12), 0.3)
            sigma = np.full(12, 0.02)
            fr = beta * h / hs_true + sigma * rng.standard_normal(12)
            plain.append(fit_froude(h, hs, fr, sigma).beta)
            f = fit_froude(h, hs, fr, sigma, hs_err)
            weighted.append(f.beta)
            pulls.append((f.beta - beta) / f.error)
        rms = lambda b: float(np.sqrt(np.mean((np.array(b) - beta) ** 2)))  # noqa: E731
        # Ignoring the h_stop errors lets the three bad points pull beta (rms 0.05);
        # the effective variance all but removes them, and its error bar holds.
        self.assertGreater(rms(plain), 10 * rms(weighted))
        self.assertLess(rms(weighted), 0.01 * beta * 2)
        pulls = np.array(pulls)
        self.assertLess(abs(np.median(pulls)), 0.3)
        self.assertAlmostEqual(pulls.std(), 1.0, delta=0.2)
        with self.assertRaisesRegex(ValueError, "needs froude_error"):
            fit_froude([10.0, 20.0], [5.0, 5.0], [1.0, 2.0], h_stop_error=[0.1, 0.1])

    def test_without_errors_the_scatter_sets_the_error(self):
        h = np.array([10.0, 20.0, 30.0, 40.0])
        hs = np.full(4, 5.0)
        exact = fit_froude(h, hs, 0.15 * h / hs)
        self.assertAlmostEqual(exact.beta, 0.15, places=12)
        self.assertLess(exact.error, 1e-12)

    def test_froude_number_and_bad_input(self):
        self.assertAlmostEqual(float(froude_number(2.0, 16.0)), 0.5)
        with self.assertRaisesRegex(ValueError, "not finite"):
            fit_froude([10.0, 20.0], [0.0, 5.0], [1.0, 2.0])
        with self.assertRaisesRegex(ValueError, "one positive value per point"):
            fit_froude([10.0, 20.0], [5.0, 5.0], [1.0, 2.0], [0.1])


if __name__ == "__main__":
    unittest.main()


class TiltSegmentsTest(unittest.TestCase):
    def recording(self):
        """A synthetic lowering: 30 deg for 20 tau, then 26, 24, 22 for 100 tau
        each; flowing until 150 tau, at rest from 150 tau on (inside the 24 deg
        segment), height 10 d."""
        from chute.recording import Command, Recording
        dt = 2.5e-3
        t = np.arange(0.1, 320.0 + 1e-9, 0.1)
        ke = np.where(t < 150.0, 0.05, 1e-6)
        rec = Recording(path="synthetic", scene={"time_step": dt, "tilt_deg": 30.0})
        rec.traces = {"time": t, "kinetic_energy_per_particle": ke, "height": np.full_like(t, 10.0)}
        steps = {26.0: 20.0, 24.0: 120.0, 22.0: 220.0}
        rec.commands = [Command(round(at / dt), {"set_tilt": {"tilt_deg": tilt}}) for tilt, at in steps.items()]
        rec.commands.append(Command(round(320.0 / dt), {"stop": {}}))
        return rec

    def test_cuts_at_the_tilt_changes_and_finds_the_stop(self):
        from chute.analysis.flowline import tilt_segments
        segs = tilt_segments(self.recording())
        self.assertEqual([s.tilt for s in segs], [30.0, 26.0, 24.0, 22.0])
        self.assertEqual([s.stopped for s in segs], [False, False, True, True])
        self.assertAlmostEqual(segs[2].stop_time, 30.0, places=6)   # 150 - 120
        self.assertAlmostEqual(segs[3].stop_time, 0.1, places=6)    # at rest from its first sample
        self.assertAlmostEqual(segs[2].start, 120.0, places=9)
        self.assertAlmostEqual(segs[3].end, 320.0, places=9)
        self.assertEqual(segs[2].height, 10.0)
        bracket = stop_bracket([(s.tilt, s.stopped) for s in segs])
        self.assertEqual((bracket.stopped, bracket.flowing), (24.0, 26.0))

    def test_a_fork_starts_its_first_segment_at_its_states_time(self):
        """A fork from a state at 770 tau: its first tilt's segment is 150 tau
        long, and its last third (for the stop rule) is that of those 150 tau."""
        from chute.analysis.flowline import tilt_segments
        from chute.recording import Command, Recording
        dt = 1e-4
        t = np.round(np.arange(770.1, 1070.0 + 1e-9, 0.1), 9)
        ke = np.where(t < 870.0, 1.0, 0.2)  # falls 100 tau in: the last third of 770-920 sees 0.2 alone
        rec = Recording(path="synthetic", scene={"time_step": dt, "tilt_deg": 20.0})
        rec.traces = {"time": t, "kinetic_energy_per_particle": ke, "height": np.full_like(t, 27.0)}
        rec.commands = [Command(round(920.0 / dt), {"set_tilt": {"tilt_deg": 19.0}})]
        self.assertAlmostEqual(rec.start_time(), 770.0, places=9)
        first = tilt_segments(rec)[0]
        self.assertAlmostEqual(first.start, 770.0, places=9)
        self.assertAlmostEqual(first.end, 920.0, places=9)
        self.assertAlmostEqual(first.kinetic_mean, 0.2, places=9)
        self.assertAlmostEqual(self.recording().start_time(), 0.0)  # a run from its pour
        self.assertIsNone(first.still_time)  # no mean v_x in this recording

    def test_a_ringing_pile_is_still_before_its_kinetic_energy_is_at_rest(self):
        """Flowing until 150 tau, then ringing: mean v_x +-6e-3 about 0 with a
        4 tau period and a kinetic energy of 1e-3 (ten times the rest level).
        Still from the end of the first 20 tau window whose mean is below
        1e-3; never at rest by the kinetic energy."""
        from chute.analysis.flowline import tilt_segments
        rec = self.recording()
        t = rec.traces["time"]
        rec.traces["mean_velocity_x"] = np.where(t < 150.0, 0.5, 6e-3 * np.sin(2 * np.pi * t / 4.0))
        rec.traces["kinetic_energy_per_particle"] = np.where(t < 150.0, 0.05, 1e-3)
        segs = tilt_segments(rec)
        self.assertFalse(segs[2].stopped)
        self.assertIsNotNone(segs[2].still_time)
        self.assertGreater(segs[2].still_time, 49.5)   # 150 + 20 - 120, give or take a period
        self.assertLess(segs[2].still_time, 54.0)
        self.assertIsNone(segs[1].still_time)          # flowing throughout
        self.assertAlmostEqual(segs[3].still_time, 20.1, places=6)  # a window after its first sample

    def test_the_tilt_in_force_follows_the_commands(self):
        rec = self.recording()
        self.assertEqual(rec.tilt_at(0.0), 30.0)       # the scene's, before any command
        self.assertEqual(rec.tilt_at(19.9), 30.0)
        self.assertEqual(rec.tilt_at(20.0), 26.0)      # applied at 20 tau
        self.assertEqual(rec.tilt_at(150.0), 24.0)
        self.assertEqual(rec.tilt_at(1e6), 22.0)

    def test_the_tilt_series_replays_steps_and_ramps(self):
        from chute.recording import Command
        rec = self.recording()
        dt = rec.time_step
        rec.commands = [Command(round(10.0 / dt), {"set_tilt": {"tilt_deg": 15.0}}),
                        Command(round(20.0 / dt), {"set_tilt": {"tilt_deg": 25.0, "ramp_rate_deg_per_tau": 0.5}}),
                        Command(round(50.0 / dt), {"set_tilt": {"tilt_deg": 20.0, "ramp_rate_deg_per_tau": 1.0}})]
        t = np.array([0.0, 9.9, 10.0, 20.0, 22.0, 30.0, 40.0, 50.0, 52.0, 60.0])
        np.testing.assert_allclose(rec.tilt_series(t), [30, 30, 15, 15, 16, 20, 25, 25, 23, 20], atol=1e-9)

    def test_the_tilt_series_is_the_applied_one_where_the_traces_carry_it(self):
        rec = self.recording()  # commands say 30, then 26 at 20 tau, ...
        t = rec.traces["time"]
        rec.traces["tilt_deg"] = np.where(t <= 50.0, 21.0, 21.0 - 0.01 * (t - 50.0))  # what the run applied
        np.testing.assert_allclose(rec.tilt_series([0.0, 50.0, 50.05, 60.0]), [21.0, 21.0, 20.999, 20.9])
        rec.traces["tilt_deg"][3] = np.nan  # a sample from a server that sent none: the replay again
        self.assertEqual(rec.tilt_at(150.0), 24.0)

    def test_a_rest_shorter_than_the_rest_time_is_not_a_stop(self):
        from chute.analysis.flowline import tilt_segments
        rec = self.recording()
        t = rec.traces["time"]
        # At rest only for the last 5 tau of the 24 deg segment.
        rec.traces["kinetic_energy_per_particle"] = np.where(t < 215.0, 0.05, 1e-6)
        segs = tilt_segments(rec)
        self.assertFalse(segs[2].stopped)
        self.assertTrue(segs[3].stopped)


class SteadySummaryTest(unittest.TestCase):
    def recording(self, ke_of_t, frames=60):
        """A synthetic steady chute: h = 10 d, v_x(z) = 0.1 z inside the pile
        (surface ~0.95 over the top 2 d with uniform phi 0.58), mean v_x 0.5
        with noise, 300 tau of traces every 0.1 tau and 5-tau profile frames."""
        from chute.recording import Recording
        rng = np.random.default_rng(2)
        t = np.arange(0.1, 300.0 + 1e-9, 0.1)
        rec = Recording(path="synthetic", scene={"time_step": 2.5e-3})
        rec.traces = {"time": t, "kinetic_energy_per_particle": ke_of_t(t),
                      "mean_velocity_x": 0.5 + 0.01 * rng.standard_normal(t.size),
                      "height": 10.0 + 0.01 * rng.standard_normal(t.size)}
        z = np.arange(-0.75, 15.0, 0.5)
        phi = np.where((z > 0) & (z < 10.0), 0.58, 0.0)
        starts = np.arange(frames) * (300.0 / frames)
        rec.profiles = {"z": np.tile(z, (frames, 1)), "volume_fraction": np.tile(phi, (frames, 1)),
                        "velocity_x": np.tile(np.where(phi > 0, 0.1 * z, 0.0), (frames, 1)),
                        "start_time": starts + 0.1, "end_time": starts + 300.0 / frames}
        return rec

    def test_steady_averages_and_their_errors(self):
        from chute.analysis.steady import steady_summary
        s = steady_summary(self.recording(lambda t: np.full_like(t, 0.2), frames=120))
        self.assertEqual(s.state, "steady")
        self.assertAlmostEqual(s.window[0], 100.0, delta=0.1)
        self.assertAlmostEqual(s.mean_velocity.mean, 0.5, delta=4 * s.mean_velocity.error)
        self.assertAlmostEqual(s.mean_velocity.error, 0.01 / np.sqrt(2000), delta=0.5 * 0.01 / np.sqrt(2000))
        # Bins with centres in [8, 10]: 8.25 ... 9.75, v = 0.1 z: mean 0.9.
        self.assertAlmostEqual(s.surface_velocity.mean, 0.9, places=9)
        self.assertAlmostEqual(s.bulk_volume_fraction.mean, 0.58, places=9)
        self.assertAlmostEqual(s.height.mean, 10.0, delta=0.01)

    def test_states(self):
        from chute.analysis.steady import steady_summary
        self.assertEqual(steady_summary(self.recording(lambda t: np.full_like(t, 1e-6))).state, "at_rest")
        self.assertEqual(steady_summary(self.recording(lambda t: 0.1 + 0.01 * t)).state, "accelerating")
        self.assertEqual(steady_summary(self.recording(lambda t: 5.0 - 0.015 * t)).state, "decelerating")
        # Bursts: at rest but for 1 tau in every 10 (no trend, O(1) fluctuations).
        bursts = steady_summary(self.recording(lambda t: np.where(np.mod(t, 10.0) < 1.0, 2.0, 1e-5)))
        self.assertEqual(bursts.state, "avalanching")
        self.assertAlmostEqual(bursts.kinetic_fluctuation, 3.0, delta=0.1)   # sqrt(p (1 - p)) / p, p = 0.1
        self.assertLess(steady_summary(self.recording(lambda t: np.full_like(t, 0.2))).kinetic_fluctuation, 1e-9)
        # Too few frames in the window for an error bar: no surface velocity rather than a wrong one.
        self.assertIsNone(steady_summary(self.recording(lambda t: np.full_like(t, 0.2), frames=30)).surface_velocity)

    def test_a_pile_sunk_into_the_base_has_no_surface_or_bulk(self):
        from chute.analysis.steady import steady_summary
        rec = self.recording(lambda t: np.full_like(t, 0.2), frames=120)
        rec.traces["height"] = np.full_like(rec.traces["time"], -0.4)
        s = steady_summary(rec)
        self.assertEqual(s.state, "steady")
        self.assertIsNone(s.surface_velocity)
        self.assertIsNone(s.bulk_volume_fraction)
        self.assertAlmostEqual(s.mean_velocity.mean, 0.5, delta=0.01)

    def test_a_dilute_pile_without_a_dense_top_has_no_surface_velocity(self):
        from chute.analysis.steady import steady_summary
        rec = self.recording(lambda t: np.full_like(t, 0.2), frames=120)
        rec.traces["height"] = np.full_like(rec.traces["time"], 14.0)   # above every filled bin
        s = steady_summary(rec)
        self.assertIsNone(s.surface_velocity)
        self.assertAlmostEqual(s.height.mean, 14.0)

    def test_surface_velocity_refuses_an_empty_top(self):
        from chute.analysis.measures import surface_velocity
        with self.assertRaisesRegex(ValueError, "no filled bin"):
            surface_velocity([0.25, 0.75], [0.5, 0.5], [1.0, 1.0], height=10.0)
