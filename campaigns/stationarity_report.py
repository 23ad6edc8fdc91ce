"""docs/reproduction.md's stationarity section: whether each steady-flow
point of the flow rule (campaigns/results/froude/, and the longer runs of
campaigns/results/froude_steady/ once they exist) was steady over its
averaging window, by the test of chute.analysis.stationarity (the approach after the
tilt fitted by a saturating exponential, the window at least three fitted
relaxation times after it and late enough that the approach's remnant is
below the error of the window's mean, and no significant trend of the block means in
the window), applied to the kinetic energy and the mean v_x traces that
each summary keeps in 0.5-tau means. Made by campaigns/report.py.

The time of the tilt is read from the campaign file's protocols (the runs
before the tilt line), the same for every grid of a campaign.
"""
import re
import tomllib

import numpy as np

from report_common import ROOT, load_summaries, pyplot, save_figure

from chute.analysis import criteria
from chute.analysis.stationarity import fit_trend, stationarity
from chute.analysis.stats import block_average, consecutive_means, deviation, long_block_error

NAME = "stationarity"
CAMPAIGNS = ("froude", "froude_steady", "froude_long")
SERIES = (("mean_velocity_x", "v_x"), ("kinetic_energy_per_particle", "KE"))


def tilt_time(campaign):
    """The simulated time [tau] at which every protocol of campaigns/CAMPAIGN.toml sets its tilt."""
    spec = tomllib.loads((ROOT / "campaigns" / f"{campaign}.toml").read_text())
    times = set()
    for grid in spec.get("grid", []) + spec.get("point", []):
        elapsed = 0.0
        for line in grid["protocol"].splitlines():
            words = line.split()
            if words[:1] == ["tilt"]:
                times.add(elapsed)
                break
            match = re.fullmatch(r"run\s+([0-9.eE+-]+)\s+tau", line.strip())
            if match:
                elapsed += float(match.group(1))
    if len(times) != 1:
        raise ValueError(f"stationarity_report: {campaign}.toml's protocols tilt at {sorted(times)}, expected one time")
    return times.pop()


def point_rows(campaign, summaries, change):
    rows = []
    for s in summaries:
        trace = s.get("trace")
        if not trace:
            continue
        row = {"campaign": campaign, "point": s["point"], "state": s["state"], "end": s["simulated_time"],
               "window_start": s["window"][0], "seed": s["settings"]["seed"], "change": change,
               "accuracy": s["settings"]["accuracy"]}
        if s["state"] == "at_rest":
            rows.append(row)
            continue
        for key, label in SERIES:
            row[label] = stationarity(trace["start_time"], trace[key], change, window_start=s["window"][0])
        rows.append(row)
    return rows


def passes(row):
    """A tested flowing point is steady: both its mean v_x and its kinetic energy pass."""
    return bool(row["v_x"].steady and row["KE"].steady)


VERDICT_WORDS = {"steady": "steady", "trend": "drifts", "undecided": "undecided", "not_reached": "not settled"}


def test_labels(campaign, summaries):
    """{point: what the stationarity test says of it, in a few words}, for a
    campaign outside this section (its summaries' windows, its protocols'
    tilt time): "passes", or the verdict of each series that does not."""
    labels = {}
    for row in point_rows(campaign, summaries, tilt_time(campaign)):
        if row["state"] == "at_rest":
            continue
        labels[row["point"]] = "passes" if passes(row) else ", ".join(
            f"{label} {VERDICT_WORDS[row[label].verdict]}" for _, label in SERIES if not row[label].steady)
    return labels


def tested_state(row):
    """A tested flowing point's state for the claims that need one: "steady"
    when it passes the stationarity test; "accelerating" or "decelerating"
    when it fails and its summary's kinetic energy changed by more than
    criteria.TREND of its mean over the window (the summary's own state,
    chute.analysis.measures.classify_flow); else "unsettled": not shown to
    be steady (a small drift, a window not yet reached, or one undecided)."""
    if passes(row):
        return "steady"
    if row["state"] in ("accelerating", "decelerating"):
        return row["state"]
    return "unsettled"


def verdict_text(result):
    return {"steady": "steady", "trend": "trend", "undecided": "undecided", "not_reached": "not reached"}[result.verdict]


