"""docs/reproduction.md's side-by-side table: the paper's numbers against
this project's, each with its error and the campaign that made it, taken
from the other sections' results (made by campaigns/report.py)."""
import math

from bases_report import BASES, STANDARD_N, h_stop_bracket, paper_h_stop, slab_pours_at_24, standard_speeds
from froude_report import pooled_estimate, quoted_error, relative_spread
from onset_report import combined, fmt
from report_common import PAPER, Row, pours_by_point, pours_text, settings_text, stationarity_text
from report_common import longest_runs as froude_longest_runs
from stationarity_report import passes, tested_state

from chute.analysis import criteria
from chute.analysis.stats import deviation

PAPER_H_STOP_24 = paper_h_stop(24.0)
PAPER_H_8000 = PAPER["height_8000_at_24"]

NAME = "table"


def _fit_row(name, paper, fit, k, unit, flow_summaries):
    if fit is None:
        return Row(name, paper, "not fitted yet", "flowline", tuple(flow_summaries), by_height=True)
    value, error = (fit.theta_1, fit.theta_2, fit.length)[k], fit.errors()[k]
    return Row(name, paper, f"{value:.2f} ± {error:.2f} {unit}", "flowline (eq. 7 fit)", tuple(flow_summaries),
               by_height=True)


def longest_runs(froude):
    """Every pour's longest run of froude.toml's and the steady-flow campaigns' (report_common.longest_runs)."""
    runs = froude_longest_runs(froude.get("points", []) + froude.get("steady_runs", []))
    return [s for _, s in sorted(runs.items())]


def state_of(s, tested):
    """A run's state by the stationarity test (`tested`: point -> tested_state),
    or its summary's own where it was not tested (at rest)."""
    return (tested or {}).get(s["point"], s["state"])


def theta_max_brackets(points, tested=None):
    """Per N: (highest tilt with a steady flow, lowest tilt above it that
    accelerated), the states by the stationarity test (state_of). Above, not
    anywhere: a wandering flow near theta_r can fit a trend over its window
    (N = 6000 at 20 deg), which is not the unstable flow that theta_max
    bounds."""
    out = {}
    for n in sorted({s["settings"]["pile_count"] for s in points}):
        mine = [s for s in points if s["settings"]["pile_count"] == n]
        steady = max((s["tilt_deg"] for s in mine if state_of(s, tested) == "steady"), default=None)
        accel = min((s["tilt_deg"] for s in mine if state_of(s, tested) == "accelerating"
                     and (steady is None or s["tilt_deg"] > steady)), default=None)
        out[n] = (steady, accel)
    return out


def mixed_tilts(points, tested=None):
    """(N, tilt) where one pour was steady and another accelerated (state_of)."""
    states = {}
    for s in points:
        states.setdefault((s["settings"]["pile_count"], s["tilt_deg"]), set()).add(state_of(s, tested))
    return sorted(k for k, v in states.items() if {"steady", "accelerating"} <= v)


def campaigns_of(runs):
    """The campaigns the summaries `runs` came from (froude_report tags them), for a row's source."""
    return ", ".join(sorted({s.get("source_campaign", "froude") for s in runs}))


def passing_text(runs, verdicts):
    """How many of `runs` (one per pour) pass the stationarity test (`verdicts`: point -> passes)."""
    tested = [verdicts[s["point"]] for s in runs if s["point"] in verdicts]
    return f"{sum(tested)} of {len(runs)} pour{'' if len(runs) == 1 else 's'} steady by the stationarity test"


