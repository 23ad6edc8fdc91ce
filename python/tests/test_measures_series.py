"""The analysis package's definitions of its measures against
tests/data/measures.toml, the test series that the engine's
tests/test_measures_series.cpp also reads: both languages must give the same
answers (docs/measures.md). The answers are closed-form results of the
series' constructions (tests/data/make_measures.py)."""
import pathlib
import tomllib
import unittest

from chute.analysis import criteria, measures

SERIES = tomllib.loads((pathlib.Path(__file__).parents[2] / "tests" / "data" / "measures.toml").read_text())


class CriteriaAndWindows(unittest.TestCase):
    def test_the_defaults_are_the_files(self):
        c, w = SERIES["criteria"], SERIES["windows"]
        self.assertEqual(measures.REST_KINETIC_ENERGY, c["rest_kinetic_energy"])
        self.assertEqual(measures.STEADY_FLUCTUATION, c["steady_fluctuation"])
        self.assertEqual(measures.TREND, c["trend"])
        self.assertEqual(measures.AVALANCHE_FLUCTUATION, c["avalanche_fluctuation"])
        self.assertEqual(measures.STILL_SPEED, c["still_speed"])
        self.assertEqual(criteria.STILL_WINDOW, c["still_window"])  # the window rest_time and the service use
        self.assertEqual(measures.BULK_RANGE, (w["bulk_low"], w["bulk_high"]))
        self.assertEqual(measures.SURFACE_DEPTH, w["surface_depth"])


class FlowStates(unittest.TestCase):
    def test_every_series_gets_its_state_and_statistics(self):
        for s in SERIES["flow_state"]:
            with self.subTest(s["name"]):
                stats = measures.flow_statistics(s["kinetic_energy"])
                self.assertAlmostEqual(stats.mean / s["mean"], 1.0, delta=1e-12)
                self.assertAlmostEqual(stats.relative_trend, s["relative_trend"], delta=1e-9)
                self.assertAlmostEqual(stats.relative_fluctuation, s["relative_fluctuation"], delta=1e-9)
                self.assertEqual(measures.classify_flow(s["kinetic_energy"]), s["state"])

    def test_too_few_samples_are_refused(self):
        with self.assertRaisesRegex(ValueError, "at least 3 samples"):
            measures.classify_flow([1.0, 2.0])


class Stillness(unittest.TestCase):
    def test_every_series_is_still_or_not_as_built(self):
        for s in SERIES["still"]:
            with self.subTest(s["name"]):
                self.assertEqual(measures.is_still(s["mean_velocity_x"]), s["still"])

    def test_too_few_samples_are_refused(self):
        with self.assertRaisesRegex(ValueError, "at least 3 samples"):
            measures.is_still([0.0, 0.0])


class ProfileMeasures(unittest.TestCase):
    def test_every_frame_gets_its_measures(self):
        for p in SERIES["profile"]:
            with self.subTest(p["name"]):
                z, phi, v = p["z"], p["volume_fraction"], p["velocity_x"]
                height, bulk = measures.pile_profile_height(z, phi)
                self.assertAlmostEqual(height, p["profile_height"], delta=1e-12)
                self.assertAlmostEqual(bulk, p["bulk_volume_fraction"], delta=1e-12)
                self.assertAlmostEqual(measures.depth_averaged_velocity(phi, v), p["depth_averaged_velocity"],
                                       delta=1e-12)
                for h, expected in zip(p["surface_at"], p["surface_velocity"], strict=True):
                    self.assertAlmostEqual(measures.surface_velocity(z, phi, v, h), expected, delta=1e-12)
                    self.assertAlmostEqual(measures.bulk_volume_fraction(z, phi, h), p["bulk_volume_fraction"],
                                           delta=1e-12)

    def test_an_empty_surface_layer_is_refused(self):
        p = SERIES["profile"][0]
        with self.assertRaisesRegex(ValueError, "no filled bin"):
            measures.surface_velocity(p["z"], p["volume_fraction"], p["velocity_x"], 30.0)


if __name__ == "__main__":
    unittest.main()
