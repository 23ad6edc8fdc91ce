"""docs/reproduction.md's section on the start and the end of flow on the long
base (the paper's section VI: Figs. 5, 6 and 16), from the committed
summaries in campaigns/results/longbase/ (summary kind `transient`; made by
campaigns/report.py).

Fronts are read from the profile frames (chute.analysis.fronts). At the start of
flow: the plug's bottom (the layer from the surface down moving within 5 %
of the surface velocity), below which the pile shears, and the peak of T_x
inside the pile, the heat front. A frame's T_x pools all its samples, so in
a pile that accelerates it holds the drift of the mean velocity across the
frame (dv^2 / 12, as large as the thermal part in the plug): the frames
near the change have it taken off (chute.analysis.fronts.drift_variance). At the end
of flow: the trapping front, the top of the layer from the base whose v_x
is below TRAPPED x the surface velocity at the change. Their resolution is the bin (0.5 d) and the
frame (0.25 tau near the change, 5 tau later). The stress ratio is
-sigma_xz / sigma_zz of the whole stress, averaged over the bulk bins
(chute.analysis.measures.BULK_RANGE) of each frame. The surface velocity is
chute.analysis.measures'.
"""
import numpy as np
from report_common import as_array, load_summaries, pyplot, save_figure

from chute.analysis.flowline import tan_theta_r
from chute.analysis.fronts import (breathing, drift_variance, front_speed, plug_bottom, rest_time, temperature_peak,
                          trapped_front)
from chute.analysis import criteria, measures
from chute.analysis.measures import bulk_bins
from chute.analysis.profiles import fit_bagnold

NAME = "longbase"
TRAPPED = criteria.TRAPPED
MOVING = criteria.MOVING
INITIATION_TIMES = (0.25, 0.5, 1.0, 2.0, 3.0, 4.0)  # [tau] after the tilt: the paper's Fig. 5 curves
CESSATION_FIRST, CESSATION_STEP = 100.0, 10.0       # [tau]: the paper's Fig. 6 curves


class Transient:
    """One transient summary's profiles as arrays: rows are frames or blocks."""

    def __init__(self, s):
        p = s["profiles"]
        self.summary = s
        self.point = s["point"]
        self.change = float(s["change_time"])
        self.tilt = float(s["tilt_after"])
        self.z = np.array(p["z"], dtype=float)
        self.start = np.array(p["start_time"], dtype=float) - self.change
        self.end = np.array(p["end_time"], dtype=float) - self.change
        self.frames = np.array(p["frames"])
        self.q = {k: as_array(p[k])
                  for k in ("volume_fraction", "velocity_x", "temperature", "temperature_x", "stress_ratio")}
        # T_x less the drift of the mean velocity within each frame
        # (chute.analysis.fronts.drift_variance), over the run of single frames near the
        # change; the 5-tau blocks change too slowly for it to matter.
        single = np.flatnonzero(self.frames == 1)
        self.q["thermal_x"] = self.q["temperature_x"].copy()
        if single.size >= 2:
            self.q["thermal_x"][single] -= drift_variance(self.q["velocity_x"][single])
        tr = s["traces"]
        self.t = np.array(tr["time"], dtype=float) - self.change
        self.ke = np.array(tr["kinetic_energy_per_particle"], dtype=float)
        self.v = np.array(tr["mean_velocity_x"], dtype=float)
        self.height = np.array(tr["height"], dtype=float)
        self.overlap = np.array(tr["max_overlap_ratio"], dtype=float)

    def h_at(self, t):
        return float(np.interp(t, self.t, self.height))

    def row_ending_at(self, t):
        """The frame or block whose end lies nearest t [tau after the change]."""
        return int(np.argmin(np.abs(self.end - t)))

    def surface_velocity(self, k):
        return measures.surface_velocity(self.z, self.q["volume_fraction"][k], self.q["velocity_x"][k],
                                         self.h_at(self.end[k]))

    def bulk_ratio(self, k):
        inside = bulk_bins(self.z, self.h_at(self.end[k]))
        return float(np.nanmean(self.q["stress_ratio"][k][inside]))

    def bulk_ratio_over(self, rows):
        """The bulk ratio's mean over frames or blocks `rows`, and the standard
        error of that mean from their scatter (NaN for one row)."""
        values = np.array([self.bulk_ratio(k) for k in rows])
        error = float(values.std(ddof=1) / np.sqrt(values.size)) if values.size > 1 else float("nan")
        return float(values.mean()), error

    def flowing_at(self, t):
        return bool(abs(np.interp(t, self.t, self.v)) > MOVING)

    def rest_time(self):
        """The time after the change at which the pile is first at rest, still over the window before it
        (chute.analysis.fronts.rest_time), or None."""
        after = self.t > 0
        return rest_time(self.t[after], self.v[after])


