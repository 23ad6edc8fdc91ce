"""docs/reproduction.md's flow-rule section (Fig. 15) and the phase diagram
(Fig. 3) with every steady-flow point's state, from the committed summaries
in campaigns/results/froude/ and the flow line fitted to
campaigns/results/flowline/ (made by campaigns/report.py).

The flow rule Fr = beta h / h_stop(theta) needs h_stop at each point's
tilt: it is this project's own, eq. (7) as fitted to its flow line, so only
tilts between the fitted theta_1 and theta_2 have one. beta is fitted twice:
with the surface velocity (the paper's text) and with the depth-averaged
velocity (Pouliquen's definition). Each point weighs by its effective
variance: its Froude number's block-averaged error and its h_stop's error
from the flow line's covariance (so a point whose h_stop is barely known
weighs little). Those h_stop errors are not independent (one flow line makes
them all), so beta is also refitted for flow lines drawn from the fit's
covariance; the larger of the two errors is the one quoted.
"""
import numpy as np
from onset_report import combined
from report_common import (PAPER, bulk_rule, draw_flow_lines, load_summaries, longest_runs, pyplot, save_figure,
                           state_rule, steady_flow_runs)

from chute.analysis import criteria
from chute.analysis.flowline import fit_froude, froude_number, h_stop
from chute.analysis.stats import BlockAverage, combine, deviation, long_block_error, pooled_spread

NAME = "froude"
STATES = {  # marker, colour, label
    "at_rest": ("s", "tab:blue", "came to rest"),
    "decelerating": ("v", "tab:cyan", "still slowing down"),
    "intermittent": ("D", "tab:purple",
                     f"intermittent (KE fluctuation > {criteria.INTERMITTENT_BEFORE:g}, the rule of before)"),
    "avalanching": ("D", "tab:purple", "avalanching"),
    "irregular": ("P", "tab:olive", "irregular"),
    "steady": ("o", "tab:green", "steady"),
    "accelerating": ("^", "tab:red", "accelerating"),
}
DRAWS = 4000  # flow lines drawn from the fit's covariance


def froude_of(s, kind):
    """(Fr, its error) from the surface or the depth-averaged velocity."""
    v = s["surface_velocity"] if kind == "surface" else s["mean_velocity"]
    h = s["height"]
    fr = float(froude_number(v["mean"], h["mean"]))
    rel = np.hypot(v["error"] / v["mean"], 0.5 * h["error"] / h["mean"])
    return fr, abs(fr) * float(rel)


POOLED = ("height", "surface_velocity", "mean_velocity", "bulk_volume_fraction")


def steady_pours(summaries, passes):
    """Per (N, tilt): the pours (seeds) whose longest run (longest_runs)
    passes the stationarity test (`passes`: point name -> verdict)."""
    out = {}
    for (n, tilt, _), s in sorted(longest_runs(summaries).items()):
        if passes.get(s["point"]) and s["surface_velocity"] is not None:
            out.setdefault((n, tilt), []).append(s)
    return out


def pooled_estimate(runs, key, relative_spread=None):
    """The summaries' estimates `key` ({"mean", "error"}) of independent pours
    combined (chute.analysis.stats.combine): the mean of the pours, with the
    largest of the propagated block errors, the pours' scatter and, given
    `relative_spread` (the spread between pours over their mean, known from
    other points: pour_spreads), that spread times the mean, each over
    sqrt(pours)."""
    estimates = [BlockAverage(r[key]["mean"], r[key]["error"], 1.0, 0.0, 0, ()) for r in runs]
    if relative_spread is None:
        return combine(estimates)
    return combine(estimates, spread=relative_spread * abs(float(np.mean([e.mean for e in estimates]))))


