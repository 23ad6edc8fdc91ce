"""campaigns/size_check_report.py: the size check near theta_r, on synthetic
summaries whose fluctuations are known by construction."""
import json
import pathlib
import sys
import tempfile
import unittest

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "campaigns"))
import size_check_report as sc  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from report_sections import section_of  # noqa: E402


def summary(n, tilt, seed, fluctuation, stress_fluctuation, state="steady", mean=0.1, wobble=0.1):
    """A profiles summary whose 0.5-tau kinetic energy means and 2-tau bulk shear stress
    scatter by the given relative amounts (a square wave: std / mean exactly that), the
    kinetic energy's amplitude 1 -+ `wobble` times that in alternate quarters of the window
    (the quarters' scatter is the error of one pour)."""
    t = np.arange(0.0, 320.0, 0.5)
    square = np.where(np.arange(t.size) % 2 == 0, 1.0, -1.0)
    quarter = np.clip(np.floor((t - 106.0) / (214.0 / 4.0)), 0, 3)
    amplitude = fluctuation * np.where(quarter % 2 == 0, 1.0 - wobble, 1.0 + wobble) / np.sqrt(1.0 + wobble ** 2)
    ke = mean * (1.0 + amplitude * square)
    ends = np.arange(2.0, 320.0 + 1e-9, 2.0)
    wave = np.where(np.arange(ends.size) % 2 == 0, 1.0, -1.0)
    return {"point": f"n{n}-t{tilt}-s{seed}", "settings": {"pile_count": n, "seed": seed}, "tilt_deg": float(tilt),
            "state": state, "height": {"mean": 9.5}, "window": [106.0, 320.0],
            "trace": {"block": 0.5, "start_time": t.tolist(), "kinetic_energy_per_particle": ke.tolist(),
                      "mean_velocity_x": [0.0 if state == "at_rest" else 1.0] * t.size},
            "bulk_stress": {"end_time": ends.tolist(), "shear": (2.0 * (1.0 + stress_fluctuation * wave)).tolist(),
                            "normal": [5.0] * ends.size}}