def fronts_of(run, k):
    """(the plug's bottom, the T_x peak) of frame k [d]."""
    h = run.h_at(run.end[k])
    return (plug_bottom(run.z, run.q["velocity_x"][k], h, run.surface_velocity(k)),
            temperature_peak(run.z, run.q["thermal_x"][k], h))


def initiation(run):
    """The numbers of Fig. 5: per curve time, the slip, the plug and the
    fronts; and the fronts' speeds over the frames from the tilt until the
    plug's bottom first reaches 0.8 h (the plug has melted: what stays
    within 5 % of the surface later is the top's flat end of the profile)."""
    rows = []
    for t in INITIATION_TIMES:
        k = run.row_ending_at(t)
        h = run.h_at(run.end[k])
        v = run.q["velocity_x"][k]
        base = np.flatnonzero((run.z >= 0) & (run.q["volume_fraction"][k] > 0.3))
        v_top = run.surface_velocity(k)
        bottom, peak = fronts_of(run, k)
        rows.append({"t": float(run.end[k]), "v_base": float(v[base[0]]), "v_top": v_top,
                     "slip": float(v[base[0]] / v_top) if v_top > 0 else None, "plug": h - bottom,
                     "bottom": bottom, "peak": peak, "ratio": run.bulk_ratio(k)})
    native = np.flatnonzero((run.frames == 1) & (run.end > 0))
    h = run.h_at(0.0)
    fronts = np.array([fronts_of(run, k) for k in native])
    melted = np.flatnonzero(fronts[:, 0] >= criteria.PLUG_MELTED * h)
    rising = slice(0, melted[0] + 1 if melted.size else len(native))
    times = run.end[native][rising]
    bin_width = float(run.z[1] - run.z[0])
    speeds = {"plug": front_speed(times, fronts[rising, 0], h, resolution=bin_width),
              "peak": front_speed(times, fronts[rising, 1], h, resolution=bin_width),
              "melted": float(times[-1]) if melted.size else None}
    return rows, speeds


def frame_mean_phi(run, k):
    inside = bulk_bins(run.z, run.h_at(run.end[k]))
    return float(np.nanmean(run.q["volume_fraction"][k][inside]))


def figure_profiles(run, rows_k, labels, title, path):
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.6), sharey=True)
    colours = plt.cm.plasma(np.linspace(0, 0.85, len(rows_k)))
    h = max(run.height)
    inside = (run.z >= 0) & (run.z <= h + 1)
    for k, label, c in zip(rows_k, labels, colours):
        axes[0].plot(run.q["velocity_x"][k][inside], run.z[inside], color=c, label=label)
        tx = run.q["thermal_x"][k][inside]
        axes[1].plot(np.where(tx > 0, tx, np.nan), run.z[inside], color=c, label=label)
    axes[0].set_xlabel("v_x [sqrt(g d)]")
    axes[0].set_ylabel("z [d]")
    axes[1].set_xlabel("T_x [g d] (single frames less their drift; gaps: none left)")
    axes[1].set_xscale("log")
    axes[0].legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    save_figure(fig, path)


