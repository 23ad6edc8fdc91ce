"""docs/reproduction.md's onset section (theta_m, the static heights), from
the committed summaries in campaigns/results/onset/ (made by
campaigns/report.py). Heights poured with several seeds are averaged, with
the standard error of the mean over the seeds as the error."""
from types import SimpleNamespace

from report_common import load_summaries

from chute.analysis import criteria
from chute.analysis.stats import combine

NAME = "onset"
LEVEL = f"{criteria.ONSET_LEVEL:g}"  # the summaries' key of the level whose theta_m the figures use


def theta_m_of(s, level=LEVEL):
    return s["theta_m"].get(level)


def mean_and_error(values):
    """(mean, standard error over the values, count) of the values that are not
    None (chute.analysis.stats.combine); the error is None for a single value."""
    values = [v for v in values if v is not None]
    if not values:
        return None, None, 0
    mean, error = combine([SimpleNamespace(mean=v, error=0.0) for v in values])
    return mean, (error if len(values) > 1 else None), len(values)


def by_height(points):
    """{N: [summaries over seeds]}."""
    out = {}
    for s in points:
        out.setdefault(s["settings"]["pile_count"], []).append(s)
    return dict(sorted(out.items()))


def combined(points):
    """Per N: (static h, theta_m at 1e-3, theta_m at 1e-2), each (mean, error, seeds)."""
    return {n: (mean_and_error([s["static_height"] for s in runs]),
                mean_and_error([s["theta_m"].get(f"{criteria.ONSET_LEVELS[0]:g}") for s in runs]),
                mean_and_error([s["theta_m"].get(f"{criteria.ONSET_LEVELS[1]:g}") for s in runs]))
            for n, runs in by_height(points).items()}


def fmt(estimate):
    m, e, n = estimate
    if m is None:
        return "never"
    return f"{m:.2f}" if e is None else f"{m:.2f} ± {e:.2f}"


def exponent_text(x):
    """1e-3 for 0.001: the levels as the table's header names them."""
    return f"{x:.0e}".replace("e-0", "e-")


def early_text(early, points):
    """The piles that move within EARLY_MOTION of the ramp's start: creep, said
    only where there is some."""
    if not early:
        return ""
    return (f"In {len(early)} of {len(points)} piles the kinetic energy rises above the rest level "
            f"({criteria.REST_KINETIC_ENERGY:g} m g d) within {criteria.EARLY_MOTION:g} deg of the ramp's start: "
            "creep and rattles at the surface (the paper's \"a few particles at the free surface rearrange\"), "
            "not flow; theta_m is where motion grows and lasts.")


def section(points):
    """The section's template and its values."""
    if not points:
        return {"template": "onset_not_run", "values": {}}
    st, ramp = points[0]["settings"], points[0]["ramp"]
    seeds = sorted({s["settings"]["seed"] for s in points})
    early = [s for s in points if s["first_motion_tilt"] is not None
             and s["first_motion_tilt"] - s["ramp"]["start_tilt"] < criteria.EARLY_MOTION]
    return {"template": "onset", "values": {
        "base": st.get("base"), "length_x": st.get("length_x"), "length_y": st.get("length_y"),
        "accuracy": st.get("accuracy"), "time_step": st.get("time_step"), "seeds": ", ".join(map(str, seeds)),
        "start_tilt": ramp["start_tilt"], "rate": ramp["rate_deg_per_tau"], "target": ramp["target"],
        "sustained": points[0]["sustained_tau"],
        "level_low": exponent_text(criteria.ONSET_LEVELS[0]), "level_high": exponent_text(criteria.ONSET_LEVELS[1]),
        "rows": [[n, h[2], fmt(h), fmt(t3), fmt(t2)] for n, (h, t3, t2) in combined(points).items()],
        "early": early_text(early, points)}}


def report(results):
    points = sorted(load_summaries(results / "onset"), key=lambda s: s["settings"]["pile_count"])
    return section(points), f"{len(points)} points", points
