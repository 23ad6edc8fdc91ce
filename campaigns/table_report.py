"""docs/reproduction.md's side-by-side table: the paper's numbers against
this project's, each with its error and the campaign that made it, taken
from the other sections' results (made by campaigns/report.py)."""
import math

import numpy as np
from bases_report import h_stop_bracket
from report_common import PAPER

NAME = "table"


def _fit_row(name, paper, fit, k, unit):
    if fit is None:
        return f"| {name} | {paper} | not fitted yet | flowline |"
    value, error = (fit.theta_1, fit.theta_2, fit.length)[k], fit.errors()[k]
    return f"| {name} | {paper} | {value:.2f} ± {error:.2f} {unit} | flowline (eq. 7 fit, 1 seed) |"


def theta_max_brackets(points):
    """Per N: (highest tilt with a steady flow, lowest that accelerated)."""
    out = {}
    for s in points:
        n = s["settings"]["pile_count"]
        steady, accel = out.get(n, (None, None))
        if s["state"] == "steady":
            steady = max(steady or -1.0, s["tilt_deg"])
        if s["state"] == "accelerating":
            accel = min(accel or 99.0, s["tilt_deg"])
        out[n] = (steady, accel)
    return out


def section(fit, froude, onset_points, base_groups):
    lines = ["## The paper against this project", "",
             "Every value of ours is made by the campaign named beside it (its section above gives the "
             "settings: base, preset, seed, lengths); errors are one standard error.", "",
             "| quantity | paper | this project | from |", "|---|---|---|---|",
             _fit_row("theta_1 [deg]", "19.6", fit, 0, "deg"),
             _fit_row("theta_2 [deg]", "28.5", fit, 1, "deg"),
             _fit_row("l [d]", "8.5", fit, 2, "d")]
    fits, spreads = froude.get("fits", {}), froude.get("spreads", {})
    for kind, name, paper in (("surface", "beta, surface velocity", "0.147"),
                              ("mean", "beta, depth-averaged velocity", "0.136 (Pouliquen's experiments)")):
        if kind in fits:
            f, (spread, _) = fits[kind], spreads[kind]
            lines.append(f"| {name} | {paper} | {f.beta:.3f} ± {max(f.error, spread):.3f} | froude (h_stop from "
                         "our flow line) |")
        else:
            lines.append(f"| {name} | {paper} | no flow rule yet | froude |")
    slab24 = base_groups.get("slab", {}).get(24.0, [])
    paper_hs = "6.3 (eq. 7 at 24 deg)"
    if slab24:
        low, high, ok = h_stop_bracket(slab24)
        hi = "inf" if math.isinf(high) else f"{high:.2f}"
        lines.append(f"| h_stop(24 deg) [d] | {paper_hs} | ({low:.2f}, {hi}] (bracket{'' if ok else ', not monotonic'})"
                     f" | bases (slab) |")
    elif fit is not None:
        lines.append(f"| h_stop(24 deg) [d] | {paper_hs} | {float(fit.h_stop(24.0)):.2f} (eq. 7 fit) | flowline |")
    phis = [s["bulk_volume_fraction"] for s in froude.get("points", []) if s["state"] == "steady"
            and s["bulk_volume_fraction"]]
    if phis:
        lo, hi = min(phis, key=lambda p: p["mean"]), max(phis, key=lambda p: p["mean"])
        lines.append(f"| bulk phi in steady flow | 0.55-0.60 | {lo['mean']:.3f} ± {lo['error']:.3f} to "
                     f"{hi['mean']:.3f} ± {hi['error']:.3f} ({len(phis)} flows) | froude |")
    n5000 = [s for s in onset_points if s["settings"]["pile_count"] == 5000]
    if n5000:
        lines.append(f"| static h, N = 5000 [d] | ~22 | {n5000[0]['static_height']:.2f} (one pour) | onset |")
    else:
        lines.append("| static h, N = 5000 [d] | ~22 | not measured yet | onset |")
    route_a = sorted({(s["settings"]["pile_count"], s["state"]) for s in slab24} |
                     {(s["settings"]["pile_count"], s["state"]) for s in froude.get("points", [])
                      if s["tilt_deg"] == 24.0})
    if route_a:
        flowing = [n for n, state in route_a if state != "at_rest"]
        resting = [n for n, state in route_a if state == "at_rest"]
        lines.append(f"| route A: N flowing at 24 deg | 1000-8000 (N = 1000, h ~ 4.5 d, flows) | flows: "
                     f"{', '.join(map(str, flowing)) or 'none'}; at rest: {', '.join(map(str, resting)) or 'none'} "
                     "| bases (slab), froude |")
    tm = theta_max_brackets(froude.get("points", []))
    if tm:
        cells = [f"N = {n}: ({a if a is not None else '-'}, {b if b is not None else '-'}]"
                 for n, (a, b) in sorted(tm.items())]
        lines.append("| theta_max(h): (highest steady, lowest accelerating tilt] [deg] | roughly constant for "
                     f"h >~ 10 d | {'; '.join(cells)} | froude |")
    thetas = [(s["static_height"], s["theta_m"].get("0.001")) for s in onset_points]
    if thetas:
        lines.append("| theta_m(h) [deg] | above theta_r, history-dependent | " +
                     "; ".join(f"h = {h:.1f}: {'never' if t is None else f'{t:.1f}'}" for h, t in thetas) +
                     " | onset |")
    return "\n".join(lines)


def report(fit, froude, onset_points, base_groups):
    return section(fit, froude, onset_points, base_groups), "table"