def pour_spreads(pours):
    """{estimate: {N: (the spread between steady pours relative to their
    mean, its degrees of freedom)}}, pooled over the tilts of each N in
    `pours` (steady_pours) that have two or more steady pours
    (stats.pooled_spread), and under None over every N. By height, because
    the pours' spread is far larger in the thin piles near theta_r than in
    the thick ones (the section's text gives the range). A point that only
    one or two pours make steady gets its height's spread in its error (or,
    where its N has none, every N's), not only its own pours' scatter; a
    spread pooled from few degrees of freedom is itself uncertain, and is
    used as a floor only, never to narrow an error."""
    out = {}
    for key in POOLED:
        groups = {}
        for (n, _), runs in pours.items():
            values = [r[key]["mean"] for r in runs if r.get(key) is not None]
            if len(values) >= 2 and np.mean(values) != 0:
                groups.setdefault(n, []).append([v / np.mean(values) for v in values])
        out[key] = {n: pooled_spread(g) for n, g in groups.items()}
        out[key][None] = pooled_spread([v for g in groups.values() for v in g])
    return out


def relative_spread(spreads, key, n):
    """The spread between pours for estimate `key` at N = n (pour_spreads): its N's, else every N's, else None."""
    by_n = (spreads or {}).get(key, {})
    return (by_n.get(n) or by_n.get(None) or (None, 0))[0]


def pooled(n, tilt, runs, spreads=None):
    """One point of the flow rule from its pours, each estimate
    pooled_estimate's (`spreads`: pour_spreads)."""
    point = {"settings": {"pile_count": n}, "tilt_deg": tilt, "pours": len(runs), "runs": runs}
    for key in POOLED:
        if any(r.get(key) is None for r in runs):  # a summary without it (no bulk bins): not pooled
            point[key] = None
            continue
        mean, error = pooled_estimate(runs, key, relative_spread(spreads, key, n))
        point[key] = {"mean": mean, "error": error}
    return point


def rule_points(pours, fit, spreads=None):
    """The pooled steady points that have an h_stop of this project's flow line."""
    return [pooled(n, tilt, runs, spreads) for (n, tilt), runs in sorted(pours.items())
            if fit.theta_1 < tilt < fit.theta_2]


def steady_campaigns_text(runs):
    """The campaigns of `runs` with the lengths of their runs, for the section's text."""
    lengths = {}
    for s in runs:
        lengths.setdefault(s.get("source_campaign", "froude"), set()).add(round(s["simulated_time"]))
    return "; ".join(f"{c}.toml, runs of {', '.join(map(str, sorted(t)))} tau" for c, t in sorted(lengths.items()))


def pour_spread_text(spreads):
    """The pooled spreads between pours, for the section's text: per estimate, the range over N."""
    names = {"height": "h", "surface_velocity": "surface v_x", "mean_velocity": "depth-averaged v_x",
             "bulk_volume_fraction": "bulk phi"}
    parts = []
    for key, by_n in spreads.items():
        values = sorted((n, v) for n, (v, _) in by_n.items() if n is not None and v is not None)
        if values:
            lo, hi = min(values, key=lambda x: x[1]), max(values, key=lambda x: x[1])
            parts.append(f"{names[key]} {100 * lo[1]:.2g} % (N = {lo[0]}) to {100 * hi[1]:.2g} % (N = {hi[0]})")
    return "; ".join(parts) if parts else "no point has two steady pours yet"


def fit_beta(points, kind, theta_1, theta_2, length, h_stop_error):
    h = np.array([s["height"]["mean"] for s in points])
    hs = h_stop(np.array([s["tilt_deg"] for s in points]), theta_1, theta_2, length)
    fr = np.array([froude_of(s, kind) for s in points])
    return fit_froude(h, hs, fr[:, 0], fr[:, 1], h_stop_error)


def quoted_error(fit, spread):
    """The error quoted for beta: the larger of the effective-variance error and
    the spread over flow lines drawn from the fit's covariance."""
    return max(fit.error, spread) if np.isfinite(spread) else fit.error


def h_stop_errors(points, fit):
    return np.array([fit.h_stop_error(s["tilt_deg"]) for s in points])