# A fitted relaxation time beyond this many run lengths says only that the
# run saw no approach to an end: its digits are noise (and could differ in
# the last bits from one machine's libraries to another's).
FAR = criteria.NO_END_IN_SIGHT


def approach_text(result, span):
    a = result.approach
    if a is None:
        return "no fit"
    if a.relaxation_time > FAR * span:
        return f"T > {FAR * span:.0f} (no end in sight)"
    return f"{a.x_inf:.3g} +- {a.x_inf_error:.2g}, T = {a.relaxation_time:.3g} +- {a.relaxation_time_error:.2g}"


def settled_text(results, change, span):
    settled = max(r.settled_time for r in results)
    return f"> {change + FAR * span:.0f}" if settled > change + FAR * span else f"{settled:.0f}"


def not_passing_text(wrong):
    """How many of the points called steady by the summaries' rule fail the
    test, counted per campaign in the order the campaigns come: `wrong` is
    (campaign, point) pairs (the table names each point)."""
    if not wrong:
        return "none fails the test"
    counts = {}
    for campaign, _ in wrong:
        counts[campaign] = counts.get(campaign, 0) + 1
    per = ", ".join(f"{campaign} {count}" for campaign, count in counts.items())
    return f"{len(wrong)} {'does' if len(wrong) == 1 else 'do'} not pass ({per}; the table shows which)"


def section(rows, changes):
    """The section's template and its values."""
    flowing = [r for r in rows if r["state"] != "at_rest"]
    steady = [r for r in flowing if passes(r)]
    unreached = [r for r in flowing if "not_reached" in (r["v_x"].verdict, r["KE"].verdict)]
    trends = [r for r in flowing if "trend" in (r["v_x"].verdict, r["KE"].verdict) and r not in unreached]
    undecided = [r for r in flowing if r not in steady and r not in unreached and r not in trends]
    said_steady = [(r["campaign"], r["point"]) for r in flowing if r["state"] == "steady"]
    passing = {(r["campaign"], r["point"]) for r in steady}
    wrong = [point for point in said_steady if point not in passing]
    table = []
    for r in rows:
        if r["state"] == "at_rest":
            table.append([r["campaign"], r["point"], r["seed"], f"{r['end']:g}", "at rest", "", "", "", "", ""])
            continue
        v, k = r["v_x"], r["KE"]
        window = f"{v.window[0]:.0f}-{v.window[1]:.0f}" if v.window else ""
        span = r["end"] - r["change"]
        table.append([r["campaign"], r["point"], r["seed"], f"{r['end']:g}", r["state"], verdict_text(v),
                      verdict_text(k), window, approach_text(v, span), settled_text((v, k), r["change"], span)])
    return {"template": NAME, "values": {
        "relaxations": criteria.RELAXATIONS, "remnant_errors": criteria.REMNANT_ERRORS, "trend_z": criteria.TREND_Z,
        "min_window": criteria.MIN_WINDOW,
        "tilt_times": ", ".join(f"{c}.toml tilts at t = {t:g} tau" for c, t in changes.items()),
        "presets": ", ".join(f"`{a}`" for a in sorted({r["accuracy"] for r in rows})),
        "flowing": len(flowing), "at_rest": len(rows) - len(flowing), "steady": len(steady), "trends": len(trends),
        "unreached": len(unreached), "undecided": len(undecided), "min_effective": criteria.MIN_EFFECTIVE_BLOCKS,
        "said_steady": len(said_steady), "wrong": not_passing_text(wrong),
        "rows": table}}


# What the long pours' drift is looked for in: the series each summary keeps
# besides mean v_x (0.5-tau means of the trace, and the bulk's volume
# fraction frame by frame), the blocks their co-movement is read in, and
# the long blocks whose scatter checks the block error of the mean v_x.
DRIFT_SERIES = (("height", "h"), ("contacts_per_particle", "contacts"))
COMOVE_BLOCK = 20.0   # [tau]
LONG_BLOCK = criteria.LONG_BLOCK  # [tau]


def trend_text(trend):
    return "" if trend is None else f"{100 * trend.relative_change:+.2f} % ({trend.z:+.1f} sigma)"


