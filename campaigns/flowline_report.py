"""docs/reproduction.md's flow-line section and docs/reproduction/flowline.png
(made by campaigns/report.py), from two kinds of committed summaries:

* lowering (campaigns/results/flowline/): one pile lowered 1 degree per
  150 tau; theta_r between the highest tilt where it stopped and the lowest
  where it still flowed;
* stop tests (campaigns/results/stops/ and the slab points of
  campaigns/results/bases/): a fresh dense pile per tilt, flowing 10 tau at
  30 deg, then 300 tau at the tilt; the same bracket over the tilts tested.

Thin piles lowered from 30 deg lift off into a dilute state, so for a
height with stop tests that bracket theta_r, the stop tests are used; the
lowering otherwise. Eq. (7) is fitted to the brackets used (theta_r at each
bracket's middle, its width spread evenly as the error) against the height
at rest.

Every tilt's verdict, lowered or tested, is the one stop rule's
(chute.analysis.stop_rule): a marginal verdict keeps its provisional call in
the brackets, and the fit is redone with each marginal call flipped.
"""
import copy
from dataclasses import dataclass, field, replace

import numpy as np
from bases_report import stop_test_verdict
from report_common import PAPER, draw_flow_lines, load_summaries, longest_by, pyplot, save_figure

from chute.analysis import criteria
from chute.analysis.flowline import fit_flow_line, h_stop, stop_bracket, theta_r
from chute.analysis.stop_rule import stop_verdict

NAME = "flowline"


@dataclass
class FlowPoint:
    n: int
    source: str                      # "lowering" or "stop tests"
    height: object = None            # at rest [d], None when it never stopped
    bracket: object = None           # Bracket, or None
    problem: str = ""
    # (tilt, height [d], StopVerdict) of each tilt: a lowering's in the
    # order lowered, the stop tests' by tilt.
    runs: list = field(default_factory=list)
    seeds: set = field(default_factory=set)     # the pours behind it
    # Stop tests held longer in place of their 300-tau runs:
    # (tilt, the 300-tau verdict, the held verdict, the time held [tau]).
    held: list = field(default_factory=list)
    # The summaries its runs come from (held runs where they stand in).
    summaries: list = field(default_factory=list)

    @property
    def tests(self):
        """(tilt, stopped) by each verdict's call."""
        return [(tilt, v.stopped) for tilt, _, v in self.runs]


# A lowered pile whose height grew beyond this factor of its height at rest
# had lifted off into a dilute state: its stop is not a dense pile's.
LIFT_OFF = criteria.LIFT_OFF


def segment_verdict(seg):
    """A lowering segment's verdict by the one stop rule: its kinetic energy
    at the segment's end against the rest level, whether it stayed at rest
    for criteria.MIN_REST before the end, and (in summaries that keep it)
    the trend over the segment's last third."""
    return stop_verdict(seg["kinetic_end"], came_to_rest=seg["stopped"], trend=seg.get("kinetic_trend"),
                        kinetic_error=seg.get("kinetic_error"))


def settle(p):
    """p with its height at rest, bracket and problem worked out from its runs' calls."""
    p.bracket, p.problem = None, ""
    rest = [(tilt, h) for tilt, h, v in p.runs if v.stopped]
    if p.source == "lowering":
        p.height = rest[-1][1] if rest else None  # the last tilt it stopped at, as lowered
    else:
        p.height = max(rest)[1] if rest else None  # the highest tilt a fresh pile stopped at
    try:
        p.bracket = stop_bracket(p.tests)
    except ValueError as e:
        p.problem = str(e)
        return p
    if p.source == "lowering" and p.height:
        tallest = max(h for _, h, _ in p.runs)
        if tallest > LIFT_OFF * p.height:
            p.problem = (f"{p.bracket} but lifted off while lowered (height up to {tallest:.1f} d, "
                         f"{tallest / p.height:.1f} times its {p.height:.1f} d at rest)")
            p.bracket = None
    return p


# flowline_held.toml's grids, each holding a pour longer than the one before
# (held20: at 20 deg until at rest): a pour's later one stands in.
HELD_GRIDS = ("held-thick-", "held21-thick-", "held20-thick-")