def figure_traces(runs, path):
    """Each cessation's mean v_x and kinetic energy against time after the change."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    for run in runs:
        after = run.t >= 0
        label = f"{run.point} ({run.tilt:g} deg)"
        axes[0].plot(run.t[after], run.v[after], lw=0.9, label=label)
        axes[1].semilogy(run.t[after], np.maximum(run.ke[after], 1e-8), lw=0.9, label=label)
    axes[0].set_ylabel("mean v_x [sqrt(g d)]")
    axes[1].set_ylabel("kinetic energy per particle [m g d]")
    for ax in axes:
        ax.set_xlabel("time after the change [tau]")
        ax.legend(fontsize=7)
    fig.suptitle("Cessations from the same flowing state", fontsize=10)
    save_figure(fig, path)


def figure_stress(runs, tan_r, tan_m, h_r, h_m, path):
    """The bulk stress ratio against time for each transient, and Fig. 16: the
    ratio against tan(theta) at the end of each run and before the tilt."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    colours = plt.cm.plasma(np.linspace(0, 0.85, len(INITIATION_TIMES)))
    init = runs[0]
    for t, c in zip(INITIATION_TIMES, colours):
        k = init.row_ending_at(t)
        h = init.h_at(init.end[k])
        inside = (init.z >= 0.5) & (init.z <= h - 1.0)
        axes[2].plot(init.q["stress_ratio"][k][inside], init.z[inside], color=c, label=f"{init.end[k]:.2f} tau")
    axes[2].axvline(np.tan(np.radians(init.tilt)), ls=":", color="0.5", lw=0.8, label=f"tan {init.tilt:g} deg")
    axes[2].set_xlabel("-sigma_xz / sigma_zz")
    axes[2].set_ylabel("z [d]")
    axes[2].set_title("initiation: the ratio by height after the tilt", fontsize=8)
    axes[2].legend(fontsize=6)
    for run in runs:
        ratios = [run.bulk_ratio(k) for k in range(run.end.size)]
        axes[0].plot(run.end, ratios, ".-", ms=2, lw=0.8, label=f"{run.point} ({run.tilt:g} deg)")
        axes[0].axhline(np.tan(np.radians(run.tilt)), ls=":", lw=0.6, color="0.5")
    for value, name, style in ((tan_r, f"tan theta_r (h = {h_r:.0f} d, our flow line)", "--"),
                               (tan_m, f"tan theta_m (our thickest onset pile, h = {h_m:.0f} d)", "-.")):
        if value is not None:
            for ax in axes[:2]:
                ax.axhline(value, ls=style, color="k", lw=0.8, label=name)
    axes[0].set_xscale("symlog", linthresh=1.0)
    axes[0].set_xlabel("time after the change [tau]")
    axes[0].set_ylabel("bulk -sigma_xz / sigma_zz")
    axes[0].legend(fontsize=6)
    for tan, ratio, error, flowing, label in fig16_points(runs):
        axes[1].errorbar(tan, ratio, yerr=error, fmt="o", color="tab:red" if flowing else "tab:blue",
                         mfc=None if flowing else "none", capsize=2)
        axes[1].annotate(label, (tan, ratio), fontsize=6, xytext=(3, -8), textcoords="offset points")
    t = np.linspace(0, 0.5, 2)
    axes[1].plot(t, t, ":", color="0.5", lw=0.8, label="ratio = tan theta")
    axes[1].plot([], [], "o", color="tab:red", label="flowing")
    axes[1].plot([], [], "o", color="tab:blue", mfc="none", label="static")
    axes[1].set_xlabel("tan theta")
    axes[1].set_ylabel("bulk -sigma_xz / sigma_zz")
    axes[1].legend(fontsize=6)
    fig.suptitle("Stress ratio at the start and the end of flow (Fig. 16)", fontsize=10)
    save_figure(fig, path)


def fig16_points(runs):
    """(tan theta, bulk ratio, its error, flowing, label): each run's last four
    frames or blocks, and the initiation's frames before the tilt; the error
    is the standard error over those rows (their scatter in time)."""
    out = []
    for run in runs:
        if run.summary["tilt_before"] is not None:
            before = np.flatnonzero(run.end <= 0)
            if before.size:
                ratio, error = run.bulk_ratio_over(before)
                out.append((np.tan(np.radians(run.summary["tilt_before"])), ratio, error,
                            run.flowing_at(run.end[before[-1]]), f"before the tilt, {run.summary['tilt_before']:g} deg"))
        last = np.arange(max(0, run.end.size - 4), run.end.size)
        ratio, error = run.bulk_ratio_over(last)
        out.append((np.tan(np.radians(run.tilt)), ratio, error, run.flowing_at(run.end[-1]), f"{run.point}, end"))
    return out


