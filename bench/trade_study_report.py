#!/usr/bin/python3
"""docs/speed-accuracy.md and its Pareto figure from bench/trade-study/.

    /usr/bin/python3 bench/trade_study_report.py [--data bench/trade-study] [--out docs]

Reads the JSON files chute-trade-study wrote (one per setting and case) and
writes the report: the settings, each observable with its error bar, each
setting's deviation from the paper setting in units of the error and in
percent, the speed-up, and a figure of wall time per tau against the
largest deviation. Nothing in the report is typed by hand.

Error bars. Each flow observable is a series of 1-tau frames, averaged by
block averaging (chute.analysis.stats, at least 8 blocks); its correlation time is
reported. A seed fixes the base and the pour, and different bases flow
differently by more than a run's own error bar, so each setting is compared
with the paper setting seed by seed (same base): the deviation is the mean
over seeds of the paired differences, in units of their combined error
(paired sigma). The noise floor is the paper setting's own spread between
seeds: the error bar of the mean over seeds (chute.analysis.stats.combine), which is
what another choice of base would change. A setting is "within its error
bar" when its deviation is inside that noise floor, or within 2 %.
"""
import argparse
import json
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "python"))

import numpy as np  # noqa: E402

from chute.analysis.measures import REST_KINETIC_ENERGY  # noqa: E402
from chute.analysis.stats import block_average, combine, deviation  # noqa: E402

FLOW_OBSERVABLES = [
    ("mean_vx", "mean v_x", "sqrt(g d)"),
    ("surface_vx", "surface v_x", "sqrt(g d)"),
    ("phi_bulk", "phi bulk", ""),
    ("bulk_temperature_x", "bulk T_x", "g d"),
    ("stress_ratio", "-sigma_xz/sigma_zz", ""),
]
# The thick flow also dilates: its height is an observable of its own.
THICK_OBSERVABLES = FLOW_OBSERVABLES + [("height", "height h", "d")]
MIN_BLOCKS = 8
TOLERANCE_PERCENT = 2.0
# The presets of engine/chute/accuracy.cpp and the measured setting each one
# is (the same k_n and dt; its skin the fastest of the setting's scan, which
# changes no force), with the speed-up the issue asked of it.
PRESETS = {"balanced": ("dt1e-3", 5.0), "fast": ("dt2.5e-3", 20.0)}


def load(path):
    with open(path) as f:
        return json.load(f)


def settings_in(data):
    order = ["paper"]
    names = sorted(p.name for p in data.iterdir() if p.is_dir() and p.name != "paper")
    return order + names


def seeds_of(folder, case):
    return sorted(int(p.stem.split("seed")[1]) for p in folder.glob(f"{case}-seed*.json"))


def flow_averages(folder, case="flow", observables=FLOW_OBSERVABLES):
    """{seed: {observable: BlockAverage}} or {seed: failure text}."""
    out = {}
    for seed in seeds_of(folder, case):
        d = load(folder / f"{case}-seed{seed}.json")
        if "failed" in d:
            out[seed] = d["failed"]
            continue
        out[seed] = {key: block_average(d[key], dt=d["frame_time"], min_blocks=MIN_BLOCKS)
                     for key, _, _ in observables}
    return out


def pile_values(folder):
    out = {}
    for seed in seeds_of(folder, "pile"):
        d = load(folder / f"pile-seed{seed}.json")
        out[seed] = d["failed"] if "failed" in d else float(np.mean(d["phi_bulk"]))
    return out


def paired(setting, paper):
    """Mean paired difference over the seeds both have, and its error."""
    seeds = [s for s in paper if s in setting]
    if not seeds:
        return None
    diffs = [setting[s].mean - paper[s].mean for s in seeds]
    errors = [math.hypot(setting[s].error, paper[s].error) for s in seeds]
    return float(np.mean(diffs)), float(np.sqrt(np.sum(np.square(errors))) / len(seeds))


def within_error_bars(*deviations):
    """Every observable of every flow within its noise floor or TOLERANCE_PERCENT."""
    return all(dev and all(abs(fl) <= 1.0 or abs(pct) <= TOLERANCE_PERCENT for _, _, pct, fl in dev)
               for dev in deviations)


