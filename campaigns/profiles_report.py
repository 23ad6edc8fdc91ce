"""docs/reproduction.md's profile-family section (the paper's Figs. 7-14 and
eq. 8), from the time-averaged profiles in the committed summaries of
campaigns/results/froude/ (summary kind `profiles`; made by
campaigns/report.py).

Route A is the tilt of 24 deg over every N, route B N = 6000 over every
tilt. For each point: the Bagnold exponent fitted with alpha free over
0.05 h-0.9 h (chute.analysis.profiles.fit_bagnold, weighted by the bins' errors),
the straight line's R^2 over 0.1 h-0.9 h, phi's constancy and the stress
ratio against tan(theta) over the bulk (chute.analysis.criteria.BULK_RANGE), and the exponents of
T_x and sigma_xz against the strain rate over 0.1 h-0.9 h (eq. 8 and
Bagnold's rheology both say 2). The intermittency near theta_r is read
from the kinetic-energy traces in 0.5-tau means over the same window.
"""
from types import SimpleNamespace

import numpy as np
from report_common import Row, as_array, load_summaries, pours_by_point, pyplot, save_figure, steady_flow_runs

from scipy import stats

from chute.analysis import criteria
from chute.analysis.flowline import theta_r
from chute.analysis.profiles import bulk_bins, bulk_constancy, fit_bagnold, fit_power_law, linearity
from chute.analysis.stats import combine, pooled_spread

NAME = "profiles"
ROUTE_A_TILT = 24.0
ROUTE_B_N = 6000
THICK = criteria.THICK
BAGNOLD_RANGE = criteria.BAGNOLD_RANGE
BULK_RANGE = criteria.BULK_RANGE
BULK_TEXT = f"{BULK_RANGE[0]:g} h-{BULK_RANGE[1]:g} h"
RHEOLOGY_RANGE = criteria.RHEOLOGY_RANGE
QUIET = criteria.QUIET


def arrays(s):
    """The point's profile as numpy arrays: z, {quantity: mean}, {quantity: error}."""
    p = s["profile"]
    return (as_array(p["z"]), {q: as_array(v) for q, v in p["mean"].items()},
            {q: as_array(v) for q, v in p["error"].items()})


def analyse(s):
    """The numbers of the paper's claims for one point (None where a fit fails)."""
    z, m, e = arrays(s)
    h = s["height"]["mean"]
    out = {"point": s["point"], "n": s["settings"]["pile_count"], "tilt": s["tilt_deg"], "h": h,
           "state": s["state"], "z": z, "mean": m, "error": e, "window": s["profile"]["window"],
           "frame_length": s["profile"]["frame_length"]}
    try:
        out["bagnold"] = fit_bagnold(z, m["velocity_x"], h, e["velocity_x"], *BAGNOLD_RANGE)
    except (ValueError, RuntimeError):
        out["bagnold"] = None
    try:
        out["linearity"] = linearity(z, m["velocity_x"], h)
    except ValueError:
        out["linearity"] = None
    try:
        out["phi"] = bulk_constancy(z, m["volume_fraction"], e["volume_fraction"], h, *BULK_RANGE)
    except ValueError:
        out["phi"] = None
    bulk = bulk_bins(z, h, *BULK_RANGE) & np.isfinite(m["stress_ratio"]) & (e["stress_ratio"] > 0)
    if bulk.sum() >= 2:
        w = 1.0 / e["stress_ratio"][bulk] ** 2
        tan = np.tan(np.radians(s["tilt_deg"]))
        dev = m["stress_ratio"][bulk] - tan
        mean_dev = float(np.sum(w * dev) / np.sum(w))
        out["stress"] = {"mean_ratio": mean_dev + tan, "error": float(np.sqrt(1.0 / np.sum(w))), "tan": tan,
                         "chi2_per_dof": float(np.sum(w * dev ** 2)) / bulk.sum(), "bins": int(bulk.sum())}
    else:
        out["stress"] = None
    out["inertia"] = inertial_deficit(s)
    rheo = bulk_bins(z, h, *RHEOLOGY_RANGE)
    for key, quantity in (("tx_exponent", "temperature_x"), ("shear_exponent", "shear_stress")):
        try:
            out[key] = fit_power_law(m["strain_rate"][rheo], m[quantity][rheo], e[quantity][rheo])
        except (ValueError, np.linalg.LinAlgError):
            out[key] = None
    return out


def inertial_deficit(s):
    """What an accelerating flow takes off the stress ratio: with every layer
    speeding up at the mean acceleration a (the slope of the mean v_x over
    the window), -sigma_xz / sigma_zz = tan(theta) - a / (g cos(theta)).
    (deficit, its error from the regression; rough: a is not the same at
    every height)."""
    tr = s["trace"]
    t = np.array(tr["start_time"], dtype=float)
    v = np.array(tr["mean_velocity_x"], dtype=float)
    inside = t >= s["window"][0]
    fit = stats.linregress(t[inside], v[inside])
    c = np.cos(np.radians(s["tilt_deg"]))
    return -fit.slope / c, fit.stderr / c


def _statistics(ke):
    mean, std = float(ke.mean()), float(ke.std())
    skew = float(np.mean((ke - mean) ** 3) / std ** 3) if std > 0 else 0.0
    return np.array([mean, std / mean if mean > 0 else 0.0, skew, float(np.mean(ke < QUIET))])


def over_parts(x, statistic, pieces=4):
    """statistic(x) over a window's samples, with an error from its scatter
    over `pieces` equal parts of the window (the standard error of the
    parts' mean): (value, error), arrays where the statistic gives several."""
    parts = np.array([statistic(part) for part in np.array_split(x, pieces)])
    return statistic(x), parts.std(axis=0, ddof=1) / np.sqrt(pieces)


def intermittency(s, pieces=4):
    """The kinetic energy's statistics over the summary's window: mean,
    relative fluctuation, skewness and the fraction of 0.5-tau means in a
    lull; each with an error from their scatter over `pieces` equal parts of
    the window (standard error of the parts' mean)."""
    tr = s["trace"]
    t = np.array(tr["start_time"], dtype=float)
    ke = np.array(tr["kinetic_energy_per_particle"], dtype=float)
    whole, errors = over_parts(ke[t >= s["window"][0]], _statistics, pieces)
    names = ("mean", "fluctuation", "skewness", "lulls")
    return {**dict(zip(names, whole)), **{f"{n}_error": float(e) for n, e in zip(names, errors)}}


def routes(points):
    a = sorted([p for p in points if abs(p["tilt_deg"] - ROUTE_A_TILT) < 1e-6 and p.get("profile")],
               key=lambda p: p["settings"]["pile_count"])
    b = sorted([p for p in points if p["settings"]["pile_count"] == ROUTE_B_N and p.get("profile")],
               key=lambda p: -p["tilt_deg"])
    return a, b


def label_of(r, route):
    return f"N = {r['n']} (h = {r['h']:.0f})" if route == "A" else f"{r['tilt']:g} deg"


