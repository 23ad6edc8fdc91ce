"""docs/reproduction.md's section on Fig. 16 swept slowly: the bulk stress
ratio -sigma_xz / sigma_zz of piles tilted slowly up from rest until they
flow and back down until they stop (campaigns/results/stress_sweep/, summary
kind `sweep`), against tan theta. Where a pile is static or flows steadily,
the momentum balance of a uniform layer makes the ratio tan theta; the
numbers say how far each branch departs from it, and at which tilts the
flow started on the way up and stopped on the way down. Made by
campaigns/report.py."""
import numpy as np
from report_common import as_array, load_summaries, pyplot

from chute.analysis import criteria
from chute.analysis.flowline import onset_tilt, rest_from, theta_r

NAME = "stress_sweep"


class Sweep:
    """One sweep's series: the 0.5-tau trace and the frames' bulk stress, split at the top of the sweep."""

    def __init__(self, s):
        self.s = s
        tr, bs = s["trace"], s["bulk_stress"]
        self.t = np.array(tr["start_time"], dtype=float)
        self.tilt = np.array(tr["tilt_deg"], dtype=float)
        self.ke = np.array(tr["kinetic_energy_per_particle"], dtype=float)
        self.v = np.array(tr["mean_velocity_x"], dtype=float)
        self.end = np.array(bs["end_time"], dtype=float)
        self.frame_length = float(np.median(np.diff(self.end)))
        self.frame_tilt = 0.5 * (np.array(bs["min_tilt_deg"], dtype=float) + np.array(bs["max_tilt_deg"], dtype=float))
        shear, normal = as_array(bs["shear"]), as_array(bs["normal"])
        self.ratio = np.where(normal > 0, shear / np.where(normal > 0, normal, 1.0), np.nan)
        # The sweep: what follows the pile's last rest at 0 deg (before it, the
        # pile was made), from its ramp's start (the last sample at its lowest
        # tilt before its top) up to the top and down again.
        rested = self.tilt <= 1e-9
        made = self.t > (self.t[rested][-1] if rested.any() else -np.inf)
        peak = int(np.flatnonzero(made)[np.argmax(self.tilt[made])])
        self.top, self.top_time = float(self.tilt[peak]), float(self.t[peak])
        rising = made & (self.t <= self.top_time)
        self.low = float(self.tilt[rising].min())
        self.start_time = float(self.t[rising & (self.tilt <= self.low + 1e-9)][-1])
        sample = float(np.median(np.diff(self.t)))
        up = (self.t >= self.start_time) & (self.t <= self.top_time)
        down = self.t > self.top_time
        self.onset = onset_tilt(self.tilt[up], self.ke[up], criteria.ONSET_LEVEL,
                                max(1, int(round(criteria.ONSET_SUSTAINED / sample))))
        rest = s["rest_kinetic_energy"]
        stopped_at = rest_from(self.t[down], self.ke[down], self.v[down], rest) if down.any() else None
        self.stop = float(np.interp(stopped_at, self.t, self.tilt)) if stopped_at is not None else None

    def branch(self, up, moving=None):
        """The frames of one branch (up or down), static (moving False) or flowing (True) or all (None)."""
        # Whole frames of the branch: a frame ends a frame's length after its start.
        inside = (self.end > self.start_time + self.frame_length) & np.isfinite(self.ratio)
        inside &= (self.end <= self.top_time) if up else (self.end > self.top_time + self.frame_length)
        if moving is None:
            return inside
        if up:
            flowing = self.frame_tilt >= self.onset if self.onset is not None else np.zeros(self.end.size, bool)
        else:
            flowing = self.frame_tilt > self.stop if self.stop is not None else np.ones(self.end.size, bool)
        return inside & (flowing if moving else ~flowing)


def departure(sweep, frames):
    """(mean of ratio - tan theta, its standard deviation, frames) over `frames`, or None."""
    if frames.sum() < 2:
        return None
    d = sweep.ratio[frames] - np.tan(np.radians(sweep.frame_tilt[frames]))
    return float(d.mean()), float(d.std(ddof=1)), int(frames.sum())


def fmt(d):
    return "-" if d is None else f"{d[0]:+.4f} (sd {d[1]:.4f}, {d[2]} frames)"


def rows(sweeps):
    out = []
    for w in sweeps:
        n = w.s["settings"]["pile_count"]
        out.append(f"| {n} | {w.s['height']:.1f} | "
                   + (f"{w.onset:.2f}" if w.onset is not None else f"none up to {w.top:g}") + " | "
                   + (f"{w.stop:.2f}" if w.stop is not None else f"still flowing at {w.low:g}") + " | "
                   + " | ".join(fmt(departure(w, w.branch(up, moving)))
                                for up, moving in ((True, False), (True, True), (False, True), (False, False)))
                   + " |")
    return "\n".join(out)