def breathing_before(run):
    """The settled pile's breathing at 0 deg (past the run's first tau), and
    its kinetic energy's peak in the first and the last 3 tau of that."""
    before = (run.t < 0) & (run.t > run.t[0] + 1.0)
    b = breathing(run.t[before], run.height[before], run.ke[before])
    if b is None:
        return None
    t = run.t[before]
    first, last = before & (run.t < t[0] + 3.0), before & (run.t > t[-1] - 3.0)
    return b, float(run.ke[first].max()), float(run.ke[last].max()), float(np.abs(run.v[before]).max())


def at_rest_text(kinetic_mean):
    """Whether the settled pile is at rest by the service's criterion."""
    verdict = "is not" if kinetic_mean >= criteria.REST_KINETIC_ENERGY else "is"
    return (f"The settled pile {verdict} at rest by the service's criterion (kinetic energy below "
            f"{criteria.REST_KINETIC_ENERGY:g} m g d per particle)")


def initiation_values(run, rows, speeds):
    """The initiation subsection's values."""
    s = run.summary
    values = {"h_settled": run.h_at(-0.01), "tilt": run.tilt, "change": run.change,
              "samples_per_frame": s["samples_per_frame"], "breathing": ""}
    found = breathing_before(run)
    if found:
        b, ke_first, ke_last, v_max = found
        values["breathing"] = (
                  f"{at_rest_text(b.kinetic_mean)}: over {b.span:.0f} tau at 0 deg its kinetic energy is {b.kinetic_mean:.1e} on "
                  f"average and up to {b.kinetic_max:.1e}, its height swings by {b.swing:.2f} d with a period of "
                  f"{b.period:.1f} tau, and its mean v_x stays below {v_max:.1e} sqrt(g d): the whole pile "
                  "breathes vertically, a slow mode of the packing (the kinetic energy's peak is "
                  f"{ke_first:.1e} in the first 3 tau and {ke_last:.1e} in the last 3 tau before the tilt, "
                  f"{ke_last / ke_first - 1.0:+.0%} from the one to the other). The start of flow below begins "
                  "from this state.")
    values["initiation_rows"] = [
        [f"{r['t']:.2f}", f"{r['v_base']:.3f}", f"{r['v_top']:.3f}", f"{r['slip']:.2f}" if r["slip"] is not None else "-",
         f"{r['plug']:.1f}", f"{r['bottom']:.1f}", f"{r['peak']:.1f}", f"{r['ratio']:.4f}"] for r in rows]
    lines = []
    for key, name in (("plug", "The plug's bottom (the top of the sheared layer)"),
                      ("peak", "The T_x peak (the heat front)")):
        sp = speeds[key]
        if sp:
            lines.append(f"- {name} rises at {sp.speed:.1f} ± {sp.error:.1f} d / tau (a line through {sp.frames} "
                         f"frames of 0.25 tau from the tilt until the plug's bottom reaches {criteria.PLUG_MELTED:g} h"
                         + (f", at {speeds['melted']:.2f} tau" if speeds["melted"] is not None else "")
                         + "; the error is the regression's, at least a bin over the frames' span).")
        else:
            lines.append(f"- {name}: too few frames with it inside the pile to give a speed.")
    first, last = rows[0], rows[-1]
    lines.append(
        f"- Slip and plug: at {first['t']:.2f} tau the lowest bin in the pile moves at {first['slip']:.2f} of the "
        f"surface velocity and the top {first['plug']:.1f} d move within {100 * criteria.PLUG_WITHIN:g} % of the surface; at {last['t']:.2f} tau "
        f"the base moves at {last['slip']:.2f} of the surface and the plug is {last['plug']:.1f} d. "
        + ("There is no slip at this rough base: the pile shears from the base up instead of sliding on it, "
           "unlike the paper's \"slips at the bottom boundary\"." if first["slip"] is not None and first["slip"] < criteria.NO_SLIP
           else "The pile slips on the base at first, as the paper says."))
    k_end = run.end.size - 1
    h_end = run.h_at(run.end[k_end])
    try:
        b = fit_bagnold(run.z, run.q["velocity_x"][k_end], h_end, None, *criteria.BAGNOLD_RANGE)
        bag = f"alpha = {b.alpha:.2f} ± {b.alpha_error:.2f}"
    except (ValueError, RuntimeError):
        bag = "no Bagnold fit"
    before = np.flatnonzero(run.end <= 0)
    phi0 = frame_mean_phi(run, before[-1]) if before.size else float("nan")
    phi_end = frame_mean_phi(run, k_end)
    tail = run.t >= run.t[-1] - 20
    trend = np.polyfit(run.t[tail], run.ke[tail], 1)[0] * 20 / np.mean(run.ke[tail])
    lines.append(
        f"- Later: at {run.end[k_end]:.0f} tau after the tilt the last 5-tau block gives a Bagnold fit with {bag} "
        f"({criteria.BAGNOLD_RANGE[0]:g} h-{criteria.BAGNOLD_RANGE[1]:g} h, unweighted), bulk phi {phi_end:.4f} against {phi0:.4f} before the tilt "
        f"({dilation_text(phi_end, phi0)}), h = {h_end:.1f} d; the kinetic energy still changes by {100 * trend:+.0f} % over the "
        "last 20 tau, so the flow the cessations start from is "
        + ("not yet steady." if abs(trend) > criteria.NEAR_STEADY else "close to steady."))
    lines.append(f"- The largest overlap over the run: {100 * np.max(run.overlap):.1f} % of a diameter.")
    values["fronts"] = "\n".join(lines)
    return values


