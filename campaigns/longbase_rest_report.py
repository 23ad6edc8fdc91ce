"""docs/reproduction.md's section on the long base from rest to rest (the
issue's item 6), from the committed summaries in campaigns/results/
longbase_rest/ (summary kind `transient`; made by campaigns/report.py).

The pile of longbase.toml, settled under a global drag (scene
preparation.settle_drag), so that it starts at rest: its kinetic energy
before the tilt against that of longbase's pile, which was settled without
one and breathes. Then the flow at 24 deg, tested for stationarity
(chute.analysis.stationarity) on its mean v_x from the tilt on: whether the
cessations, which the paper starts from steady flow, can fork from it.
Then the cessations from flow-24's last state, read as the long base's
(longbase_report: the trapping front, the rest time, the paper's Fig. 6).
"""
import numpy as np
import template
from longbase_report import (CESSATION_FIRST, CESSATION_STEP, Transient, at_rest_text, breathing_before, cessation,
                             cessation_values, figure_profiles, figure_traces)
from report_common import load_summaries

from chute.analysis import criteria, measures
from chute.analysis.stationarity import stationarity
from chute.analysis.stop_rule import series_verdict

NAME = "longbase_rest"
CAMPAIGN_POINTS = ("initiation-24", "flow-24", "cessation-18", "cessation-20", "cessation-22")  # longbase_rest.toml
AFTER_TILT = (1.0, 10.0, 50.0, 100.0, 200.0, 300.0, 400.0, 500.0, 700.0, 900.0, 1100.0)  # [tau]: the table's times
SERIES = ("time", "mean_velocity_x", "kinetic_energy_per_particle", "height")


def flow_series(run, flow):
    """The traces from the tilt on [tau after it]: the initiation's, then
    flow-24's (`flow`, its summary, or None), which goes on from the
    initiation's last state on the same clock. {name: array} of SERIES."""
    out = {"time": run.t, "mean_velocity_x": run.v, "kinetic_energy_per_particle": run.ke, "height": run.height}
    if flow is not None:
        tr = flow["traces"]
        later = np.array(tr["time"], dtype=float) - run.change > run.t[-1]
        for key in SERIES:
            shift = run.change if key == "time" else 0.0
            out[key] = np.concatenate([out[key], np.array(tr[key], dtype=float)[later] - shift])
    return out


def rest_before_tilt(run):
    """The pile's breathing at 0 deg before the tilt (chute.analysis.fronts.Breathing:
    its kinetic energy's mean and peak, the height's swing, the time span), or None."""
    found = breathing_before(run)
    return found[0] if found else None


def after_tilt_rows(series):
    t = series["time"]
    rows = []
    for when in AFTER_TILT:
        if when > t[-1] + 0.5:  # the last trace sample lies a sample short of the end
            break
        k = int(np.argmin(np.abs(t - when)))
        rows.append([f"{t[k]:.0f}", f"{series['mean_velocity_x'][k]:.3f}",
                     f"{series['kinetic_energy_per_particle'][k]:.3g}", f"{series['height'][k]:.2f}"])
    return rows


def run_on_text(result, reached, v_last, seconds_per_tau):
    """What running a flow that has not reached its window on would cost at
    its run's measured speed (to its settling time and a window of half that
    after it, criteria.MIN_WINDOW at least), and what it would settle."""
    a = result.approach
    if result.verdict != "not_reached" or a is None or not seconds_per_tau or result.settled_time <= reached:
        return ""
    more = result.settled_time - reached + max(criteria.MIN_WINDOW, 0.5 * result.settled_time)
    return (f" Running it on to a window after that, about {more:.0f} tau more, would take about "
            f"{more * seconds_per_tau / 3600:.1f} h of wall time at this run's {seconds_per_tau:.1f} s per tau, and "
            "the cessations would then start again from there; what it would settle is a start from a flow about "
            f"{100 * abs(a.x_inf - v_last) / v_last:.1f} % {'faster' if a.x_inf > v_last else 'slower'} than the one "
            "they started from, by the fitted v_inf (an extrapolation).")


