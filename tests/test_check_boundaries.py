"""check_boundaries.py's rules on the Python package's two rooms and on the
engine's includes, on small trees made for them: each rule passes a clean
tree and names each import or include that crosses (ctest
Boundaries.PythonRoomsRule)."""
import pathlib
import sys
import tempfile
import unittest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

from check_boundaries import engine_problems, python_room_problems  # noqa: E402

CLEAN = {
    "chute/__init__.py": "from pkgutil import extend_path\n",
    "chute/client.py": "import zmq\nfrom chute.v1 import commands_pb2\n",
    "chute/recording.py": "import h5py\n",
    "chute/plot.py": "from chute.analysis.recording_figures import energy_figure\nfrom chute.recording import open_recording\n",
    "chute/analysis/__init__.py": "",
    "chute/analysis/stats.py": "import numpy as np\n",
    "chute/analysis/steady.py": "from chute.analysis import criteria\nfrom .stats import block_average\n",
}


def tree(files, folder="python"):
    root = pathlib.Path(tempfile.mkdtemp())
    for name, text in files.items():
        path = root / folder / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return root


class PythonRooms(unittest.TestCase):
    def test_a_clean_tree_passes(self):
        self.assertEqual(python_room_problems(tree(CLEAN)), [])

    def test_the_analysis_importing_the_client_side_fails(self):
        for text, culprit in (("from chute.recording import open_recording\n", "chute.recording"),
                              ("import zmq\n", "zmq"),
                              ("from chute.v1 import stream_pb2\n", "chute.v1"),
                              ("from chute import client\n", "chute.client"),
                              ("from .. import recording\n", "chute.recording")):
            with self.subTest(text):
                problems = python_room_problems(tree({**CLEAN, "chute/analysis/bad.py": text}))
                self.assertEqual(len(problems), 1, problems)
                self.assertIn("python/chute/analysis/bad.py:1", problems[0])
                self.assertIn(culprit, problems[0])
                self.assertIn("chute.analysis imports nothing of the client side", problems[0])

    def test_the_client_side_importing_the_analysis_fails(self):
        for text in ("from chute.analysis.stats import block_average\n", "from chute import analysis\n",
                     "import chute.analysis.measures\n", "from .analysis import criteria\n"):
            with self.subTest(text):
                problems = python_room_problems(tree({**CLEAN, "chute/recording.py": "import h5py\n" + text}))
                self.assertEqual(len(problems), 1, problems)
                self.assertIn("python/chute/recording.py:2", problems[0])
                self.assertIn("the client side imports nothing of chute.analysis", problems[0])

    def test_the_real_package_passes(self):
        self.assertEqual(python_room_problems(pathlib.Path(__file__).resolve().parents[1]), [])


class EngineIncludes(unittest.TestCase):
    CLEAN = {"chute/simulation.cpp": '#include "chute/simulation.hpp"\n#include <vector>\n',
             "chute_mpi/domain_simulation.cpp": '#include <mpi.h>\n#include "chute/simulation.hpp"\n'
                                                '#include "chute_mpi/domain_grid.hpp"\n'}

    def test_a_clean_engine_passes(self):
        self.assertEqual(engine_problems(tree(self.CLEAN, "engine")), [])

    def test_the_one_process_engine_including_mpi_fails(self):
        for text, culprit in (('#include "chute_mpi/domain_grid.hpp"\n', "chute_mpi/domain_grid.hpp"),
                              ("#include <mpi.h>\n", "<mpi.h>"),
                              ('#include "chuted/run.hpp"\n', "chuted/run.hpp")):
            with self.subTest(text):
                problems = engine_problems(tree({**self.CLEAN, "chute/bad.cpp": text}, "engine"))
                self.assertEqual(len(problems), 1, problems)
                self.assertIn("engine/chute/bad.cpp:1", problems[0])
                self.assertIn(culprit, problems[0])

    def test_the_real_engine_passes(self):
        self.assertEqual(engine_problems(pathlib.Path(__file__).resolve().parents[1]), [])


if __name__ == "__main__":
    unittest.main()