def systematic_spread(points, kind, fit, rng):
    """The standard deviation of beta over flow lines drawn from the fit's
    covariance, and the fraction of draws that gave every point an h_stop."""
    draws = rng.multivariate_normal([fit.theta_1, fit.theta_2, fit.length], fit.covariance, size=DRAWS)
    errors = h_stop_errors(points, fit)
    betas = []
    for t1, t2, l in draws:
        if l <= 0 or not all(t1 < s["tilt_deg"] < t2 for s in points):
            continue
        betas.append(fit_beta(points, kind, t1, t2, l, errors).beta)
    return (float(np.std(betas)) if len(betas) > 1 else float("nan")), len(betas) / DRAWS


def phase_figure(flow_points, points, onset_points, fit, path):
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for p in flow_points:  # flowline_report.FlowPoint: the brackets the flow line is fitted to
        if p.bracket is not None and p.height is not None:
            ax.errorbar(p.bracket.middle, p.height, xerr=0.5 * (p.bracket.flowing - p.bracket.stopped), fmt="s",
                        color="k", ms=5, capsize=2)
    ax.plot([], [], "s", color="k", label="theta_r bracket (flow line section)")
    for h, t, _ in combined(onset_points).values():
        if t[0] is not None:
            ax.errorbar(t[0], h[0], xerr=t[1], fmt="s", color="tab:orange", mfc="none", ms=7, mew=1.5, capsize=2)
    ax.plot([], [], "s", color="tab:orange", mfc="none", ms=7, mew=1.5, label="theta_m (onset section)")
    for state, (marker, colour, label) in STATES.items():
        xs = [s["tilt_deg"] for s in points if s["state"] == state]
        ys = [s["height"]["mean"] for s in points if s["state"] == state]
        if xs:
            ax.plot(xs, ys, marker, color=colour, ms=7, mfc="none" if state == "at_rest" else colour,
                    alpha=0.85, label=label)
    draw_flow_lines(ax, fit, np.linspace(0.5, 40, 200))
    ax.set_xlabel("tilt theta [deg]")
    ax.set_ylabel("height h [d]")
    ax.set_xlim(17, 34)
    ax.set_ylim(0, 40)
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title("Phase diagram: steady-flow grid (state over 107-320 tau) and flow line", fontsize=9)
    save_figure(fig, path)


def froude_figure(points, fit, fits, path):
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 4.2))
    x = np.array([s["height"]["mean"] / float(fit.h_stop(s["tilt_deg"])) for s in points])
    for kind, colour, label in (("surface", "tab:red", "surface velocity"),
                                ("mean", "tab:blue", "depth-averaged velocity")):
        fr = np.array([froude_of(s, kind) for s in points])
        ax.errorbar(x, fr[:, 0], yerr=fr[:, 1], fmt="o", color=colour, ms=5, capsize=2,
                    label=f"{label}: beta = {fits[kind].beta:.3f}")
        xx = np.linspace(0, 1.1 * max(x), 2)
        ax.plot(xx, fits[kind].beta * xx, "-", color=colour, lw=1)
    xx = np.linspace(0, 1.1 * max(x), 2)
    ax.plot(xx, PAPER["beta_surface"] * xx, "--", color="tab:red", lw=1, label="paper: beta = 0.147 (surface)")
    ax.plot(xx, PAPER["beta_pouliquen"] * xx, ":", color="tab:blue", lw=1,
            label="Pouliquen: beta = 0.136 (depth-averaged)")
    for s, xi in zip(points, x):
        ax.annotate(f"{s['tilt_deg']:g}", (xi, froude_of(s, "surface")[0]), fontsize=6, xytext=(3, 3),
                    textcoords="offset points")
    ax.set_xlabel("h / h_stop(theta)  (h_stop from this project's flow line)")
    ax.set_ylabel("Fr = v / sqrt(g h)")
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title("Flow rule (Fig. 15); labels: tilt [deg]", fontsize=9)
    save_figure(fig, path)