def findings(sweeps, fit=None, ramped=None):
    """What each sweep shows; with `fit` (the flow line, eq. 7), its stop set
    beside theta_r at its height; with `ramped` ({(N, seed): onset summary}),
    its start beside the same pour's theta_m at another ramp rate."""
    out = []
    for w in sweeps:
        n = w.s["settings"]["pile_count"]
        if w.onset is None:
            out.append(f"- N = {n}: the pile did not start to flow on the way up to {w.top:g} deg.")
            continue
        same = (ramped or {}).get((n, w.s["settings"].get("seed")))
        theta_m = same["theta_m"].get(f"{criteria.ONSET_LEVEL:g}") if same else None
        said = (f"- N = {n} (h = {w.s['height']:.1f} d): flow starts at {w.onset:.2f} deg on the way up"
                + (f" (the same pour ramped at {same['ramp']['rate_deg_per_tau']:g} deg per tau, onset_flowed.toml: "
                   f"{theta_m:.2f} deg)" if theta_m is not None else "") + " and "
                + (f"stops at {w.stop:.2f} deg on the way down" if w.stop is not None
                   else f"still flows at {w.low:g} deg at the end of the way down")
                + ((f", {w.onset - w.stop:.2f} deg lower: the ramp's hysteresis, theta_m over theta_r together with "
                    "the lag of a pile that starts and stops on a moving tilt" if w.onset > w.stop else
                    f", {w.stop - w.onset:.2f} deg higher: no hysteresis on this ramp") if w.stop is not None
                   else ""))
        if fit is not None and w.stop is not None:
            r = float(theta_r(w.s["height"], fit.theta_1, fit.theta_2, fit.length))
            said += f" (our flow line's theta_r at h = {w.s['height']:.1f} d: {r:.2f} deg, {w.stop - r:+.2f} deg)"
        said += "."
        parts = []
        for label, up, moving in (("static on the way up", True, False), ("flowing on the way up", True, True),
                                  ("flowing on the way down", False, True), ("static after the stop", False, False)):
            d = departure(w, w.branch(up, moving))
            if d is not None:
                within = abs(d[0]) <= criteria.AGREEMENT_SIGMAS * d[1] / np.sqrt(d[2])
                parts.append(f"{label} {d[0]:+.4f}" + (" (tan theta within the frames' scatter)" if within else ""))
        out.append(said + " The ratio minus tan theta: " + "; ".join(parts) + ".")
    return "\n".join(out)


def figure(sweeps, path):
    plt = pyplot()
    fig, axes = plt.subplots(2, len(sweeps), figsize=(5.0 * len(sweeps), 7.0), squeeze=False)
    for k, w in enumerate(sweeps):
        ax, bx = axes[0][k], axes[1][k]
        for up, marker, colour, label in ((True, "o", "tab:blue", "tilted up"), (False, "s", "tab:red", "tilted down")):
            f = w.branch(up)
            ax.plot(np.tan(np.radians(w.frame_tilt[f])), w.ratio[f], marker, ms=2.5, color=colour, label=label)
            t = (w.t >= w.start_time) & ((w.t <= w.top_time) if up else (w.t > w.top_time))
            bx.semilogy(w.tilt[t], np.maximum(w.ke[t], 1e-9), color=colour, lw=0.8, label=label)
        span = np.tan(np.radians([w.low, w.top]))
        ax.plot(span, span, "k-", lw=0.5, label="tan theta")
        for tilt, style in ((w.onset, "--"), (w.stop, ":")):
            if tilt is not None:
                ax.axvline(np.tan(np.radians(tilt)), color="grey", lw=0.6, ls=style)
                bx.axvline(tilt, color="grey", lw=0.6, ls=style)
        ax.set_xlabel("tan theta")
        ax.set_ylabel("bulk -sigma_xz / sigma_zz")
        ax.set_title(f"N = {w.s['settings']['pile_count']} (h = {w.s['height']:.1f} d)", fontsize=9)
        ax.legend(fontsize=7)
        bx.axhline(w.s["rest_kinetic_energy"], color="k", lw=0.5, ls=":")
        bx.set_xlabel("tilt [deg]")
        bx.set_ylabel("kinetic energy per particle [m g d]")
    fig.suptitle("The stress ratio swept slowly up and down (Fig. 16)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def report(results, figures, fit=None):
    """`fit`: the flow line (eq. 7), for theta_r at each pile's height."""
    summaries = load_summaries(results / NAME)
    if not summaries:
        return {"template": "stress_sweep_not_run", "values": {}}, "not run"
    sweeps = sorted((Sweep(s) for s in summaries), key=lambda w: w.s["settings"]["pile_count"])
    figure(sweeps, figures / "stress_sweep.png")
    first = sweeps[0]
    ramped = {(s["settings"]["pile_count"], s["settings"].get("seed")): s
              for s in load_summaries(results / "onset_flowed")}
    values = {"rows": rows(sweeps), "findings": findings(sweeps, fit, ramped), "low": first.low, "top": first.top,
              "onset_level": criteria.ONSET_LEVEL, "sustained": criteria.ONSET_SUSTAINED,
              "rest": first.s["rest_kinetic_energy"], "still_window": criteria.STILL_WINDOW,
              "still_speed": criteria.STILL_SPEED}
    return {"template": NAME, "values": values}, f"{len(sweeps)} sweeps"
