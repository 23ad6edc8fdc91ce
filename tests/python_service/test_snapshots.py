"""Snapshot series a user can open: chute-run --snapshot-every writes one
that meshio (Debian's python3-meshio, an XDMF reader independent of ours)
reads, and its last step's positions and velocities are the run's final
state (chute-run --write-data, a LAMMPS data file), particle by particle.

Needs CHUTE_BUILD_DIR (apps/chute-run); ctest sets it."""
import os
import pathlib
import subprocess
import tempfile
import unittest

import meshio
import numpy as np

BUILD = pathlib.Path(os.environ.get("CHUTE_BUILD_DIR", "build")).resolve()


def read_lammps_data(path):
    """{id: (x, y, z, vx, vy, vz)} of a LAMMPS data file with Atoms (sphere) and Velocities."""
    lines = pathlib.Path(path).read_text().splitlines()
    atoms, velocities, section = {}, {}, None
    for line in lines:
        words = line.split()
        if not words:
            continue
        if words[0] in ("Atoms", "Velocities"):
            section = words[0]
            continue
        if section == "Atoms" and len(words) >= 7:
            atoms[int(words[0])] = tuple(float(w) for w in words[4:7])
        elif section == "Velocities" and len(words) >= 4:
            velocities[int(words[0])] = tuple(float(w) for w in words[1:4])
    return {i: atoms[i] + velocities[i] for i in atoms}


class SnapshotSeriesTest(unittest.TestCase):
    def test_meshio_reads_every_step_and_the_last_is_the_final_state(self):
        with tempfile.TemporaryDirectory() as tmp:
            stem = pathlib.Path(tmp) / "series"
            data = pathlib.Path(tmp) / "final.data"
            subprocess.run([str(BUILD / "apps" / "chute-run"), "--n", "150", "--lx", "6", "--ly", "6", "--accuracy",
                            "fast", "--time", "1", "--snapshot-every", "0.25", "--snapshots", str(stem),
                            "--write-data", str(data), "--quiet"], check=True, stdout=subprocess.DEVNULL)
            reader = meshio.xdmf.TimeSeriesReader(str(stem) + ".xmf")
            points, _ = reader.read_points_cells()
            steps = [reader.read_data(k) for k in range(reader.num_steps)]
            final = read_lammps_data(data)
        self.assertEqual([t for t, _, _ in steps], [0.0, 0.25, 0.5, 0.75, 1.0])
        self.assertEqual(points.shape, (len(final), 3))   # base and pile, every step
        _, last, _ = steps[-1]
        ids = last["id"].astype(int).ravel()
        # The data file numbers particles from 1, in the engine's id order.
        offset = min(final) - ids.min()
        for i, position, velocity in zip(ids, last["position"], last["velocity"]):
            x, y, z, vx, vy, vz = final[i + offset]
            # Positions are wrapped into the periodic box in both files; compare across its seam.
            dx = np.array([x, y]) - position[:2]
            dx -= 6.0 * np.round(dx / 6.0)
            self.assertLess(np.max(np.abs(dx)), 1e-9)
            self.assertAlmostEqual(z, position[2], places=9)
            np.testing.assert_allclose([vx, vy, vz], velocity, atol=1e-12)
        fixed = last["fixed"].ravel()
        np.testing.assert_array_equal(last["velocity"][fixed == 1], 0.0)   # the base does not move
        self.assertTrue(np.any(np.abs(last["velocity"][fixed == 0]) > 0))  # the pile does


if __name__ == "__main__":
    unittest.main()
