"""chute.recording: every series comes with its unit."""
import json
import pathlib
import tempfile
import unittest

import h5py
import numpy as np

from chute.recording import open_recording


class UnitsTest(unittest.TestCase):
    def test_units_from_the_table_and_from_the_file(self):
        with tempfile.TemporaryDirectory() as tmp:
            path = pathlib.Path(tmp) / "r.h5"
            with h5py.File(path, "w") as f:
                f["scene"] = json.dumps({"time_step": 2.5e-3})
                f["traces/time"] = np.arange(3.0)
                f["traces/height"] = np.ones(3)
                f["traces/new_series"] = np.ones(3)
                f["traces/new_series"].attrs["units"] = "d / tau"
                f["profiles/temperature_x"] = np.ones((2, 4))
                f["profiles/stress_contact_xz"] = np.ones((2, 4))
                f["commands/applied_step"] = np.zeros(0, dtype=np.int64)
                f["commands/request"] = np.zeros(0, dtype="S1")
            rec = open_recording(path)
        self.assertEqual(rec.units["time"], "tau")
        self.assertEqual(rec.units["height"], "d")
        self.assertEqual(rec.units["temperature_x"], "g d")          # <v_x^2> - <v_x>^2
        self.assertEqual(rec.units["stress_contact_xz"], "m g / d^2")
        self.assertEqual(rec.units["new_series"], "d / tau")           # the file's own attribute


if __name__ == "__main__":
    unittest.main()
