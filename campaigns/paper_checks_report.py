"""docs/reproduction.md's section on the paper's setting where a verdict
hinges, from the committed summaries in campaigns/results/stops_paper/ (the
marginal stop tests run again at the paper's setting, held 1000 tau) beside
the same points at `fast`: their 300-tau stop tests (campaigns/results/stops,
or the slab rows of campaigns/results/bases) and their held runs
(campaigns/results/stops_held). Every verdict is the one stop rule's
(chute.analysis.stop_rule), as the flow line takes it. And one thick steady
flow at both settings: campaigns/results/froude_paper/ beside the same
point of campaigns/results/froude_steady/, each with its stationarity
verdict. And the thick flow line at 20 and 19 deg: campaigns/results/
flowline_paper/ (the lowering at `fast` down to 21 deg, then 20 and 19 deg
at the paper's setting) beside the same pour's lowering at `fast`
(campaigns/results/flowline_held/ and flowline/). And the long base's first
10 tau after the tilt and its settling (campaigns/longbase_paper_report.py).
Made by campaigns/report.py."""

import longbase_paper_report
import numpy as np
import stationarity_report
from bases_report import stop_test_verdict
from flowline_report import segment_verdict
from report_common import load_summaries

from chute.analysis.criteria import REST_KINETIC_ENERGY
from chute.analysis.stats import deviation, pooled_spread

NAME = "paper_checks"
THICK_QUANTITIES = (("height", "height h [d]"), ("mean_velocity", "mean v_x [sqrt(g d)]"),
                    ("surface_velocity", "surface v_x [sqrt(g d)]"),
                    ("bulk_volume_fraction", "bulk phi"), ("kinetic_energy", "kinetic energy [m g d]"))


def key(s):
    return s["settings"]["pile_count"], s["tilt_deg"]


def call_text(v):
    """A StopVerdict as 'stopped', 'flowing' or 'marginal (provisionally ...)'."""
    return f"marginal (provisionally {'stopped' if v.stopped else 'flowing'})" if v.marginal else v.verdict


def verdict_text(s):
    """A stop test's call_text, or a dash when not run."""
    return "-" if s is None else call_text(stop_test_verdict(s))


def kinetic_text(s):
    """The window's mean kinetic energy per particle with its block error."""
    if s is None:
        return "-"
    ke = s["kinetic_energy"]
    return f"{ke['mean']:.3g} +- {ke['error']:.2g}" if ke.get("error") is not None else f"{ke['mean']:.3g}"


def same_call(a, b):
    return stop_test_verdict(a).stopped == stop_test_verdict(b).stopped


def differences_text(rows):
    """Which points change their call at the paper's setting, and what that moves."""
    done = [(n, t, held, paper) for n, t, _, held, paper in rows if paper is not None and held is not None]
    if not done:
        return "No point has run at the paper's setting yet."
    changed = [(n, t, held, paper) for n, t, held, paper in done if not same_call(held, paper)]
    undecided = [(n, t) for n, t, _, paper in done if stop_test_verdict(paper).marginal]
    # Where either setting's call is still marginal, agreeing calls are provisional ones.
    provisional = [(n, t) for n, t, held, paper in done
                   if stop_test_verdict(held).marginal or stop_test_verdict(paper).marginal]
    out = [f"Points run at both settings: {len(done)}. Of these, {len(done) - len(changed)} have the same call "
           "(stopped or flowing, provisional where marginal) at the paper's setting as at `fast` held as long."]
    if changed:
        listed = "; ".join(f"N = {n} at {t:g} deg: {verdict_text(h)} at `fast`, {verdict_text(p)} at `paper`"
                           for n, t, h, p in changed)
        out.append(f"The call changes at {listed}. Where such a point is an end of the flow line's bracket at "
                   "its height, that bracket (and so the eq. (7) fit) rests on a verdict that the step size "
                   "decides, and the flow-line section's fit with that verdict flipped is the one the paper's "
                   "setting would give.")
    elif not provisional:
        out.append("No conclusion of the flow line changes at these points: its brackets there stand at "
                   "the paper's setting.")
    else:
        out.append("No call of the flow line changes at these points.")
    if provisional:
        out.append("At " + ", ".join(f"N = {n} at {t:g} deg" for n, t in provisional)
                   + " at least one setting's call is still marginal, so that the agreement or the change there "
                   "is of provisional calls: the brackets stand at the paper's setting only where both calls are "
                   "decided.")
    if undecided:
        out.append("Still marginal at the paper's setting after 1000 tau: "
                   + ", ".join(f"N = {n} at {t:g} deg" for n, t in undecided) + ".")
    return " ".join(out)