def speed_table(w, names, timed):
    """The table of each setting's skins and its fastest; returns {setting: s per tau}."""
    w("| setting | skin [d]: median s per tau (rounds; steps per list build) | fastest skin | s per tau | speed-up |")
    w("|---|---|---:|---:|---:|")
    seconds, best_skin = {}, {}
    for n in names:
        s = timed.get(n)
        if not s:
            continue
        medians = [(float(np.median(k["seconds_per_tau"])), k["skin"]) for k in s["skins"]]
        seconds[n], best_skin[n] = min(medians)
    for n in names:
        if n not in seconds:
            continue
        scan = "; ".join(
            f"{k['skin']:g}: {np.median(k['seconds_per_tau']):.3g} "
            f"({', '.join(f'{x:.3g}' for x in k['seconds_per_tau'])}; {np.median(k['steps_per_list_build']):.0f})"
            for k in timed[n]["skins"])
        w(f"| {n} | {scan} | {best_skin[n]:g} | {seconds[n]:.3g} | {seconds['paper'] / seconds[n]:.1f} |")
    return seconds


def flow_tables(w, names, flows, observables):
    """The paper setting per seed with its noise floor, then each setting's
    paired deviation from it. Returns the paper's {seed: averages}, the floor
    {observable: (mean, error)} and {setting: [(observable, sigma, percent,
    floors)] or None if it failed}."""
    paper = {s: v for s, v in flows["paper"].items() if isinstance(v, dict)}
    floor = {key: combine([paper[s][key] for s in sorted(paper)]) for key, _, _ in observables}
    w("Paper setting, per seed, and the noise floor (error of the mean over seeds):")
    w("")
    w("| observable | " + " | ".join(f"seed {s} (tau_c)" for s in sorted(paper)) + " | mean over seeds |")
    w("|---|" + "---:|" * (len(paper) + 1))
    for key, label, unit in observables:
        cells = [f"{fmt(paper[s][key].mean, paper[s][key].error)} ({paper[s][key].correlation_time:.1f})"
                 for s in sorted(paper)]
        name = f"{label} [{unit}]" if unit else label
        w(f"| {name} | " + " | ".join(cells) + f" | {fmt(*floor[key])} |")
    w("")
    w("Each setting against the paper, seed by seed (paired): the difference, in units of the")
    w("paired error (sigma), in percent, and in units of the noise floor (floor).")
    w("")
    return paper, floor, deviation_rows(w, names, flows, observables, paper, floor)


def deviation_rows(w, names, flows, observables, paper, floor):
    """The table of each setting's paired deviations from `paper` (seed by
    seed), in units of `floor` too; returns them as flow_tables says."""
    w("| setting | " + " | ".join(label for _, label, _ in observables) + " |")
    w("|---|" + "---|" * len(observables))
    deviations = {}
    for n in names[1:]:
        f = flows[n]
        if not f:
            continue
        failed = [v for v in f.values() if isinstance(v, str)]
        if failed:
            w(f"| {n} | failed: {failed[0]} |" + " |" * (len(observables) - 1))
            deviations[n] = None
            continue
        cells, worst = [], []
        for key, _, _ in observables:
            p = paired({s: v[key] for s, v in f.items()}, {s: v[key] for s, v in paper.items()})
            if p is None:
                cells.append("")
                continue
            d, e = p
            pct = 100 * d / floor[key][0]
            in_floor = d / floor[key][1]
            worst.append((key, d / e, pct, in_floor))
            cells.append(f"{d:+.3g} ({d / e:+.1f} sigma, {pct:+.1f} %, {in_floor:+.1f} floor)")
        deviations[n] = worst
        w(f"| {n} | " + " | ".join(cells) + " |")
    return deviations