def above_theta_2_text(points, fit):
    """What the piles tilted at or above the fitted theta_2 did: h_stop = 0 says all flow."""
    above = [s for s in points if s["tilt_deg"] >= fit.theta_2]
    resting = [s for s in above if s["state"] == "at_rest"]
    if not above:
        return "no pile of this grid was tilted that far"
    if not resting:
        return f"all {len(above)} piles measured there flow"
    return f"yet {len(resting)} of the {len(above)} piles measured there came to rest"


EVEN = 0.35  # two errors within this fraction of each other set beta's error about equally


def error_source_text(fits, spreads):
    """Whether the flow line's uncertainty or the velocities' errors set beta's error."""
    if all(np.isfinite(spreads[k][0]) and abs(spreads[k][0] / fits[k].error - 1.0) < EVEN for k in fits):
        return (f"the flow line's uncertainty and the velocities' errors set beta's about equally (each within "
                f"{100 * EVEN:.0f} % of the other)")
    line = [k for k in fits if np.isfinite(spreads[k][0]) and spreads[k][0] > fits[k].error]
    if len(line) == len(fits):
        return ("the flow line's uncertainty (its fit's theta_1, theta_2 and l: the flow-line section), not the "
                "velocities', sets beta's")
    if not line:
        return "yet the velocities' errors, not the flow line's uncertainty, set beta's"
    return ("the flow line's uncertainty sets beta's error for " + ", ".join(line)
            + " and the velocities' errors for the other")


ESTIMATES = ("mean_velocity", "surface_velocity", "height", "kinetic_energy", "bulk_volume_fraction")


def correlation_times_text(points):
    """The range of the correlation times of every estimate of the points [tau]."""
    times = [s[k]["correlation_time"] for s in points for k in ESTIMATES if s.get(k)]
    return f"{min(times):.0f}-{max(times):.0f}" if times else "-"


WIDENED = ("mean_velocity", "surface_velocity")  # the estimates the long blocks widen


def long_block_factor(run):
    """How far a run's long blocks widen the block error of its mean v_x:
    the error from its criteria.LONG_BLOCK means over its own window
    (stats.long_block_error) over the summary's block error, at least 1.
    None where the summary keeps no trace or its window holds fewer than 4
    long blocks."""
    trace = run.get("trace") or {}
    if "mean_velocity_x" not in trace or not run.get("window"):
        return None
    t = np.asarray(trace["start_time"], dtype=float)
    inside = (t >= run["window"][0]) & (t < run["window"][1])
    error, _ = long_block_error(np.asarray(trace["mean_velocity_x"], dtype=float)[inside],
                                int(round(criteria.LONG_BLOCK / float(trace["block"]))))
    return None if error is None else max(1.0, error / run["mean_velocity"]["error"])


def widened_pours(pours):
    """`pours` (steady_pours) with each run's errors of its mean and surface
    v_x times its long_block_factor (the surface's by the mean's: the one
    slow mode moves both, and the surface frames are not kept); a run
    without a factor takes the largest found. Returns (the widened pours,
    {point: its own factor or None})."""
    factors = {r["point"]: long_block_factor(r) for runs in pours.values() for r in runs}
    worst = max((f for f in factors.values() if f is not None), default=1.0)

    def widened(run):
        f = factors[run["point"]] if factors[run["point"]] is not None else worst
        return dict(run, **{k: dict(run[k], error=run[k]["error"] * f) for k in WIDENED if run.get(k)})
    return {key: [widened(r) for r in runs] for key, runs in pours.items()}, factors


def error_setter_text(between):
    """Which error sets the combined ones, from the spread between pours over a pour's widened error at each point."""
    if not between:
        return "no point has two pours to compare their spread with a pour's own error bar"
    median = float(np.median(between))
    if median > 1.0:
        return "the spread between pours, not a pour's own error bar, sets the combined errors"
    if median < 0.5:
        return ("a pour's own error bar, widened, is larger than the spread between pours (median ratio "
                f"{median:.2f}), so it sets the combined errors")
    return ("a pour's own error bar, widened, is about as large as the spread between pours (median ratio "
            f"{median:.2f}), so it sets the combined errors as much")