def family_figure(results, route, path):
    plt = pyplot()
    fig, axes = plt.subplots(2, 4, figsize=(14, 7))
    colours = plt.cm.viridis(np.linspace(0, 0.9, len(results)))
    for r, c in zip(results, colours):
        z, m, h = r["z"], r["mean"], r["h"]
        inside = (z >= 0) & (z <= h)
        label = label_of(r, route)
        axes[0, 0].plot(m["volume_fraction"][inside], z[inside], color=c, label=label)
        for ax, q in ((axes[0, 1], "velocity_x"), (axes[0, 2], "strain_rate"), (axes[1, 0], "temperature_x"),
                      (axes[0, 3], "temperature")):
            peak = np.nanmax(np.abs(m[q][inside])) if inside.any() else 1.0
            ax.plot(m[q][inside] / (peak if peak > 0 else 1.0), z[inside] / h, color=c, label=label)
        bulk = bulk_bins(z, h, 0.05, 0.95)
        axes[1, 1].errorbar(m["stress_ratio"][bulk], z[bulk] / h, xerr=r["error"]["stress_ratio"][bulk], color=c,
                            fmt="-", lw=1, elinewidth=0.5)
        axes[1, 1].axvline(np.tan(np.radians(r["tilt"])), color=c, ls=":", lw=0.8)
        rheo = bulk_bins(z, h, *RHEOLOGY_RANGE)
        axes[1, 2].loglog(m["shear_stress"][rheo], m["strain_rate"][rheo], ".", color=c, ms=4)
        axes[1, 3].loglog(m["strain_rate"][rheo], m["temperature_x"][rheo], ".", color=c, ms=4)
    axes[0, 0].set_xlabel("phi")
    axes[0, 0].set_ylabel("z [d]")
    axes[0, 0].legend(fontsize=6)
    for ax, name in ((axes[0, 1], "v_x / max"), (axes[0, 2], "strain rate / max"), (axes[1, 0], "T_x / max"),
                     (axes[0, 3], "T / max")):
        ax.set_xlabel(name)
        ax.set_ylabel("z / h")
    axes[1, 1].set_xlabel("-sigma_xz / sigma_zz (dotted: tan theta)")
    axes[1, 1].set_ylabel("z / h")
    axes[1, 2].set_xlabel("-sigma_xz [m g / d^2]")
    axes[1, 2].set_ylabel("strain rate [1 / tau]")
    axes[1, 3].set_xlabel("strain rate [1 / tau]")
    axes[1, 3].set_ylabel("T_x [g d] (eq. 8: ~ strain rate^2)")
    title = (f"Route A: {ROUTE_A_TILT:g} deg, N = {spread([r['n'] for r in results])}" if route == "A"
             else f"Route B: N = {ROUTE_B_N}, {spread([r['tilt'] for r in results])} deg")
    w = results[0]["window"] if results else (0.0, 0.0)
    fig.suptitle(f"{title} (Figs. {'7-10' if route == 'A' else '11-14'}); time averages over {w[0]:.0f}-{w[1]:.0f} tau",
                 fontsize=10)
    save_figure(fig, path)


def collapse_figure(results, path):
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 4.4))
    colours = plt.cm.viridis(np.linspace(0, 0.9, len(results)))
    zeta = np.linspace(0, 1, 100)
    for r, c in zip(results, colours):
        z, v, h = r["z"], r["mean"]["velocity_x"], r["h"]
        inside = (z >= 0) & (z <= h)
        ax.plot(z[inside] / h, v[inside] / h ** 1.5, "-" if r["h"] >= THICK else "--", color=c, label=label_of(r, "A"))
    thick = [r for r in results if r["h"] >= THICK and r.get("amplitude")]
    if thick:
        a = np.mean([r["amplitude"][0] for r in thick])
        ax.plot(zeta, a * (1 - (1 - zeta) ** 1.5), ":", color="k", label=f"A [1 - (1 - z/h)^1.5], A = {a:.3f}")
    ax.set_xlabel("z / h")
    ax.set_ylabel("v_x / h^1.5  [sqrt(g d) / d^1.5]")
    ax.legend(fontsize=6)
    ax.set_title("Bagnold collapse, route A (24 deg); solid: h >= 20 d", fontsize=9)
    save_figure(fig, path)


def kinetic_figure(points, path):
    plt = pyplot()
    fig, axes = plt.subplots(len(points), 1, figsize=(7, 1.6 * len(points) + 0.6), sharex=True, squeeze=False)
    for ax, s in zip(axes[:, 0], points):
        tr = s["trace"]
        ax.plot(tr["start_time"], tr["kinetic_energy_per_particle"], lw=0.7)
        ax.axvspan(0, s["window"][0], color="0.9")
        ax.set_ylabel("KE / N")
        ax.set_title(f"N = {s['settings']['pile_count']}, {s['tilt_deg']:g} deg (h = {s['height']['mean']:.1f} d): "
                     f"{s['state']}", fontsize=8)
    axes[-1, 0].set_xlabel("time [tau] (grey: before the averaging window)")
    save_figure(fig, path)


def agreement(sigmas, names):
    """A sentence on which of the deviations (in sigma) lie within AGREEMENT_SIGMAS."""
    k = criteria.AGREEMENT_SIGMAS
    out = [n for n, x in zip(names, sigmas) if abs(x) > k]
    if not out:
        return f"All lie within {k:g} sigma of tan theta."
    return (f"{len(sigmas) - len(out)} of {len(sigmas)} lie within {k:g} sigma of tan theta; beyond it: "
            + ", ".join(out) + ".")


def drift_share_text(r):
    """What a steady flow's slow drift would give of its bulk deviation from
    tan theta: -a / (g cos theta) beside the deviation, and the share."""
    deviation = r["stress"]["mean_ratio"] - r["stress"]["tan"]
    drift = r["inertia"][0]
    share = f", {drift / deviation:.0%} of it" if deviation != 0 and drift / deviation > 0 else ", the other sign"
    return f"its slow drift would give -a / (g cos theta) = {drift:+.4f} against the {deviation:+.4f} measured{share}"


def fmt(x, err, digits=3):
    return "-" if x is None else f"{x:.{digits}f} ± {err:.{digits}f}"


def table(results, route):
    """The route's table rows (cells)."""
    rows = []
    for r in results:
        b, phi, st = r["bagnold"], r["phi"], r["stress"]
        tx, sh = r["tx_exponent"], r["shear_exponent"]
        rows.append([
            str(r["n"]) if route == "A" else f"{r['tilt']:g}", f"{r['h']:.1f}", r["state"],
            f"{b.alpha:.3f} ± {b.alpha_error:.3f} ({b.chi2_per_dof:.1f})" if b else "-",
            f"{r['linearity']:.4f}" if r["linearity"] is not None else "-",
            f"{phi[0]:.4f} ({phi[1]:.1f})" if phi else "-",
            f"{st['mean_ratio'] - st['tan']:+.4f} ± {st['error']:.4f} ({st['chi2_per_dof']:.1f})" if st else "-",
            f"{r['inertia'][0]:+.4f} ± {r['inertia'][1]:.1g}",
            fmt(tx.exponent, tx.exponent_error, 2) if tx else "-", fmt(sh.exponent, sh.exponent_error, 2) if sh else "-"])
    return rows


def spread(values):
    return f"{min(values):g}-{max(values):g}" if values else "none"


def within(sigmas):
    return abs(sigmas) <= criteria.AGREEMENT_SIGMAS


def states_text(records):
    """Whether the thick piles' flows are steady: a count, not a label."""
    steady = [r for r in records if r["state"] == "steady"]
    accelerating = [r for r in records if r["state"] == "accelerating"]
    if not steady:
        who = "all of them are" if len(accelerating) == len(records) else f"{len(accelerating)} of them are"
        return f"None of them is steady: {who} still accelerating over the window."
    return (f"{len(steady)} of them {'is' if len(steady) == 1 else 'are'} steady, {len(accelerating)} still "
            "accelerating over the window.")