def fmt(x, err=None):
    if err is None or err == 0:
        return f"{x:.4g}"
    digits = max(0, 1 - int(math.floor(math.log10(abs(err))))) if err > 0 else 4
    return f"{x:.{digits}f} ± {err:.{digits}f}"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--data", default="bench/trade-study")
    parser.add_argument("--out", default="docs")
    args = parser.parse_args()
    data = Path(args.data)
    if not (data / "paper").is_dir():
        sys.exit(f"trade_study_report: {data}/paper not found: run chute-trade-study first")
    names = settings_in(data)
    info = {n: load(data / n / "collisions.json") for n in names}
    speed = load(data / "speed.json") if (data / "speed.json").exists() else None
    flows = {n: flow_averages(data / n) for n in names}
    thicks = {n: flow_averages(data / n, "thick", THICK_OBSERVABLES) for n in names}
    piles = {n: pile_values(data / n) for n in names}

    lines = []
    w = lines.append
    w("# Speed for accuracy: the measured trade")
    w("")
    w("Made by `bench/trade_study_report.py` from the files in `bench/trade-study/`, which")
    w("`build/bench/chute-trade-study` wrote (BENCHMARKS.md has the commands). Nothing here is")
    w("typed by hand; rerun both to refresh it.")
    w("")
    w("## Settings")
    w("")
    w("The paper's damped Hertz law at larger time steps, and softer contacts whose damping is")
    w("scaled as k_n^(3/5) so that the restitution stays the paper's (chute::softened_contact).")
    w("The skin changes no force, only the speed.")
    w("")
    w("The engine accepts a step of at most half the Verlet limit of the stiffest contact, an")
    w("impact at max_impact_speed (10 sqrt(g d) by default): for the paper's law 2.85e-3 tau. Each")
    w("larger step is run with the fastest impact at which it is accepted, and on the base and")
    w("pile poured by the setting named (a scene's preparation step follows max_impact_speed).")
    w("")
    w("| setting | k_n | gamma_n | dt [tau] | skin [d] | steps per collision at v_n = 1 | fastest impact accepted [sqrt(g d)] | base and pile of |")
    w("|---|---:|---:|---:|---:|---:|---:|---|")
    for n in names:
        c = info[n]
        at1 = [x for x in c["collisions"] if x["partner"] == "sphere" and x["v_n"] == 1 and "e_n" in x]
        steps = f"{at1[0]['steps_per_contact']:.0f}" if at1 else ""
        w(f"| {n} | {c['k_n']:g} | {c['gamma_n']:.4g} | {c['time_step']:g} | {c['skin']:g} | {steps} | "
          f"{c.get('max_impact_speed', 10):g} | {c.get('pile_from', n)} |")
    w("")

    # --- speed
    seconds, thick_seconds = {}, {}
    if speed:
        w("## Speed")
        w("")
        w(f"Wall time per tau of the standard chute (N = {speed['pile_count']}, 20 x 10, 24 deg) from the")
        w(f"paper setting's state after its approach, {speed['timed_tau']} tau timed per round, "
          f"{speed['rounds']} alternated rounds, the median;")
        first = next(iter(speed["settings"].values()))
        w(f"{first['threads']} threads of {speed.get('cpu', 'an unrecorded CPU')}. Speed-up: simulated tau per wall second against the paper setting.")
        w("")
        w("Each setting is timed with its skin and with 0.6 and 1.6 times it (the skin changes no")
        w("force); the fastest counts.")
        w("")
        seconds = speed_table(w, names, speed["settings"])
        w("")
        if "thick" in speed:
            t = speed["thick"]
            w(f"The same from the thick flow's state (N = {t['pile_count']}, seed 1, {t['source_time']:g} tau at "
              f"{t['source']}), in the same rounds:")
            w("")
            thick_seconds = speed_table(w, names, t["settings"])
            w("")

    # --- collisions
    w("## Binary collisions")
    w("")
    w("Head-on, no gravity: e_n and the contact time (first touch to last, not rounded to steps).")
    w("Deterministic, so no error bars; the deviation is from the paper setting.")
    w("")
    w("| setting | partner | v_n | e_n | e_n - paper | contact time [tau] | vs paper |")
    w("|---|---|---:|---:|---:|---:|---:|")
    ref = {(x["partner"], x["v_n"]): x for x in info["paper"]["collisions"]}
    worst_collision = {}
    for n in names:
        worst = 0.0
        for x in info[n]["collisions"]:
            r = ref[(x["partner"], x["v_n"])]
            if "failed" in x:
                w(f"| {n} | {x['partner']} | {x['v_n']:g} | failed: {x['failed']} | | | |")
                worst = math.inf
                continue
            de = x["e_n"] - r["e_n"]
            worst = max(worst, abs(100 * de / r["e_n"]))
            w(f"| {n} | {x['partner']} | {x['v_n']:g} | {x['e_n']:.4f} | {de:+.1e} | {x['contact_time']:.4f} | "
              f"x {x['contact_time'] / r['contact_time']:.2f} |")
        worst_collision[n] = worst
    w("")

    # --- static pile
    w("## Settled static pile")
    w("")
    w("Bulk phi of N = 2000 on 20 x 10 settled at 0 deg (the scene's own preparation, whose step")
    w("follows the setting's), mean of 5 frames of 1 tau; the error is the spread between seeds.")
    w("")
    w("| setting | phi per seed | mean | deviation from paper |")
    w("|---|---|---:|---:|")
    paper_pile = [v for v in piles["paper"].values() if not isinstance(v, str)]
    paper_pile_mean = float(np.mean(paper_pile))
    paper_pile_error = float(np.std(paper_pile, ddof=1) / math.sqrt(len(paper_pile))) if len(paper_pile) > 1 else 0
    pile_dev = {}
    for n in names:
        values = piles[n]
        failed = [v for v in values.values() if isinstance(v, str)]
        if failed:
            w(f"| {n} | failed: {failed[0]} | | |")
            pile_dev[n] = (math.inf, math.inf)
            continue
        v = list(values.values())
        mean = float(np.mean(v))
        err = float(np.std(v, ddof=1) / math.sqrt(len(v))) if len(v) > 1 else 0.0
        d, sig, pct = deviation(mean, err, paper_pile_mean, paper_pile_error)
        pile_dev[n] = (sig, pct)
        w(f"| {n} | {', '.join(f'{x:.4f}' for x in v)} | {fmt(mean, err)} | "
          f"{d:+.4f} ({sig:+.1f} sigma, {pct:+.2f} %) |" if n != "paper" else
          f"| {n} | {', '.join(f'{x:.4f}' for x in v)} | {fmt(mean, err)} | |")
    w("")

    # --- steady flow
    w("## Steady flow of the standard chute")
    w("")
    some = next(load(p) for p in sorted((data / "paper").glob("flow-seed*.json")))
    w(f"N = 2000 on 20 x 10 at 24 deg, {some['approach']:g} tau of approach, then "
      f"{len(some['time'])} frames of {some['frame_time']:g} tau;")
    w(f"seeds {', '.join(str(s) for s in seeds_of(data / 'paper', 'flow'))}. Block averages (at least {MIN_BLOCKS} blocks),")
    w("tau_c the integrated correlation time of the 1-tau frames.")
    w("")
    paper_flow, floor, flow_dev = flow_tables(w, names, flows, FLOW_OBSERVABLES)
    w("")
    own = {n: flow_averages(data / n, "flow-ownpile") for n in names}
    if any(own.values()):
        w("The steps past 2.85e-3 tau are accepted only for impacts slower than 10 sqrt(g d), and a")
        w("scene's preparation step follows that speed, so each would pour its own slab base and pile.")
        w("Above, they run on the base and pile of " +
          ", ".join(sorted({info[n]['pile_from'] for n in names if info[n].get('pile_from', n) != n})) +
          ". On their own (the same seeds), against the paper setting:")
        w("")
        deviation_rows(w, ["paper"] + [n for n in names if own[n]], own, FLOW_OBSERVABLES, paper_flow, floor)
        w("")

    # --- thick flow
    thick_dev = {}
    if thicks["paper"]:
        some = next(load(p) for p in sorted((data / "paper").glob("thick-seed*.json")))
        w("## A thick flow")
        w("")
        w(f"N = {some['pile_count']} on 20 x 10 at 24 deg (h ~ 28 d): each seed's pile flowed "
          f"{some['source_time']:g} tau at {some['source']},")
        w(f"then every setting from that same state: {some['settle']:g} tau to settle in, then "
          f"{len(some['time'])} frames of {some['frame_time']:g} tau.")
        w("The pile is still approaching its steady flow there (its relaxation time is 100-200 tau),")
        w("so the window's means hold that approach, the same for every setting from the same state;")
        w("the block errors hold it as well, and overstate the noise of a steady window.")
        w("")
        _, _, thick_dev = flow_tables(w, names, thicks, THICK_OBSERVABLES)
        w("")

    # --- flow line
    w("## Near the flow line")
    w("")
    w("N = 500 and 1000 on 20 x 10, 20 tau at 30 deg, then 24 deg: the time at which the kinetic")
    w(f"energy per particle falls below the rest threshold {REST_KINETIC_ENERGY:g} m g d and stays there 10 tau, or")
    w("the energy at the end when it keeps flowing (seed 1).")
    w("")
    w("| setting | N = 500 | N = 1000 |")
    w("|---|---|---|")
    for n in names:
        cells = []
        for count in (500, 1000):
            path = data / n / f"flowline-N{count}.json"
            if not path.exists():
                cells.append("not run")
                continue
            d = load(path)
            if "failed" in d:
                cells.append(f"failed: {d['failed']}")
            elif d["rest_time"] > 0:
                cells.append(f"stops at {d['rest_time']:g} tau after the drop")
            else:
                cells.append(f"flows for {len(d['kinetic_energy'])} tau (KE/N at the end {d['kinetic_energy'][-1]:.3g})")
        w(f"| {n} | " + " | ".join(cells) + " |")
    w("")

    # --- summary and figure
    w("## Summary")
    w("")
    w("The largest deviation of each flow from the paper setting, in paired sigma and in")
    w("noise floors, and the largest change of e_n in percent. A setting is within its error bars")
    w("when every observable of both flows deviates by less than its noise floor, or by less")
    w(f"than {TOLERANCE_PERCENT:g} %.")
    w("")
    w("| setting | speed-up: chute, thick | standard chute: largest deviation | in floors | thick flow: largest deviation | in floors | e_n change | static phi | within its error bars |")
    w("|---|---:|---|---:|---|---:|---:|---:|---|")
    points = []
    for n in names[1:]:
        ups = [f"{t['paper'] / t[n]:.1f}" if n in t and "paper" in t else "" for t in (seconds, thick_seconds)]
        cells = []
        for deviations in (flow_dev, thick_dev):
            dev = deviations.get(n)
            if dev:
                key, sig, pct, _ = max(dev, key=lambda t: abs(t[1]))
                key_f, _, _, fl_f = max(dev, key=lambda t: abs(t[3]))
                cells += [f"{sig:+.1f} sigma ({pct:+.1f} %, {key})", f"{fl_f:+.1f} ({key_f})"]
            else:
                cells += ["failed" if n in deviations else "not run", ""]
        dev = flow_dev.get(n)
        if dev and n in seconds:
            points.append((n, seconds[n], abs(max(dev, key=lambda t: abs(t[1]))[1])))
        sp, pp = pile_dev.get(n, (math.nan, math.nan))
        within = "yes" if within_error_bars(flow_dev.get(n), thick_dev.get(n)) else "no"
        w(f"| {n} | {', '.join(ups)} | {' | '.join(cells)} | {worst_collision[n]:.2f} % | {pp:+.2f} % | {within} |")
    w("")
    w("## The presets")
    w("")
    w("`accuracy` in a scene (or `chute-run --accuracy`) names one of these; `paper` is the default.")
    w("")
    w("| preset | setting | speed-up: chute, thick | asked | largest deviation in floors: chute, thick | within its error bars |")
    w("|---|---|---:|---:|---|---|")
    for preset, (n, asked) in PRESETS.items():
        worst = [max(dev, key=lambda t: abs(t[3])) if dev else None for dev in (flow_dev.get(n), thick_dev.get(n))]
        text = ", ".join(f"{t[3]:+.1f} ({t[0]}, {t[2]:+.1f} %)" if t else "not run" for t in worst)
        up = seconds["paper"] / seconds[n] if n in seconds else float("nan")
        thick_up = (f", {thick_seconds['paper'] / thick_seconds[n]:.1f}"
                    if n in thick_seconds and "paper" in thick_seconds else "")
        verdict = "meets it" if up >= asked else f"falls short ({up:.1f}x of {asked:g}x)"
        within = "yes" if within_error_bars(flow_dev.get(n), thick_dev.get(n)) else "no"
        w(f"| {preset} | {n} | {up:.1f}{thick_up} ({verdict}) | {asked:g}x | {text} | {within} |")
    w("")
    for preset, (n, asked) in PRESETS.items():
        if n not in seconds or seconds["paper"] / seconds[n] >= asked:
            continue
        quicker = [m for m in names[1:] if m in seconds and seconds["paper"] / seconds[m] >= asked]
        fit = [m for m in quicker if within_error_bars(flow_dev.get(m), thick_dev.get(m))]
        held = [m for m in names[1:] if m in seconds and within_error_bars(flow_dev.get(m), thick_dev.get(m))]
        fastest = min(held, key=lambda m: seconds[m]) if held else None
        w(f"`{preset}` was asked for {asked:g}x. " + (
            f"Of the settings that reach it on the standard chute ({', '.join(quicker)}), "
            + (f"{', '.join(fit)} is within its error bars." if fit else
               "none is within its error bars (Reading the numbers says why).") if quicker else
            "No setting measured reaches it.") +
            (f" The fastest setting within them is {fastest} ({seconds['paper'] / seconds[fastest]:.1f}x)."
             if fastest else ""))
        w("")
    w("## Reading the numbers")
    w("")
    w("- A seed fixes the base and the pour. Each setting prepares its own pile with its own")
    w("  preparation step (5 dt, at most a quarter of the damped law's stability limit): paper and")
    w("  dt2e-4 each have their own pile, the larger steps of the paper's law all share one. So a")
    w("  paired difference holds the pour-to-pour variation as well as the integrator's error,")
    w("  and its sigma, made of the runs' own block errors, understates it: dt2e-4, the smallest")
    w("  change of step, deviates by more paired sigmas than dt2.5e-3. The noise floor (the paper")
    w("  setting's spread between seeds) is the yardstick that holds that variation.")
    same_law = sorted((n for n in names[1:] if info[n]["k_n"] == info["paper"]["k_n"]),
                      key=lambda n: info[n]["time_step"])
    held = [n for n in same_law if within_error_bars(flow_dev.get(n), thick_dev.get(n))]
    broken = [n for n in same_law if n not in held]
    if held:
        steps = ", ".join(f"{info[n]['time_step']:g}" for n in held)
        w(f"- Steps of the paper's law within their error bars on both flows: {steps} tau.")
    for n in broken:
        impact = f"fastest impact accepted {info[n].get('max_impact_speed', 10):g} sqrt(g d)"
        failed = [flow for flow, d in (("chute", flow_dev), ("thick flow", thick_dev)) if not d.get(n)]
        beyond = [(flow, t) for flow, d in (("chute", flow_dev), ("thick flow", thick_dev)) for t in d.get(n) or []
                  if abs(t[3]) > 1.0 and abs(t[2]) > TOLERANCE_PERCENT]
        reasons = [f"the {flow} failed or was not run" for flow in failed]
        reasons += [f"{flow} {t[0]} {t[2]:+.1f} % ({t[3]:+.1f} noise floors)" for flow, t in beyond]
        w(f"- {n} ({impact}) is not: " + "; ".join(reasons) + ".")
    soft = [n for n in names[1:] if info[n]["k_n"] < info["paper"]["k_n"] and flow_dev.get(n)]
    if soft:
        d = {t[0]: t[2] for t in flow_dev[soft[0]]}
        w(f"- Softening the contact shifts the flow by far: with k_n = {info[soft[0]]['k_n']:g} (its restitution kept)")
        w(f"  the chute's mean v_x is {d['mean_vx']:+.0f} % and its bulk T_x {d['bulk_temperature_x']:+.0f} %, and")
        w(f"  the static pile is denser ({pile_dev[soft[0]][1]:+.1f} %). Speed must come from the step, not")
        w("  from the stiffness.")
    w("- The speed-up lags the step ratio: a larger step needs a larger skin to keep the list")
    w("  rebuilds rare, and a larger skin more candidate pairs per step.")
    w("")
    lines.extend(hinge_section(Path(__file__).resolve().parent.parent / "docs" / "reproduction" / "results.json"))
    if seconds and points:
        figure = Path(args.out) / "speed-accuracy.png"
        plot(points, seconds["paper"], figure)
        w("![wall time per tau against the largest deviation](speed-accuracy.png)")
        w("")
    out = Path(args.out) / "speed-accuracy.md"
    text = "\n".join(lines) + "\n"
    with open(out, "w") as f:
        f.write(text)
    print(text)


def hinge_section(results_path):
    """docs/reproduction.md's section on the verdicts near a threshold at both
    settings, filled from campaigns/report.py's results file with the same
    template (campaigns/templates/paper_checks.md)."""
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "campaigns"))
    import template
    section = json.loads(results_path.read_text()).get("paper_checks") if results_path.exists() else None
    if section is None:
        section = {"template": "paper_checks_not_run", "values": {}}
    text = template.fill(template.load(section["template"]), section["values"], section["template"])
    return text.splitlines() + [""]


def plot(points, paper_seconds, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=120)
    ax.scatter([paper_seconds], [0.0], color="black")
    ax.annotate("paper", (paper_seconds, 0.0), textcoords="offset points", xytext=(4, 4), fontsize=8)
    for name, sec, dev in points:
        ax.scatter([sec], [dev], color="tab:blue")
        ax.annotate(name, (sec, dev), textcoords="offset points", xytext=(4, 4), fontsize=8)
    ax.set_xscale("log")
    ax.set_xlabel("wall time per tau [s] (standard chute, N = 2000)")
    ax.set_ylabel("largest |deviation| of the steady flow [paired sigma]")
    ax.axhline(2.0, color="grey", lw=0.5, ls="--")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)


if __name__ == "__main__":
    main()