def long_block_check(pours, fit, spreads, rule, fits):
    """What the pours' own error bars, widened by their long blocks, would
    move: the rule points' combined errors and beta (refitted by effective
    variance with them). The section's text values."""
    wide, factors = widened_pours(pours)
    found = sorted(f for f in factors.values() if f is not None)
    values = {"long_runs": f"{len(found)} of {len(factors)} runs",
              "long_factors": (f"{found[0]:.2f}-{found[-1]:.2f} (median {float(np.median(found)):.2f})"
                               if found else "-")}
    between = [np.std([r["mean_velocity"]["mean"] for r in runs], ddof=1)
               / np.mean([r["mean_velocity"]["error"] for r in runs]) for runs in wide.values() if len(runs) >= 2]
    values["spread_over_long"] = (f"{min(between):.1f}-{max(between):.1f} (median {float(np.median(between)):.1f}, "
                                  f"over {len(between)} points with two or more steady pours)" if between else "-")
    values["error_setter"] = error_setter_text(between)
    wide_rule = rule_points(wide, fit, spreads)
    changes = []
    for key, name in (("mean_velocity", "depth-averaged v_x"), ("surface_velocity", "surface v_x")):
        grown = [b[key]["error"] / a[key]["error"] - 1.0 for a, b in zip(rule, wide_rule) if a.get(key)]
        changes.append(f"the {name}'s grow in {sum(g > 0.005 for g in grown)} of {len(grown)} points, "
                       f"by at most {100 * max(grown, default=0.0):.0f} %")
    values["combined_change"] = "; ".join(changes)
    betas = []
    for kind, name in (("surface", "surface"), ("mean", "depth-averaged")):
        f = fit_beta(wide_rule, kind, fit.theta_1, fit.theta_2, fit.length, h_stop_errors(wide_rule, fit))
        betas.append(f"{name} {f.beta:.4f} ± {f.error:.4f} (with the block errors {fits[kind].beta:.4f} ± "
                     f"{fits[kind].error:.4f})")
    values["beta_change"] = "; ".join(betas)
    return values