def alpha_text(thick):
    """How the thick piles' alpha moves with h, and which reach 3/2 within the errors."""
    alphas = [r["bagnold"].alpha for r in sorted(thick, key=lambda r: r["h"])]
    grows = all(b > a for a, b in zip(alphas, alphas[1:]))
    reach = [r for r in thick if within((r["bagnold"].alpha - 1.5) / r["bagnold"].alpha_error)]
    nearest = min(thick, key=lambda r: abs(r["bagnold"].alpha - 1.5) / r["bagnold"].alpha_error)
    text = "alpha grows with h" if grows else "alpha does not grow steadily with h"
    if not reach:
        text += f" and reaches 1.5 within {criteria.AGREEMENT_SIGMAS:g} sigma in none of them"
    elif len(reach) == len(thick):
        text += f" and is 1.5 within {criteria.AGREEMENT_SIGMAS:g} sigma in all of them"
    else:
        text += (f" and reaches 1.5 within {criteria.AGREEMENT_SIGMAS:g} sigma only at "
                 + ", ".join(f"h = {r['h']:.0f} d" for r in reach))
    return (text + f" (closest: h = {nearest['h']:.0f} d, "
            f"{(nearest['bagnold'].alpha - 1.5) / nearest['bagnold'].alpha_error:+.1f} sigma)")


def steady_bagnold_text(steady_b, fit=None):
    """The steady thick flows' alpha (route B), and whether it is Bagnold's; with a flow line, how far
    above theta_r they lie (near it: within ROUTE_B_COLLAPSE_MARGIN)."""
    if not steady_b:
        return ""
    bagnold = [r for r in steady_b if within((r["bagnold"].alpha - 1.5) / r["bagnold"].alpha_error)]
    verdict = ("there the profile is not Bagnold" if not bagnold else
               "there the profile is Bagnold" if len(bagnold) == len(steady_b) else
               f"there the profile is Bagnold in {len(bagnold)} of {len(steady_b)}")
    where = ""
    if fit is not None:
        above = [r["tilt"] - float(theta_r(r["h"], fit.theta_1, fit.theta_2, fit.length)) for r in steady_b]
        near = sum(a < criteria.ROUTE_B_COLLAPSE_MARGIN for a in above)
        lie = ("all near theta_r" if near == len(above) else "none near theta_r" if near == 0 else
               f"{near} of {len(above)} near theta_r")
        where = (f" lie {', '.join(f'{a:.2f}' for a in above)} deg above theta_r ({lie}: within "
                 f"{criteria.ROUTE_B_COLLAPSE_MARGIN:g} deg), and")
    return (f" The thick flows these runs call steady (their summaries' own rule){where} "
            f"{verdict}: "
            + "; ".join(f"alpha = {r['bagnold'].alpha:.2f} ± {r['bagnold'].alpha_error:.2f} at {r['tilt']:g} deg"
                        for r in steady_b) + f" (route B, h ~ {np.mean([r['h'] for r in steady_b]):.0f} d).")


def dilatancy_text(route_b):
    """Whether bulk phi falls as the tilt rises along route B (the paper's dilatancy)."""
    by_tilt = sorted((r["tilt"], r["phi"][0]) for r in route_b if r["phi"])
    if len(by_tilt) < 2:
        return ""
    falls = all(b[1] < a[1] for a, b in zip(by_tilt, by_tilt[1:]))
    said = ("Bulk phi falls with the tilt along route B (dilatancy, as the paper says): " if falls else
            "Bulk phi does not fall steadily with the tilt along route B (the paper's dilatancy says it should): ")
    return said + ", ".join(f"{phi:.4f} at {tilt:g} deg" for tilt, phi in reversed(by_tilt)) + "."


def square_text(thick_tx):
    """Whether the thick piles' p is 2 within the errors."""
    sigmas = [abs(r["tx_exponent"].exponent - 2) / r["tx_exponent"].exponent_error for r in thick_tx]
    agree = sum(within(s) for s in sigmas)
    verdict = ("not equal to it within our errors" if agree == 0 else
               "equal to it within our errors" if agree == len(sigmas) else
               f"equal to it within our errors in {agree} of {len(sigmas)}")
    exponents = [r["tx_exponent"].exponent for r in thick_tx]
    furthest = max(abs(p - 2.0) for p in exponents) / 2.0
    size = f"at most {100 * furthest:.0f} % from the paper's square"
    return (f"{min(exponents):.2f}-{max(exponents):.2f}, {min(sigmas):.1f}-{max(sigmas):.1f} sigma from 2: "
            f"{size}, {verdict}")


def thin_scatter_text(tx):
    """Whether the thin piles' exponents scatter more than the thick ones' (the paper found them noisier)."""
    thin = [r["tx_exponent"].exponent for r in tx if r["h"] < THICK]
    thick = [r["tx_exponent"].exponent for r in tx if r["h"] >= THICK]
    if len(thin) < 2 or len(thick) < 2:
        return ""
    if np.std(thin) > np.std(thick):
        return (f"; the thin piles' exponents scatter more widely (standard deviation {np.std(thin):.2f} against "
                f"{np.std(thick):.2f}), as the paper found their data noisier")
    return (f"; the thin piles' exponents scatter no more than the thick ones' (standard deviation "
            f"{np.std(thin):.2f} against {np.std(thick):.2f}), where the paper found their data noisier")


def drifting_text(every):
    """How many of the flows are still accelerating over the window."""
    accelerating = [r for r in every if r["state"] == "accelerating"]
    if not accelerating:
        return "None of these flows is still accelerating over the window (the state column)."
    return (f"{len(accelerating)} of these {len(every)} flows are still accelerating over the window (the state "
            "column, as in the flow-rule section): their profiles are averages over a slow drift, not of a "
            "steady state.")


def below_count(moving):
    """How many of the flows' bulk stress ratios lie below tan theta."""
    return sum(r["stress"]["mean_ratio"] < r["stress"]["tan"] for r in moving)


def below_text(moving):
    """Where the accelerating flows' stress ratio lies against tan theta."""
    deficits = [-(r["stress"]["mean_ratio"] - r["stress"]["tan"]) for r in moving]
    below = below_count(moving)
    where = ("lies below tan theta" if below == len(deficits) else
             f"lies below tan theta in {below} of them")
    return f"the ratio {where}, by {min(deficits):.4f} to {max(deficits):.4f}"