def rows_of(fit, flow_summaries, froude, onset_points, base_groups, slab_pours=(), verdicts=None, tested=None):
    """`slab_pours`: the slab's stop tests at 24 deg of other seeds (campaigns/seeds.toml);
    `verdicts`: point -> whether it passes the stationarity test; `tested`: point -> its tested_state."""
    verdicts = verdicts or {}
    rows = [_fit_row("theta_1 [deg]", "19.6", fit, 0, "deg", flow_summaries),
            _fit_row("theta_2 [deg]", "28.5", fit, 1, "deg", flow_summaries),
            _fit_row("l [d]", "8.5", fit, 2, "d", flow_summaries)]
    fits, spreads = froude.get("fits", {}), froude.get("spreads", {})
    rule = tuple(froude.get("rule", ()))
    for kind, name, paper in (("surface", "beta, surface velocity", "0.147"),
                              ("mean", "beta, depth-averaged velocity", "0.136 (Pouliquen's experiments)")):
        if kind in fits:
            f, (spread, _) = fits[kind], spreads[kind]
            rows.append(Row(name, paper, f"{f.beta:.3f} ± {quoted_error(f, spread):.3f}",
                            f"{campaigns_of(rule)} (h_stop from our flow line)", rule, steady_claim=True))
        else:
            rows.append(Row(name, paper, "no flow rule yet", "froude"))
    slab24 = base_groups.get("slab", {}).get(24.0, [])
    paper_hs = "6.3 (eq. 7 at 24 deg)"
    if slab24:
        by_seed = slab_pours_at_24(slab24, slab_pours)
        brackets = [h_stop_bracket(pts) for pts in by_seed.values()]
        low, high, ok = brackets[0]
        hi = "inf" if math.isinf(high) else f"{high:.2f}"
        ours = f"({low:.2f}, {hi}] (bracket{'' if ok else ', not monotonic'})"
        if len(brackets) > 1:
            lows, highs = [b[0] for b in brackets], [b[1] for b in brackets]
            ours = (f"({min(lows):.2f}-{max(lows):.2f}, {min(highs):.2f}-{max(highs):.2f}] over {len(brackets)} "
                    f"pours (the brackets' ends from pour to pour; seed {min(by_seed)}: {ours})")
        if fit is not None and fit.theta_2 > 24.0:
            ours += f"; the eq. (7) fit gives {float(fit.h_stop(24.0)):.2f} ± {fit.h_stop_error(24.0):.2f}"
        rows.append(Row("h_stop(24 deg) [d]", paper_hs, ours, "bases (slab), seeds, stops_pours",
                        tuple(s for pts in by_seed.values() for s in pts)))
    elif fit is not None:
        rows.append(Row("h_stop(24 deg) [d]", paper_hs, f"{float(fit.h_stop(24.0)):.2f} (eq. 7 fit)", "flowline",
                        tuple(flow_summaries)))
    # Bulk phi over the flows that pass the stationarity test, each pooled over its pours.
    steady = [p for p in froude.get("steady", []) if p["bulk_volume_fraction"] is not None]
    if steady:
        lo = min(steady, key=lambda p: p["bulk_volume_fraction"]["mean"])
        hi = max(steady, key=lambda p: p["bulk_volume_fraction"]["mean"])

        poured = pours_by_point(longest_runs(froude))  # (N, tilt) -> the pours run there

        def cell(p):
            phi = p["bulk_volume_fraction"]
            n, tilt = p["settings"]["pile_count"], p["tilt_deg"]
            return (f"{phi['mean']:.4f} ± {phi['error']:.4f} (N = {n}, {tilt:g} deg, {p['pours']} of "
                    f"{len(poured.get((n, tilt), ())) or p['pours']} pours steady)")

        behind = tuple(r for p in steady for r in p["runs"])
        rows.append(Row("bulk phi in steady flow", "0.55-0.60",
                        f"{cell(lo)} to {cell(hi)} ({len(steady)} flows that pass the stationarity test)",
                        campaigns_of(behind), behind, steady_claim=True))
    onset = combined(onset_points)
    at_5000 = tuple(s for s in onset_points if s["settings"]["pile_count"] == 5000)
    if 5000 in onset:
        h = onset[5000][0]
        rows.append(Row("static h, N = 5000 [d]", "~22", fmt(h), "onset", at_5000))
    else:
        rows.append(Row("static h, N = 5000 [d]", "~22", "not measured yet", "onset"))
    at_24 = [s for s in froude.get("points", []) if s["tilt_deg"] == 24.0]
    # Fig. 2's pile: each pour's longest steady run (froude_steady, froude_long) where one exists, else
    # froude.toml's 300 tau.
    long_8000 = [s for s in froude.get("steady_runs", [])
                 if s["tilt_deg"] == 24.0 and s["settings"]["pile_count"] == 8000]
    at_8000 = long_8000 or [s for s in at_24 if s["settings"]["pile_count"] == 8000]
    if at_8000:
        spread = froude.get("pour_spreads", {})
        mean, error = pooled_estimate(at_8000, "height", relative_spread(spread, "height", 8000))
        _, sigmas, percent = deviation(mean, error, PAPER_H_8000, 0.0)
        rows.append(Row("h, N = 8000 flowing at 24 deg [d]", f"{PAPER_H_8000:g} (Fig. 2)",
                        f"{mean:.2f} ± {error:.2f} ({percent:+.1f} %, {sigmas:+.0f} of our errors; "
                        f"{passing_text(at_8000, verdicts)})",
                        campaigns_of(at_8000), tuple(at_8000), steady_claim=True))
    else:
        rows.append(Row("h, N = 8000 flowing at 24 deg [d]", f"{PAPER_H_8000:g} (Fig. 2)", "not run yet", "froude"))
    # Per N, whether its pours flow at 24 deg: froude's and froude_steady's
    # longest run of each pour, and the slab's stop tests (they start dense).
    runs = longest_runs(froude)
    every_24 = [s for s in runs if s["tilt_deg"] == 24.0] + list(slab24) + [s for s in slab_pours
                                                                           if s["tilt_deg"] == 24.0]
    route_a = {}
    for s in every_24:
        route_a.setdefault(s["settings"]["pile_count"], []).append(s["state"] not in ("at_rest", "decelerating"))
    if route_a:
        flowing = [n for n, flows in sorted(route_a.items()) if all(flows)]
        resting = [n for n, flows in sorted(route_a.items()) if not any(flows)]
        mixed = [n for n, flows in sorted(route_a.items()) if any(flows) and not all(flows)]
        rows.append(Row("route A: N flowing at 24 deg", "1000-8000 (N = 1000, h ~ 4.5 d, flows)",
                        f"flows: {', '.join(map(str, flowing)) or 'none'}; at rest: "
                        f"{', '.join(map(str, resting)) or 'none'}"
                        + (f"; pours disagree: {', '.join(map(str, mixed))}" if mixed else ""),
                        "bases (slab), seeds, stops_pours, " + campaigns_of(runs), tuple(every_24)))
    tm = theta_max_brackets(runs, tested)
    if tm:
        cells = [f"N = {n}: ({a if a is not None else '-'}, {b if b is not None else '-'}]"
                 for n, (a, b) in sorted(tm.items())]
        rows.append(Row("theta_max(h): (highest steady, lowest accelerating tilt above it] [deg]",
                        "roughly constant for h >~ 10 d", "; ".join(cells) + " (over every pour's longest run, states "
                        "by the stationarity test"
                        + "".join(f"; pours steady and accelerating at N = {n}, {t:g} deg"
                                  for n, t in mixed_tilts(runs, tested))
                        + ")", campaigns_of(runs),
                        tuple(s for s in runs if state_of(s, tested) in ("steady", "accelerating")), steady_claim=True))
    if onset:
        rows.append(Row("theta_m(h) [deg]", "above theta_r, history-dependent",
                        "; ".join(f"h = {h[0]:.1f}: {fmt(t)}" for h, t, _ in onset.values()), "onset",
                        tuple(onset_points)))
    return rows