def held_rank(summary):
    """The place of a held lowering's grid in HELD_GRIDS (-1: none of them)."""
    return max((i for i, prefix in enumerate(HELD_GRIDS) if summary["point"].startswith(prefix)), default=-1)


def lowering_pours(results):
    """Every lowering, one FlowPoint per pour: {N: [the first pour's, the others' by seed]}.
    A lowering held longer at its marginal tilts (campaigns/flowline_held.toml:
    the same pour) stands in for that pour's flowline.toml run; of two, the
    later grid's (held_rank), else the longer."""
    held = longest_by(load_summaries(results / "flowline_held"),
                      lambda s: (s["settings"]["pile_count"], s["settings"]["seed"]), rank=held_rank)
    out = {}
    for s in sorted(load_summaries(results / "flowline"), key=lambda s: s["settings"]["seed"]):
        h = held.get((s["settings"]["pile_count"], s["settings"]["seed"]))
        replaced = []
        if h is not None:
            after = {seg["tilt"]: seg for seg in h["segments"]}
            for seg in s["segments"]:
                v = segment_verdict(seg)
                if v.marginal and seg["tilt"] in after:
                    longer = after[seg["tilt"]]
                    replaced.append((seg["tilt"], v, segment_verdict(longer), longer["end"] - longer["start"]))
            s = h
        runs = [(seg["tilt"], seg["height"], segment_verdict(seg)) for seg in s["segments"]]
        p = FlowPoint(s["settings"]["pile_count"], "lowering", runs=runs, seeds={s["settings"]["seed"]},
                      held=replaced, summaries=[s])
        out.setdefault(p.n, []).append(settle(p))
    return out


def stop_test_summaries(results):
    """Every stop test's summary: stops.toml's, the base study's slab points
    (22 and 24 deg, seed 1), seeds.toml's (24 deg, seeds 2 and 3) and
    stops_pours.toml's (seeds 2 and 3 at the other tilts)."""
    return (load_summaries(results / "stops") + [s for s in load_summaries(results / "bases")
                                                 if s["point"].startswith("slab-")]
            + load_summaries(results / "seeds") + load_summaries(results / "stops_pours"))


def stop_test_pours(results):
    """Every height's stop tests, one FlowPoint per pour (seed): {N: [the
    first pour's, the others' by seed]}."""
    runs = stop_test_summaries(results)
    # A marginal stop test held longer (campaigns/stops_held.toml: the same
    # pour, run on at the tilt) stands in for its 300-tau run.
    def key(s):
        return s["settings"]["pile_count"], s["settings"]["seed"], s["tilt_deg"]
    held = longest_by(load_summaries(results / "stops_held"), key)  # the longer of a test's held runs
    replaced = {}  # (N, seed) -> [(tilt, the 300-tau verdict, the held one, the time held)]
    for k, s in enumerate(runs):
        h = held.get(key(s))
        if h is not None:
            replaced.setdefault(key(s)[:2], []).append(
                (s["tilt_deg"], stop_test_verdict(s), stop_test_verdict(h), h["simulated_time"] - 10.0))
            runs[k] = h
    by_pour = {}
    for s in runs:
        by_pour.setdefault(key(s)[:2], []).append(s)
    out = {}
    for (n, seed), runs in sorted(by_pour.items()):
        tests = sorted(((s["tilt_deg"], s["height"]["mean"], stop_test_verdict(s)) for s in runs),
                       key=lambda r: r[0])
        p = FlowPoint(n, "stop tests", runs=tests, seeds={seed}, held=replaced.get((n, seed), []), summaries=runs)
        out.setdefault(n, []).append(settle(p))
    return out