def cessation(run, v_ref):
    """Per block: the trapping front, the base and surface T_x; the rest time."""
    rows = []
    for k in range(run.end.size):
        if run.end[k] <= 0:
            continue
        h = run.h_at(run.end[k])
        tx = run.q["temperature_x"][k]
        top = measures.surface_layer(run.z, h)
        mid = (run.z >= 0.45 * h) & (run.z <= 0.55 * h)
        low = (run.z >= 0.5) & (run.z <= 2.5)
        rows.append({"t": float(run.end[k]), "front": trapped_front(run.z, run.q["velocity_x"][k], TRAPPED * v_ref),
                     "tx_base": float(np.nanmean(tx[low])), "tx_mid": float(np.nanmean(tx[mid])),
                     "tx_top": float(np.nanmean(tx[top])), "v_top": run.surface_velocity(k),
                     "ratio": run.bulk_ratio(k)})
    return rows


FRONT_TIMES = (50, 100, 200, 300, 400)   # [tau] after the change: the front's height tabulated
FRONT_LEVELS = (0.25, 0.5, 0.9)          # of the height: when the front first passes each
SWEEP = 0.25  # a front that climbs from h/4 to 0.9 h in less than this fraction of its time to h/4 swept the pile


def front_passes(times, fronts, height):
    """The first time the trapping front reaches each of FRONT_LEVELS x height (None: never in the run)."""
    out = []
    for level in FRONT_LEVELS:
        reached = np.flatnonzero(np.asarray(fronts) >= level * height)
        out.append(float(np.asarray(times)[reached[0]]) if reached.size else None)
    return out


def times_of(rows):
    return np.array([r["t"] for r in rows])


def rise_text(times, rows, height):
    """How the trapping front rose through the pile, from when it passed h/4 and 0.9 h: steadily, as the
    paper's Fig. 6 shows, or creeping along the base and then sweeping the rest at once."""
    quarter, _, top = front_passes(times, [r["front"] for r in rows], height)
    if quarter is None or top is None:
        return ", a trapping front rising from the base as the paper describes."
    if top - quarter < SWEEP * quarter:
        return (f"; but the front passes h/4 only at {quarter:.0f} tau and 0.9 h {top - quarter:.0f} tau later: the "
                f"trapped layer creeps along the base, then the whole pile slows below the threshold at once, where "
                f"the paper's Fig. 6 shows a front rising through the pile from 100 tau on.")
    return (f", a trapping front rising from the base as the paper describes: it passes h/4 at {quarter:.0f} tau and "
            f"0.9 h at {top:.0f} tau.")


def dilation_text(phi, phi_before):
    """How the flowing pile's bulk packing fraction stands against the one before the tilt."""
    if not (np.isfinite(phi) and np.isfinite(phi_before)):
        return "no packing fraction before the tilt to compare"
    change = phi - phi_before
    return (f"dilated by {-change:.4f}" if change < 0 else f"no dilation: denser by {change:.4f}" if change > 0 else
            "no dilation")