def stationarity_text(result, reached, v_last):
    a = result.approach
    fit = (f"The approach of the mean v_x fits v_inf - A exp(-t / T) with v_inf = {a.x_inf:.2f} ± {a.x_inf_error:.2f} "
           f"sqrt(g d) and T = {a.relaxation_time:.0f} ± {a.relaxation_time_error:.1f} tau (the regression's errors "
           "on a smooth curve: the extrapolation is less sure than they say)"
           if a is not None else "The approach of the mean v_x does not fit a saturating exponential")
    if result.verdict == "steady":
        tr = result.trend
        return (f"{fit}. Over {result.window[0]:.0f}-{result.window[1]:.0f} tau after the tilt it is steady: its "
                f"trend is {tr.z:+.1f} standard errors ({tr.blocks} blocks of {tr.block_length:.1f} tau).")
    if result.verdict == "trend":
        tr = result.trend
        return (f"{fit}. Over {result.window[0]:.0f}-{result.window[1]:.0f} tau after the tilt it still drifts: its "
                f"trend is {tr.z:+.1f} standard errors, {100 * tr.relative_change:+.1f} % over the window.")
    if result.verdict == "undecided":
        tr = result.trend
        return (f"{fit}. Over {result.window[0]:.0f}-{result.window[1]:.0f} tau after the tilt it shows no "
                f"significant trend ({tr.z:+.1f} standard errors), but its block means leave "
                f"{tr.effective_blocks:.1f} effective blocks, too few to show that it holds none: undecided.")
    return (f"{fit}. So it is not steady: its window could start no earlier than {result.settled_time:.0f} tau "
            f"after the tilt (three relaxation times; later where the remnant is above the mean's error), and the "
            f"run reached {reached:.0f} tau ({100 * reached / result.settled_time:.0f} % of that), "
            f"with a mean v_x of {v_last:.2f}, {100 * abs(a.x_inf - v_last) / a.x_inf:.1f} % "
            f"{'below' if v_last < a.x_inf else 'above'} v_inf."
            if a is not None else f"{fit}; the run reached {reached:.0f} tau after the tilt.")


def run_end_text(c, tail=criteria.STILL_WINDOW):
    """How far a cessation ran, and how its end stands against the service's
    two criteria of rest (docs/measures.md): the kinetic energy below its
    run's rest level, or the pile still (its mean v_x averaged over the
    still window below the still speed)."""
    rest_level = c.summary["rest_kinetic_energy"]
    last = c.t >= c.t[-1] - tail
    ke_mean = float(np.mean(c.ke[last]))
    drift, swing = float(np.mean(c.v[last])), float(np.max(np.abs(c.v[last])))
    low, still = ke_mean < rest_level, measures.is_still(c.v[last])
    said = (f"{c.point} ran {c.t[-1]:.0f} tau after the change; over its last {tail:g} tau the kinetic energy is "
            f"{ke_mean:.1e} m g d per particle on average (the rest level: {rest_level:g}), and the mean v_x "
            f"{drift:+.1e} sqrt(g d) on average ({'below' if still else 'not below'} the still speed, "
            f"{criteria.STILL_SPEED:g}), swinging up to {swing:.1e}: ")
    if low and still:
        said += "at rest by both criteria."
    elif still:
        said += "still, so at rest, while the kinetic energy stays above the rest level: the arrested pile rings."
    elif low:
        said += "at rest by its kinetic energy."
    else:
        said += "not at rest."
    v = series_verdict(c.t, c.ke, tail, rest=rest_level)
    told = f"marginal: {v.reason}" if v.marginal else v.reason
    return said + f" By the one stop rule (the flow-line section) over the same {tail:g} tau: {told}."