def long_block_ratio(t, x, dt):
    """The error of the window's mean from its LONG_BLOCK means about the
    fitted line (chute.analysis.stats.long_block_error) over its block error,
    both of the series less that line, so that a trend itself does not
    count: about 1 when the block averaging caught every correlation, above
    1 when a slower one escaped it. (None, blocks) when fewer than 4 long
    blocks fit."""
    error, blocks = long_block_error(x, int(round(LONG_BLOCK / dt)), about_line=True)
    if error is None:
        return None, blocks
    residual = x - np.polyval(np.polyfit(t - t.mean(), x, 1), t - t.mean())
    return error / block_average(residual, dt=dt).error, blocks


def long_ratios_text(ratios):
    """The long-block ratios' spread over the points, for the section's text."""
    if not ratios:
        return "no point holds four long blocks yet"
    above = sum(r > 1.0 for r in ratios)
    median = float(np.median(ratios))
    return (f"over the {len(ratios)} points that hold four or more, the ratio is {ratios[0]:.2f}-{ratios[-1]:.2f}, "
            f"median {median:.2f}, above 1 in {above}"
            + (". So a pour's own error bar can be short by about that factor, and a sigma count between two windows "
               "of one pour (the next table) overstated by as much" if median > 1.0 else
               ": the block errors caught the slow correlations in most of them"))


def comovement(t, a, b, dt):
    """The correlation coefficient of the COMOVE_BLOCK means of two series."""
    per = int(round(COMOVE_BLOCK / dt))
    if t.size // per < 4:
        return None
    return float(np.corrcoef(consecutive_means(a, per), consecutive_means(b, per))[0, 1])


def drift_rows(rows, summaries):
    """For each tested point whose summary keeps the drift series: the trend
    over its v_x window of v_x and of each of them, how the mean v_x moves
    with the contacts, and the long-block check of its error."""
    by_point = {s["point"]: s for s in summaries}
    table = []
    for r in rows:
        s = by_point.get(r["point"])
        v = r.get("v_x")
        if s is None or v is None or v.window is None or "contacts_per_particle" not in s["trace"]:
            continue
        trace = s["trace"]
        t = np.asarray(trace["start_time"], dtype=float)
        inside = t >= v.window[0]
        vx = np.asarray(trace["mean_velocity_x"], dtype=float)[inside]
        contacts = np.asarray(trace["contacts_per_particle"], dtype=float)[inside]
        dt = float(trace["block"])
        cells = [r["point"], f"{v.window[0]:.0f}-{v.window[1]:.0f}", trend_text(v.trend)]
        for key, _ in DRIFT_SERIES:
            cells.append(trend_text(fit_trend(t[inside], np.asarray(trace[key], dtype=float)[inside])))
        frames = s.get("bulk_volume_fraction_frames")
        if frames:
            ft = np.asarray(frames["end_time"], dtype=float)
            phi = np.array([np.nan if m is None else m for m in frames["mean"]], dtype=float)
            keep = (ft >= v.window[0]) & np.isfinite(phi)
            cells.append(trend_text(fit_trend(ft[keep], phi[keep])))
        else:
            cells.append("")
        r_vc = comovement(t[inside], vx, contacts, dt)
        ratio, blocks = long_block_ratio(t[inside], vx, dt)
        cells += ["" if r_vc is None else f"{r_vc:+.2f}", "" if ratio is None else f"{ratio:.2f} ({blocks})"]
        table.append((cells, ratio))
    return table


FIGURE_BLOCK = 50.0   # [tau] means drawn
FIGURE_FROM = 500.0   # [tau] drawn from


