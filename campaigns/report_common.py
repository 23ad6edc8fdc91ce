"""What the report's sections share: the paper's numbers and reading the
committed summaries."""
import json
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "client" / "python"))

# Silbert, Landry and Grest (2003): eq. (7) fitted to their flow line, and the
# Froude slopes they quote (theirs from the surface velocity; Pouliquen's
# from the depth-averaged one).
PAPER = {"theta_1": 19.60, "theta_2": 28.50, "length": 8.5, "beta_surface": 0.147, "beta_pouliquen": 0.136}


def _all(folder):
    return [json.loads(p.read_text()) for p in sorted(pathlib.Path(folder).glob("*.json"))]


def load_summaries(folder):
    """Every point's summary in `folder`, in name order (none when it does not
    exist), without the points whose run failed (failed_points)."""
    return [s for s in _all(folder) if "failed" not in s]


def failed_points(folder):
    """(point, reason) of the points whose run failed."""
    return [(s["point"], s["failed"]) for s in _all(folder) if "failed" in s]
