"""Pictures of a recording's data: the latest and the time-averaged depth
profiles (phi, v_x, T and the stress ratio against tan theta) and the energy
trace. `rec` is any object with a recording's fields (chute.recording.Recording
has them: path, traces, profiles, units, tilt_at, tilt_changes); this module
reads no file itself, so the science needs nothing of the client side.
"""
import pathlib
import warnings

import numpy as np

from chute.analysis.profile_average import frame_stress_ratio

PROFILES = (("volume_fraction", "phi"), ("velocity_x", "v_x"), ("temperature", "T"))


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def profiles_figure(rec, average_from, path):
    """The latest frame and the mean of the frames from `average_from` on."""
    plt = _pyplot()
    pr = rec.profiles
    if "z" not in pr or not len(pr["z"]):
        raise ValueError(f"{rec.path}: no profile frames to plot")
    t0 = np.asarray(pr["start_time"], dtype=float)
    z = np.asarray(pr["z"][-1], dtype=float)
    window = np.flatnonzero((t0 >= average_from) & np.all(np.asarray(pr["z"]) == z, axis=1))
    ratio = frame_stress_ratio(pr)
    height = float(rec.traces["height"][-1]) if len(rec.traces.get("height", [])) else float(z.max())
    inside = (z >= 0.0) & (z <= height + 1.0)
    fig, axes = plt.subplots(1, 4, figsize=(13, 4.2), sharey=True)
    for ax, (name, label) in zip(axes, PROFILES + (("stress_ratio", "-sigma_xz / sigma_zz"),)):
        series = ratio if name == "stress_ratio" else np.asarray(pr[name], dtype=float)
        ax.plot(series[-1][inside], z[inside], color="tab:red", lw=1, label=f"latest ({pr['end_time'][-1]:.1f} tau)")
        if window.size:
            with warnings.catch_warnings():  # bins empty in every frame (above the pile) stay NaN
                warnings.simplefilter("ignore", RuntimeWarning)
                mean = np.nanmean(series[window], axis=0)
            ax.plot(mean[inside], z[inside], color="k", lw=1.5,
                    label=f"mean of {window.size} frames from {t0[window[0]]:.1f} tau")
        unit = rec.units.get(name, "1")
        ax.set_xlabel(label + ("" if unit == "1" else f" [{unit}]"))
    tilt = rec.tilt_at(float(pr["end_time"][-1]))
    axes[3].axvline(np.tan(np.radians(tilt)), ls=":", color="0.4", label=f"tan {tilt:g} deg")
    axes[0].set_ylabel("z [d]")
    axes[3].legend(fontsize=7)
    fig.suptitle(pathlib.Path(rec.path).name, fontsize=10)
    _save(fig, path)


def energy_figure(rec, path):
    plt = _pyplot()
    tr = rec.traces
    t = np.asarray(tr["time"], dtype=float)
    fig, ax = plt.subplots(figsize=(8, 3.6))
    for name in ("kinetic_energy_per_particle", "rotational_energy_per_particle", "elastic_energy_per_particle"):
        if name in tr:
            ax.plot(t, np.maximum(np.asarray(tr[name], dtype=float), 1e-12), lw=0.8, label=name.replace("_", " "))
    ax.set_yscale("log")
    ax.set_xlabel("time [tau]")
    ax.set_ylabel("energy per particle [m g d]")
    for at, tilt in rec.tilt_changes():
        ax.axvline(at, color="0.6", lw=0.6)
        ax.annotate(f"{tilt:g} deg", (at, ax.get_ylim()[1]), fontsize=7, va="top")
    ax.legend(fontsize=7)
    ax.set_title(pathlib.Path(rec.path).name, fontsize=10)
    _save(fig, path)


def _save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    _pyplot().close(fig)
