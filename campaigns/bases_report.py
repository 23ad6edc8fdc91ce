"""docs/reproduction.md's base-roughness section, from the committed
summaries in campaigns/results/bases/ (made by campaigns/report.py).

For each base construction and tilt, the piles that came to rest and those
that kept flowing bracket h_stop(theta): between the tallest pile that
stopped and the shortest that flowed. The standard chute (N = 2000) at
24 deg gives the speed. Both are set beside the paper's: h_stop from its
eq. (7) fit, and the surface velocity its flow rule implies,
v = 0.147 h / h_stop sqrt(g h).
"""
import math

from report_common import PAPER, failed_points, load_summaries, longest_by

from chute.analysis.flowline import h_stop
from chute.analysis import criteria
from chute.analysis.stop_rule import stop_verdict

NAME = "bases"
# The campaign's bases (campaigns/bases.toml), by the prefix of their points' names.
BASES = {
    "slab": "slab: monolayer + 2 d of settled random packing, cut flat (the default)",
    "mono": "saturated random monolayer (lambda = 1)",
    "sparse50": "sparse monolayer on a plate, area fraction 0.50",
    "sparse40": "sparse monolayer on a plate, area fraction 0.40",
    "mono-l0.5": "saturated monolayer of spheres lambda = 0.5",
    "mono-l2": "saturated monolayer of spheres lambda = 2",
}
STANDARD_N = 2000


def paper_h_stop(theta):
    return float(h_stop(theta, PAPER["theta_1"], PAPER["theta_2"], PAPER["length"]))


def base_of(point):
    return point.rsplit("-t", 1)[0]  # "mono-l0.5-t24-n300" -> "mono-l0.5"


def stop_test_verdict(s):
    """A stop test's verdict by the one stop rule (chute.analysis.stop_rule):
    its kinetic energy averaged over the window, against the rest level, and
    its fitted change over the window with that mean's error."""
    ke = s["kinetic_energy"]
    return stop_verdict(ke["mean"], trend=s.get("kinetic_trend"), kinetic_error=ke.get("error"))


def stopped(s):
    """A stop test's call: came to rest (provisionally, when its verdict is marginal)."""
    return stop_test_verdict(s).stopped


def was_flowing(s, level=criteria.LOWERED_FLOWING):
    """The pile moved in bulk when it was lowered (else its rest proves nothing)."""
    ke = s.get("kinetic_energy_when_lowered")
    return ke is not None and ke > level


def h_stop_bracket(points):
    """(tallest stopped h, shortest flowing h, consistent?) at one tilt."""
    rest = [s["height"]["mean"] for s in points if stopped(s)]
    flow = [s["height"]["mean"] for s in points if not stopped(s)]
    low = max(rest) if rest else 0.0
    high = min(flow) if flow else math.inf
    return low, high, low < high


def bracket_text(low, high, consistent):
    hi = "inf" if math.isinf(high) else f"{high:.2f}"
    text = f"({low:.2f}, {hi}]"
    return text if consistent else text + " (not monotonic: a taller pile stopped)"


def paper_surface_velocity(h, theta):
    return PAPER["beta_surface"] * h / paper_h_stop(theta) * math.sqrt(h)


def standard_speeds(groups):
    """(base, surface velocity, its ratio to the paper's flow rule at its height)
    of the standard chute at 24 deg on each base where it flows, not accelerating."""
    out = []
    for b in BASES:
        std = [s for s in groups.get(b, {}).get(24.0, []) if s["settings"]["pile_count"] == STANDARD_N
               and not stopped(s) and s["surface_velocity"]]
        if std and std[0]["state"] != "accelerating":
            v = std[0]["surface_velocity"]["mean"]
            out.append((b, v, v / paper_surface_velocity(std[0]["height"]["mean"], 24.0)))
    return out


