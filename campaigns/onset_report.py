"""docs/reproduction.md's onset section (theta_m, the static heights), from
the committed summaries in campaigns/results/onset/ (poured piles) and
campaigns/results/onset_flowed/ (the paper's procedure: piles that flowed
and were brought to rest), made by campaigns/report.py. Heights poured with
several seeds are averaged, with the standard error of the mean over the
seeds as the error. Each theta_m is set beside this project's theta_r at its
static height (the flow line's eq. 7 fit), and one below it is flagged: a
pile cannot start flowing below the tilt at which a flowing one stops."""
from types import SimpleNamespace

import numpy as np
from report_common import Row, load_summaries
from scipy.stats import norm
from scipy.stats import t as student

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
    only where there is some; motion that did not grow into flow where the
    pile's theta_m lies more than EARLY_MOTION above its first motion."""
    if not early:
        return ""
    # How far above its first motion each pile's theta_m lies (None: no theta_m reached).
    rise = [None if theta_m_of(s) is None else theta_m_of(s) - s["first_motion_tilt"] for s in early]
    grew = [r for r in rise if r is None or r <= criteria.EARLY_MOTION]
    head = (f"In {len(early)} of {len(points)} piles the kinetic energy rises above the rest level "
            f"({criteria.REST_KINETIC_ENERGY:g} m g d) within {criteria.EARLY_MOTION:g} deg of the ramp's start")
    where = ("the summaries keep no place for it; the paper saw \"a few particles at the free surface "
             "rearrange\"")
    if not grew:
        return (f"{head}: motion that does not grow into flow (their theta_m lie "
                f"{min(rise):.1f} deg or more above it; {where}); "
                "theta_m is where motion grows and lasts.")
    return (f"{head} ({where}); in {len(grew)} of them it grows into flow within {criteria.EARLY_MOTION:g} deg "
            "or no theta_m was reached, so there the early motion is the onset itself; theta_m is where motion grows "
            "and lasts.")


def theta_r_at(fit, h):
    return None if fit is None or h is None else fit.theta_r(h)


def below_theta_r(rows):
    """Where theta_m lies below theta_r: (N, kind, theta_m, theta_r, the
    difference in units of its error or None where neither has one)."""
    out = []
    for n, kind, tm, tr, error, pours in rows:
        if tm is not None and tr is not None and tm < tr:
            out.append((n, kind, tm, tr, (tm - tr) / error if error else None, pours))
    return out


def level_for(pours, level=2.0):
    """The |z| beyond which beyond_level calls a difference significant for `pours` pours."""
    return float(student.ppf(norm.cdf(level), pours - 1))


def beyond_level(z, pours, level=2.0):
    """Whether a difference of z errors lies beyond the two-sided level of
    `level` normal errors, by Student's t for the pours' degrees of freedom
    (pours - 1): two or three pours' scatter is itself uncertain. The error
    holds the flow line's part too, whose degrees of freedom are more, so
    this errs on the cautious side."""
    return z is not None and pours > 1 and abs(z) > level_for(pours, level)


def theta_r_error_at(fit, h):
    return None if fit is None or h is None else fit.theta_r_error(h)


def comparison_rows(poured, flowed, fit):
    """(table rows, flag entries) of theta_m poured and flowed beside theta_r(static h)."""
    pc, fc = combined(poured), combined(flowed)
    table, flags = [], []
    for n in sorted(set(pc) | set(fc)):
        cells = [n]
        for kind, c in (("poured", pc), ("flowed", fc)):
            h, t3, _ = c.get(n, ((None, None, 0), (None, None, 0), (None, None, 0)))
            tr, tr_error = theta_r_at(fit, h[0]), theta_r_error_at(fit, h[0])
            cells += [fmt(h) if h[2] else "-", fmt(t3) if h[2] else "-", "-" if tr is None else f"{tr:.2f}"]
            # One pour has no spread to give theta_m an error: its difference then has no sigma.
            error = float(np.hypot(t3[1], tr_error or 0.0)) if t3[1] is not None else None
            flags.append((n, kind, t3[0], tr, error, t3[2]))
        table.append(cells)
    return table, below_theta_r(flags)