def bullets(route_a, route_b, collapse, fit=None):
    """The claims' sentences, each "" where there is nothing to say."""
    out = {k: "" for k in ("bagnold", "collapse", "thin", "phi", "stress", "accelerating", "tx", "shear")}
    thick = [r for r in route_a if r["h"] >= THICK and r["bagnold"]]
    low, high = criteria.THIN_RANGE
    thin = [r for r in route_a if low <= r["h"] < high and r["linearity"] is not None]
    if thick:
        parts = [f"{r['bagnold'].alpha:.2f} ± {r['bagnold'].alpha_error:.2f} (h = {r['h']:.0f}, {r['state']})"
                 for r in thick]
        steady_b = [r for r in route_b if r["state"] == "steady" and r["bagnold"]]
        out["bagnold"] = (
            f"- **Bagnold profile of thick piles** (paper: alpha = 3/2 for h >~ 20 d). Route A's piles with "
            f"h >= {THICK:g} d give alpha = {'; '.join(parts)}: {alpha_text(thick)}. {states_text(thick)}"
            + steady_bagnold_text(steady_b, fit))
    if collapse:
        out["collapse"] = (
            f"- **Collapse of v_x / h^1.5 against z / h** (thick piles, alpha fixed at 1.5): the amplitudes A are "
            f"{', '.join(f'{a:.4f} ± {e:.4f}' for a, e in collapse['amplitudes'])}; their spread is "
            f"{100 * collapse['spread']:.0f} % of their mean (chi^2 per dof against one A: "
            f"{collapse['chi2']:.0f}). A perfect collapse has one A.")
    if thin:
        out["thin"] = (
            f"- **Near-linear profiles of thin piles** (paper: {low:g} <~ h <~ {high:g} d): straight-line R^2 = "
            + ", ".join(f"{r['linearity']:.4f} (h = {r['h']:.1f})" for r in thin)
            + "; alpha = " + ", ".join(fmt(r['bagnold'].alpha, r['bagnold'].alpha_error, 2) if r['bagnold'] else "-"
                                       for r in thin) + " (1 is a straight line).")
    every = list({r["point"]: r for r in route_a + route_b}.values())  # N = 6000 at 24 deg is on both routes
    phis = [r for r in every if r["phi"]]
    if phis:
        def chi_range(rs):
            return f"{min(r['phi'][1] for r in rs):.1f}-{max(r['phi'][1] for r in rs):.1f}" if rs else "-"
        thick_phi = [r for r in phis if r["h"] >= THICK]
        thin_phi = [r for r in phis if r["h"] < THICK]
        out["phi"] = (
            "- **phi constant through the bulk** (chi^2 per dof of the bulk bins against their mean; 1 is constant "
            "within the errors, which are those of correlated frames, see chute.analysis.profile_average): "
            f"{chi_range(thick_phi)} for the {len(thick_phi)} piles with h >= {THICK:g} d, "
            f"{chi_range(thin_phi)} for the {len(thin_phi)} thinner ones"
            + (", all less constant than the thick ones: the base's layering reaches their bulk. "
               if thick_phi and thin_phi and min(r["phi"][1] for r in thin_phi) > max(r["phi"][1] for r in thick_phi)
               else ". ")
            + dilatancy_text(route_b))
    stress = [r for r in every if r["stress"]]
    steady = [r for r in stress if r["state"] == "steady"]
    moving = [r for r in stress if r["state"] == "accelerating"]
    if steady:
        out["stress"] = (
            "- **Stress ratio = tan theta in every bulk bin** (the momentum balance of a uniform, steady flow). "
            "In the flows these 300-tau runs call steady (their summaries' own rule; the side-by-side table tests "
            "them) the bulk mean of -sigma_xz / sigma_zz - tan theta is "
            + ", ".join(f"{r['stress']['mean_ratio'] - r['stress']['tan']:+.4f} ± {r['stress']['error']:.4f} "
                        f"({(r['stress']['mean_ratio'] - r['stress']['tan']) / r['stress']['error']:+.1f} sigma; "
                        f"chi^2 per dof of the bins {r['stress']['chi2_per_dof']:.1f})"
                        for r in steady)
            + ". " + agreement([(r["stress"]["mean_ratio"] - r["stress"]["tan"]) / r["stress"]["error"] for r in steady],
                               [f"N = {r['n']} at {r['tilt']:g} deg ({drift_share_text(r)})" for r in steady]))
    if moving:
        ratios = [(r["stress"]["mean_ratio"] - r["stress"]["tan"]) / r["inertia"][0] for r in moving
                  if r["inertia"][0] < 0]
        out["accelerating"] = (
            f"- In the {len(moving)} accelerating flows {below_text(moving)}"
            + (": the part of gravity that accelerates the pile is not carried by the stress" if below_count(moving) == len(moving)
               else "") + ". The mean acceleration a (the slope of the mean v_x) predicts a deficit of "
            "a / (g cos theta) if every layer sped up alike; the measured bulk deficit is "
            + (f"{min(ratios):.1f} to {max(ratios):.1f} times that" if ratios else "not comparable")
            + (f" (the bulk, {BULK_TEXT}, speeds up faster than the slow layers at the base)"
               if ratios and min(ratios) > 1.0 else "")
            + ". Not a failure of the claim, which is for steady flows; a check of the stresses against the "
            "momentum balance.")
    tx = [r for r in every if r["tx_exponent"]]
    if tx:
        thick_tx = [r for r in tx if r["h"] >= THICK and r["state"] in ("steady", "accelerating")]
        out["tx"] = (
            "- **T_x ~ strain rate^2 for all sizes** (eq. 8): route A's exponents p by N are "
            + ", ".join(f"{r['n']}: {fmt(r['tx_exponent'].exponent, r['tx_exponent'].exponent_error, 2)}"
                        for r in route_a if r["tx_exponent"])
            + (f". The thick piles (h >= {THICK:g} d, both routes, steady or accelerating) give p = "
               + square_text(thick_tx) + thin_scatter_text(tx) if thick_tx else "") + ".")
    sh = [r for r in route_a if r["shear_exponent"]]
    sh_thick = [r for r in sh if r["h"] >= THICK]
    negative = [r for r in sh if r["shear_exponent"].exponent + 2 * r["shear_exponent"].exponent_error < 0]
    if sh:
        out["shear"] = (
            "- **Bagnold rheology of thick piles** (-sigma_xz ~ strain rate^2): route A's exponents q by N: "
            + ", ".join(f"{r['n']}: {fmt(r['shear_exponent'].exponent, r['shear_exponent'].exponent_error, 2)}"
                        for r in sh)
            + ((f". For h >= {THICK:g} d q runs from "
                + " to ".join(f"{r['shear_exponent'].exponent:.2f} (h = {r['h']:.0f})"
                              for r in (sh_thick[0], sh_thick[-1]))) if sh_thick else "")
            + ("; q is negative for " + ", ".join(f"h = {r['h']:.1f}" for r in negative)
               + ": the strain rate falls as the shear stress rises"
               + (", as the paper found for its thinnest piles (h ~ 5 d)"
                  if all(r["h"] < criteria.THIN_RANGE[1] for r in negative) else
                  ", which the paper found only for its thinnest piles (h ~ 5 d)") if negative else "") + ".")
    return out


def later_text(s, later):
    """What the same N and tilt did when run longer (`later`: (N, tilt) -> the longer runs' summaries,
    each pour's longest), where every one of them came to rest."""
    runs = (later or {}).get((s["settings"]["pile_count"], s["tilt_deg"]), [])
    if runs and all(r["state"] == "at_rest" for r in runs):
        return (f"; run longer ({len(runs)} pours, to {max(r['simulated_time'] for r in runs):.0f} tau), every pour "
                "came to rest")
    return ""


