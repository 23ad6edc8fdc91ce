"""docs/reproduction.md's section on the paper's size check near theta_r,
from the committed summaries in campaigns/results/size_check/ (the standard
chute's N = 2000 on 20 x 10 d against N = 32000 on 80 x 40 d, both h ~ 9.5 d,
at the same tilts): the fluctuations of the kinetic energy and of the bulk
shear stress over each run's averaging window. An ordinary flow's relative
fluctuations shrink as 1 / sqrt(N) (4 times from the small system to the
big one); avalanche-like flow keeps fluctuations of order one (the flow
state's avalanche criterion) at any size. Made by campaigns/report.py."""
from types import SimpleNamespace

import numpy as np
from profiles_report import intermittency, over_parts
from report_common import Row, as_array, load_summaries, pyplot

from chute.analysis import criteria
from chute.analysis.flowline import rest_from
from chute.analysis.stats import combine
from chute.analysis.stop_rule import series_verdict

NAME = "size_check"
SMALL, BIG = 2000, 32000
EXPECTED_RATIO = float(np.sqrt(BIG / SMALL))  # of the relative fluctuations, small over big, for an ordinary flow
UNSTEADY = {"avalanching", "irregular", "intermittent"}  # flow states of a flow that wanders
RULE_WINDOW = 40.0  # [tau] the one stop rule's window at a run's end


def stress_fluctuation(s):
    """The bulk shear stress -sigma_xz over the window's frames: (relative
    fluctuation std / mean, its error from the window's four quarters,
    profiles_report.over_parts as the kinetic energy's), or
    None without the series."""
    bs = s.get("bulk_stress")
    if bs is None:
        return None
    t = np.array(bs["end_time"], dtype=float)
    shear = as_array(bs["shear"])
    inside = (t > s["window"][0]) & (t <= s["window"][1] + 1e-9) & np.isfinite(shear)
    x = shear[inside]
    if x.size < 8 or not x.mean() > 0:
        return None
    value, error = over_parts(x, lambda part: part.std() / part.mean())
    return float(value), float(error)


def came_to_rest(s):
    """The time from which the run stays at rest by the service's criteria
    (flowline.rest_from over its 0.5-tau trace), or None. A pile that stops
    inside the averaging window has a window state of decelerating."""
    tr = s["trace"]
    return rest_from(tr["start_time"], tr["kinetic_energy_per_particle"], tr["mean_velocity_x"],
                     s.get("rest_kinetic_energy", criteria.REST_KINETIC_ENERGY))


def point_row(s):
    """One run's numbers: kinetic energy statistics (intermittency) and the stress's fluctuation;
    its state is at_rest when it came to rest within the run, else its window's flow state."""
    ke = intermittency(s)
    stress = stress_fluctuation(s)
    rest = came_to_rest(s)
    tr = s["trace"]
    rule = series_verdict(tr["start_time"], tr["kinetic_energy_per_particle"], RULE_WINDOW,
                          rest=s.get("rest_kinetic_energy", criteria.REST_KINETIC_ENERGY))
    return {"point": s["point"], "rule": rule.verdict, "n": s["settings"]["pile_count"], "tilt": s["tilt_deg"], "seed": s["settings"]["seed"],
            "h": s["height"]["mean"], "state": "at_rest" if rest is not None else s["state"], "rest_from": rest,
            "summary": s,
            "fluctuation": ke["fluctuation"], "fluctuation_error": ke["fluctuation_error"],
            "stress": stress[0] if stress else None, "stress_error": stress[1] if stress else None}


def combined(rows, key):
    """(mean, error) of rows' `key` over the pours of one system, pooled as
    every pooled number is (chute.analysis.stats.combine: the larger of the
    propagated error, from `key`_error, and the pours' scatter); None when a
    pour lacks it."""
    if not rows or any(r[key] is None for r in rows):
        return None
    return combine([SimpleNamespace(mean=r[key], error=r[key + "_error"]) for r in rows])


def ratio(small, big):
    """small / big with its propagated error, or None."""
    if small is None or big is None or not (big[0] > 0 and small[0] > 0):
        return None
    r = small[0] / big[0]
    return r, r * float(np.hypot(small[1] / small[0], big[1] / big[0]))


def fmt(pair, digits=2):
    return "-" if pair is None else f"{pair[0]:.{digits}f} ± {pair[1]:.{digits}f}"