def base_verdict(speeds):
    """Whether any base construction brings the standard chute's speed down to
    the paper's flow rule (a ratio to the rule of 1 or less)."""
    if not speeds:
        return "No base construction has a steady standard chute to compare yet"
    slow = [BASES[b] for b, _, ratio in speeds if ratio <= 1.0]
    if not slow:
        return (f"None of the {len(speeds)} base constructions where it still flows after 300 tau (the base study: one "
                "pour each, not tested for stationarity) brings it down to the rule "
                f"(the closest is still {min(r for _, _, r in speeds):.1f} times it; the base-roughness section "
                "gives the spread)")
    return (f"{len(slow)} of the {len(speeds)} base constructions where it still flows after 300 tau (the base "
            "study: one pour each, not tested for stationarity) bring it down to the "
            f"rule: {'; '.join(slow)}")


def theta_max_text(tm, points):
    """How theta_max moves from the thinnest to the thickest pile with an accelerating tilt."""
    if len(tm) < 2:
        return ""
    (n0, b0), (n1, b1) = min(tm.items()), max(tm.items())
    move = (f"falls from {b0[1]:g} deg (N = {n0}) to {b1[1]:g} deg (N = {n1})" if b1[1] < b0[1] else
            f"rises from {b0[1]:g} deg (N = {n0}) to {b1[1]:g} deg (N = {n1})" if b1[1] > b0[1] else
            f"stays at {b0[1]:g} deg from N = {n0} to N = {n1}")
    windows = sorted({(round(s["window"][0]), round(s["window"][1])) for s in points})
    ends = sorted({round(s["simulated_time"]) for s in points})
    text = (f"theta_max: the lowest tilt at which a pile still accelerated over "
            f"{', '.join(f'{a}-{b}' for a, b in windows)} tau {move}, where the paper has it roughly constant "
            "for h >~ 10 d.")
    if b1[1] < b0[1]:
        text += (" The thick piles' acceleration may be their slow approach to a steady state (the paper ran "
                 f"1000 tau before measuring; these runs {', '.join(map(str, ends))} tau), which the stationarity "
                 "column of its row weighs.")
    return text


