"""campaigns/bases_report.py: a base study's marginal stop verdict held
longer stands in with its held run's verdict (bases_held.toml's runs, and
the slab's stops_held.toml seed-1 tests); a decided one is kept."""
import json
import pathlib
import sys
import tempfile
import unittest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "campaigns"))
import bases_report as br  # noqa: E402

REST = 1e-4


def point(name, n, tilt, kinetic, time=310.0, seed=1, base="MONOLAYER", trend=None):
    return {"point": name, "settings": {"pile_count": n, "seed": seed, "base": base, "length_x": 20, "length_y": 10,
                                        "accuracy": "fast", "time_step": 0.0025},
            "tilt_deg": float(tilt), "simulated_time": time, "state": "at_rest" if kinetic < REST else "decelerating",
            "height": {"mean": n / 250.0}, "kinetic_energy": {"mean": kinetic, "error": 0.01 * kinetic},
            "kinetic_trend": trend, "kinetic_energy_when_lowered": 1.0,
            "mean_velocity": {"mean": 0.0, "error": 0.0}, "surface_velocity": None}


def write(root, campaign, summaries):
    (root / campaign).mkdir(exist_ok=True)
    for s in summaries:
        (root / campaign / f"{s['point']}.json").write_text(json.dumps(s))


class BasesHeld(unittest.TestCase):
    def test_a_marginal_point_takes_its_held_verdict_and_a_decided_one_keeps_its_own(self):
        with tempfile.TemporaryDirectory() as tmp:
            root = pathlib.Path(tmp)
            write(root, "bases", [point("mono-t24-n500", 500, 24, 1.5 * REST),     # marginal: within 3x
                                  point("mono-t24-n700", 700, 24, 0.01 * REST),    # stopped
                                  point("slab-t22-n300", 300, 22, 2.0 * REST, base="SLAB")])
            write(root, "bases_held", [point("mono-t24-n500-held", 500, 24, 0.01 * REST, time=1010.0),
                                       point("mono-t24-n700-held", 700, 24, 10.0, time=1010.0)])
            write(root, "stops_held", [point("held-t22-n300", 300, 22, 0.01 * REST, time=1010.0, base="SLAB"),
                                       point("held-t22-n300-s2", 300, 22, 10.0, time=1010.0, seed=2, base="SLAB")])
            _, _, groups = br.report(root)
        mono = {s["settings"]["pile_count"]: s for s in groups["mono"][24.0]}
        self.assertEqual(mono[500]["point"], "mono-t24-n500-held", "marginal: its held run stands in")
        self.assertEqual(mono[700]["point"], "mono-t24-n700", "decided: kept, whatever a held run says")
        self.assertEqual(groups["slab"][22.0][0]["point"], "held-t22-n300", "the slab's seed-1 held stop test")
        self.assertTrue(br.stopped(groups["slab"][22.0][0]))
        text = br.marginal_text([br.stop_test_verdict(s) for s in mono.values()], [mono[500]])
        self.assertIn("1 marginal after 300 tau were held longer", text)
        self.assertIn("1000 tau at the tilt", text)
        self.assertIn("None of the 2 stop verdicts is marginal", text)


if __name__ == "__main__":
    unittest.main()