def chosen_points(lowering, stops):
    """Per N: the stop tests when they bracket theta_r; the lowering when
    there are none, or when every stop test flowed and the lowering's bracket
    lies below them; else nothing usable (a stop test that came to rest above
    the lowering's bracket contradicts it: the lowered pile was fluidised)."""
    out = []
    for n in sorted(set(lowering) | set(stops)):
        s, lo = stops.get(n), lowering.get(n)
        if s is None:
            out.append(lo)
        elif s.bracket is not None and s.height is not None:
            out.append(s)
        elif lo is not None and lo.bracket is not None and not any(stopped for _, stopped in s.tests) \
                and lo.bracket.flowing <= min(t for t, _ in s.tests):
            out.append(lo)
        else:
            rested = [t for t, stopped in s.tests if stopped]
            if lo is not None and lo.bracket is not None and rested and max(rested) >= lo.bracket.flowing:
                s = replace(s, problem=s.problem + f" (the lowering's {lo.bracket} is contradicted: a fresh "
                                                   f"pile came to rest at {max(rested):g} deg)")
            out.append(s)
    return out


def usable(points):
    return [p for p in points if p.bracket is not None and p.height is not None]


def flow_line_fit(points):
    """eq. (7) fitted to the usable points, or None (with the reasons) when there are fewer than 4."""
    good = usable(points)
    problems = [f"N = {p.n} ({p.source}): {p.problem or 'no height at rest'}" for p in points if p not in good]
    if len(good) < 4:
        return None, problems + [f"{len(good)} usable points, the fit needs 4"]
    return fit_flow_line([p.height for p in good], [p.bracket for p in good]), problems


@dataclass
class Flip:
    """A marginal verdict, and the flow line fitted with its call flipped."""
    n: int
    source: str
    tilt: float
    verdict: object   # StopVerdict
    fit: object       # FlowLine, or None when the flipped points do not fit
    problems: list


def firsts(pours):
    """{N: the first pour's point} of {N: [the pours' points]}."""
    return {n: ps[0] for n, ps in pours.items()}


def fitted_points(pours, stop_pours):
    """The points eq. (7) is fitted to: the chosen point of each height (the
    first pour's lowering or stop tests) and the other pours' points of the
    same kind (lowering_pours, stop_test_pours)."""
    chosen = chosen_points(firsts(pours), firsts(stop_pours))
    return chosen + more_pours(chosen, pours, stop_pours)


def marginal_flips(pours, stop_pours):
    """Each marginal verdict of every pour's lowering and stop tests, with
    eq. (7) refitted on the points the fit takes (fitted_points) once that
    one call is flipped (the rest as they are)."""
    out = []
    for kind, which in (("lowering", 0), ("stop tests", 1)):
        mine = (pours, stop_pours)[which]
        for n in sorted(mine):
            for q, pour in enumerate(mine[n]):
                for k, (tilt, height, verdict) in enumerate(pour.runs):
                    if not verdict.marginal:
                        continue
                    both = copy.deepcopy((pours, stop_pours))
                    point = both[which][n][q]
                    point.runs[k] = (tilt, height, verdict.flipped())
                    settle(point)
                    fit, problems = flow_line_fit(fitted_points(*both))
                    out.append(Flip(n, f"{kind}, seed {min(pour.seeds)}", tilt, verdict, fit, problems))
    return out


def flip_rows(flips, fit):
    rows = []
    for f in flips:
        call = "stopped" if f.verdict.stopped else "flowing"
        if f.fit is None:
            refit = f"no fit: {f.problems[-1]}" if f.problems else "no fit"
        elif fit is None:
            refit = (f"theta_1 {f.fit.theta_1:.2f}, theta_2 {f.fit.theta_2:.2f}, l {f.fit.length:.2f}, "
                     f"chi^2/dof {f.fit.chi2_per_dof:.2f}")
        else:
            refit = (f"theta_1 {f.fit.theta_1:.2f} ({f.fit.theta_1 - fit.theta_1:+.2f}), "
                     f"theta_2 {f.fit.theta_2:.2f} ({f.fit.theta_2 - fit.theta_2:+.2f}), "
                     f"l {f.fit.length:.2f} ({f.fit.length - fit.length:+.2f}), chi^2/dof {f.fit.chi2_per_dof:.2f}")
        rows.append([f.n, f.source, f"{f.tilt:g}", f.verdict.reason, call, refit])
    return rows