def avalanches_text(lull_rows, later=None):
    """Which of the near-theta_r flows fluctuate by the avalanche criterion (`later`: later_text's)."""
    bursty = [(s, st) for s, st in lull_rows if st["fluctuation"] >= criteria.AVALANCHE_FLUCTUATION]
    calm = [st["fluctuation"] for s, st in lull_rows if st["fluctuation"] < criteria.AVALANCHE_FLUCTUATION]
    if not bursty:
        return (f"None of these flows fluctuates by the flow state's avalanche criterion (at least "
                f"{criteria.AVALANCHE_FLUCTUATION:g}).")
    return (f"Avalanche-like flow (fluctuation at least {criteria.AVALANCHE_FLUCTUATION:g}, the flow "
            "state's avalanche criterion) shows in "
            + ", ".join(f"N = {s['settings']['pile_count']} at {s['tilt_deg']:g} deg (h = "
                        f"{s['height']['mean']:.1f} d: fluctuation {st['fluctuation']:.2f} ± "
                        f"{st['fluctuation_error']:.2f}, skewness {st['skewness']:+.2f}, lulls "
                        f"{100 * st['lulls']:.0f} %{later_text(s, later)})" for s, st in bursty)
            + (f", against {min(calm):.2f}-{max(calm):.2f} in the other flows" if calm else "")
            + ". The paper describes such flow near theta_r without numbers to set beside these.")


def section(route_a, route_b, collapse, lull_rows, settings, rheology_b=None, route_b_steady="", route_a_steady="",
            later=None, fit=None):
    """The section's template and its values."""
    first = (route_a or route_b)[0]
    every = list({r["point"]: r for r in route_a + route_b}.values())

    def range_text(low_high):
        return f"{low_high[0]:g} h-{low_high[1]:g} h"

    values = {"base": settings.get("base"), "length_x": settings.get("length_x"),
              "length_y": settings.get("length_y"), "accuracy": settings.get("accuracy"),
              "seed": settings.get("seed"), "frame": first["frame_length"], "window_start": first["window"][0],
              "window_end": first["window"][1], "bin_width": float(first["z"][1] - first["z"][0]),
              "route_a_tilt": ROUTE_A_TILT, "route_a_n": spread([r["n"] for r in route_a]), "route_b_n": ROUTE_B_N,
              "route_b_tilts": spread([r["tilt"] for r in route_b]), "bagnold_range": range_text(BAGNOLD_RANGE),
              "rheology_range": range_text(RHEOLOGY_RANGE), "bulk_range": BULK_TEXT,
              "drifting": drifting_text(every), "route_a_rows": table(route_a, "A"),
              "route_b_rows": table(route_b, "B"), **bullets(route_a, route_b, collapse, fit),
              "route_b_rheology": route_b_rheology_text(rheology_b), "route_b_steady": route_b_steady,
              "route_a_steady": route_a_steady}
    if not lull_rows:
        return {"template": "profiles_no_lulls", "values": values}
    values.update({"quiet": QUIET, "quiet_over_rest": QUIET / criteria.REST_KINETIC_ENERGY,
                   "avalanches": avalanches_text(lull_rows, later), "lull_rows": [
                       [s["settings"]["pile_count"], f"{s['tilt_deg']:g}", f"{s['height']['mean']:.1f}", s["state"],
                        f"{st['mean']:.3g} ± {st['mean_error']:.2g}",
                        f"{st['fluctuation']:.2f} ± {st['fluctuation_error']:.2f}",
                        f"{st['skewness']:+.2f} ± {st['skewness_error']:.2f}",
                        f"{100 * st['lulls']:.0f} ± {100 * st['lulls_error']:.0f} %"] for s, st in lull_rows]})
    return {"template": NAME, "values": values}


def route_b_rheology(route_b, fit):
    """Fig. 14: route B's strain rate over (theta - theta_r) against -sigma_xz.

    Each tilt's strain rate is fitted as c (-sigma_xz)^q over the rheology
    bins; its scaled rate at one stress common to every tilt (the geometric
    middle of the stresses they share) is then c sigma_ref^q / (theta - theta_r),
    theta_r taken at the pile's own height from our flow line. The paper: the
    curves collapse for theta - theta_r >~ 1 deg, the one closest to theta_r
    departs. None without a flow line or with fewer than three fitted tilts."""
    if fit is None:
        return None
    curves = []
    for r in route_b:
        rheo = bulk_bins(r["z"], r["h"], *RHEOLOGY_RANGE)
        stress, rate, rate_error = (r["mean"]["shear_stress"][rheo], r["mean"]["strain_rate"][rheo],
                                    r["error"]["strain_rate"][rheo])
        try:
            law = fit_power_law(stress, rate, rate_error)
        except (ValueError, np.linalg.LinAlgError):
            continue
        above = r["tilt"] - float(theta_r(r["h"], fit.theta_1, fit.theta_2, fit.length))
        ok = (stress > 0) & (rate > 0)
        curves.append({"tilt": r["tilt"], "h": r["h"], "state": r["state"], "point": r.get("point"), "above": above,
                       "law": law,
                       "low": float(stress[ok].min()), "high": float(stress[ok].max())})
    if len(curves) < 3 or any(c["above"] <= 0 for c in curves):
        return None
    low, high = max(c["low"] for c in curves), min(c["high"] for c in curves)
    reference = float(np.sqrt(low * high)) if high > low else float(np.median([c["low"] for c in curves]))
    for c in curves:
        c["scaled"] = c["law"].prefactor * reference ** c["law"].exponent / c["above"]
    far = [c for c in curves if c["above"] >= criteria.ROUTE_B_COLLAPSE_MARGIN]
    mean_far = float(np.mean([c["scaled"] for c in far])) if far else None
    spread_far = float(np.std([c["scaled"] for c in far], ddof=1) / mean_far) if len(far) > 1 else None
    return {"curves": sorted(curves, key=lambda c: -c["tilt"]), "reference": reference,
            "shared": high > low, "far_mean": mean_far, "far_spread": spread_far}


def route_b_rheology_text(rb):
    if rb is None:
        return ("- **Route B's rheology scaled by theta - theta_r** (Fig. 14): not made (no flow line, or fewer "
                "than three route-B tilts fitted).")
    margin = criteria.ROUTE_B_COLLAPSE_MARGIN
    cells = "; ".join(f"{c['tilt']:g} deg (theta - theta_r = {c['above']:.2f}, {c['state']}): "
                      f"{c['scaled']:.3g}" for c in rb["curves"])
    near = [c for c in rb["curves"] if c["above"] < margin]
    text = (f"- **Route B's rheology scaled by theta - theta_r** (Fig. 14; N = {ROUTE_B_N}, theta_r at each pile's "
            f"height from our flow line): the strain rate over (theta - theta_r) [1 / (tau deg)] at -sigma_xz = "
            f"{rb['reference']:.3g} m g / d^2 (from c (-sigma_xz)^q fitted to each tilt over the rheology range"
            f"{'' if rb['shared'] else '; the tilts share no stress range, so this is an extrapolation'}) is "
            f"{cells}.")
    if rb["far_spread"] is not None:
        text += (f" The tilts at least {margin:g} deg above theta_r spread by {100 * rb['far_spread']:.0f} % "
                 "(standard deviation over mean)")
        if near:
            text += ("; closer to theta_r, " + ", ".join(
                f"{c['tilt']:g} deg lies at {c['scaled'] / rb['far_mean']:.2f} times their mean" for c in near))
        text += (". The paper finds the curves collapse for theta - theta_r >~ 1 deg and the closest departs; "
                 + ("the same holds here" if near and rb["far_spread"] < criteria.ROUTE_B_COLLAPSE_SPREAD
                    and all(abs(c["scaled"] / rb["far_mean"] - 1.0) > 2 * rb["far_spread"] for c in near)
                    else "that is not what these numbers show") + ".")
    return text