def against_theta_r_text(tilt, theta_r, error):
    """Where a cessation's tilt lies against theta_r +- its error: whether the flow line says it must stop."""
    if tilt < theta_r - error:
        return f"{tilt:g} deg is below it (the flow line says the pile stops)"
    if tilt > theta_r + error:
        return f"{tilt:g} deg is above it (the flow line says the pile need not stop)"
    return f"{tilt:g} deg is within its error of it (whether the pile must stop is not settled by our flow line)"


def cessation_values(runs_rows, source_v):
    """The cessation subsection's values."""
    lines = []
    for run, rows in runs_rows:
        rest = run.rest_time()
        times = np.array([r["t"] for r in rows])
        fronts = np.array([r["front"] for r in rows])
        sp = front_speed(times, fronts, run.h_at(0.0), resolution=float(run.z[1] - run.z[0]))

        def at(t):
            if not times.size or t > times[-1] + 2.5:
                return "-"
            return f"{fronts[int(np.argmin(np.abs(times - t)))]:.1f}"

        k100 = int(np.argmin(np.abs(times - 100.0))) if times.size else None
        salt = (rows[k100]["tx_top"] / rows[k100]["tx_mid"]
                if k100 is not None and rows[k100]["tx_mid"] > 0 and abs(times[k100] - 100) < 5 else None)
        after = run.t >= 0
        late = run.t >= run.t[-1] - 30.0
        (slope, _), cov = np.polyfit(run.t[late], np.log(np.maximum(np.abs(run.v[late]), 1e-12)), 1, cov=True)
        # The regression's error, propagated to 1 / slope (the trace's 0.1-tau samples are correlated:
        # a lower bound).
        efold = (f"{-1.0 / slope:.0f} ± {np.sqrt(cov[0, 0]) / slope ** 2:.1g}" if slope < 0
                 else ("grows" if slope > 0 else "-"))
        passes = front_passes(times, fronts, run.h_at(0.0))
        lines.append([run.point, f"{run.tilt:g}", f"{rest:.1f}" if rest is not None else f"not at rest by {run.t[-1]:.0f}",
                      f"{run.v[after][0]:.3f} -> {run.v[after][-1]:.3f}", efold,
                      f"{sp.speed:.3f} ± {sp.error:.3f}" if sp else "-",
                      " / ".join(at(t) for t in FRONT_TIMES),
                      " / ".join("-" if p is None else f"{p:.0f}" for p in passes),
                      f"{salt:.1f}" if salt is not None else "-", f"{100 * np.max(run.overlap):.1f} %"])
    run, rows = min(runs_rows, key=lambda rr: rr[0].tilt)
    after = run.t >= 0
    front = max((r["front"] for r in rows), default=0.0)
    h = run.h_at(0.0)
    said = (f"Against the paper, at {run.tilt:g} deg: the pile "
            + (f"comes to rest by {run.rest_time():.0f} tau after the change" if run.rest_time() is not None
               else f"does not come to rest within {run.t[-1]:.0f} tau")
            + f"; its mean v_x falls from {run.v[after][0]:.2f} to {run.v[after][-1]:.2f} sqrt(g d). The slow layer at "
            + (f"the base reaches at most {front:.1f} d of the {h:.0f} d pile" if front < h
               else f"the base reaches the top of the {h:.0f} d pile (its top filled bin, {front:.1f} d)"))
    said += (": no trapping front rises through it in the run, where the paper's Fig. 6 shows one rising from the base "
             "in its curves from 100 tau on." if front < criteria.FRONT_RISEN * h else rise_text(times_of(rows), rows, h))
    return {"source_velocity": source_v, "trapped": TRAPPED, "cessation_rows": lines, "against_paper": said}