def cessations(points, figures):
    """The cessations' subsection, filled (campaigns/templates/longbase_rest_cessations.md),
    with its figures; "" while none has a summary."""
    source = points.get("flow-24")
    done = [Transient(points[p]) for p in CAMPAIGN_POINTS if p.startswith("cessation-") and p in points]
    if source is None or not done:
        return ""
    flow = Transient(source)
    v_ref = flow.surface_velocity(flow.end.size - 1)
    ceasing = [(c, cessation(c, v_ref)) for c in done]
    values = cessation_values(ceasing, v_ref)
    values["ends"] = " ".join(run_end_text(c) for c in done)
    values.update(still_window=criteria.STILL_WINDOW, still_speed=criteria.STILL_SPEED)
    lowest = min(done, key=lambda c: c.tilt)
    # The paper's curves are 10 tau apart over its ~100 tau of stopping; ours
    # stops over hundreds of tau: at most about ten curves, as many as its.
    step = max(CESSATION_STEP, CESSATION_STEP * np.ceil((lowest.end[-1] - CESSATION_FIRST) / (10 * CESSATION_STEP)))
    wanted = np.arange(CESSATION_FIRST, lowest.end[-1] + 1e-9, step)
    ks = sorted({lowest.row_ending_at(t) for t in wanted}) or [lowest.end.size - 1]
    figure_profiles(lowest, ks, [f"{lowest.end[k]:.0f} tau" for k in ks],
                    f"Cessation from rest-to-rest flow: 24 -> {lowest.tilt:g} deg (Fig. 6), 5-tau blocks",
                    figures / "longbase_rest_cessation.png")
    figure_traces(done, figures / "longbase_rest_cessation_traces.png")
    name = "longbase_rest_cessations"
    return template.fill(template.load(name), values, name).rstrip("\n")


def report(results, figures):
    """The section's template and values, and what it found, in a few words."""
    points = {s["point"]: s for s in load_summaries(results / NAME)}
    init_s = points.get("initiation-24")
    if init_s is None:
        return {"template": "longbase_rest_not_run", "values": {}}, "no summaries"
    run = Transient(init_s)
    st = init_s["settings"]
    values = {k: st.get(k) for k in ("base", "length_x", "length_y", "pile_count", "accuracy", "time_step", "seed")}
    values["tilt"] = run.tilt
    seeds = {p["settings"].get("seed") for p in points.values()}
    values["pours"] = "One pour, one seed." if len(seeds) == 1 else f"{len(seeds)} seeds, one pour each."
    rest = rest_before_tilt(run)
    values["rest"] = (
        f"Before the tilt, over {rest.span:.0f} tau at 0 deg, its kinetic energy is {rest.kinetic_mean:.1e} m g d per "
        f"particle on average and up to {rest.kinetic_max:.1e}, and its height swings by {rest.swing:.2g} d. "
        f"{at_rest_text(rest.kinetic_mean)}.") if rest else "Too short a time at 0 deg to say."
    lb = {s["point"]: s for s in load_summaries(results / "longbase")}.get("initiation-24")
    lb_rest = rest_before_tilt(Transient(lb)) if lb else None
    values["against_breathing"] = (
        f"The same pile settled without the drag (longbase.toml, section above) had {lb_rest.kinetic_mean:.1e} on "
        f"average and up to {lb_rest.kinetic_max:.1e}, with a height swing of {lb_rest.swing:.3f} d: the drag takes "
        f"the average down {lb_rest.kinetic_mean / rest.kinetic_mean:.0f} times."
        if lb_rest and rest else "")
    series = flow_series(run, points.get("flow-24"))
    values["after_tilt_rows"] = after_tilt_rows(series)
    t, v = series["time"], series["mean_velocity_x"]
    after = t >= 0.0
    reached = float(t[-1])
    result = stationarity(t[after], v[after], 0.0)
    wall = points.get("flow-24", {}).get("wall_time")
    values["stationarity"] = stationarity_text(result, reached, float(v[-1])) + run_on_text(
        result, reached, float(v[-1]), wall["seconds"] / wall["tau"] if wall and wall.get("tau") else None)
    values["verdict"] = {"steady": "steady", "trend": "drifting", "undecided": "undecided",
                         "not_reached": "not reached"}[result.verdict]
    costs = []
    for name in ("initiation-24", "flow-24"):
        wall = points.get(name, {}).get("wall_time")
        if wall:
            costs.append(f"{name} took {wall['seconds'] / 60:.0f} min of wall time for {wall['tau']:.0f} tau "
                         f"({wall['seconds'] / wall['tau']:.1f} s per tau)")
    values["cost"] = ("; ".join(costs) + ", from the first to the last command of each." if costs else "")
    values["cessations"] = cessations(points, figures)
    missing = [p for p in CAMPAIGN_POINTS if p not in points]
    values["not_run"] = ("Not run yet: " + ", ".join(missing) + "." if missing else "Every point has run.")
    return {"template": NAME, "values": values}, f"{len(points)} of {len(CAMPAIGN_POINTS)} points"