def pour_mean(estimates, spread=0.0):
    """Independent pours' (value, error) combined as every pooled number is
    (chute.analysis.stats.combine: their mean, with the largest of the
    propagated error, the pours' scatter and a known spread between pours
    over sqrt(pours)), or None when there are none."""
    if not estimates:
        return None
    return combine([SimpleNamespace(mean=m, error=e) for m, e in estimates], spread=spread)


def route_a_pours(pours, passes=None):
    """Route A with the spread between pours: the steady-flow campaigns'
    thick piles (h >= THICK) at ROUTE_A_TILT, each pour's longest run; per N
    the pours' Bagnold alpha and T_x exponent p (pour_mean), their mean
    height, their states and how many pass the stationarity test (`passes`:
    point -> verdict)."""
    groups = {}
    for r in pours:
        if abs(r["tilt"] - ROUTE_A_TILT) < 1e-6 and r["h"] >= THICK:
            groups.setdefault(r["n"], []).append(r)
    return [{"n": n, "h": float(np.mean([r["h"] for r in rs])), "pours": len(rs), "records": rs,
             "states": sorted({r["state"] for r in rs}),
             "steady": sum(bool((passes or {}).get(r["point"])) for r in rs),
             "alpha": pour_mean([(r["bagnold"].alpha, r["bagnold"].alpha_error) for r in rs if r["bagnold"]]),
             "p": pour_mean([(r["tx_exponent"].exponent, r["tx_exponent"].exponent_error)
                             for r in rs if r["tx_exponent"]])}
            for n, rs in sorted(groups.items())]


def route_a_pours_text(ra):
    if not ra:
        return "Not made: froude_steady has no thick pile at 24 deg yet."

    def cell(pair):
        return "-" if pair is None else f"{pair[0]:.3f} ± {pair[1]:.3f}"

    def sigmas(pair, target):
        return "" if pair is None or not pair[1] > 0 else f" ({(pair[0] - target) / pair[1]:+.1f} sigma)"

    rows = "\n".join(f"| {g['n']} | {g['h']:.1f} | {g['pours']} | {g['steady']} | {', '.join(g['states'])} | "
                      f"{cell(g['alpha'])}{sigmas(g['alpha'], 1.5)} | {cell(g['p'])}{sigmas(g['p'], 2.0)} |"
                      for g in ra)
    alphas = [g["alpha"][0] for g in ra if g["alpha"]]
    grows = len(alphas) > 1 and all(b > a for a, b in zip(alphas, alphas[1:]))
    reach = [g for g in ra if g["alpha"] and g["alpha"][1] > 0
             and abs(g["alpha"][0] - 1.5) <= criteria.AGREEMENT_SIGMAS * g["alpha"][1]]
    said = (("alpha grows with h" if grows else "alpha does not grow steadily with h")
            + (f"; it is 3/2 within {criteria.AGREEMENT_SIGMAS:g} sigma of the pooled error at "
               + ", ".join(f"h = {g['h']:.0f} d ({g['steady']} of {g['pours']} pours steady)" for g in reach) if reach
               else f"; it is 3/2 within {criteria.AGREEMENT_SIGMAS:g} sigma of the pooled error at no height"))
    steady, pours = sum(g["steady"] for g in ra), sum(g["pours"] for g in ra)
    said += (f". {steady} of these {pours} pours pass the stationarity test (the section \"Steady means steady\"); "
             "the others are flows not shown to be steady (drifting, not yet settled, or undecided: too few "
             "effective blocks), so for them the exponents are the runs' averages, not steady-state values"
             if steady < pours else
             f". All {pours} pours pass the stationarity test")
    return ("| N | h [d] | pours | steady by the test | states (the summaries' own) | Bagnold alpha (paper: 3/2) | "
            "p of T_x ~ strain rate^p (paper: 2) |\n"
            "|---:|---:|---:|---:|---|---:|---:|\n" + rows + "\n\n" + said[0].upper() + said[1:] + ".")


def runs_text(records, by_name):
    """The campaigns, run lengths and averaging windows behind `records`, for a section's settings."""
    by_campaign = {}
    for r in records:
        s = by_name[r["point"]]
        c = by_campaign.setdefault(s.get("source_campaign", "froude"), [set(), set()])
        c[0].add(round(s["simulated_time"]))
        c[1].add((round(s["window"][0]), round(s["window"][1])))
    return "; ".join(f"{c}.toml: runs of {', '.join(map(str, sorted(t)))} tau, averaged over "
                     + ", ".join(f"{a}-{b}" for a, b in sorted(w)) + " tau"
                     for c, (t, w) in sorted(by_campaign.items()))


def route_b_pours(pours, fit, passes=None):
    """Fig. 14 at steady state with the spread between pours: route_b_rheology
    over every pour of froude_steady's N = 6000 (1000 tau at each tilt), each
    pour a curve scaled at one common stress, then per tilt the pours' mean
    with the standard error of their spread. The collapse: the tilts at
    least criteria.ROUTE_B_COLLAPSE_MARGIN above theta_r against their mean,
    and each closer tilt's departure from it in units of its error. None
    when route_b_rheology makes nothing."""
    rb = route_b_rheology(pours, fit)
    if rb is None:
        return None
    by_tilt = {}
    for c in rb["curves"]:
        by_tilt.setdefault(c["tilt"], []).append(c)
    tilts = []
    for tilt in sorted(by_tilt, reverse=True):
        cs = by_tilt[tilt]
        scaled = np.array([c["scaled"] for c in cs])
        tilts.append({"tilt": tilt, "above": float(np.mean([c["above"] for c in cs])), "pours": len(cs),
                      "scaled": float(scaled.mean()),
                      "error": float(scaled.std(ddof=1) / np.sqrt(scaled.size)) if scaled.size > 1 else float("nan"),
                      "states": sorted({c["state"] for c in cs}),
                      "steady": sum(bool((passes or {}).get(c["point"])) for c in cs)})
    far = [t for t in tilts if t["above"] >= criteria.ROUTE_B_COLLAPSE_MARGIN]
    far_values = np.array([t["scaled"] for t in far])
    far_mean = float(far_values.mean()) if far else None
    far_spread = float(far_values.std(ddof=1) / far_mean) if len(far) > 1 else None
    far_errors = np.array([t["error"] for t in far])
    far_chi2 = (float(np.sum(((far_values - far_mean) / far_errors) ** 2) / (len(far) - 1))
                if len(far) > 1 and np.all(far_errors > 0) else None)
    # Whether the far tilts' scaled rates rise (or fall) with the tilt all the way.
    steps = np.sign(np.diff([t["scaled"] for t in sorted(far, key=lambda t: t["tilt"])]))
    far_trend = int(steps[0]) if steps.size and np.all(steps == steps[0]) else 0
    for t in tilts:
        if far_mean is not None and far_spread is not None and t["above"] < criteria.ROUTE_B_COLLAPSE_MARGIN:
            t["departure"] = (t["scaled"] - far_mean) / float(np.hypot(t["error"], far_spread * far_mean))
    return {**rb, "tilts": tilts, "far_mean": far_mean, "far_spread": far_spread, "far_chi2": far_chi2,
            "far_trend": far_trend}