def stationarity_of(campaign, s):
    """'steady', or what the stationarity test found instead, for v_x and KE."""
    row = stationarity_report.point_rows(campaign, [s], stationarity_report.tilt_time(campaign))[0]
    if stationarity_report.passes(row):
        return "steady"
    return ", ".join(f"{label}: {stationarity_report.verdict_text(row[label])}"
                     for _, label in stationarity_report.SERIES)


def thick_flow_text(paper_runs, fast_runs, verdicts=None):
    """The thick flow's table at both settings and what it says; `verdicts`
    (campaign, summary) -> text, the stationarity test by default."""
    verdicts = verdicts or stationarity_of
    fast = {s["point"]: s for s in fast_runs}
    pairs = [(fast[s["point"]], s) for s in paper_runs if s["point"] in fast]
    if not pairs:
        return "Not run yet: `campaigns/run.sh froude_paper`, then `/usr/bin/python3 campaigns/report.py`."
    out = []
    for f, p in pairs:
        n, tilt = p["settings"]["pile_count"], p["tilt_deg"]
        pours = [s for s in fast_runs if s["settings"]["pile_count"] == n and s["tilt_deg"] == tilt]
        tested = {"`fast`": verdicts("froude_steady", f), "`paper`": verdicts("froude_paper", p)}
        out += [f"{p['point']} (N = {p['settings']['pile_count']}, {p['tilt_deg']:g} deg, seed "
                f"{p['settings']['seed']}): `fast` over {f['window'][0]:.0f}-{f['window'][1]:.0f} tau, stationarity "
                f"{tested['`fast`']}; `paper` over {p['window'][0]:.0f}-{p['window'][1]:.0f} tau, "
                f"stationarity {tested['`paper`']}.", "",
                f"| quantity | `fast` | `paper` | `fast` - `paper` | in units of two `fast` pours' spread "
                f"({len(pours)} pours) |", "|---|---:|---:|---:|---:|"]
        apart, beyond = [], []
        for key, name in THICK_QUANTITIES:
            a, b = f.get(key), p.get(key)
            if not a or not b:
                continue
            diff, sigmas, percent = deviation(a["mean"], a["error"], b["mean"], b["error"])
            spread = pair_spread(pours, key)
            in_spread = diff / spread if spread else None
            out.append(f"| {name} | {a['mean']:.4g} ± {a['error']:.2g} | {b['mean']:.4g} ± {b['error']:.2g} | "
                       f"{diff:+.3g} ({percent:+.1f} %, {sigmas:+.1f} sigma) | "
                       + ("-" if in_spread is None else f"{in_spread:+.1f}") + " |")
            if abs(sigmas) > 2.0:
                apart.append(f"{name.split(' [')[0]} ({percent:+.1f} %)")
                if in_spread is None or abs(in_spread) > 2.0:
                    beyond.append(name.split(" [")[0])
        said = ("The two settings differ by more than 2 sigma in " + ", ".join(apart) + ". Each setting made its own "
                "pour, so the difference holds the spread between pours as well: two `fast` pours of this N and tilt "
                "differ by sqrt(2) times their standard deviation (the last column's unit). ") if apart else ""
        said += (("Beyond 2 of that in " + ", ".join(beyond) + ": a difference the pours do not explain, which the "
                  "setting may make.") if beyond else
                 ("Within 2 of that in each: the pours' spread accounts for the differences, and no difference "
                  "the setting makes is shown." if apart else
                  "The two settings agree within 2 sigma in every quantity."))
        unsettled = [name for name, text in tested.items() if text != "steady"]
        if unsettled:
            said += (" Neither run is steady by the stationarity test" if len(unsettled) == 2 else
                     f" The {unsettled[0]} run is not steady by the stationarity test") + (
                f" over {p['window'][0]:.0f}-{p['window'][1]:.0f} tau: this compares the two settings on the same "
                "approach to a steady state, not on steady states.")
        out += ["", said]
    return "\n".join(out)


def pair_spread(pours, key):
    """How far two pours' estimates `key` lie apart, typically: sqrt(2) times the standard deviation of the
    pours' means (None with fewer than two)."""
    spread, _ = pooled_spread([[s[key]["mean"] for s in pours if s.get(key)]])
    return None if spread is None else float(np.sqrt(2.0) * spread)