def held_text(pours, stop_pours):
    """What holding the marginal verdicts longer settled."""
    held = [(p.n, f"{p.source}, seed {min(p.seeds)}", *h)
            for ps in list(pours.values()) + list(stop_pours.values()) for p in ps for h in p.held]
    if not held:
        return ("No marginal verdict has been held longer yet (campaigns/stops_held.toml holds stop tests "
                "1000 tau from the same pour, campaigns/flowline_held.toml the thick lowerings at 19 and 18 deg).")
    parts = [f"N = {n} ({source}) at {tilt:g} deg, held {time:g} tau: {new.verdict} ({new.reason}; after "
             f"{'300' if source.startswith('stop tests') else '150'} tau {old.verdict}, {old.reason})"
             for n, source, tilt, old, new, time in sorted(held, key=lambda h: (h[1], h[0], h[2]))]
    settled = sum(1 for *_, new, _ in held if not new.marginal)
    one = len(held) == 1
    return (f"{len(held)} marginal verdict{'' if one else 's'} {'was' if one else 'were'} held longer from the "
            "same pour (campaigns/stops_held.toml, campaigns/flowline_held.toml), and "
            f"{'its held verdict stands' if one else 'their held verdicts stand'} in above; {settled} of "
            f"{len(held)} {'is' if settled == 1 else 'are'} no longer marginal: " + "; ".join(parts) + ".")


# Eq. (7)'s parameters as the texts name them: (name, unit, its value in a FlowLine).
FIT_PARAMETERS = (("theta_1", " deg", lambda f: f.theta_1), ("theta_2", " deg", lambda f: f.theta_2),
                  ("l", " d", lambda f: f.length))


def flip_range_text(flips, fit):
    """How far the single flips move the fit: the span of each parameter's change."""
    moved = [f.fit for f in flips if f.fit is not None]
    if fit is None or not moved:
        return ""
    e = fit.errors()
    parts = []
    for k, (name, unit, value) in enumerate(FIT_PARAMETERS):
        changes = [value(f) - value(fit) for f in moved]
        parts.append(f"{name} by {min(changes):+.2f} to {max(changes):+.2f}{unit} (its error {e[k]:.2f})")
    return f" One flip at a time moves {', '.join(parts)}."


def hinge_flips(flips, fit, fraction=0.5):
    """The marginal verdicts whose one flip moves theta_1, theta_2 or l by more
    than `fraction` of its error (or leaves no fit): the flow line's
    conclusions that rest on a near-threshold verdict. (Flip, {name: (change,
    change / error)}) each."""
    if fit is None:
        return []
    e = fit.errors()
    out = []
    for f in flips:
        if f.fit is None:
            out.append((f, {}))
            continue
        moves = {name: (value(f.fit) - value(fit), (value(f.fit) - value(fit)) / e[k] if e[k] > 0
                        else (0.0 if value(f.fit) == value(fit) else float("inf")))
                 for k, (name, _, value) in enumerate(FIT_PARAMETERS)}
        if any(not abs(z) <= fraction for _, z in moves.values()):  # a NaN move counts: it cannot be ruled out
            out.append((f, moves))
    return out


def hinge_text(flips, fit, fraction=0.5):
    """hinge_flips in words, for the side-by-side table's section."""
    hinges = hinge_flips(flips, fit, fraction)
    if fit is None:
        return "The flow line is not fitted yet."
    if not hinges:
        return (f"No single marginal verdict of the flow line moves theta_1, theta_2 or l by more than {fraction:g} "
                "of its error when flipped.")
    parts = []
    for f, moves in hinges:
        said = ", ".join(f"{name} {d:+.2f} ({z:+.1f} of its error)" for name, (d, z) in moves.items()
                         if not abs(z) <= fraction) or "no fit"
        parts.append(f"N = {f.n} ({f.source}) at {f.tilt:g} deg, {f.verdict.reason}: flipped, {said}")
    return (f"{len(hinges)} marginal verdict{'' if len(hinges) == 1 else 's'} of the flow line move{'s' if len(hinges) == 1 else ''} "
            f"theta_1, theta_2 or l by more than {fraction:g} of its error when flipped (the flow-line section): "
            + "; ".join(parts) + ".")