def route_b_pours_text(rp, pours_total):
    if rp is None:
        return (f"Not made: froude_steady's N = {ROUTE_B_N} pours ({pours_total} summaries) give fewer than three "
                "fitted curves, or no flow line.")
    margin = criteria.ROUTE_B_COLLAPSE_MARGIN
    rows = "\n".join(f"| {t['tilt']:g} | {t['above']:.2f} | {t['pours']} | {t['steady']} | {', '.join(t['states'])} | "
                      f"{t['scaled']:.4f} ± {t['error']:.4f} | "
                      + (f"{t['departure']:+.1f}" if "departure" in t else "-") + " |" for t in rp["tilts"])
    text = ("| tilt [deg] | theta - theta_r [deg] | pours | steady by the test | state (the summaries' own) | strain "
            f"rate / (theta - theta_r) at -sigma_xz = {rp['reference']:.3g} [1 / (tau deg)] | departure from the far "
            "tilts' mean [sigma] |\n|---:|---:|---:|---:|---|---:|---:|\n" + rows + "\n\n")
    near = [t for t in rp["tilts"] if "departure" in t]
    if rp["far_spread"] is None:
        return text + f"Fewer than two tilts lie at least {margin:g} deg above theta_r: no collapse to test."
    text += (f"The tilts at least {margin:g} deg above theta_r spread by {100 * rp['far_spread']:.0f} % (standard "
             f"deviation of their pour means over their mean, {rp['far_mean']:.4f})")
    if rp["far_chi2"] is not None:
        text += (f"; that scatter is {rp['far_chi2']:.0f} times what the pours' errors allow (chi^2 per dof)"
                 + ({1: ", the scaled rate rising with the tilt all the way: a collapse within that spread, not "
                        "within the errors",
                     -1: ", the scaled rate falling with the tilt all the way: a collapse within that spread, not "
                         "within the errors"}.get(rp["far_trend"], "") if rp["far_chi2"] > 4 else ""))
    if not near:
        return text + f"; no tilt lies closer to theta_r than {margin:g} deg, so the departure is not tested here."
    departs = [t for t in near if abs(t["departure"]) > criteria.AGREEMENT_SIGMAS]
    text += "; closer to theta_r, " + ", ".join(
        f"{t['tilt']:g} deg lies at {t['scaled'] / rp['far_mean']:.2f} times their mean ({t['departure']:+.1f} sigma)"
        for t in near)
    collapse = rp["far_spread"] < criteria.ROUTE_B_COLLAPSE_SPREAD
    return text + (". The paper: the curves collapse for theta - theta_r >~ 1 deg and the closest departs. Here the "
                   + ((f"far tilts collapse to within {100 * rp['far_spread']:.0f} %"
                       + (", though not within the pours' errors" if rp["far_chi2"] is not None and rp["far_chi2"] > 4
                          else ""))
                      if collapse else "far tilts do not collapse (spread beyond "
                                       f"{100 * criteria.ROUTE_B_COLLAPSE_SPREAD:.0f} %)")
                   + (" and the closest departs beyond its error." if departs and len(departs) == len(near)
                      else " but the closest does not depart beyond its error." if not departs
                      else " and some of the closer tilts depart beyond their errors.")
                   + " The same numbers over froude.toml's 300 tau are in the bullet above.")


def scaled_rheology_figure(rows, above, reference, title, path):
    """Fig. 14: each row's strain rate over its tilt's theta - theta_r (`above`,
    {tilt: deg}) against -sigma_xz over the rheology range, one colour per
    tilt (its pours alike), the common stress `reference` marked."""
    plt = pyplot()
    colours = dict(zip(sorted(above), plt.cm.viridis(np.linspace(0, 0.9, len(above)))))
    fig, ax = plt.subplots(figsize=(5.5, 4.2), dpi=110)
    labelled = set()
    for r in rows:
        if r["tilt"] not in above:
            continue
        rheo = bulk_bins(r["z"], r["h"], *RHEOLOGY_RANGE)
        label = None if r["tilt"] in labelled else f"{r['tilt']:g} deg (theta - theta_r = {above[r['tilt']]:.1f})"
        labelled.add(r["tilt"])
        ax.loglog(r["mean"]["shear_stress"][rheo], r["mean"]["strain_rate"][rheo] / above[r["tilt"]], ".-", ms=3,
                  lw=0.7, color=colours[r["tilt"]], label=label)
    ax.axvline(reference, color="grey", lw=0.5, ls="--")
    ax.set_xlabel("-sigma_xz [m g / d^2]")
    ax.set_ylabel("strain rate / (theta - theta_r) [1 / (tau deg)]")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, which="both")
    save_figure(fig, path)


def collapse_of(route_a):
    """A of v_x = A [h^1.5 - (h - z)^1.5] for each thick pile of route A, and how
    far the A's spread: one A for all heights is the paper's collapse."""
    amplitudes = []
    for r in route_a:
        if r["h"] < THICK:
            continue
        z, v, e, h = r["z"], r["mean"]["velocity_x"], r["error"]["velocity_x"], r["h"]
        inside = bulk_bins(z, h, *BAGNOLD_RANGE) & np.isfinite(e) & (e > 0)
        basis = h ** 1.5 - np.clip(h - z[inside], 0, None) ** 1.5
        w = 1 / e[inside] ** 2
        a = float(np.sum(w * basis * v[inside]) / np.sum(w * basis ** 2))
        chi2 = float(np.sum(w * (v[inside] - a * basis) ** 2)) / (inside.sum() - 1)
        r["amplitude"] = (a, float(np.sqrt(max(chi2, 1.0) / np.sum(w * basis ** 2))))
        amplitudes.append(r["amplitude"])
    if len(amplitudes) < 2:
        return None
    a = np.array(amplitudes)
    w = 1 / a[:, 1] ** 2
    mean = float(np.sum(w * a[:, 0]) / np.sum(w))
    return {"amplitudes": amplitudes, "spread": float(a[:, 0].std(ddof=1) / a[:, 0].mean()),
            "chi2": float(np.sum(w * (a[:, 0] - mean) ** 2)) / (len(a) - 1)}