def drift_figure(summaries, path):
    """Each long pour's mean v_x and contacts per particle in FIGURE_BLOCK
    means, in percent of their mean from FIGURE_FROM on: whether they move
    together. One column per tilt (a slow pile near theta_r swings far more
    than a thick fast one). False when no summary keeps the contacts."""
    pours = [s for s in summaries if s["state"] != "at_rest" and "contacts_per_particle" in s.get("trace", {})]
    if not pours:
        return False
    tilts = sorted({float(s["tilt_deg"]) for s in pours})
    plt = pyplot()
    fig, axes = plt.subplots(2, len(tilts), figsize=(1.5 + 4.5 * len(tilts), 6.0), sharex=True, squeeze=False)
    for column, tilt in enumerate(tilts):
        top, bottom = axes[0][column], axes[1][column]
        for s in (s for s in pours if float(s["tilt_deg"]) == tilt):
            trace = s["trace"]
            t = np.asarray(trace["start_time"], dtype=float)
            per = int(round(FIGURE_BLOCK / float(trace["block"])))
            keep = t >= FIGURE_FROM
            times = consecutive_means(t[keep], per)
            for ax, key in ((top, "mean_velocity_x"), (bottom, "contacts_per_particle")):
                x = consecutive_means(np.asarray(trace[key], dtype=float)[keep], per)
                ax.plot(times, 100.0 * (x / x.mean() - 1.0), "-", lw=1.0, label=s["point"])
        top.set_title(f"{tilt:g} deg: {FIGURE_BLOCK:g}-tau means from {FIGURE_FROM:g} tau", fontsize=9)
        top.legend(fontsize=6, ncol=2)
        bottom.set_xlabel("t [tau]")
        for ax in (top, bottom):
            ax.axhline(0.0, color="gray", lw=0.5)
    axes[0][0].set_ylabel("mean v_x [% of its mean]")
    axes[1][0].set_ylabel("touching pairs per particle\n[% of their mean]")
    save_figure(fig, path)
    return True


def longer_rows(short_runs, long_runs):
    """For each pour that froude_long.toml (`long_runs`, its summaries) ran
    longer than froude_steady.toml (`short_runs`): the same scene, seed and
    commands, so the long run's start is the short one's bits. How its time
    averages moved, short run against long run."""
    short = {s["point"]: s for s in short_runs}
    rows = []
    for long in long_runs:
        s = short.get(long["point"].removesuffix("-long"))
        if s is None or s["state"] == "at_rest" or long["state"] == "at_rest":
            continue
        row = [long["point"], f"{s['window'][0]:.0f}-{s['window'][1]:.0f}",
               f"{long['window'][0]:.0f}-{long['window'][1]:.0f}"]
        for key in ("mean_velocity", "surface_velocity", "height", "bulk_volume_fraction"):
            a, b = s[key], long[key]
            difference, sigmas, percent = deviation(b["mean"], b["error"], a["mean"], a["error"])
            row.append(f"{percent:+.2f} % ({sigmas:+.1f} sigma)")
        rows.append(row)
    return rows


def run_ends_text(runs):
    """How long the runs ran, by N: the commonest end, then the others with their N."""
    ends = {}
    for s in runs:
        ends.setdefault(round(s["simulated_time"]), set()).add(s["settings"]["pile_count"])
    if not ends:
        return "(none run yet)"
    common = max(sorted(ends), key=lambda t: len(ends[t]))
    others = [f"{t} for N = {', '.join(map(str, sorted(ns)))}" for t, ns in sorted(ends.items()) if t != common]
    return f"{common} tau" + (f" ({'; '.join(others)})" if others else "")


def report(results, figures):
    rows, changes, drifts = [], {}, []
    loaded = {campaign: load_summaries(results / campaign) for campaign in CAMPAIGNS}
    drawn = drift_figure(loaded["froude_long"], figures / "long_pours.png")
    for campaign, summaries in loaded.items():
        if not summaries:
            continue
        changes[campaign] = tilt_time(campaign)
        rows += point_rows(campaign, summaries, changes[campaign])
        drifts += drift_rows([r for r in rows if r["campaign"] == campaign], summaries)
    flowing = [r for r in rows if r["state"] != "at_rest"]
    said = f"{sum(passes(r) for r in flowing)} of {len(flowing)} flowing points steady"
    computed = section(rows, changes)
    longer = longer_rows(loaded["froude_steady"], loaded["froude_long"])
    ratios = sorted(ratio for _, ratio in drifts if ratio is not None)
    computed["values"].update({"drift_rows": [cells for cells, _ in drifts], "drift_points": len(drifts),
                               "comove_block": COMOVE_BLOCK, "long_ratios": long_ratios_text(ratios),
                               "long_block": LONG_BLOCK, "longer_rows": longer, "longer_pours": len(longer),
                               "longer_ends": run_ends_text(loaded["froude_long"]),
                               "run_on_limit": ", ".join(f"{t:.0f}" for t in sorted({
                                   s["simulated_time"] - tilt_time("froude_long") for s in loaded["froude_long"]}))
                               or "-",
                               "drift_figure": "![mean v_x and contacts of the long pours](reproduction/long_pours.png)"
                               if drawn else "(no long pour keeps the contacts yet)"})
    return computed, said, rows
