"""What the report's sections share: the paper's numbers, reading the
committed summaries, and drawing figures."""
import json
import pathlib
import sys
from dataclasses import dataclass

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "python"))

# Silbert, Landry and Grest (2003): eq. (7) fitted to their flow line, and the
# Froude slopes they quote (theirs from the surface velocity; Pouliquen's
# from the depth-averaged one).
PAPER = {"theta_1": 19.60, "theta_2": 28.50, "length": 8.5, "beta_surface": 0.147, "beta_pouliquen": 0.136,
         "height_8000_at_24": 39.6}  # [d], Fig. 2: N = 8000 on the 20 x 10 base, flowing at 24 deg


def _all(folder):
    return [json.loads(p.read_text()) for p in sorted(pathlib.Path(folder).glob("*.json"))]


def load_summaries(folder):
    """Every point's summary in `folder`, in name order (none when it does not
    exist), without the points whose run failed (failed_points)."""
    return [s for s in _all(folder) if "failed" not in s]


# The campaigns of steady flows run long (froude_steady.toml's 1000 tau, and
# froude_long.toml's same pours run longer: the same scene, seed and
# commands, so that their first 1020 tau are froude_steady's bits).
STEADY_CAMPAIGNS = ("froude_steady", "froude_long")


def longest_by(summaries, key, rank=lambda s: 0):
    """{key(s): the longest run (simulated time) of the summaries with that key};
    with `rank`, the highest-ranked of them first and the longest among those."""
    def order(s):
        return rank(s), s.get("simulated_time", 0.0)
    longest = {}
    for s in summaries:
        k = key(s)
        if k not in longest or order(s) > order(longest[k]):
            longest[k] = s
    return longest


def longest_runs(summaries):
    """{(N, tilt, seed): the pour's longest run}. A pour's shorter runs
    (froude.toml's 300 tau, froude_steady.toml's 1000 tau where
    froude_long.toml ran the same pour longer) are the same pour's start,
    not other pours."""
    return longest_by(summaries, lambda s: (s["settings"]["pile_count"], s["tilt_deg"], s["settings"].get("seed")))


def steady_flow_runs(results):
    """The summaries of STEADY_CAMPAIGNS under `results`, each pour's longest run only, in point order,
    each with the campaign it came from ("source_campaign")."""
    runs = [dict(s, source_campaign=campaign) for campaign in STEADY_CAMPAIGNS
            for s in load_summaries(results / campaign)]
    return sorted(longest_runs(runs).values(), key=lambda s: s["point"])


def failed_points(folder):
    """(point, reason) of the points whose run failed."""
    return [(s["point"], s["failed"]) for s in _all(folder) if "failed" in s]


def draw_flow_lines(ax, fit, heights):
    """Eq. (7) as fitted here (when there is a fit) and as the paper fitted it, h against theta_r(h)."""
    from chute.analysis.flowline import theta_r
    if fit is not None:
        ax.plot(theta_r(heights, fit.theta_1, fit.theta_2, fit.length), heights, "-", color="k",
                label=f"eq. (7) fit: {fit.theta_1:.1f}, {fit.theta_2:.1f} deg, l = {fit.length:.1f} d")
    ax.plot(theta_r(heights, PAPER["theta_1"], PAPER["theta_2"], PAPER["length"]), heights, "--", color="gray",
            label="paper: 19.6, 28.5 deg, l = 8.5 d")


def as_array(values):
    """A summary's list (or list of lists) as floats, with None (a NaN the
    summary could not store in JSON) as NaN."""
    if isinstance(values, (list, tuple)) and values and isinstance(values[0], (list, tuple)):
        return np.array([as_array(row) for row in values], dtype=float)
    return np.array([np.nan if x is None else x for x in values], dtype=float)