def section(init, ceasing, tan_r, tan_m, theta_r_fit, h_r=None, h_m=None):
    """The section's template and its values."""
    if init is None:
        return {"template": "longbase_none", "values": {}}
    run, rows, speeds = init
    st = run.summary["settings"]
    values = {"base": st.get("base"), "length_x": st.get("length_x"), "length_y": st.get("length_y"),
              "pile_count": st.get("pile_count"), "accuracy": st.get("accuracy"), "time_step": st.get("time_step"),
              "seed": st.get("seed")}
    pours = {(s.summary["settings"].get("seed")) for s in [run] + [c for c, _ in ceasing]}
    values["pours"] = ("One pour, one seed: the fronts' errors below are the regressions', not a spread over pours."
                       if len(pours) == 1 else
                       f"{len(pours)} seeds, one pour each: the fronts' errors below are the regressions'.")
    costs = [(r.point, r.summary.get("wall_time")) for r in [run] + [c for c, _ in ceasing]]
    costs = [(name, w) for name, w in costs if w]
    values["costs"] = ("What it cost (2 cores of this project's machine, wall time from each run's first to its last "
                       "command, preparation not included): " + "; ".join(
                           f"{name} {w['seconds'] / 60:.1f} min for {w['tau']:.0f} tau ({w['seconds'] / w['tau']:.1f} s "
                           "per tau)" for name, w in costs) + ".") if costs else ""
    values.update(initiation_values(run, rows, speeds))
    if ceasing:
        values.update(cessation_values(ceasing, run.surface_velocity(run.end.size - 1)))
        values["theta_r"] = ""
        if theta_r_fit is not None:
            values["theta_r"] = (
                f"This project's flow line puts theta_r at h = {run.h_at(run.end[-1]):.0f} d at "
                f"{theta_r_fit[0]:.1f} ± {theta_r_fit[1]:.1f} deg (eq. 7 fit; the paper's is about 20 deg): "
                + "; ".join(against_theta_r_text(c.tilt, *theta_r_fit) for c, _ in ceasing) + ".")
    runs = [run] + [r for r, _ in ceasing]
    values["stress_rows"] = [[f"{label} ({'flowing' if flowing else 'static'})", f"{tan:.4f}",
                              f"{ratio:.4f} ± {error:.4f}", f"{ratio - tan:+.4f} ({(ratio - tan) / error:+.1f} sigma)"]
                             for tan, ratio, error, flowing, label in fig16_points(runs)]
    values["thresholds"] = values["crossings"] = ""
    if tan_r is not None and tan_m is not None:
        values["thresholds"] = (
            f"tan theta_r(h = {h_r:.0f} d) = {tan_r:.4f} (our flow line), tan theta_m = {tan_m:.4f} (our "
            f"thickest onset pile, h = {h_m:.0f} d: the long base's pile is "
            + ("thicker than any we ramped)." if h_r > h_m else "no thicker than the piles we ramped)."))
        values["crossings"] = "\n".join(crossing_lines(runs, tan_r, tan_m))
    return {"template": NAME if ceasing else "longbase_no_cessation", "values": values}


def first_time(times, values, above):
    """The first time whose value is above (or, above=False, below) zero, or None."""
    hit = np.flatnonzero(np.asarray(values) > 0 if above else np.asarray(values) < 0)
    return float(times[hit[0]]) if hit.size else None