def flag_text(flags):
    if not flags:
        return "No theta_m lies below theta_r at its height."
    parts = [f"N = {n} ({kind}: theta_m {tm:.2f} against theta_r {tr:.2f} deg"
             + ("" if z is None else f", {z:+.1f} sigma, {k} pours") + ")" for n, kind, tm, tr, z, k in flags]
    beyond = sum(1 for *_, z, k in flags if beyond_level(z, k))
    meaning = ("within the errors none of them shows an onset below theta_r, which would not be physical (a static "
               "pile would start to flow where a flowing one stops)" if beyond == 0 else
               f"an onset below theta_r is not physical (a static pile would start to flow where a flowing one "
               f"stops), so the {beyond} beyond the level point to a fault in one of the two measurements")
    return (f"theta_m lies below theta_r in {len(flags)} case{'' if len(flags) == 1 else 's'}, "
            f"{beyond} of them beyond the two-sided level of 2 sigma (the pours' error of theta_m and the flow "
            "line's of theta_r combined, judged by Student's t for the pours' degrees of freedom: for "
            + ", ".join(f"{k} pours beyond {level_for(k):.1f} sigma" for k in sorted({k for *_, k in flags if k > 1}))
            + "; a height of one pour has no sigma): " + "; ".join(parts) + f". So {meaning}.")


def flowed_text(flowed):
    if not flowed:
        return ("The paper's procedure (campaigns/onset_flowed.toml: flowed 10 tau at 30 deg, brought back to "
                "0 deg at 0.5 deg per tau, relaxed, then the same ramp) has not run yet.")
    return (f"The paper's procedure, {len(flowed)} piles (campaigns/onset_flowed.toml, seed "
            f"{', '.join(sorted({str(s['settings']['seed']) for s in flowed}))}): each flowed 10 tau at 30 deg, "
            "was brought back to 0 deg at 0.5 deg per tau and relaxed, then took the same ramp.")


def section(points, flowed=(), fit=None):
    """The section's template and its values."""
    if not points:
        return {"template": "onset_not_run", "values": {}}
    st, ramp = points[0]["settings"], points[0]["ramp"]
    seeds = sorted({s["settings"]["seed"] for s in points})
    early = [s for s in points if s["first_motion_tilt"] is not None
             and s["first_motion_tilt"] - s["ramp"]["start_tilt"] < criteria.EARLY_MOTION]
    table, flags = comparison_rows(points, list(flowed), fit)
    return {"template": "onset", "values": {
        "base": st.get("base"), "length_x": st.get("length_x"), "length_y": st.get("length_y"),
        "accuracy": st.get("accuracy"), "time_step": st.get("time_step"), "seeds": ", ".join(map(str, seeds)),
        "start_tilt": ramp["start_tilt"], "rate": ramp["rate_deg_per_tau"], "target": ramp["target"],
        "sustained": points[0]["sustained_tau"],
        "level_low": exponent_text(criteria.ONSET_LEVELS[0]), "level_high": exponent_text(criteria.ONSET_LEVELS[1]),
        "rows": [[n, h[2], fmt(h), fmt(t3), fmt(t2)] for n, (h, t3, t2) in combined(points).items()],
        "early": early_text(early, points), "flowed": flowed_text(list(flowed)), "comparison_rows": table,
        "below_theta_r": flag_text(flags)}}


def flowed_rows(flowed, fit=None):
    """The side-by-side table's row for theta_m by the paper's procedure, with
    the heights where it lies below theta_r named."""
    if not flowed:
        return []
    c = combined(flowed)
    _, flags = comparison_rows([], flowed, fit)
    below = {n for n, *_ in flags}
    cells = "; ".join(f"h = {h[0]:.1f}: {fmt(t)}" + (" (below theta_r)" if n in below else "")
                      for n, (h, t, _) in c.items())
    return [Row("theta_m(h) by the paper's procedure (flowed, brought to rest, relaxed, tilted) [deg]",
                "above theta_r, history-dependent", cells, "onset_flowed", tuple(flowed))]


def report(results, fit=None):
    """(section, what it says, the poured piles' summaries, the side-by-side
    table's rows of the flowed ones); `fit`: the flow line (eq. 7), for
    theta_r at each static height."""
    order = lambda s: s["settings"]["pile_count"]  # noqa: E731
    points = sorted(load_summaries(results / "onset"), key=order)
    flowed = sorted(load_summaries(results / "onset_flowed"), key=order)
    return (section(points, flowed, fit), f"{len(points)} points, {len(flowed)} flowed", points,
            flowed_rows(flowed, fit))