def marginal_text(flips, verdicts):
    """How many verdicts the flow line's brackets rest on are marginal."""
    if not flips:
        return f"None of the {verdicts} verdicts is marginal."
    return (f"{len(flips)} of the {verdicts} verdicts are marginal; each keeps its provisional call in the "
            "brackets above, and eq. (7) is fitted again with that one call flipped:")


def figure(lowering, stops, chosen, fit, path):
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for points, dx, colour in ((lowering, -0.12, "tab:gray"), (stops, 0.12, None)):
        for p in points.values():
            h = p.height if p.height is not None else (chosen_height(chosen, p.n))
            if h is None:
                continue
            for tilt, stopped in p.tests:
                c = colour or ("tab:blue" if stopped else "tab:red")
                ax.plot(tilt + dx, h, "s" if stopped else "o", ms=4.5, color=c, mfc="none" if stopped else c)
    ax.plot([], [], "s", color="tab:blue", mfc="none", label="stop test: came to rest")
    ax.plot([], [], "o", color="tab:red", label="stop test: kept flowing")
    ax.plot([], [], "o", color="tab:gray", label="lowering (rest: open)")
    draw_flow_lines(ax, fit, np.linspace(0.5, 48, 200))
    ax.set_xlabel("tilt theta [deg]")
    ax.set_ylabel("height at rest h [d]")
    ax.set_xlim(17, 31)
    ax.set_ylim(0, 48)  # room for the legend above the thickest pile
    ax.legend(fontsize=7, loc="upper right")
    ax.set_title("Flow line on the slab base (preset fast, the first pour of each height)", fontsize=9)
    save_figure(fig, path)


def chosen_height(chosen, n):
    for p in chosen:
        if p.n == n:
            return p.height
    return None


def bracket_text(p):
    if p is None:
        return "-"
    return f"({p.bracket.stopped:g}, {p.bracket.flowing:g}]" if p.bracket else f"none: {p.problem}"


def error_basis(points):
    """What the fit's error rests on: the brackets' widths, and whether the
    pour-to-pour spread is in it (more than one seed at some height)."""
    widths = sorted({p.bracket.flowing - p.bracket.stopped for p in points})
    width = f"{widths[0]:g}" if widths[0] == widths[-1] else f"{widths[0]:g} to {widths[-1]:g}"
    per_height = {}
    for p in points:
        per_height.setdefault(p.n, set()).update(p.seeds)
    seeds = max(len(v) for v in per_height.values())
    if seeds <= 1:
        return (f"One seed per height: the brackets' width ({width} deg) is the only error in the fit, so the "
                "intervals do not hold the pour-to-pour spread.")
    return (f"Up to {seeds} seeds per height (each pour's lowering or stop tests a point of the fit): the brackets' width "
            f"({width} deg) and the spread of the pours at the same height are in the fit's error (its chi^2). "
            "Every pour's marginal verdicts are flipped below, one at a time.")


def more_pours(chosen, pours, stop_pours=None):
    """The other pours' points of each height, of the kind chosen there
    (lowerings or stop tests): each is a point of the fit as well (their
    spread enters the fit)."""
    stop_pours = stop_pours or {}
    return [q for p in chosen for q in (pours if p.source == "lowering" else stop_pours).get(p.n, [])[1:]]


def pours_text(first, others):
    """The first pour's bracket, and the other pours' by seed."""
    return bracket_text(first) + "".join(f"; seed {min(q.seeds)}: {bracket_text(q)}" for q in others)