def ranked(groups):
    """(miss, base, low, high, consistent) of each base whose 24 deg stop tests
    bracket h_stop, closest to the paper's first; and the bases they cannot rank."""
    target = paper_h_stop(24.0)
    scored, unranked = [], []
    for base in BASES:
        pts = groups.get(base, {}).get(24.0, [])
        if not pts:
            continue
        low, high, ok = h_stop_bracket(pts)
        if low == 0.0 or math.isinf(high):
            unranked.append(BASES[base])
            continue
        lo, hi = min(low, high), max(low, high)
        miss = 0.0 if lo <= target <= hi else min(abs(target - lo), abs(target - hi))
        scored.append((miss, base, lo, hi, ok))
    return sorted(scored), unranked


def closest_text(scored):
    """Which base comes closest to the paper's h_stop(24 deg), and how far the bases spread it."""
    if not scored:
        return "No base has both a pile that stopped and one that flowed at 24 deg yet."
    miss, base, lo, hi, ok = scored[0]
    return (f"Closest to the paper's h_stop(24 deg) = {paper_h_stop(24.0):.2f} d: {BASES[base]}, with h_stop between "
            f"{lo:.2f} and {hi:.2f} d" + (" (the paper's value inside)" if miss == 0.0 else f" ({miss:.2f} d short)")
            + f". Over the {len(scored)} bases ranked, the interval's lower end runs from "
            f"{min(s[2] for s in scored):.2f} to {max(s[2] for s in scored):.2f} d, one pour per base (the spread "
            "between pours of one base is not separated from the base's own effect here).")


def unranked_text(unranked):
    if not unranked:
        return ""
    return " Not ranked (no pile stopped, or none flowed, at 24 deg): " + "; ".join(unranked) + "."


def relative_span(values):
    return max(values) / min(values) - 1.0 if values and min(values) > 0 else float("nan")


def speeds_text(scored, speeds):
    """How far the base moves the standard chute's speed, set against how far it
    moves h_stop: the relative spans of the two decide the phrasing."""
    if not speeds:
        return ""
    v = [a for _, a, _ in speeds]
    r = [b for _, _, b in speeds]
    text = (f" The standard chute's surface velocity at 24 deg spans {min(v):.2f}-{max(v):.2f} "
            f"sqrt(g d) over the {len(v)} bases where it flows and does not accelerate (one pour each, by its "
            f"summary's state, not tested for stationarity), {min(r):.1f}-{max(r):.1f} times what "
            "the paper's flow rule gives at each one's height")
    h_span, v_span = relative_span([s[2] for s in scored]), relative_span(v)
    if not scored or not h_span > 0:
        return text + "."
    if v_span < 0.5 * h_span:
        return text + (f": {100 * v_span:.0f} % against h_stop's {100 * h_span:.0f} %, so the base moves h_stop "
                       f"{h_span / v_span:.1f} times as much as the speed.")
    if v_span > 2.0 * h_span:
        return text + (f": {100 * v_span:.0f} % against h_stop's {100 * h_span:.0f} %, so the base moves the speed "
                       f"{v_span / h_span:.1f} times as much as h_stop.")
    return text + (f": {100 * v_span:.0f} % against h_stop's {100 * h_span:.0f} %, so the base moves the speed "
                   "about as much as h_stop.")