def segment_text(seg):
    """A lowering segment's verdict by the one stop rule, with when it came to rest."""
    if seg is None:
        return "-"
    call = call_text(segment_verdict(seg))
    rest = f", at rest after {seg['stop_time']:.0f} tau" if seg.get("stop_time") is not None else ""
    if seg.get("still_time") is not None and not seg["stopped"]:
        rest += f", still after {seg['still_time']:.0f} tau with its kinetic energy above the rest level (ringing)"
    return f"{call} ({seg['end'] - seg['start']:.0f} tau{rest}; KE at end {seg['kinetic_end']:.3g})"


def by_tilt(summary):
    return {seg["tilt"]: seg for seg in summary["segments"]} if summary else {}


def same_segments(a, b):
    """Whether lowering `a`'s segments are `b`'s at the tilts `a` has, to every
    digit, in every measured field both summaries keep (not the count of
    trace samples: a recorder that missed a few messages counts fewer)."""
    other = by_tilt(b)
    return all(seg["tilt"] in other and all(other[seg["tilt"]][k] == v for k, v in seg.items()
                                            if k in other[seg["tilt"]] and k != "samples")
               for seg in a["segments"])


def flowline_paper_text(paper_runs, held_runs, lowering_runs):
    """flowline_paper's points at 20 and 19 deg beside the same pour at
    `fast`: its 150 tau (flowline.toml) and its held lowering
    (flowline_held.toml); a paper point held longer (paper-nN-held, a fork
    of paper-nN's last state, or paper20-nN at 20 deg) gives the verdict
    where it ran, against fast20-nN, its `fast` twin from the same state,
    at 20 deg. And whether flowline_paper's own `fast` part repeated the
    held lowering's bits; then the twins at 20 deg side by side
    (creep20_text)."""
    def pour(runs, n):
        return next((s for s in runs if s["settings"]["pile_count"] == n and s["settings"]["seed"] == 1), None)
    papers = sorted((s for s in paper_runs if s["point"].startswith("paper-") and not s["point"].endswith("-held")),
                    key=lambda s: s["settings"]["pile_count"])
    longer_of = {s["point"][:-len("-held")]: s for s in paper_runs if s["point"].endswith("-held")}
    named = {s["point"]: s for s in paper_runs}
    if not papers:
        return "Not run yet: `campaigns/run.sh flowline_paper`, then `/usr/bin/python3 campaigns/report.py`."
    out = ["| N | tilt [deg] | `fast`, 150 tau | `fast`, held | `paper` | `paper`, held longer |",
           "|---:|---:|---|---|---|---|"]
    notes, changed, marginal, unmatched = [], [], [], []
    for p in papers:
        n = p["settings"]["pile_count"]
        short, held = by_tilt(pour(lowering_runs, n)), by_tilt(pour(held_runs, n))
        longer, at_paper = by_tilt(longer_of.get(p["point"])), by_tilt(p)
        # At 20 deg the twins held there from the same state stand in: a
        # hold from the start of the tilt, not a run on from paper's end.
        held.update({t: seg for t, seg in by_tilt(named.get(f"fast20-n{n}")).items() if t in at_paper})
        afresh = {t: seg for t, seg in by_tilt(named.get(f"paper20-n{n}")).items() if t in at_paper}
        longer.update(afresh)
        for tilt, seg in sorted(at_paper.items(), reverse=True):
            last = longer.get(tilt, seg)  # the latest word on this tilt
            out.append(f"| {n} | {tilt:g} | {segment_text(short.get(tilt))} | {segment_text(held.get(tilt))} | "
                       f"{segment_text(seg)} | {segment_text(longer.get(tilt))} |")
            v, other = segment_verdict(last), segment_verdict(held[tilt]) if tilt in held else None
            if v.marginal:
                length = last["end"] - last["start"] + (seg["end"] - seg["start"] if tilt not in afresh and
                                                        last is not seg else 0.0)
                differs = other is not None and other.stopped != v.stopped
                marginal.append(f"N = {n} at {tilt:g} deg (held {length:.0f} tau"
                                + (f"; provisionally {'stopped' if v.stopped else 'flowing'}, where `fast` held "
                                   f"longer is {other.verdict})" if differs else ")"))
            elif other is not None and other.stopped != v.stopped:
                changed.append(f"N = {n} at {tilt:g} deg")
            elif other is None or other.marginal:
                unmatched.append(f"N = {n} at {tilt:g} deg ("
                                 + ("no `fast` hold" if other is None else "`fast` held is marginal") + ")")
        fast_part = next((s for s in paper_runs if s["point"] == f"lower-n{n}"), None)
        held_pour = pour(held_runs, n)
        if fast_part and held_pour:
            notes.append(f"lower-n{n}'s segments at {max(by_tilt(fast_part)):g}-{min(by_tilt(fast_part)):g} deg "
                         + ("are held-thick-n{}'s to every digit (the same bits).".format(n)
                            if same_segments(fast_part, held_pour)
                            else f"differ from held-thick-n{n}'s: the `fast` part did not repeat its bits."))
    st = papers[0]["settings"]
    out += ["", f"`paper`: dt = {st['time_step']:g} tau, skin {st['skin']:g} d, from the `fast` lowering's state at "
            "the end of its 21 deg (seed 1); held longer: from the `paper` run's last state, at its last tilt, and "
            "at 20 deg paper20-nN, held there from the same state as `paper`; "
            "`fast`, held: at 20 deg fast20-nN, `fast` from that same state, held as long, where it ran. "
            + " ".join(notes)]
    out.append("The call changes at the paper's setting at " + ", ".join(changed) + ": the flow line's bracket "
               "there rests on a verdict that the step size decides." if changed else
               "No decided call at the paper's setting differs from the one `fast` gave held longer.")
    if marginal:
        out.append("Marginal at the paper's setting, to be held longer there before the flow line's brackets at "
                   "these heights can be said to stand or move: " + "; ".join(marginal) + ".")
    elif not changed and unmatched:
        out.append("The paper's setting decides every call here, but the `fast` call it would confirm is not "
                   "decided at " + "; ".join(unmatched) + ": the brackets there stand on the paper's setting alone.")
    elif not changed:
        out.append("The flow line's brackets at these heights stand at the paper's setting.")
    out += ["", creep20_text(paper_runs, held_runs)]
    return "\n".join(out)