def section(pours, stop_pours, chosen, fit, problems, flips, fitted=None):
    """The section's template and its values (`pours`, `stop_pours`: every
    pour's lowering and stop tests); `fitted`: the points the fit took (the
    chosen ones and the other pours', more_pours)."""
    st = next(iter(load_settings_cache.values()), {}) if load_settings_cache else {}
    rows = []
    for p in chosen:
        lo, sp = pours.get(p.n, [None]), stop_pours.get(p.n, [None])
        brackets = [pours_text(lo[0], lo[1:]), pours_text(sp[0], sp[1:])]
        h = p.height
        if h is None or p.bracket is None:
            rows.append([p.n, "-" if h is None else f"{h:.2f}", *brackets, "none", "-", "-"])
            continue
        paper = float(theta_r(h, PAPER["theta_1"], PAPER["theta_2"], PAPER["length"]))
        diff = p.bracket.middle - paper
        rows.append([p.n, f"{h:.2f}", *brackets, p.source, f"{paper:.1f}",
                     f"{diff:+.1f} deg ({diff / p.bracket.error:+.0f} sigma)"])
    every = [q for ps in list(pours.values()) + list(stop_pours.values()) for q in ps]
    verdicts = sum(len(q.runs) for q in every)
    seeds = sorted({seed for q in every for seed in q.seeds}) or [st.get("seed")]
    values = {"base": st.get("base"), "length_x": st.get("length_x"), "length_y": st.get("length_y"),
              "accuracy": st.get("accuracy"), "time_step": st.get("time_step"),
              "seed": ("seed " if len(seeds) == 1 else "seeds ") + ", ".join(map(str, seeds)),
              "rest": criteria.REST_KINETIC_ENERGY, "min_rest": criteria.MIN_REST,
              "trend_percent": 100 * criteria.TREND, "factor": criteria.MARGINAL_FACTOR,
              "trend_z": criteria.TREND_Z, "rows": rows, "marginal": marginal_text(flips, verdicts) + flip_range_text(flips, fit), "held": held_text(pours, stop_pours),
              "flips": flip_rows(flips, fit) if flips else [["-", "-", "-", "-", "-", "-"]]}
    if fit is None:
        return {"template": "flowline_no_fit", "values": {**values, "problems": "; ".join(problems)}}
    e = fit.errors()
    values.update({f"paper_{k}": PAPER[k] for k in ("theta_1", "theta_2", "length")})
    for k, (name, value) in enumerate((("theta_1", fit.theta_1), ("theta_2", fit.theta_2), ("length", fit.length))):
        values.update({name: value, f"{name}_error": e[k], f"{name}_low": fit.interval[k][0],
                       f"{name}_high": fit.interval[k][1]})
    hs, hs_err = float(fit.h_stop(24.0)), fit.h_stop_error(24.0)
    values["paper_h_stop_24"] = float(h_stop(24.0, PAPER["theta_1"], PAPER["theta_2"], PAPER["length"]))
    values["h_stop_24"] = (f"{hs:.2f} ± {hs_err:.2f}" if fit.theta_2 > 24.0 else
                           "0: the fitted theta_2 is below 24 deg")
    fitted = usable(fitted if fitted is not None else chosen)
    values.update({"heights": len(usable(chosen)), "points": len(fitted), "chi2_per_dof": fit.chi2_per_dof,
                   "error_basis": error_basis(fitted),
                   "not_used": " Not used: " + "; ".join(problems) + "." if problems else ""})
    return {"template": NAME, "values": values}


load_settings_cache = {}


def fit_summaries(fitted):
    """The summaries behind the fitted points that are used: each pour's
    lowering, or each of its stop tests (held runs where they stand in)."""
    return [s for p in usable(fitted) for s in p.summaries]


def report(results, figures):
    """(the section, what it says in one line, the fit, the chosen point of
    each height, the summaries behind the fit) from the flow-line summaries."""
    for s in load_summaries(results / "flowline")[:1]:
        load_settings_cache["flowline"] = s["settings"]
    pours, stop_pours = lowering_pours(results), stop_test_pours(results)
    chosen = chosen_points(firsts(pours), firsts(stop_pours))
    fitted = fitted_points(pours, stop_pours)
    fit, problems = flow_line_fit(fitted)
    flips = marginal_flips(pours, stop_pours)
    figure(firsts(pours), firsts(stop_pours), chosen, fit, figures / "flowline.png")
    return section(pours, stop_pours, chosen, fit, problems, flips, fitted), \
        f"{len(chosen)} heights, {len(usable(chosen))} usable", fit, chosen, fit_summaries(fitted), \
        hinge_text(flips, fit)
