"""chute.plot on a synthetic recording."""
import contextlib
import io
import json
import pathlib
import tempfile
import unittest

import h5py
import numpy as np

from chute.plot import main


def write(path, with_profiles=True):
    t = np.arange(0.1, 30.0, 0.1)
    with h5py.File(path, "w") as f:
        f["scene"] = json.dumps({"time_step": 2.5e-3, "tilt_deg": 24.0})
        for name, v in (("time", t), ("kinetic_energy_per_particle", 0.1 + 0 * t),
                        ("rotational_energy_per_particle", 0.01 + 0 * t), ("height", 8.0 + 0 * t)):
            f[f"traces/{name}"] = v
        f["commands/applied_step"] = np.array([4000], dtype=np.int64)
        f["commands/request"] = np.array([json.dumps({"set_tilt": {"tilt_deg": 22.0}}).encode()])
        if with_profiles:
            z = np.arange(-0.75, 12.0, 0.5)
            n = 15
            depth = np.clip(8.0 - z, 0, None)
            rows = lambda a: np.tile(a, (n, 1))  # noqa: E731
            p = {"z": rows(z), "start_time": np.arange(n) * 2.0, "end_time": np.arange(n) * 2.0 + 2.0,
                 "volume_fraction": rows(np.where(depth > 0, 0.58, 0.0)), "velocity_x": rows(0.1 * z),
                 "temperature": rows(0.01 + 0 * z), "stress_contact_zz": rows(depth),
                 "stress_kinetic_zz": rows(0 * z), "stress_contact_xz": rows(-0.4 * depth),
                 "stress_kinetic_xz": rows(0 * z)}
            for k, v in p.items():
                f[f"profiles/{k}"] = v


class PlotTest(unittest.TestCase):
    def test_writes_both_pictures_and_prints_their_paths(self):
        with tempfile.TemporaryDirectory() as tmp:
            rec = pathlib.Path(tmp) / "run.h5"
            write(rec)
            out = io.StringIO()
            with contextlib.redirect_stdout(out):
                self.assertEqual(main([str(rec), "-o", str(pathlib.Path(tmp) / "pics")]), 0)
            paths = out.getvalue().split()
            self.assertEqual([pathlib.Path(p).name for p in paths], ["run-profiles.png", "run-energy.png"])
            for p in paths:
                self.assertEqual(pathlib.Path(p).read_bytes()[:8], b"\x89PNG\r\n\x1a\n")

    def test_a_recording_without_profiles_is_a_clear_error(self):
        with tempfile.TemporaryDirectory() as tmp:
            rec = pathlib.Path(tmp) / "bare.h5"
            write(rec, with_profiles=False)
            err = io.StringIO()
            with contextlib.redirect_stderr(err):
                self.assertEqual(main([str(rec)]), 1)
            self.assertIn("no profile frames", err.getvalue())


if __name__ == "__main__":
    unittest.main()
