"""docs/reproduction.md's onset section (theta_m, the static heights), from
the committed summaries in campaigns/results/onset/ (made by
campaigns/report.py)."""
from report_common import load_summaries

NAME = "onset"
LEVEL = "0.001"  # the kinetic-energy level [m g d] whose theta_m the figures use


def theta_m_of(s, level=LEVEL):
    return s["theta_m"].get(level)


def section(points):
    lines = ["## The onset of flow: theta_m (Fig. 3, open squares)", ""]
    if not points:
        return "\n".join(lines + ["Not run yet: `campaigns/run.sh onset`."])
    st, ramp = points[0]["settings"], points[0]["ramp"]
    lines.append(
        f"Settings: base {st.get('base')} {st.get('length_x')} x {st.get('length_y')} d, preset "
        f"`{st.get('accuracy')}` (dt = {st.get('time_step')} tau), seed {st.get('seed')}; each pile poured and "
        f"settled at 0 deg (this project's preparation, phi ~ 0.60), tilted to {ramp['start_tilt']:g} deg, then "
        f"ramped at {ramp['rate_deg_per_tau']:g} deg per tau to {ramp['target']:g} deg. theta_m: the tilt from "
        f"which the kinetic energy per particle stays above the level for {points[0]['sustained_tau']:g} tau, "
        "counted from the first moment the pile is at rest on the ramp. Command: `campaigns/run.sh onset`, then "
        "`/usr/bin/python3 campaigns/report.py`.")
    lines += ["", "| N | static h [d] | theta_m, KE > 1e-3 [deg] | theta_m, KE > 1e-2 [deg] | "
              "above the rest level (1e-4) from [deg] |", "|---:|---:|---:|---:|---:|"]
    fmt = lambda x: "never" if x is None else f"{x:.2f}"  # noqa: E731
    for s in points:
        lines.append(f"| {s['settings']['pile_count']} | {s['static_height']:.2f} | "
                     f"{fmt(s['theta_m'].get('0.001'))} | {fmt(s['theta_m'].get('0.01'))} | "
                     f"{fmt(s['first_motion_tilt'])} |")
    early = [s for s in points if s["first_motion_tilt"] is not None
             and s["first_motion_tilt"] - s["ramp"]["start_tilt"] < 0.5]
    if early:
        lines += ["", f"In {len(early)} of {len(points)} piles the kinetic energy rises above the rest level within "
                  "half a degree of the ramp's start: creep and rattles at the surface (the paper's \"a few "
                  "particles at the free surface rearrange\"), not flow; theta_m is where motion grows and lasts."]
    lines += ["", "One seed per height, so no pour-to-pour spread yet (the paper quotes 3-4 degrees from "
              "experiments on construction history). A ramp reads theta_m late by the rate times the time "
              f"the flow takes to grow past the level: {ramp['rate_deg_per_tau']:g} deg per tau of growth; the two "
              "levels' columns show how much that is."]
    return "\n".join(lines)


def report(results):
    points = sorted(load_summaries(results / "onset"), key=lambda s: s["settings"]["pile_count"])
    return section(points), f"{len(points)} points", points
