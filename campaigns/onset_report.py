"""docs/reproduction.md's onset section (theta_m, the static heights), from
the committed summaries in campaigns/results/onset/ (made by
campaigns/report.py). Heights poured with several seeds are averaged, with
the standard error of the mean over the seeds as the error."""
from types import SimpleNamespace

from report_common import load_summaries

from chute.analysis.measures import REST_KINETIC_ENERGY
from chute.analysis.stats import combine

NAME = "onset"
LEVEL = "0.001"  # the kinetic-energy level [m g d] whose theta_m the figures use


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
                mean_and_error([s["theta_m"].get("0.001") for s in runs]),
                mean_and_error([s["theta_m"].get("0.01") for s in runs]))
            for n, runs in by_height(points).items()}


def fmt(estimate):
    m, e, n = estimate
    if m is None:
        return "never"
    return f"{m:.2f}" if e is None else f"{m:.2f} ± {e:.2f}"


def section(points):
    lines = ["## The onset of flow: theta_m (Fig. 3, open squares)", ""]
    if not points:
        return "\n".join(lines + ["Not run yet: `campaigns/run.sh onset`."])
    st, ramp = points[0]["settings"], points[0]["ramp"]
    seeds = sorted({s["settings"]["seed"] for s in points})
    lines.append(
        f"Settings: base {st.get('base')} {st.get('length_x')} x {st.get('length_y')} d, preset "
        f"`{st.get('accuracy')}` (dt = {st.get('time_step')} tau), seeds {', '.join(map(str, seeds))}; each pile "
        f"poured and settled at 0 deg (this project's preparation, phi ~ 0.60), tilted to {ramp['start_tilt']:g} "
        f"deg, then ramped at {ramp['rate_deg_per_tau']:g} deg per tau to {ramp['target']:g} deg. theta_m: the tilt "
        f"from which the kinetic energy per particle stays above the level for {points[0]['sustained_tau']:g} tau, "
        "counted from the first moment the pile is at rest on the ramp. Means over the seeds, with the standard "
        "error of the mean. Command: `campaigns/run.sh onset`, then `/usr/bin/python3 campaigns/report.py`.")
    lines += ["", "| N | seeds | static h [d] | theta_m, KE > 1e-3 [deg] | theta_m, KE > 1e-2 [deg] |",
              "|---:|---:|---:|---:|---:|"]
    for n, (h, t3, t2) in combined(points).items():
        lines.append(f"| {n} | {h[2]} | {fmt(h)} | {fmt(t3)} | {fmt(t2)} |")
    early = [s for s in points if s["first_motion_tilt"] is not None
             and s["first_motion_tilt"] - s["ramp"]["start_tilt"] < 0.5]
    if early:
        lines += ["", f"In {len(early)} of {len(points)} piles the kinetic energy rises above the rest level "
                  f"({REST_KINETIC_ENERGY:g} m g d) within half a degree of the ramp's start: creep and rattles at the surface (the paper's "
                  "\"a few particles at the free surface rearrange\"), not flow; theta_m is where motion grows "
                  "and lasts."]
    lines += ["", "The paper quotes 3-4 degrees of spread in theta_m from experiments on construction history. A "
              "ramp reads theta_m late by the rate times the time the flow takes to grow past the level "
              f"({ramp['rate_deg_per_tau']:g} deg per tau of growth); the two levels' columns show how much that "
              "is."]
    return "\n".join(lines)


def report(results):
    points = sorted(load_summaries(results / "onset"), key=lambda s: s["settings"]["pile_count"])
    return section(points), f"{len(points)} points", points
