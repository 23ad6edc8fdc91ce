"""docs/reproduction.md's flow-line section and docs/reproduction/flowline.png,
from the committed summaries in campaigns/results/flowline/ alone (made by
campaigns/report.py).

Fits eq. (7) to the stop brackets (theta_r at each bracket's middle, its
width spread evenly as the error) against the height at rest, and sets the
result beside the paper's numbers.
"""
import numpy as np
from report_common import PAPER, load_summaries

from chute.flowline import Bracket, fit_flow_line, h_stop, theta_r

NAME = "flowline"


def flows_at(s, tilt):
    for seg in s["segments"]:
        if seg["tilt"] == tilt:
            return not seg["stopped"]
    return None


def figure(points, fit, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for s in points:
        h = s["height_at_rest"]
        for seg in s["segments"]:
            ax.plot(seg["tilt"], h, "s" if seg["stopped"] else "o", ms=5,
                    color="tab:blue" if seg["stopped"] else "tab:red", mfc="none" if seg["stopped"] else None)
    ax.plot([], [], "s", color="tab:blue", mfc="none", label="came to rest")
    ax.plot([], [], "o", color="tab:red", label="kept flowing")
    hh = np.linspace(0.5, 48, 200)
    if fit is not None:
        ax.plot(theta_r(hh, fit.theta_1, fit.theta_2, fit.length), hh, "-", color="k",
                label=f"eq. (7) fit: {fit.theta_1:.1f}, {fit.theta_2:.1f} deg, l = {fit.length:.1f} d")
    ax.plot(theta_r(hh, PAPER["theta_1"], PAPER["theta_2"], PAPER["length"]), hh, "--", color="gray",
            label="paper: 19.6, 28.5 deg, l = 8.5 d")
    ax.set_xlabel("tilt theta [deg]")
    ax.set_ylabel("height at rest h [d]")
    ax.set_ylim(0, 48)  # room for the legend above the thickest pile
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title("Flow line: piles lowered 1 deg per 150 tau (preset fast)", fontsize=9)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)