def section(groups):
    """The section's values (the template's slots but the failed runs and the seeds)."""
    any_point = next(iter(next(iter(groups.values())).values()))[0]
    st = any_point["settings"]
    rows, notes = [], []
    for base, label in BASES.items():
        tilts = groups.get(base)
        if not tilts:
            rows.append([label, "not run", "", "", "", "", ""])
            continue
        cells = []
        for tilt in (24.0, 22.0):
            pts = tilts.get(tilt, [])
            if not pts:
                cells.append("-")
                continue
            cells.append(bracket_text(*h_stop_bracket(pts)))
            for s in pts:
                if stopped(s) and not was_flowing(s):
                    notes.append(f"{s['point']} was not moving when lowered (kinetic energy "
                                 f"{s.get('kinetic_energy_when_lowered')}): its rest says nothing of h_stop")
        std = [s for s in tilts.get(24.0, []) if s["settings"]["pile_count"] == STANDARD_N]
        if std and not stopped(std[0]):
            s = std[0]
            vs = s["surface_velocity"]
            surface = f"{vs['mean']:.3f} ± {vs['error']:.3f}" if vs else "-"
            vel = [f"{s['height']['mean']:.2f}", f"{s['mean_velocity']['mean']:.3f} ± {s['mean_velocity']['error']:.3f}",
                   f"{surface} (paper's rule: {paper_surface_velocity(s['height']['mean'], 24.0):.2f})", s["state"]]
        elif std:
            vel = [f"{std[0]['height']['mean']:.2f}", "0", "0", "at rest"]
        else:
            vel = ["-", "-", "-", "-"]
        rows.append([label] + cells + vel)
    pile_rows = []
    for base in BASES:
        for tilt in (24.0, 22.0):
            pts = {s["settings"]["pile_count"]: s for s in groups.get(base, {}).get(tilt, [])}
            if pts:
                pile_rows.append([base, f"{tilt:g}"] + [
                    f"{pts[n]['height']['mean']:.1f}, {pts[n]['state'].replace('_', ' ')}"
                    + (f" (held {held_time(pts[n]):.0f} tau)" if is_held(pts[n]) else "") if n in pts else "-"
                    for n in (300, 500, 700, 1000, 1400, 2000, 3000)])
    scored, unranked = ranked(groups)
    points = [s for tilts in groups.values() for pts in tilts.values() for s in pts]
    verdicts = [stop_test_verdict(s) for s in points]
    held = [s for s in points if is_held(s)]
    return {"length_x": st.get("length_x"), "length_y": st.get("length_y"), "accuracy": st.get("accuracy"),
            "factor": criteria.MARGINAL_FACTOR, "marginal": marginal_text(verdicts, held),
            "time_step": st.get("time_step"), "seed": st.get("seed"), "rest": criteria.REST_KINETIC_ENERGY,
            "trend_percent": 100 * criteria.TREND, "paper_h_stop_24": paper_h_stop(24.0),
            "paper_h_stop_22": paper_h_stop(22.0), "paper_beta": PAPER["beta_surface"], "rows": rows,
            "caveats": "Caveats: " + "; ".join(notes) + "." if notes else "",
            "closest": closest_text(scored), "unranked": unranked_text(unranked),
            "speeds": speeds_text(scored, standard_speeds(groups)), "pile_rows": pile_rows}


def held_time(s):
    """How long a held run stayed at its tilt [tau]: its run less the 10 tau at 30 deg."""
    return s["simulated_time"] - 10.0


def marginal_text(verdicts, held=()):
    """How many of the section's stop verdicts are marginal, and so provisional (`held`: the
    points whose verdict is a held run's)."""
    marginal = sum(v.marginal for v in verdicts)
    holding = (f"{len(held)} marginal after 300 tau were held longer (campaigns/bases_held.toml, and the slab's "
               f"campaigns/stops_held.toml: the same pour, {', '.join(sorted({f'{held_time(s):.0f}' for s in held}))} "
               "tau at the tilt), and their held verdicts stand in. ") if held else ""
    if not marginal:
        return holding + f"None of the {len(verdicts)} stop verdicts is marginal."
    return holding + (f"{marginal} of the {len(verdicts)} stop verdicts are marginal: their calls are provisional, "
                      "and the brackets that rest on them may move when they are held longer.")


def other_pours_at_24(results):
    """The slab's stop tests at 24 deg of seeds 2 and 3: seeds.toml's
    (N = 500-1400) and stops_pours.toml's (N = 300)."""
    return [s for s in load_summaries(results / "seeds") + load_summaries(results / "stops_pours")
            if s["tilt_deg"] == 24.0]


