"""campaigns/onset_report.py: theta_m of the flowed piles pooled over their
pours, set beside theta_r, and the side-by-side table's row that names the
heights where it lies below theta_r."""
import pathlib
import sys
import unittest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "campaigns"))
import onset_report as orp  # noqa: E402

from chute.analysis import criteria  # noqa: E402


def flowed(n, seed, h, theta_m):
    levels = {f"{criteria.ONSET_LEVELS[0]:g}": theta_m, f"{criteria.ONSET_LEVELS[1]:g}": theta_m + 0.5}
    return {"point": f"flowed-n{n}-s{seed}", "settings": {"pile_count": n, "seed": seed}, "static_height": h,
            "theta_m": levels}


class FlowedRow(unittest.TestCase):
    def test_pours_pool_and_a_theta_m_below_theta_r_is_named(self):
        import numpy as np
        from chute.analysis.flowline import FlowLine
        # A flow line (eq. 7) with theta_r = 25 deg at every height, known exactly.
        line = FlowLine(25.0, 25.0, 1.0, np.zeros((3, 3)), ((0, 0),) * 3, 1.0)

        points = [flowed(1000, s, 5.0, t) for s, t in ((1, 24.0), (2, 24.2), (3, 23.8))]
        points += [flowed(3000, s, 14.0, t) for s, t in ((1, 26.0), (2, 26.4))]
        row, = orp.flowed_rows(points, line)
        self.assertEqual(row.ours, "h = 5.0: 24.00 ± 0.12 (below theta_r); h = 14.0: 26.20 ± 0.20")
        self.assertEqual(len(row.points), 5)
        self.assertEqual(orp.flowed_rows([], line), [])
        # Without a flow line nothing is flagged.
        self.assertNotIn("below", orp.flowed_rows(points)[0].ours)

    def test_a_flag_says_how_many_errors_below(self):
        import numpy as np
        from chute.analysis.flowline import FlowLine
        line = FlowLine(25.0, 25.0, 1.0, np.diag([0.1 ** 2, 0.1 ** 2, 0.0]), ((0, 0),) * 3, 1.0)
        points = [flowed(1000, s, 5.0, t) for s, t in ((1, 24.0), (2, 24.2), (3, 23.8))]
        _, flags = orp.comparison_rows([], points, line)
        (n, kind, tm, tr, z, pours), = flags
        self.assertEqual(pours, 3)
        self.assertEqual((n, kind), (1000, "flowed"))
        e = np.exp(-5.0)  # theta_r's weights on theta_1 and theta_2 at h = 5 d, l = 1 d (both 25 deg)
        self.assertAlmostEqual(z, -1.0 / np.hypot(0.2 / np.sqrt(3), 0.1 * np.hypot(1 - e, e)), places=4)
        self.assertIn("1 of them beyond the two-sided level of 2 sigma", orp.flag_text(flags))  # |z| 6.5 > t(2) 4.5
        self.assertIn("for 3 pours beyond 4.5 sigma", orp.flag_text(flags))
        self.assertIn("so the 1 beyond the level point to a fault", orp.flag_text(flags))
        within_errors = [(n, kind, tm, tr, -1.0, pours)]
        self.assertIn("within the errors none of them shows an onset below theta_r", orp.flag_text(within_errors))
        self.assertFalse(orp.beyond_level(-4.0, 3), "4 errors from three pours' scatter is within t(2)'s 4.5")
        self.assertTrue(orp.beyond_level(-4.0, 30))



class EarlyMotion(unittest.TestCase):
    def test_early_motion_is_said_not_to_grow_only_where_theta_m_lies_well_above_it(self):
        def pile(first, theta_m):
            return dict(flowed(1000, 1, 5.0, theta_m), first_motion_tilt=first)
        far = [pile(15.1, 22.0), pile(15.2, 24.0)]
        self.assertIn("2 of 3 piles", orp.early_text(far, far + [pile(20.0, 22.0)]))
        self.assertIn("motion that does not grow into flow (their theta_m lie 6.9 deg or more above it",
                      orp.early_text(far, far))
        grown = [pile(15.1, 22.0), pile(15.2, 15.4)]
        self.assertIn("in 1 of them it grows into flow", orp.early_text(grown, grown))
        self.assertNotIn("does not grow", orp.early_text(grown, grown))
        self.assertEqual(orp.early_text([], far), "")


if __name__ == "__main__":
    unittest.main()