def tilt_rows(rows):
    """Per tilt: the small system's and the big one's fluctuations and their ratios."""
    out = []
    for tilt in sorted({r["tilt"] for r in rows}):
        small = [r for r in rows if r["tilt"] == tilt and r["n"] == SMALL]
        big = [r for r in rows if r["tilt"] == tilt and r["n"] == BIG]
        entry = {"tilt": tilt, "small": small, "big": big}
        for key in ("fluctuation", "stress"):
            entry[key] = (combined(small, key), combined(big, key))
            entry[key + "_ratio"] = ratio(*entry[key])
        out.append(entry)
    return out


def states_text(rows):
    return ", ".join(sorted({r["state"] for r in rows})) if rows else "-"


def states_and_rule_text(rows):
    """The rows' states, each with the one stop rule's verdict at its run's end in brackets, and,
    for a flowing run, the stationarity test's word on it."""
    def one(r):
        test = f"; stationarity test: {r['test']}" if r.get("test") else ""
        return f"{r['state']} ({r['rule']}{test})"
    return ", ".join(sorted({one(r) for r in rows})) if rows else "-"


def table(entries):
    lines = []
    for e in entries:
        h = [r["h"] for r in e["small"] + e["big"]]
        lines.append(f"| {e['tilt']:g} | {np.mean(h):.1f} | {len(e['small'])} | {states_and_rule_text(e['small'])} | "
                     f"{states_and_rule_text(e['big'])} | {fmt(e['fluctuation'][0])} | {fmt(e['fluctuation'][1])} | "
                     f"{fmt(e['fluctuation_ratio'], 1)} | {fmt(e['stress'][0], 3)} | {fmt(e['stress'][1], 3)} | "
                     f"{fmt(e['stress_ratio'], 1)} |")
    return "\n".join(lines)


def verdict(e):
    """What the tilt's numbers say, from the data: avalanche-like at both sizes,
    ordinary flow shrinking as 1 / sqrt(N), or neither."""
    small, big = e["fluctuation"]
    if small is None or big is None:
        return f"- {e['tilt']:g} deg: only one of the two systems has run."
    resting = {n: sum(r["state"] == "at_rest" for r in rs) for n, rs in ((SMALL, e["small"]), (BIG, e["big"]))}
    pours = {SMALL: len(e["small"]), BIG: len(e["big"])}
    if resting[SMALL] == pours[SMALL] and resting[BIG] == pours[BIG]:
        return (f"- {e['tilt']:g} deg: both systems come to rest within the run (every pour; at rest from "
                + ", ".join(f"{r['rest_from']:.0f}" for r in e["small"]) + f" tau at N = {SMALL}, "
                + ", ".join(f"{r['rest_from']:.0f}" for r in e["big"]) + f" tau at N = {BIG}), so their "
                "fluctuations are those of the last bursts before rest and of a static pile; neither flows.")
    if resting[SMALL] or resting[BIG]:
        counts = "; ".join(f"N = {n}: {resting[n]} of {pours[n]} pours come to rest "
                           f"({states_text(e['small'] if n == SMALL else e['big'])})" for n in (SMALL, BIG))
        moves = ("the size moves this tilt's verdict" if {resting[SMALL] / pours[SMALL], resting[BIG] / pours[BIG]}
                 == {0.0, 1.0} else "the verdict here hangs on the pour")
        return f"- {e['tilt']:g} deg: {counts}: {moves}; the fluctuations mix flow and rest."
    wild = criteria.AVALANCHE_FLUCTUATION
    r = e["fluctuation_ratio"]
    said = (f"- {e['tilt']:g} deg: the kinetic energy fluctuates by {small[0]:.2f} in the small system and "
            f"{big[0]:.2f} in the big one (ratio {r[0]:.1f} ± {r[1]:.1f}; {EXPECTED_RATIO:.0f} for fluctuations "
            "that shrink as 1 / sqrt(N)): ")
    if small[0] >= wild and big[0] >= wild:
        return said + (f"both at least {wild:g}, the flow state's avalanche criterion: avalanche-like at both sizes, "
                       "as the paper says of its big system.")
    if small[0] >= wild:
        return said + (f"avalanche-like in the small system only; the big one's fluctuations are below {wild:g}.")
    if big[0] >= wild:
        return said + "avalanche-like in the big system only."
    shrink = abs(r[0] - EXPECTED_RATIO) <= criteria.AGREEMENT_SIGMAS * r[1]
    unsteady = sorted({r["state"] for r in e["small"]} & UNSTEADY)
    if unsteady and all(r["state"] == "steady" for r in e["big"]):
        tests = [r.get("test") for r in e["big"]]
        failed = sorted({t for t in tests if t not in (None, "passes")})
        said += (f"the small system's pours are {states_text(e['small'])}, the big one steady by its flow state"
                 + (f" (the stationarity test: {'; '.join(failed)} over this run, so not shown steady)" if failed
                    else " and by the stationarity test" if tests and all(t == "passes" for t in tests) else "")
                 + ", " + (f"its fluctuations smaller by 1 / sqrt(N) within {criteria.AGREEMENT_SIGMAS:g} sigma"
                           if shrink else f"its fluctuations {r[0]:.1f} times smaller" if r[0] >= 1.0 else
                           f"its fluctuations {1.0 / r[0]:.1f} times larger")
                 + ": the small system's wandering does not survive in the big one, which flows without avalanches "
                   "at this tilt; the paper reports avalanche-like flow in its big system near theta_r, without its "
                   "tilt.")
    else:
        said += ("an ordinary flow at both sizes, its fluctuations shrinking as 1 / sqrt(N) within "
                 f"{criteria.AGREEMENT_SIGMAS:g} sigma." if shrink else
                 f"below the avalanche criterion at both sizes, but not shrinking as 1 / sqrt(N) "
                 f"({(r[0] - EXPECTED_RATIO) / r[1]:+.1f} sigma from {EXPECTED_RATIO:.0f}).")
    rs = e["stress_ratio"]
    if rs is not None and rs[1] > 0:
        said += (f" The bulk shear stress's fluctuations: ratio {rs[0]:.1f} ± {rs[1]:.1f} "
                 f"({(rs[0] - EXPECTED_RATIO) / rs[1]:+.1f} sigma from {EXPECTED_RATIO:.0f}).")
    return said