def evidence_text(zs, ps, zu, pu):
    """Which velocity brings this model's beta nearer the paper's 0.147: a reading of the numbers.
    Faster or slower follows the sign of the surface beta's deviation (a larger beta is a faster
    flow at a given h / h_stop); the depth average is called close only within AGREEMENT_SIGMAS."""
    if abs(zu) >= abs(zs):
        return ""
    k = criteria.AGREEMENT_SIGMAS
    faster = "faster" if zs > 0 else "slower"
    text = (f"What the evidence points to: with the depth-averaged velocity (Pouliquen's definition) "
            f"this model's beta is {zu:+.1f} sigma ({pu:+.0f} %) from the paper's 0.147; with the "
            f"surface velocity its text names, {zs:+.1f} sigma ({ps:+.0f} %). ")
    if abs(zu) <= k:
        text += ("So either the paper's Fig. 15 used a velocity close to the depth average, or this model's "
                 f"steady flows are {faster} than the paper's at a given h / h_stop. ")
    else:
        text += (f"The depth average lies nearer but still beyond {k:g} sigma, so neither velocity alone "
                 f"reconciles the two: by the surface velocity this model's steady flows are {faster} than the "
                 "paper's at a given h / h_stop. ")
    return text + "That is a reading of the numbers, not a settled cause."


def conclusions(fit, froude, base_groups, verdicts=None, tested=None):
    """What the numbers say, each a sentence made from them ("" where there is nothing to say)."""
    out = {k: "" for k in ("flow_line", "h_stop", "standard_chute", "theta_max", "flow_rule", "evidence")}
    if fit is not None:
        e = fit.errors()
        d1, d2 = fit.theta_1 - PAPER["theta_1"], fit.theta_2 - PAPER["theta_2"]
        out["flow_line"] = (
            f"The flow line: theta_1 = {fit.theta_1:.1f} ± {e[0]:.1f} deg against the paper's 19.6 "
            f"({d1:+.1f} deg, {d1 / e[0]:+.1f} sigma), theta_2 = {fit.theta_2:.1f} ± {e[1]:.1f} deg against "
            f"28.5 ({d2:+.1f} deg, {d2 / e[1]:+.1f} sigma), l = {fit.length:.1f} ± {e[2]:.1f} d against 8.5.")
    slab24 = base_groups.get("slab", {}).get(24.0, [])
    if slab24:
        low, high, ok = h_stop_bracket(slab24)
        target = PAPER_H_STOP_24
        if ok and not math.isinf(high):
            mid, half = 0.5 * (low + high), 0.5 * (high - low)
            out["h_stop"] = (
                f"h_stop(24 deg) from seed 1's stop tests on the slab lies in ({low:.2f}, {high:.2f}] d, middle "
                f"{mid:.2f} d: {mid - target:+.2f} d from the paper's {target:.2f} "
                f"({100 * (mid - target) / target:+.0f} %, {(mid - target) / (half / math.sqrt(3)):+.1f} sigma of "
                "the bracket).")
    if fit is not None:
        hs, hs_error = float(fit.h_stop(24.0)), float(fit.h_stop_error(24.0))
        target = PAPER_H_STOP_24
        out["h_stop"] += ((" " if out["h_stop"] else "")
                          + f"The eq. (7) fit over every pour gives h_stop(24 deg) = {hs:.2f} ± {hs_error:.2f} d: "
                            f"{hs - target:+.2f} d from the paper's ({100 * (hs - target) / target:+.0f} %, "
                            f"{(hs - target) / hs_error:+.1f} sigma).")
    # The standard chute from its pours run to steady state (froude_steady: each pour's longest run), else
    # the base study's 300 tau of one pour.
    pours = [s for s in froude.get("steady_runs", []) if s["tilt_deg"] == 24.0
             and s["settings"]["pile_count"] == STANDARD_N and s["surface_velocity"]]
    std = pours or [s for s in slab24 if s["settings"]["pile_count"] == STANDARD_N and s["surface_velocity"]]
    if std:
        h, _ = pooled_estimate(std, "height")
        vs, es = pooled_estimate(std, "surface_velocity",
                                 relative_spread(froude.get("pour_spreads", {}), "surface_velocity", STANDARD_N))
        rule = PAPER["beta_surface"] * h / PAPER_H_STOP_24 * math.sqrt(h)
        lengths = ", ".join(f"{t:.0f}" for t in sorted({s["simulated_time"] for s in std}))
        over = (f"over {len(std)} pour{'' if len(std) == 1 else 's'} run {lengths} tau, "
                f"{passing_text(std, verdicts or {})}")
        out["standard_chute"] = (
            f"The standard chute (N = {STANDARD_N}, h = {h:.1f} d) flows at 24 deg with a surface velocity of "
            f"{vs:.2f} ± {es:.2f} sqrt(g d) ({over}), {vs / rule:.1f} times the "
            f"{rule:.2f} that the paper's own flow rule (beta = 0.147, h_stop = 6.3 d) gives. "
            f"{base_verdict(standard_speeds(base_groups))}.")
    points = longest_runs(froude)
    tm = {n: b for n, b in theta_max_brackets(points, tested).items() if b[1] is not None}
    out["theta_max"] = theta_max_text(tm, points)
    fits, spreads = froude.get("fits", {}), froude.get("spreads", {})
    if "surface" in fits and "mean" in fits:
        (bs, es), (bu, eu) = ((fits[k].beta, quoted_error(fits[k], spreads[k][0])) for k in ("surface", "mean"))
        _, zs, ps = deviation(bs, es, PAPER["beta_surface"], 0.0)
        _, zu, pu = deviation(bu, eu, PAPER["beta_surface"], 0.0)
        _, zp, _ = deviation(bu, eu, PAPER["beta_pouliquen"], 0.0)
        out["flow_rule"] = (
            f"The flow rule: beta from the surface velocity is {bs:.3f} ± {es:.3f}, {zs:+.1f} sigma from the "
            f"paper's 0.147; from the depth-averaged velocity it is {bu:.3f} ± {eu:.3f}, {zu:+.1f} sigma from "
            f"0.147 and {zp:+.1f} sigma from Pouliquen's 0.136.")
        out["evidence"] = evidence_text(zs, ps, zu, pu)
    return out


