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
        f"which the kinetic energy per particle stays above the level for {points[0]['sustained_tau']:g} tau; "
        "first motion: above 1e-4 m g d for 3 samples (0.3 tau). Command: `campaigns/run.sh onset`, then "
        "`/usr/bin/python3 campaigns/report.py`.")
    lines += ["", "| N | static h [d] | first motion [deg] | theta_m, KE > 1e-3 [deg] | theta_m, KE > 1e-2 [deg] |",
              "|---:|---:|---:|---:|---:|"]
    fmt = lambda x: "never" if x is None else f"{x:.2f}"  # noqa: E731
    for s in points:
        lines.append(f"| {s['settings']['pile_count']} | {s['static_height']:.2f} | {fmt(s['first_motion_tilt'])} | "
                     f"{fmt(s['theta_m'].get('0.001'))} | {fmt(s['theta_m'].get('0.01'))} |")
    lines += ["", "One seed per height, so no pour-to-pour spread yet (the paper quotes 3-4 degrees from "
              "experiments on construction history). A ramp reads theta_m late by the rate times the time "
              "flow takes to build up past the level: at 0.05 deg per tau, 0.25 deg per 5 tau."]
    return "\n".join(lines)


def report(results):
    points = sorted(load_summaries(results / "onset"), key=lambda s: s["settings"]["pile_count"])
    return section(points), f"{len(points)} points", points