def span_text(values, spec):
    """'a' when all the values print alike, else 'lowest-highest'."""
    low, high = format(min(values), spec), format(max(values), spec)
    return low if low == high else f"{low}-{high}"


def creep20_text(paper_runs, held_runs):
    """fast20-nN and paper20-nN, the thick piles held at 20 deg from the
    same state at both settings, side by side: the one stop rule's verdict,
    the mean kinetic energy over the hold's last third with its block error, its value
    at the end against the rest level, and the trend; and what a decided
    verdict would take, from flowline_held's held20 pours at `fast`."""
    named = {s["point"]: s for s in paper_runs}
    sizes = sorted({int(name.split("-n")[1]) for name in named if name.startswith(("fast20-n", "paper20-n"))})
    at_20 = [(s, by_tilt(s)[20.0]) for s in held_runs if s["point"].startswith("held20-") and 20.0 in by_tilt(s)]
    creep = ""
    if at_20:
        runs = [seg["end"] - seg["start"] for _, seg in at_20]
        unstopped = [seg for _, seg in at_20 if not segment_verdict(seg).stopped and seg["stop_time"] is None]
        levels = [seg["kinetic_end"] / REST_KINETIC_ENERGY for seg in unstopped]
        rest_times = [seg["stop_time"] if seg["stop_time"] is not None else seg["end"] - seg["start"]
                      for _, seg in at_20]  # stop_time counts from the segment's start
        creep = (f"At `fast`, flowline_held's held20 pours ({len(at_20)}: "
                 + ", ".join(s["point"] for s, _ in at_20) + f") were held {span_text(runs, '.0f')} tau at "
                 f"20 deg; {len(unstopped)} of them did not come to rest there"
                 + (f", ending at {span_text(levels, '.0f')} times the rest level" if levels else "")
                 + (". A decided verdict at 20 deg at the paper's setting would need at least as long a hold: "
                    "flowline_paper.toml's comments give its cost." if unstopped else
                    f". All came to rest, the last {max(rest_times):.0f} tau into its hold."))
    if not sizes:
        return ("The thick piles held at 20 deg at both settings from the same state (flowline_paper.toml's fast20 "
                "and paper20 points): not run yet. " + creep).strip()
    out = ["Held at 20 deg from the same state (the end of lower-nN's 21 deg) at both settings: fast20-nN at "
           "`fast`, paper20-nN at the paper's setting, each until at rest or 1000 tau, then 20 tau more. Kinetic "
           "energies per particle [m g d]; the mean and the trend are over the hold's last third (the stop rule's "
           "window), the mean with its block error.", "",
           "| N | setting | verdict | mean KE, last third | KE at end (x rest level) | trend, last third |",
           "|---:|---|---|---:|---:|---:|"]
    said = []
    for n in sizes:
        segs = {}
        for setting, name in (("`fast`", f"fast20-n{n}"), ("`paper`", f"paper20-n{n}")):
            seg = by_tilt(named.get(name)).get(20.0)
            if seg is None:
                out.append(f"| {n} | {setting} | not run yet | | | |")
                continue
            segs[setting] = seg
            trend = "-" if seg.get("kinetic_trend") is None else f"{100 * seg['kinetic_trend']:+.0f} %"
            out.append(f"| {n} | {setting} | {segment_text(seg)} | {seg['kinetic_mean']:.3g} ± "
                       f"{seg['kinetic_error']:.2g} | {seg['kinetic_end']:.3g} "
                       f"({seg['kinetic_end'] / REST_KINETIC_ENERGY:.3g}) | {trend} |")
        if len(segs) == 2:
            a, b = segs["`paper`"], segs["`fast`"]
            diff, sigmas, percent = deviation(a["kinetic_mean"], a["kinetic_error"], b["kinetic_mean"],
                                              b["kinetic_error"])
            va, vb = segment_verdict(a), segment_verdict(b)
            same = "the same call" if (va.stopped, va.marginal) == (vb.stopped, vb.marginal) else "different calls"
            said.append(f"N = {n}: {same} ({call_text(va)} at `paper`, {call_text(vb)} at `fast`); the mean "
                        f"kinetic energy over the hold's last third differs by {diff:+.3g} ({percent:+.0f} %, {sigmas:+.1f} "
                        f"sigma of the block errors), the end value by a factor "
                        f"{a['kinetic_end'] / b['kinetic_end']:.2f} (`paper` over `fast`).")
    if said:
        out += ["", " ".join(said) + " Both start from one state but follow their own chaotic paths, so the "
                "block errors understate how far two paths of one setting would lie apart: a difference of a few "
                "sigma here is not by itself the setting's."]
    if creep:
        out += ["", creep]
    return "\n".join(out)