def pyplot():
    """matplotlib.pyplot on the Agg backend (files only, no display)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def save_figure(fig, path):
    import matplotlib.pyplot as plt
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def made_with_shared_definitions(points):
    """How many of `points` were summarised with chute.analysis.measures' definitions
    (their `definitions` field; none before it existed)."""
    from chute.analysis import measures
    return sum(1 for s in points if s.get("definitions", 1) >= measures.DEFINITIONS)


def state_rule(points):
    """How the flow states of `points` (steady or profiles summaries) were
    decided, in a sentence: chute.analysis.measures' one definition, or the analysis'
    own rule of before (summaries without `definitions`), or both with
    their counts."""
    from chute.analysis import criteria
    shared = made_with_shared_definitions(points)
    now = (f"the project's one flow-state rule (chute.analysis.measures, the service's own): at rest below "
           f"{criteria.REST_KINETIC_ENERGY:g} m g d per particle; accelerating or decelerating when the "
           f"least-squares change over the window exceeds {100 * criteria.TREND:g} % of the mean and the "
           f"scatter about the fit; else steady (scatter under {100 * criteria.STEADY_FLUCTUATION:g} % of the "
           f"mean), avalanching (at least {100 * criteria.AVALANCHE_FLUCTUATION:g} %) or irregular")
    before = (f"the analysis' rule of before the shared definitions: at rest below "
              f"{criteria.REST_KINETIC_ENERGY:g} m g d per particle, accelerating or decelerating when the fitted "
              f"change over the window exceeds {100 * criteria.TREND_BEFORE:g} % of the mean, intermittent when the "
              f"standard deviation about the mean exceeds {100 * criteria.INTERMITTENT_BEFORE:g} % of it, else steady")
    if shared == len(points):
        return f"The state is {now}."
    if shared == 0:
        return f"The state is {before}."
    return (f"The state of {shared} of these {len(points)} summaries is {now}; that of the "
            f"{len(points) - shared} made before is {before}.")


def bulk_rule(points):
    """Over which bins the summaries' bulk phi was averaged (chute.analysis.measures'
    bulk since the shared definitions, 0.2 h-0.8 h before)."""
    from chute.analysis import criteria
    shared = made_with_shared_definitions(points)
    now = f"{criteria.BULK_RANGE[0]:g} h to {criteria.BULK_RANGE[1]:g} h"
    if shared == len(points):
        return now
    before = f"{criteria.BULK_RANGE_BEFORE[0]:g} h to {criteria.BULK_RANGE_BEFORE[1]:g} h"
    if shared == 0:
        return before
    return f"{now} in {shared} summaries, {before} in the {len(points) - shared} made before"


@dataclass(frozen=True)
class Row:
    """A row of the side-by-side table: the quantity, the paper's value, ours,
    the campaign that made it, and the summaries behind our value (their
    pours, settings and stationarity go in the row). steady_claim: the value
    rests on steady flows (so each point's stationarity verdict counts),
    not on stop or onset verdicts. by_height: the value's points are
    heights (the flow line's: each height's pours are its lowerings' and stop
    tests' seeds, whatever the tilt), not settings (N, tilt)."""
    quantity: str
    paper: str
    ours: str
    source: str
    points: tuple = ()
    steady_claim: bool = False
    by_height: bool = False


def pours_by_point(points, by_height=False):
    """{(N, tilt): the pours (seeds) with a summary among `points`}; {(N,): ...} by_height."""
    seeds = {}
    for s in points:
        n = s["settings"].get("pile_count")
        key = (n,) if by_height else (n, s.get("tilt_deg"))
        seeds.setdefault(key, set()).add(s["settings"].get("seed"))
    return seeds


def pours_text(points, by_height=False):
    """How many pours (seeds) stand behind each of `points`' settings (N, tilt),
    or each height (by_height): "1", or the range over them ("1-3")."""
    counts = sorted(len(v) for v in pours_by_point(points, by_height).values())
    if not counts:
        return "-"
    return f"{counts[0]}" if counts[0] == counts[-1] else f"{counts[0]}-{counts[-1]}"


def settings_text(points):
    """The accuracy presets that made `points`."""
    presets = sorted({str(s["settings"].get("accuracy")) for s in points})
    return ", ".join(f"`{p}`" for p in presets) if presets else "-"


def stationarity_text(row, verdicts):
    """How many of the row's flowing points pass the stationarity test
    (`verdicts`: point name -> passes), or why the test does not apply."""
    if not row.steady_claim:
        return "n/a (stop or onset verdicts)"
    tested = [verdicts[s["point"]] for s in row.points if s["point"] in verdicts]
    if not tested:
        return "not tested"
    return f"{sum(tested)} of {len(tested)} pass"


def plain(value):
    """`value` with numpy's numbers and arrays as Python's, tuples as lists:
    what the results file (JSON) can hold and give back unchanged."""
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [plain(v) for v in value]
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    return value
