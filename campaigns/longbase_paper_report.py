"""The long base's transients at both settings, for docs/reproduction.md's
section on the paper's setting where a verdict hinges: its first 10 tau
after the tilt from one state at rest (campaigns/results/longbase_paper/
tilt-fast and tilt-paper, forks of rest-fast), checked against
longbase_rest's initiation-24, and the settling of a column of its recipe
and height at each setting (column-fast and column-paper). Each is one
trajectory from one state: a difference holds the setting's effect and the
divergence of two chaotic trajectories, with no error bar between pours."""
import numpy as np

TIMES_AFTER_TILT = (0.5, 1.0, 2.0, 3.0, 5.0, 10.0)  # [tau]
TRACES = (("mean_velocity_x", "mean v_x [sqrt(g d)]"), ("kinetic_energy_per_particle", "KE [m g d]"),
          ("height", "height h [d]"), ("max_overlap_ratio", "largest overlap / d"))
SETTLED_WINDOW = 5.0  # [tau] the column's last tau whose kinetic energy is its settled level


def by_point(runs):
    return {s["point"]: s for s in runs}


def value_after(summary, quantity, after):
    """The trace's sample nearest `after` tau past the summary's change of tilt."""
    t = np.asarray(summary["traces"]["time"], dtype=float) - summary["change_time"]
    return float(np.asarray(summary["traces"][quantity], dtype=float)[np.argmin(np.abs(t - after))])


def repeats(fork, source, span=10.0):
    """Whether `fork`'s traces over its first `span` tau are `source`'s at the
    same times to every digit the summaries keep (None: the times do not meet)."""
    def window(s):
        t = np.asarray(s["traces"]["time"], dtype=float)
        keep = (t >= fork["change_time"] - 1e-9) & (t <= fork["change_time"] + span + 1e-9)
        return {round(x, 6): i for i, x in zip(np.flatnonzero(keep), t[keep])}
    a, b = window(fork), window(source)
    common = sorted(set(a) & set(b))
    if len(common) < 10:
        return None
    return all(fork["traces"][q][a[t]] == source["traces"][q][b[t]] for q, _ in TRACES for t in common)


def percent(a, b):
    return 100.0 * (a - b) / abs(b) if b else float("nan")


def tilt_text(runs, initiation=None):
    """The first 10 tau after the tilt at `fast` and at `paper`, side by side."""
    p = by_point(runs)
    fast, paper = p.get("tilt-fast"), p.get("tilt-paper")
    if fast is None or paper is None:
        return "Not run yet: `campaigns/run.sh longbase_paper`, then `/usr/bin/python3 campaigns/report.py`."
    out = ["| tau after the tilt | " + " | ".join(f"{name}: `fast` / `paper` (diff.)" for _, name in TRACES) + " |",
           "|---:|" + "---:|" * len(TRACES)]
    largest = {}
    for after in TIMES_AFTER_TILT:
        cells = []
        for q, name in TRACES:
            a, b = value_after(fast, q, after), value_after(paper, q, after)
            d = percent(a, b)
            largest[name] = max(largest.get(name, 0.0), abs(d))
            cells.append(f"{a:.4g} / {b:.4g} ({d:+.1f} %)")
        out.append(f"| {after:g} | " + " | ".join(cells) + " |")
    st = paper["settings"]
    out += ["", f"From rest-fast's state (10 tau at 0 deg after its preparation), tilted at once to "
            f"{fast['tilt_after']:g} deg: `fast` (dt = {fast['settings']['time_step']:g} tau) and `paper` "
            f"(dt = {st['time_step']:g} tau, skin {st['skin']:g} d). Largest difference over these times: "
            + ", ".join(f"{name.split(' [')[0]} {v:.1f} %" for name, v in largest.items()) + "."]
    if initiation is not None:
        same = repeats(fast, initiation)
        out.append({True: "tilt-fast's traces over its 10 tau are initiation-24's (longbase_rest.toml) to every "
                          "digit the summaries keep: the state the fork starts from is the one the long base's "
                          "initiation was tilted from.",
                    False: "tilt-fast's traces differ from initiation-24's over the same 10 tau: the fork did "
                           "not start from the state the long base's initiation was tilted from.",
                    None: "tilt-fast's and initiation-24's traces do not share their sample times."}[same])
    return "\n".join(out)


def settled(summary):
    """(mean, largest) kinetic energy per particle over the run's last SETTLED_WINDOW tau, and its height at the end."""
    t = np.asarray(summary["traces"]["time"], dtype=float)
    ke = np.asarray(summary["traces"]["kinetic_energy_per_particle"], dtype=float)
    last = t >= t[-1] - SETTLED_WINDOW
    return float(ke[last].mean()), float(ke[last].max()), float(summary["traces"]["height"][-1])


def settling_text(runs):
    """The settled kinetic energy and height of the long base and of the
    column, each prepared at both settings."""
    p = by_point(runs)
    rows = [(name, p[name]) for name in ("rest-fast", "rest-paper", "column-fast", "column-paper") if name in p]
    if not any(name.endswith("-paper") for name, _ in rows):
        return "Not run yet: `campaigns/run.sh longbase_paper`, then `/usr/bin/python3 campaigns/report.py`."
    out = ["| point | N | box [d] | setting | KE over the last 5 tau: mean | largest | rest level | height h [d] |",
           "|---|---:|---|---|---:|---:|---:|---:|"]
    for name, s in rows:
        mean, top, height = settled(s)
        st = s["settings"]
        out.append(f"| {name} | {st['pile_count']} | {st['length_x']:g} x {st['length_y']:g} | "
                   f"`{st.get('accuracy')}` | {mean:.3g} | {top:.3g} | {s['rest_kinetic_energy']:.3g} | {height:.2f} |")
    out.append("")
    for pile, label in (("rest", "The long base"), ("column", "The column")):
        pair = {name.split("-")[1]: settled(s) for name, s in rows if name.startswith(pile + "-")}
        if len(pair) != 2:
            continue
        fh, ph = pair["fast"][2], pair["paper"][2]
        rest = p[f"{pile}-paper"]["rest_kinetic_energy"]
        below = [setting for setting, (_, top, _) in pair.items() if top < rest]
        out.append(f"{label} settles to a height {percent(fh, ph):+.2f} % apart at the two settings "
                   f"({fh:.2f} and {ph:.2f} d); its kinetic energy over the last 5 tau stays below the rest level "
                   f"({rest:.3g} m g d) at " + (" and ".join(f"`{b}`" for b in below) if below else "neither setting")
                   + ".")
    return "\n".join(out).rstrip("\n")