def section(points, rule, fit, fits, spreads, pour_spreads=None, long_check=None):
    """The section's template and its values (`spreads`: beta's over drawn
    flow lines; `pour_spreads`: between pours, pour_spreads; `long_check`:
    long_block_check's values)."""
    s0 = points[0]["settings"] if points else {}
    rows = []
    for s in sorted(points, key=lambda s: (s["settings"]["pile_count"], s["tilt_deg"])):
        vs, phi = s["surface_velocity"], s["bulk_volume_fraction"]
        rows.append([s["settings"]["pile_count"], f"{s['tilt_deg']:g}", f"{s['height']['mean']:.2f}", s["state"],
                     f"{s['mean_velocity']['mean']:.3f} ± {s['mean_velocity']['error']:.3f}",
                     f"{vs['mean']:.3f} ± {vs['error']:.3f}" if vs else "-",
                     f"{phi['mean']:.4f} ± {phi['error']:.4f}" if phi else "-"])
    steady_phi = [s["bulk_volume_fraction"] for s in points if s["state"] == "steady" and s["bulk_volume_fraction"]]
    phi_text = ""
    if steady_phi:
        lo = min(steady_phi, key=lambda p: p["mean"])
        hi = max(steady_phi, key=lambda p: p["mean"])
        phi_text = (f"Bulk volume fraction ({bulk_rule(points)}) of the flows these summaries call steady (their "
                    f"own rule, over the runs above): {lo['mean']:.4f} ± {lo['error']:.4f} to {hi['mean']:.4f} ± "
                    f"{hi['error']:.4f} (paper: 0.55-0.60). The side-by-side table's row takes the flows that pass "
                    "the stationarity test instead.")
    windows = sorted({(round(s["window"][0]), round(s["window"][1])) for s in points})
    values = {"base": s0.get("base"), "length_x": s0.get("length_x"), "length_y": s0.get("length_y"),
              "accuracy": s0.get("accuracy"), "time_step": s0.get("time_step"), "seed": s0.get("seed"),
              "window": ", ".join(f"{a}-{b} tau" for a, b in windows),
              "correlation_times": correlation_times_text(points),
              "state_rule": state_rule(points), "rows": rows, "steady_phi": phi_text, "rule_points": len(rule),
              "pour_spread": pour_spread_text(pour_spreads or {}),
              "steady_campaigns": steady_campaigns_text(r for p in rule for r in p["runs"])}
    if fit is None or len(rule) < 2:
        return {"template": "froude_no_rule", "values": values}
    rule_rows = []
    for s in rule:
        hs = float(fit.h_stop(s["tilt_deg"]))
        fu, fs = froude_of(s, "mean"), froude_of(s, "surface")
        rule_rows.append([s["settings"]["pile_count"], f"{s['tilt_deg']:g}", s["pours"],
                          ", ".join(r["point"] for r in s["runs"]), f"{s['height']['mean']:.2f}",
                          f"{hs:.2f} ± {fit.h_stop_error(s['tilt_deg']):.2f}", f"{s['height']['mean'] / hs:.2f}",
                          f"{fu[0]:.4f} ± {fu[1]:.4f}", f"{fs[0]:.4f} ± {fs[1]:.4f}"])
    beta_rows = []
    for kind, label, paper in (("surface", "surface velocity (the paper's)", PAPER["beta_surface"]),
                               ("mean", "depth-averaged (Pouliquen's)", PAPER["beta_pouliquen"])):
        f = fits[kind]
        spread, kept = spreads[kind]
        diff, sigmas, percent = deviation(f.beta, quoted_error(f, spread), paper, 0.0)
        beta_rows.append([label, f"{paper:.3f}", f"{f.beta:.4f}", f"{f.error:.4f}",
                          f"{spread:.4f} ({100 * kept:.0f} % of draws usable)", f"{f.chi2_per_dof:.1f}",
                          f"{diff:+.3f} ({percent:+.0f} %, {sigmas:+.1f} sigma)"])
    values.update({"theta_1": fit.theta_1, "theta_2": fit.theta_2, "above_theta_2": above_theta_2_text(points, fit),
                   "rule_rows": rule_rows, "beta_rows": beta_rows, "error_source": error_source_text(fits, spreads),
                   "long_block": criteria.LONG_BLOCK, **(long_check or {})})
    return {"template": NAME, "values": values}


def report(results, figures, fit, flow_points, onset_points, passes):
    """`passes`: point name -> whether it passes the stationarity test (stationarity_report)."""
    points = [dict(s, source_campaign="froude") for s in load_summaries(results / "froude")]
    steady_runs = steady_flow_runs(results)
    phase_figure(flow_points, points, onset_points, fit, figures / "phase.png")
    pours = steady_pours(points + steady_runs, passes)
    spreads = pour_spreads(pours)
    rule = rule_points(pours, fit, spreads) if fit is not None else []
    fits, beta_spreads = {}, {}
    if fit is not None and len(rule) >= 2:
        rng = np.random.default_rng(1)
        for kind in ("surface", "mean"):
            fits[kind] = fit_beta(rule, kind, fit.theta_1, fit.theta_2, fit.length, h_stop_errors(rule, fit))
            beta_spreads[kind] = systematic_spread(rule, kind, fit, rng)
        froude_figure(rule, fit, fits, figures / "froude.png")
    said = f"{len(points)} points, {len(rule)} in the flow rule"
    behind = [r for p in rule for r in p["runs"]]  # the summaries behind the rule, for the table's columns
    steady = [pooled(n, tilt, runs, spreads) for (n, tilt), runs in sorted(pours.items())]  # every steady point
    long_check = long_block_check(pours, fit, spreads, rule, fits) if fits else None
    return section(points, rule, fit, fits, beta_spreads, spreads, long_check), said, {
        "points": points, "fits": fits, "spreads": beta_spreads, "rule": behind, "steady_runs": steady_runs,
        "steady": steady, "pour_spreads": spreads}