def section(points, fit, problems):
    lines = ["## The flow line (Fig. 3)", ""]
    s0 = points[0]["settings"] if points else {}
    lines.append(f"Settings: base {s0.get('base')} {s0.get('length_x')} x {s0.get('length_y')} d, "
                 f"preset `{s0.get('accuracy')}` (dt = {s0.get('time_step')} tau), seed {s0.get('seed')}; "
                 "each pile lowered 1 degree at a time, 150 tau at each tilt, from 30 deg (N <= 1500) or "
                 "26 deg. A tilt counts as stopped when the kinetic energy per particle stays below "
                 "1e-4 m g d for the last 10 tau or more of its 150. Command: `campaigns/run.sh flowline`, "
                 "then `/usr/bin/python3 campaigns/report.py`.")
    lines += ["", "| N | h at rest [d] | theta_r bracket [deg] | paper's eq. (7) at this h [deg] | "
              "ours - paper | flows at 24 deg |", "|---:|---:|---|---:|---|---|"]
    for s in points:
        b = s["bracket"]
        text = f"({b['stopped']:g}, {b['flowing']:g}]" if b else f"none: {s.get('bracket_problem', '?')}"
        h = s["height_at_rest"]
        flows = flows_at(s, 24.0)
        if h is None:
            lines.append(f"| {s['settings']['pile_count']} | - | {text} | - | - | - |")
            continue
        paper = float(theta_r(h, PAPER["theta_1"], PAPER["theta_2"], PAPER["length"]))
        diff = f"{b['middle'] - paper:+.1f} deg ({(b['middle'] - paper) / b['error']:+.0f} sigma)" if b else "-"
        lines.append(f"| {s['settings']['pile_count']} | {h:.2f} | {text} | {paper:.1f} | {diff} | "
                     f"{'-' if flows is None else ('yes' if flows else 'no')} |")
    lines.append("")
    if fit is None:
        lines.append("No fit yet: " + "; ".join(problems))
    else:
        e = fit.errors()
        hs, hs_err = float(fit.h_stop(24.0)), fit.h_stop_error(24.0)
        paper_hs = float(h_stop(24.0, PAPER["theta_1"], PAPER["theta_2"], PAPER["length"]))
        hs_text = (f"{hs:.2f} ± {hs_err:.2f}" if fit.theta_2 > 24.0 else
                   "0: the fitted theta_2 is below 24 deg, every pile measured flows at 24 deg")
        lines += ["| | paper | this project (95 % interval) |", "|---|---:|---|",
                  f"| theta_1 [deg] | 19.60 | {fit.theta_1:.2f} ± {e[0]:.2f} ({fit.interval[0][0]:.2f}, {fit.interval[0][1]:.2f}) |",
                  f"| theta_2 [deg] | 28.50 | {fit.theta_2:.2f} ± {e[1]:.2f} ({fit.interval[1][0]:.2f}, {fit.interval[1][1]:.2f}) |",
                  f"| l [d] | 8.5 | {fit.length:.2f} ± {e[2]:.2f} ({fit.interval[2][0]:.2f}, {fit.interval[2][1]:.2f}) |",
                  f"| h_stop(24 deg) [d] | {paper_hs:.2f} | {hs_text} |",
                  "", f"chi^2 per degree of freedom of the fit: {fit.chi2_per_dof:.2f} "
                  "(the intervals are widened by it when it exceeds 1). One seed per height: the "
                  "brackets' width (1 degree) is the only error in the fit, so the intervals do not "
                  "hold the pour-to-pour spread yet.", "",
                  "Ours disagrees with the paper: every pile stops at a lower tilt than the paper's "
                  "flow line gives at its height, by the amounts in the table (sigma: the bracket's "
                  "error), most for the thinnest piles, and the fitted theta_2 (the stop angle of the "
                  "thinnest piles) is 5 degrees below the paper's. This is the same disagreement as "
                  "the standard chute's speed (docs/physics.md, \"Open\"): this project's piles flow "
                  "more easily than the paper's on its slab base. theta_1 is not pinned down: the "
                  "thickest pile (h = 32 d) still stops lower than the next, so the plateau of eq. (7) "
                  "lies beyond the heights measured. The cause is not settled; the base-roughness "
                  "study of the issue is the next step. Caveats: piles above about 25 deg "
                  "(N <= 1500 start at 30 deg) lift off into a dilute, accelerating state (kinetic "
                  "energy up to 70 m g d per particle at h ~ 2 d), so their stops start from a "
                  "fluidised state; the preset `fast` was validated for steady dense flow, not for "
                  "those impacts."]
    lines += ["", "![flow line](reproduction/flowline.png)"]
    return "\n".join(lines)


def usable_points(points):
    return [s for s in points if s["bracket"] and s["height_at_rest"] is not None]


def flow_line_fit(points):
    """eq. (7) fitted to the usable points, or None (with the reasons) when there are fewer than 4."""
    usable = usable_points(points)
    problems = [f"{s['point']}: {s.get('bracket_problem', 'no height at rest')}" for s in points
                if s not in usable]
    if len(usable) < 4:
        return None, problems + [f"{len(usable)} usable points, the fit needs 4"]
    fit = fit_flow_line([s["height_at_rest"] for s in usable],
                        [Bracket(s["bracket"]["stopped"], s["bracket"]["flowing"]) for s in usable])
    return fit, problems


def report(results, figures):
    """(markdown, what it says in one line, the fit) from the flow-line summaries."""
    points = sorted(load_summaries(results / "flowline"), key=lambda s: s["settings"]["pile_count"])
    fit, problems = flow_line_fit(points)
    figure(points, fit, figures / "flowline.png")
    return section(points, fit, problems), f"{len(points)} points, {len(usable_points(points))} usable", fit