def report(results_dir, figures, fit=None, passes=None):
    """`fit`: the flow line (eq. 7), for theta_r of route B's pile (Fig. 14);
    `passes`: point -> stationarity verdict, for the steady stress ratios."""
    points = load_summaries(results_dir / "froude")
    a_points, b_points = routes(points)
    if not a_points and not b_points:
        return {"template": "profiles_none", "values": {}}, "none", {"rows": []}
    route_a = [analyse(s) for s in a_points]
    route_b = [analyse(s) for s in b_points]
    collapse = collapse_of(route_a)
    family_figure(route_a, "A", figures / "profiles_route_a.png")
    family_figure(route_b, "B", figures / "profiles_route_b.png")
    collapse_figure(route_a, figures / "bagnold_collapse.png")
    rheology_b = route_b_rheology(route_b, fit)
    if rheology_b is not None:
        scaled_rheology_figure(route_b, {c["tilt"]: c["above"] for c in rheology_b["curves"]}, rheology_b["reference"],
                               f"route B, N = {ROUTE_B_N} (Fig. 14)", figures / "route_b_rheology.png")
    longer_runs = steady_flow_runs(results_dir)
    steady_points = [s for s in longer_runs if s.get("profile")]
    steady_records = [analyse(s) for s in steady_points]
    pours_b = [r for r in steady_records if r["n"] == ROUTE_B_N]
    route_a_steady = route_a_pours(steady_records, passes)
    steady_stress = stress_pours(steady_records, passes or {})
    route_b_steady = route_b_pours(pours_b, fit, passes)
    if route_b_steady is not None:
        scaled_rheology_figure(pours_b, {t["tilt"]: t["above"] for t in route_b_steady["tilts"]},
                               route_b_steady["reference"],
                               f"route B at steady state, N = {ROUTE_B_N}, every pour (Fig. 14)",
                               figures / "route_b_steady_rheology.png")
    # Near theta_r: route A's thinnest pile, route B's two lowest tilts, every
    # flowing point of the grid whose kinetic energy fluctuates by the flow
    # state's avalanche criterion; and a flow far from theta_r for reference.
    wild = [s for s in points
            if s["state"] != "at_rest" and s["kinetic_fluctuation"] >= criteria.AVALANCHE_FLUCTUATION]
    near = a_points[:1] + b_points[-2:] + wild + [s for s in b_points if abs(s["tilt_deg"] - ROUTE_A_TILT) < 1e-6]
    near = list({s["point"]: s for s in near if s.get("trace")}.values())
    lull_rows = [(s, intermittency(s)) for s in near]
    if near:
        kinetic_figure(near, figures / "intermittency.png")
    settings = (a_points or b_points)[0]["settings"]
    said = f"route A {len(route_a)} piles, route B {len(route_b)} tilts"
    rows = table_rows(route_a, route_b, {s["point"]: s for s in points}, route_a_steady,
                      {s["point"]: s for s in steady_points}, steady_stress)
    by_name = {s["point"]: s for s in steady_points}
    later = {}
    for r in longer_runs:
        later.setdefault((r["settings"]["pile_count"], r["tilt_deg"]), []).append(r)
    out = section(route_a, route_b, collapse, lull_rows, settings, rheology_b,
                  route_b_pours_text(route_b_steady, len(pours_b)), route_a_pours_text(route_a_steady), later,
                  fit)
    out["values"].update({"route_a_runs": runs_text([r for g in route_a_steady for r in g["records"]], by_name),
                          "route_b_runs": runs_text(pours_b, by_name)})
    return out, said, {"rows": rows}


def stress_pours(records, passes):
    """Per (N, tilt), the bulk stress ratio minus tan theta over the pours
    whose run passes the stationarity test (`passes`: point -> verdict):
    (n, tilt, (mean, error), records), combined by pour_mean with the spread
    between pours pooled over every point."""
    groups = {}
    for r in records:
        if r["stress"] and passes.get(r["point"]):
            groups.setdefault((r["n"], r["tilt"]), []).append(r)

    def deviation(r):
        return r["stress"]["mean_ratio"] - r["stress"]["tan"]
    # The spread between steady pours, pooled over every point with two or more
    # (stats.pooled_spread): a point that one pour makes steady carries it too.
    spread, _ = pooled_spread([[deviation(r) for r in rs] for rs in groups.values()])
    out = []
    for (n, tilt), rs in sorted(groups.items()):
        out.append((n, tilt, pour_mean([(deviation(r), r["stress"]["error"]) for r in rs], spread or 0.0), rs))
    return out


def table_rows(route_a, route_b, summaries, steady_a=(), steady_summaries=None, steady_stress=()):
    """The side-by-side table's rows for the profile claims (`summaries`: by
    point name). With route A at steady state (route_a_pours, over
    `steady_summaries` by point name), its thick piles give the Bagnold and
    T_x rows, with the pours' spread."""
    rows = []

    def behind(records, by_name=summaries):
        return tuple(by_name[r["point"]] for r in records)

    thick = [r for r in route_a if r["h"] >= THICK and r["bagnold"]]
    with_alpha = [g for g in steady_a if g["alpha"]]
    if with_alpha:
        rows.append(Row("Bagnold exponent alpha, thick piles at 24 deg", "3/2",
                        "; ".join(f"{g['alpha'][0]:.2f} ± {g['alpha'][1]:.2f} (h = {g['h']:.0f})" for g in with_alpha)
                        + f" (the pours pooled: their mean, the larger of the propagated error and their scatter; "
                        f"{sum(g['steady'] for g in with_alpha)} of {sum(g['pours'] for g in with_alpha)} pours steady "
                        "by the stationarity test)", "froude_steady, froude_long (route A)",
                        behind([r for g in with_alpha for r in g["records"]], steady_summaries), steady_claim=True))
    elif thick:
        rows.append(Row("Bagnold exponent alpha, thick piles at 24 deg", "3/2",
                        "; ".join(f"{r['bagnold'].alpha:.2f} ± {r['bagnold'].alpha_error:.2f} (h = {r['h']:.0f})"
                                  for r in thick) + f" (states: {', '.join(sorted({r['state'] for r in thick}))})",
                        "froude (route A)", behind(thick), steady_claim=True))
    every = list({r["point"]: r for r in route_a + route_b}.values())
    steady = [r for r in every if r["state"] == "steady" and r["stress"]]
    poured = pours_by_point((steady_summaries or {}).values())  # (N, tilt) -> the pours with a longest run there
    if steady_stress:
        rows.append(Row("bulk -sigma_xz / sigma_zz - tan theta, steady flows", "0",
                        "; ".join(f"{m:+.4f} ± {e:.4f} (N = {n}, {t:g} deg, {len(rs)} of "
                                  f"{len(poured.get((n, t), ())) or len(rs)} "
                                  "pours steady)" for n, t, (m, e), rs in steady_stress)
                        + " (flows that pass the stationarity test)",
                        "froude_steady", behind([r for *_, rs in steady_stress for r in rs], steady_summaries),
                        steady_claim=True))
    elif steady:
        rows.append(Row("bulk -sigma_xz / sigma_zz - tan theta, steady flows", "0",
                        "; ".join(f"{r['stress']['mean_ratio'] - r['stress']['tan']:+.4f} ± {r['stress']['error']:.4f}"
                                  f" (N = {r['n']}, {r['tilt']:g} deg)" for r in steady),
                        "froude", behind(steady), steady_claim=True))
    tx = [r for r in every if r["h"] >= THICK and r["tx_exponent"] and r["state"] in ("steady", "accelerating")]
    with_p = [g for g in steady_a if g["p"]]
    if with_p:
        rows.append(Row(f"p of T_x ~ strain rate^p, h >= {THICK:g} d", "2",
                        "; ".join(f"{g['p'][0]:.2f} ± {g['p'][1]:.2f} (h = {g['h']:.0f})" for g in with_p)
                        + f" (at 24 deg, the pours pooled: their mean, the larger of the propagated error and their "
                        f"scatter; {sum(g['steady'] for g in with_p)} of {sum(g['pours'] for g in with_p)} pours steady "
                        "by the stationarity test)", "froude_steady, froude_long (route A)",
                        behind([r for g in with_p for r in g["records"]], steady_summaries), steady_claim=True))
    elif tx:
        rows.append(Row(f"p of T_x ~ strain rate^p, h >= {THICK:g} d", "2",
                        f"{min(r['tx_exponent'].exponent for r in tx):.2f}-"
                        f"{max(r['tx_exponent'].exponent for r in tx):.2f} (errors "
                        f"{min(r['tx_exponent'].exponent_error for r in tx):.2f}-"
                        f"{max(r['tx_exponent'].exponent_error for r in tx):.2f}, {len(tx)} flows)",
                        "froude", behind(tx), steady_claim=True))
    return rows