def crossing_lines(runs, tan_r, tan_m):
    """When the bulk ratio passes tan theta_r and tan theta_m, against when the
    pile moves or stops: the paper's claim read on the clock."""
    out = []
    init = runs[0]
    after = np.flatnonzero(init.end > 0)
    ratios = np.array([init.bulk_ratio(k) for k in after])
    times = init.end[after]
    moving = first_time(times, [init.surface_velocity(k) - MOVING for k in after], True)
    t_r, t_m = first_time(times, ratios - tan_r, True), first_time(times, ratios - tan_m, True)
    def when(t):
        return f"{t:.2f} tau" if t is not None else "never in the run"
    said = (f"- Start: the surface moves faster than {MOVING:g} sqrt(g d) from {when(moving)} after the tilt, "
            f"while the bulk ratio passes tan theta_r at {when(t_r)} and tan theta_m at {when(t_m)}.")
    if moving is not None and (t_m is None or moving < t_m):
        tan_tilt = float(np.tan(np.radians(init.tilt)))
        over = first_time(times, ratios - tan_tilt, True)
        said += (" The pile moves before the ratio reaches tan theta_m: after a step tilt it starts to move as a "
                 "whole and the ratio follows, rising from the base as the shear reaches up (the right panel)"
                 + (" and staying below tan theta while the pile speeds up (tan theta - a / (g cos theta), as in the "
                    "profile section)" if over is None else f", and exceeds tan theta at {over:.2f} tau")
                 + (". Here a ratio above tan theta_m is not what starts the flow; the tilt above theta_m is."
                    if tan_tilt > tan_m else "."))
    else:
        said += " The ratio exceeds tan theta_m before the pile moves, as the paper says."
    out.append(said)
    for run in runs[1:]:
        after = np.flatnonzero(run.end > 0)
        ratios = np.array([run.bulk_ratio(k) for k in after])
        below = first_time(run.end[after], ratios - tan_r, False)
        rest = run.rest_time()
        out.append(f"- {run.point} ({run.tilt:g} deg, tan theta = {np.tan(np.radians(run.tilt)):.4f}): the bulk ratio "
                   f"is {ratios[0]:.4f} in the first frame and {ratios[-1]:.4f} in the last; "
                   + (f"it falls below tan theta_r at {below:.1f} tau" if below is not None
                      else "it does not fall below tan theta_r in the run")
                   + ", and the pile "
                   + (f"is at rest by {rest:.1f} tau." if rest is not None else "is not at rest by the run's end."))
    return out


def report(results, figures, fit, onset_theta_m):
    """onset_theta_m: (theta_m [deg], its pile's static height [d]) of the thickest onset pile, or None."""
    points = {s["point"]: s for s in load_summaries(results / "longbase")}
    init_s = points.get("initiation-24")
    if init_s is None:
        return section(None, [], None, None, None), "no summaries", {}
    run = Transient(init_s)
    rows, speeds = initiation(run)
    ks = [run.row_ending_at(t) for t in INITIATION_TIMES]
    figure_profiles(run, ks, [f"{run.end[k]:.2f} tau" for k in ks],
                    f"Initiation: 0 -> {run.tilt:g} deg, h ~ {run.h_at(0):.0f} d (Fig. 5)", figures / "initiation.png")
    v_ref = run.surface_velocity(run.end.size - 1)
    ceasing = []
    for name in sorted(p for p in points if p.startswith("cessation-")):
        c = Transient(points[name])
        ceasing.append((c, cessation(c, v_ref)))
    if ceasing:
        c18 = min(ceasing, key=lambda cr: cr[0].tilt)[0]
        wanted = np.arange(CESSATION_FIRST, c18.end[-1] + 1e-9, CESSATION_STEP)
        if not wanted.size:
            wanted = np.arange(CESSATION_STEP, c18.end[-1] + 1e-9, CESSATION_STEP)
        ks = sorted({c18.row_ending_at(t) for t in wanted})
        figure_profiles(c18, ks, [f"{c18.end[k]:.0f} tau" for k in ks],
                        f"Cessation: 24 -> {c18.tilt:g} deg (Fig. 6), 5-tau blocks", figures / "cessation.png")
        figure_traces([c for c, _ in ceasing], figures / "cessation_traces.png")
    tan_r = theta_r_fit = None
    h = run.h_at(run.end[-1])
    if fit is not None:
        tan_r = float(tan_theta_r(h, fit.theta_1, fit.theta_2, fit.length))
        theta = np.degrees(np.arctan(tan_r))
        draws = np.random.default_rng(2).multivariate_normal([fit.theta_1, fit.theta_2, fit.length], fit.covariance,
                                                             size=2000)
        spread = np.degrees(np.arctan([tan_theta_r(h, *d) for d in draws if d[2] > 0]))
        theta_r_fit = (float(theta), float(np.std(spread)))
    tan_m = float(np.tan(np.radians(onset_theta_m[0]))) if onset_theta_m is not None else None
    h_m = onset_theta_m[1] if onset_theta_m is not None else None
    figure_stress([run] + [c for c, _ in ceasing], tan_r, tan_m, h, h_m or 0.0, figures / "stress_ratio.png")
    said = f"initiation and {len(ceasing)} cessations"
    return section((run, rows, speeds), ceasing, tan_r, tan_m, theta_r_fit, h, h_m), said, {}