def slab_pours_at_24(slab24, seeds):
    """{seed: its stop tests at 24 deg}, in seed order: the slab's (bases.toml)
    and the other seeds' (seeds.toml)."""
    by_seed = {}
    for s in list(slab24) + [p for p in seeds if p["tilt_deg"] == 24.0]:
        by_seed.setdefault(s["settings"]["seed"], []).append(s)
    return dict(sorted(by_seed.items()))


def seed_spread(groups, seeds):
    """The slab's stop tests at 24 deg over seeds: per N, which seeds stopped,
    and h_stop(24 deg) bracketed per seed."""
    by_seed = slab_pours_at_24(groups.get("slab", {}).get(24.0, []), seeds)
    if len(by_seed) < 2:
        return ""
    ns = sorted({s["settings"]["pile_count"] for s in seeds})
    lines = ["", "Pour-to-pour spread (campaigns/seeds.toml: the slab at 24 deg, other seeds; each seed is "
             "another base and another pour):", "",
             "| seed | " + " | ".join(f"N = {n}" for n in ns) + " | h_stop(24 deg) bracket [d] |",
             "|---:|" + "---|" * (len(ns) + 1)]
    lows = []
    for seed, pts in by_seed.items():
        at = {s["settings"]["pile_count"]: s for s in pts}
        cells = [f"{at[n]['height']['mean']:.1f}, {'rest' if stopped(at[n]) else 'flows'}" if n in at else "-"
                 for n in ns]
        low, high, ok = h_stop_bracket(pts)
        lows.append(low)
        lines.append(f"| {seed} | " + " | ".join(cells) + f" | {bracket_text(low, high, ok)} |")
    lines += ["", f"The tallest pile that stops at 24 deg: {min(lows):.2f} to {max(lows):.2f} d over "
              f"{len(lows)} seeds (mean {sum(lows) / len(lows):.2f} d)."]
    return "\n".join(lines)


def held_runs(results):
    """{(base, tilt, N): the longest held run of a base study's point}: bases_held.toml's
    ("POINT-held") and, for the slab, stops_held.toml's seed-1 tests (the slab points are
    the stop tests' seed-1 pours)."""
    slab = [s for s in load_summaries(results / "stops_held")
            if s["settings"].get("seed", 1) == 1 and s["settings"].get("base") == "SLAB"]

    def key(s):
        base = base_of(s["point"].removesuffix("-held")) if s["point"].endswith("-held") else "slab"
        return base, float(s["tilt_deg"]), s["settings"]["pile_count"]
    return longest_by(load_summaries(results / "bases_held") + slab, key)


def is_held(s):
    return s["point"].endswith("-held") or s["point"].startswith("held")


def report(results):
    groups = {}
    held = held_runs(results)
    for s in load_summaries(results / "bases"):
        base, tilt = base_of(s["point"]), float(s["tilt_deg"])
        # A marginal point held longer stands in with its held run's verdict.
        s = held.get((base, tilt, s["settings"]["pile_count"]), s) if stop_test_verdict(s).marginal else s
        groups.setdefault(base, {}).setdefault(tilt, []).append(s)
    for tilts in groups.values():
        for pts in tilts.values():
            pts.sort(key=lambda s: s["settings"]["pile_count"])
    values = section(groups) if groups else {}
    failed = failed_points(results / "bases")
    values["failed"] = ("Runs that failed (the engine stopped them, as it does when an overlap passes "
                        "max_overlap_fraction; they fail the same way every time): "
                        + "; ".join(f"{p}: {why}" for p, why in failed) + ".") if failed else ""
    values["seed_spread"] = seed_spread(groups, other_pours_at_24(results)).strip("\n")
    said = f"{sum(len(p) for t in groups.values() for p in t.values())} points"
    return {"template": NAME if groups else "bases_not_run", "values": values}, said, groups