def held_for(s, tilt_time):
    """How long a stop test was held at its tilt [tau]."""
    return f"{s['simulated_time'] - tilt_time:g}"


def section(paper, stops, held, thick="", tilt_times=(10.0, 10.0), flowline="", longbase=("", "")):
    """`tilt_times`: when stops_paper's and stops_held's protocols set the tilt [tau]."""
    if not paper:
        return {"template": "paper_checks_not_run", "values": {}}
    by_key = lambda runs: {key(s): s for s in runs}  # noqa: E731
    short, longer = by_key(stops), by_key(held)
    rows = []
    for s in sorted(paper, key=key):
        n, t = key(s)
        rows.append((n, t, short.get((n, t)), longer.get((n, t)), s))
    st = paper[0]["settings"]
    table = [[n, f"{t:g}", verdict_text(a), verdict_text(h), kinetic_text(h), verdict_text(p), kinetic_text(p)]
             for n, t, a, h, p in rows]
    return {"template": "paper_checks", "values": {
        "time_step": st.get("time_step"), "skin": st.get("skin"), "base": st.get("base"),
        "length_x": st.get("length_x"), "length_y": st.get("length_y"), "seed": st.get("seed"),
        "held": held_for(paper[0], tilt_times[0]),
        "fast_held": held_for(held[0], tilt_times[1]) if held else "-",
        "rows": table, "differences": differences_text(rows), "thick_flow": thick,
        "flowline_paper": flowline, "longbase_tilt": longbase[0], "longbase_settling": longbase[1]}}


def report(results):
    paper = load_summaries(results / "stops_paper")
    stops = load_summaries(results / "stops") + [s for s in load_summaries(results / "bases")
                                                 if s["point"].startswith("slab-")]
    held = load_summaries(results / "stops_held")
    thick = thick_flow_text(load_summaries(results / "froude_paper"), load_summaries(results / "froude_steady"))
    tilt_times = tuple(stationarity_report.tilt_time(c) for c in ("stops_paper", "stops_held"))
    flowline = flowline_paper_text(load_summaries(results / "flowline_paper"), load_summaries(results / "flowline_held"),
                                   load_summaries(results / "flowline"))
    lb = load_summaries(results / "longbase_paper")
    initiation = next((s for s in load_summaries(results / "longbase_rest") if s["point"] == "initiation-24"), None)
    longbase = (longbase_paper_report.tilt_text(lb, initiation), longbase_paper_report.settling_text(lb))
    return (section(paper, stops, held, thick, tilt_times, flowline, longbase),
            f"{len(paper)} points at the paper's setting")
