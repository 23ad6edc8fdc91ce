"""chute.recording: each series comes with the unit and description its file gives it."""
import json
import pathlib
import tempfile
import unittest

import h5py
import numpy as np

from chute.recording import open_recording


class UnitsTest(unittest.TestCase):
    def test_units_and_descriptions_from_the_files_attributes(self):
        with tempfile.TemporaryDirectory() as tmp:
            path = pathlib.Path(tmp) / "r.h5"
            with h5py.File(path, "w") as f:
                f["scene"] = json.dumps({"time_step": 2.5e-3})
                f["traces/time"] = np.arange(3.0)
                f["traces/time"].attrs["units"] = "tau"
                f["traces/height"] = np.ones(3)
                f["traces/height"].attrs["units"] = np.bytes_("d")          # as the C++ writer stores them
                f["traces/height"].attrs["description"] = np.bytes_("pile height")
                f["profiles/temperature_x"] = np.ones((2, 4))
                f["profiles/temperature_x"].attrs["units"] = "g d"
                f["profiles/bare"] = np.ones((2, 4))
                f["commands/applied_step"] = np.zeros(0, dtype=np.int64)
                f["commands/request"] = np.zeros(0, dtype="S1")
            rec = open_recording(path)
        self.assertEqual(rec.units, {"time": "tau", "height": "d", "temperature_x": "g d"})
        self.assertEqual(rec.descriptions, {"height": "pile height"})


if __name__ == "__main__":
    unittest.main()