def transient_text(rows, verdicts):
    """The side-by-side table's values that rest on flows not all steady by the test, or not all tested."""
    parts = []
    for r in rows:
        if not r.steady_claim:
            continue
        tested = [verdicts[s["point"]] for s in r.points if s["point"] in verdicts]
        failing, untested = len(tested) - sum(tested), len(r.points) - len(tested)
        why = []
        if failing:
            why.append(f"all {failing} of its flows fail it" if failing == len(r.points) else
                       f"{failing} of {len(tested)} of its tested flows fail it")
        if untested:
            why.append(f"{untested} of its {len(r.points)} flows not tested")
        if why:
            parts.append(f"{r.quantity} ({', '.join(why)})")
    if not parts:
        return "Every value of the table that rests on steady flows rests on flows that pass the stationarity test."
    return ("These values rest in part or wholly on flows that do not pass the stationarity test (drifting, not "
            "yet settled, or undecided: too few effective blocks to show they are steady) or were not tested: "
            + "; ".join(parts) + ".")


def report(fit, flow_summaries, froude, onset_points, base_groups, stationarity_rows, extra_rows=(), slab_pours=(),
           flow_hinges=""):
    """extra_rows: Rows that other sections make of their own results;
    stationarity_rows: the stationarity section's, one per tested point;
    flow_hinges: what of the flow line rests on near-threshold verdicts
    (flowline_report.hinge_text)."""
    flowing = [r for r in stationarity_rows if r["state"] != "at_rest"]
    verdicts = {r["point"]: passes(r) for r in flowing}
    tested = {r["point"]: tested_state(r) for r in flowing}
    every = rows_of(fit, flow_summaries, froude, onset_points, base_groups, slab_pours, verdicts, tested) + list(extra_rows)
    rows = [[r.quantity, r.paper, r.ours, pours_text(r.points, r.by_height), settings_text(r.points),
             stationarity_text(r, verdicts), r.source] for r in every]
    return {"template": NAME, "values": {"rows": rows, "flow_hinges": flow_hinges,
                                         "transients": transient_text(every, verdicts),
                                         **conclusions(fit, froude, base_groups, verdicts, tested)}}, "table"