class SizeCheckTest(unittest.TestCase):
    def section(self, summaries):
        (section, _, self.rows), figures = section_of(sc, summaries)
        self.figure = "size_check.png" in figures
        return section

    def test_ordinary_flow_shrinks_and_avalanches_do_not(self):
        pours = [summary(2000, 24, seed, 0.08 + 0.002 * seed, 0.04) for seed in (1, 2, 3)]
        pours += [summary(2000, 22, seed, 0.9, 0.05) for seed in (1, 2, 3)]
        big = [summary(32000, 24, 1, 0.02, 0.01), summary(32000, 22, 1, 0.8, 0.04)]
        values = self.section(pours + big)["values"]
        self.assertTrue(self.figure)
        verdicts = values["verdicts"]
        self.assertIn("- 24 deg: the kinetic energy fluctuates by 0.08 in the small system and 0.02 in the big one "
                      "(ratio 4.2", verdicts)
        self.assertIn("an ordinary flow at both sizes, its fluctuations shrinking as 1 / sqrt(N)", verdicts)
        self.assertIn("- 22 deg", verdicts)
        self.assertIn("avalanche-like at both sizes", verdicts)
        # The table: three pours of the small system, the stress ratio 4 at 24 deg.
        row24 = [r for r in values["rows"].splitlines() if r.startswith("| 24 |")][0]
        self.assertIn("| 3 |", row24)
        self.assertIn("| 4.0 ± 0.", row24)
        self.assertIn("24 deg: N = 32000 steady, KE fluctuation 0.02 ± 0.00 (N = 2000: steady, 0.08 ± 0.00)",
                      self.rows[0].ours)

    def test_fluctuations_that_do_not_shrink_are_said_to(self):
        pours = [summary(2000, 23, seed, 0.2 + 0.01 * seed, 0.04) for seed in (1, 2, 3)]
        values = self.section(pours + [summary(32000, 23, 1, 0.2, 0.04)])["values"]
        self.assertIn("but not shrinking as 1 / sqrt(N)", values["verdicts"])

    def test_a_small_system_that_wanders_beside_a_big_one_that_flows_steadily(self):
        pours = [summary(2000, 22, 1, 0.45, 0.03, state="avalanching"), summary(2000, 22, 2, 0.3, 0.03, state="irregular"),
                 summary(2000, 22, 3, 0.36, 0.03, state="irregular")]
        values = self.section(pours + [summary(32000, 22, 1, 0.1, 0.008)])["values"]
        self.assertIn("the small system's pours are avalanching, irregular, the big one steady by its flow state, its "
                      "fluctuations smaller by 1 / sqrt(N) within 2 sigma", values["verdicts"])
        self.assertIn("the paper reports avalanche-like flow in its big system near theta_r", values["verdicts"])
        # With the stationarity test's word on the big run: a pass is said, an undecided one qualifies "steady".
        results = pathlib.Path(tempfile.mkdtemp())
        (results / "size_check").mkdir()
        for p in pours + [summary(32000, 22, 1, 0.1, 0.008)]:
            (results / "size_check" / f"{p['point']}.json").write_text(json.dumps(p))
        for label, said in (("passes", "the big one steady by its flow state and by the stationarity test, its"),
                            ("v_x undecided", "(the stationarity test: v_x undecided over this run, so not shown "
                                              "steady)")):
            section, _, rows = sc.report(results, results, {"n32000-t22-s1": label})
            self.assertIn(said, section["values"]["verdicts"])
        self.assertIn("N = 32000 steady (not shown steady by the stationarity test)", rows[0].ours)

    def test_rest_and_a_size_that_moves_the_verdict(self):
        pours = [summary(2000, 21, seed, 3.0, 0.0, state="at_rest", mean=1e-5) for seed in (1, 2)]
        values = self.section(pours + [summary(32000, 21, 1, 0.6, 0.02, state="avalanching")])["values"]
        self.assertIn("N = 2000: 2 of 2 pours come to rest (at_rest); N = 32000: 0 of 1 pours come to rest (avalanching): "
                      "the size moves this tilt's verdict", values["verdicts"])
        # The table gives each state the one stop rule's verdict at the run's end beside it.
        self.assertIn("| at_rest (stopped) | avalanching (flowing) |", values["rows"])
        mixed = pours + [summary(2000, 21, 3, 0.6, 0.02, state="decelerating")]
        values = self.section(mixed + [summary(32000, 21, 1, 3.0, 0.0, state="at_rest", mean=1e-5)])["values"]
        self.assertIn("N = 2000: 2 of 3 pours come to rest (at_rest, decelerating); N = 32000: 1 of 1 pours come to rest "
                      "(at_rest): the verdict here hangs on the pour", values["verdicts"])
        values = self.section(pours + [summary(32000, 21, 1, 3.0, 0.0, state="at_rest", mean=1e-5)])["values"]
        self.assertIn("both systems come to rest", values["verdicts"])

    def test_a_pour_that_stops_inside_its_window_counts_as_at_rest(self):
        s = summary(2000, 21, 1, 0.6, 0.02, state="decelerating")
        t = np.array(s["trace"]["start_time"])
        s["trace"]["kinetic_energy_per_particle"] = np.where(t < 150.0, 0.1, 1e-7).tolist()
        s["trace"]["mean_velocity_x"] = np.where(t < 150.0, 0.5, 0.0).tolist()
        row = sc.point_row(s)
        self.assertEqual((row["state"], row["rest_from"]), ("at_rest", 150.0))
        self.assertEqual(sc.point_row(summary(2000, 21, 1, 0.6, 0.02, state="decelerating"))["state"], "decelerating")

    def test_nothing_run(self):
        with tempfile.TemporaryDirectory() as tmp:
            self.assertEqual(sc.report(pathlib.Path(tmp), pathlib.Path(tmp))[0]["template"], "size_check_not_run")


if __name__ == "__main__":
    unittest.main()
