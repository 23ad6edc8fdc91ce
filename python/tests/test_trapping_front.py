"""How the long base's report reads a trapping front's rise
(campaigns/longbase_report.py): when it passes h/4, h/2 and 0.9 h, and
whether it rose through the pile or the pile stopped at once."""
import pathlib
import sys
import unittest

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "campaigns"))

import longbase_report as lr  # noqa: E402


def rows(times, fronts):
    return [{"t": float(t), "front": float(f)} for t, f in zip(times, fronts)]


class TrappingFront(unittest.TestCase):
    def test_passes_are_the_first_frames_at_or_above_each_level(self):
        t = np.arange(0.0, 500.0, 5.0)
        front = 0.1 * t  # 0.1 d per tau on a 40 d pile: h/4 at 100, h/2 at 200, 0.9 h at 360 tau
        self.assertEqual(lr.front_passes(t, front, 40.0), [100.0, 200.0, 360.0])
        self.assertEqual(lr.front_passes(t, np.minimum(front, 15.0), 40.0), [100.0, None, None],
                         "a front that stops at 15 d never passes h/2")

    def test_a_steady_rise_is_the_papers_front(self):
        t = np.arange(0.0, 500.0, 5.0)
        text = lr.rise_text(t, rows(t, 0.1 * t), 40.0)
        self.assertIn("as the paper describes", text)
        self.assertIn("h/4 at 100 tau", text)
        self.assertIn("0.9 h at 360 tau", text)

    def test_a_creep_and_then_an_arrest_all_at_once_is_said_to_differ(self):
        t = np.arange(0.0, 500.0, 5.0)
        front = np.where(t < 380.0, 0.015 * t, 50.0)  # ~6 d by 380 tau, then the whole 50 d pile
        text = lr.rise_text(t, rows(t, front), 50.0)
        self.assertIn("passes h/4 only at 380 tau and 0.9 h 0 tau later", text)
        self.assertIn("the whole pile slows below the threshold at once", text)


if __name__ == "__main__":
    unittest.main()