def figure(entries, path):
    plt = pyplot()
    fig, axes = plt.subplots(1, len(entries), figsize=(4.5 * len(entries), 3.6), squeeze=False)
    for ax, e in zip(axes[0], entries):
        for s, colour in ((e["small"][:1], "tab:blue"), (e["big"][:1], "tab:red")):
            for r in s:
                tr = r["summary"]["trace"]
                t = np.array(tr["start_time"], dtype=float)
                ke = np.array(tr["kinetic_energy_per_particle"], dtype=float)
                ax.plot(t, ke, color=colour, lw=0.7, label=f"N = {r['n']} (seed {r['seed']})")
        ax.set_yscale("log")
        ax.set_xlabel("t [tau]")
        ax.set_title(f"{e['tilt']:g} deg")
        ax.axhline(criteria.REST_KINETIC_ENERGY, color="k", lw=0.5, ls=":")
    axes[0][0].set_ylabel("kinetic energy per particle [m g d], 0.5-tau means")
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def table_row(entries, summaries):
    """The side-by-side table's row: each tilt's states and fluctuations at both sizes."""
    def shown(rows):
        return ("" if all(r.get("test") in (None, "passes") for r in rows)
                else " (not shown steady by the stationarity test)")
    cells = [f"{e['tilt']:g} deg: N = {BIG} {states_text(e['big'])}{shown(e['big'])}, KE fluctuation "
             f"{fmt(e['fluctuation'][1])} "
             f"(N = {SMALL}: {states_text(e['small'])}, {fmt(e['fluctuation'][0])})"
             for e in entries if e["big"] and e["small"]]
    return Row(f"avalanche-like flow near theta_r at N = {BIG} (80 x 40 d, h ~ 10 d)",
               "observed (no tilt or numbers given)", "; ".join(cells) or "not run yet", NAME, tuple(summaries))


def report(results, figures, tested=None):
    """(section, said, the side-by-side table's rows). `tested`: point -> the
    stationarity test's word on it (stationarity_report.test_labels)."""
    summaries = load_summaries(results / NAME)
    if not summaries:
        return {"template": "size_check_not_run", "values": {}}, "not run", []
    rows = [point_row(s) for s in summaries]
    for r in rows:  # the test's word on the runs that flow to the end
        r["test"] = (tested or {}).get(r["point"]) if r["state"] != "at_rest" else None
    entries = tilt_rows(rows)
    figure(entries, figures / "size_check.png")
    big = [r for r in rows if r["n"] == BIG]
    values = {"rows": table(entries), "verdicts": "\n".join(verdict(e) for e in entries),
              "small_pours": len({r["seed"] for r in rows if r["n"] == SMALL}),
              "big_pours": len({r["seed"] for r in big}), "expected": EXPECTED_RATIO, "rule_window": RULE_WINDOW,
              "big_pours_word": "pour" if len({r["seed"] for r in big}) == 1 else "pours",
              "wild": criteria.AVALANCHE_FLUCTUATION}
    return ({"template": "size_check", "values": values}, f"{len(rows)} points ({len(big)} big)",
            [table_row(entries, summaries)])
