"""One point's recording reduced to the small summary that is committed.

    /usr/bin/python3 campaigns/summarize.py KIND POINT RECORDING.h5 OUT.json

KIND "steady": the averages of chute.analysis.steady over the run's last two thirds
(depth-averaged and surface v_x, height, bulk phi, kinetic energy, each
with its block-averaged error and correlation time), the flow state, the
tilt over the window and the kinetic energy when the pile was lowered to it.

KIND "profiles": the "steady" summary plus the depth profiles (phi, v_x,
the strain rate, T, T_x and -sigma_xz / sigma_zz) averaged bin by bin over
the same window, with block-averaged errors, up to 3 d above the pile
(chute.analysis.profile_average): the paper's profile families; and the kinetic
energy and mean velocity traces in means over 0.5 tau (the intermittent
flows near theta_r, the acceleration of those still speeding up), and the
bulk's stress frame by frame over the whole run (its fluctuations: the
size check near theta_r).

KIND "transient": a change of tilt and what followed (the start or the end
of flow on the long base): the change's time and tilts, the traces every
0.1 tau, and the profiles (phi, v_x, T, T_x, -sigma_xz / sigma_zz) frame
by frame from 2 tau before the change to 10 tau after it, then in blocks
of 5 tau (chute.analysis.profile_average.frames_in_blocks), up to 3 d above the
highest pile, to 4 significant digits.

For the flow line: the pile's tilt segments (tilt, whether and when it came
to rest, its kinetic energy at the end, its height) and the bracket of
theta_r between the highest tilt that stopped and the lowest that flowed.
The settings that made it (scene, preset, time step, seed) go with it.

KIND "onset": a static pile tilted slowly (a ramp): its static height, the
tilt of its first motion and theta_m, the tilt from which it flows.

KIND "sweep": a pile swept slowly up and down in tilt (Fig. 16): the traces
(tilt, kinetic energy, mean v_x, height) in 0.5-tau means and the bulk's
stress frame by frame with the tilts each frame integrated with.
"""
import json
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / "python"))

import numpy as np  # noqa: E402

from chute.analysis import criteria  # noqa: E402
from chute.analysis.measures import DEFINITIONS, rest_kinetic_energy  # noqa: E402
from chute.analysis.flowline import onset_tilt, stop_bracket, tilt_segments  # noqa: E402
from chute.analysis.profile_average import (average_profiles, bulk_stress_series,  # noqa: E402
                                           bulk_volume_fraction_series, frames_in_blocks)
from chute.recording import open_recording  # noqa: E402
from chute.analysis.steady import steady_summary  # noqa: E402

SETTINGS = ("length_x", "length_y", "pile_count", "seed", "base", "base_diameter", "base_area_fraction",
            "accuracy", "time_step", "skin", "polydispersity", "trace_interval")
INTEGERS = ("pile_count", "seed", "trace_interval")  # 64-bit integers are strings in proto3 JSON


def settings_of(rec):
    return {k: int(rec.scene[k]) if k in INTEGERS and k in rec.scene else rec.scene.get(k) for k in SETTINGS}


def kinetic_energy_before(rec, times):
    """Kinetic energy per particle at the last trace sample before the last of
    `times` (the tilt change into the averaged tilt): whether the pile was
    flowing when it was lowered. None without a tilt change."""
    if not times:
        return None
    t = rec.traces["time"]
    before = t < times[-1] - 1e-9
    return float(rec.traces["kinetic_energy_per_particle"][before][-1]) if before.any() else None


def steady_point_summary(point, recording):
    return steady_of(point, open_recording(recording))


def steady_of(point, rec):
    s = steady_summary(rec)
    start, end = s.window
    tilt = rec.tilt_at(start)
    change_times = [at for at, _ in rec.tilt_changes()]
    changes = [at for at in change_times if start < at < end]
    if changes:
        raise ValueError(f"{rec.path}: the tilt changes at {changes[0]:g} tau, inside the averaging window "
                         f"[{start:g}, {end:g}] tau")
    return {"campaign": "steady", "point": point, "settings": settings_of(rec),
            "tilt_deg": tilt, "start_tilt_deg": float(rec.scene.get("tilt_deg", 0.0)),
            "kinetic_energy_when_lowered": kinetic_energy_before(rec, change_times),
            "contact": rec.scene.get("contact", {}),
            "simulated_time": rec.end_time(), **s.as_dict()}


PROFILE_ABOVE_PILE = 3.0  # [d] of bins kept above the pile's mean height
TRACE_BLOCK = 0.5  # [tau]


def block_means(t, x, block):
    """(block start times, means of x) over consecutive blocks of `block` [tau]."""
    t, x = np.asarray(t, dtype=float), np.asarray(x, dtype=float)
    index = np.floor((t - t[0]) / block + 1e-9).astype(int)
    counts = np.bincount(index)
    sums = np.bincount(index, weights=x)
    full = counts > 0
    return t[0] + block * np.flatnonzero(full), sums[full] / counts[full]


def profiles_point_summary(point, recording):
    rec = open_recording(recording)
    summary = steady_of(point, rec)
    start, end = summary["window"]
    top = summary["height"]["mean"] + PROFILE_ABOVE_PILE
    try:
        summary["profile"] = average_profiles(rec, start, end).as_dict(top)
    except ValueError as e:  # too few frames: said in the summary, not hidden
        summary["profile"] = None
        summary["profile_problem"] = str(e)
    t = rec.traces["time"]
    times, ke = block_means(t, rec.traces["kinetic_energy_per_particle"], TRACE_BLOCK)
    _, vx = block_means(t, rec.traces["mean_velocity_x"], TRACE_BLOCK)
    # What else a slow drift of the flow could follow: the pile's height and
    # how many contacts hold it (touching pairs, base included, per mobile particle).
    _, height = block_means(t, rec.traces["height"], TRACE_BLOCK)
    contacts = np.asarray(rec.traces["contact_count"], dtype=float) / np.asarray(rec.traces["mobile_count"], dtype=float)
    _, contacts = block_means(t, contacts, TRACE_BLOCK)
    summary["trace"] = {"block": TRACE_BLOCK, "start_time": significant(times, 6),
                        "kinetic_energy_per_particle": significant(ke, 5), "mean_velocity_x": significant(vx, 5),
                        "height": significant(height, 6), "contacts_per_particle": significant(contacts, 5)}
    try:
        ends, shear, normal = bulk_stress_series(rec, summary["height"]["mean"])
        summary["bulk_stress"] = {"end_time": significant(ends, 6), "shear": significant(shear, 5),
                                  "normal": significant(normal, 5)}
        _, phi = bulk_volume_fraction_series(rec, summary["height"]["mean"])
        summary["bulk_volume_fraction_frames"] = {"end_time": significant(ends, 6), "mean": significant(phi, 5)}
    except ValueError as e:
        summary["bulk_stress_problem"] = str(e)
    return summary


TRANSIENT_NATIVE = (-2.0, 10.0)  # [tau] around the change kept frame by frame
TRANSIENT_BLOCK = 5.0            # [tau] blocks after that
TRANSIENT_TRACE_EVERY = 0.1      # [tau]


def significant(values, digits=4):
    """`values` (nested lists) rounded to `digits` significant digits, None for NaN."""
    if isinstance(values, (list, tuple, np.ndarray)):
        return [significant(v, digits) for v in values]
    v = float(values)
    return None if not np.isfinite(v) else float(f"{v:.{digits}g}")


def command_wall_span(rec):
    """(wall seconds, simulated tau) from the recording's first to its last command."""
    timed = [c for c in rec.commands if c.wall_time_ns is not None]
    if len(timed) < 2:
        return None
    wall = np.array([c.wall_time_ns for c in timed], dtype=float) * 1e-9
    step = np.array([c.applied_step for c in timed], dtype=float)
    return {"seconds": float(wall.max() - wall.min()), "tau": float((step.max() - step.min()) * rec.time_step)}


def transient_summary(point, recording):
    rec = open_recording(recording)
    t = np.asarray(rec.traces["time"], dtype=float)
    changes = rec.tilt_changes()
    # A fork starts at its source's last step with its own (lower) tilt: the
    # change is the recording's start.
    change = changes[-1][0] if changes else float(t[0])
    tilt_after = rec.tilt_at(change + 1e-6)
    tilt_before = rec.tilt_at(change - 1e-6) if changes else None
    t0 = np.asarray(rec.profiles["start_time"], dtype=float)
    t1 = np.asarray(rec.profiles["end_time"], dtype=float)
    near = (t0 >= change + TRANSIENT_NATIVE[0] - 1e-9) & (t1 <= change + TRANSIENT_NATIVE[1] + 1e-9)
    if not near.any():
        raise ValueError(f"{recording}: no profile frame within {TRANSIENT_NATIVE} tau of the change at {change:g} tau")
    native = np.append(t0[near], t1[near][-1])  # each frame its own block
    blocks = np.arange(native[-1] + TRANSIENT_BLOCK, rec.end_time() + TRANSIENT_BLOCK, TRANSIENT_BLOCK)
    starts, ends, counts, z, profiles = frames_in_blocks(rec, np.concatenate([native, blocks]),
                                                         ("volume_fraction", "velocity_x", "temperature",
                                                          "temperature_x"))
    keep = z <= float(np.max(rec.traces["height"])) + PROFILE_ABOVE_PILE
    step = max(1, int(round(TRANSIENT_TRACE_EVERY / float(np.median(np.diff(t))))))
    traces = {k: significant(np.asarray(rec.traces[k], dtype=float)[::step], 6)
              for k in ("time", "kinetic_energy_per_particle", "mean_velocity_x", "height", "max_overlap_ratio")}
    return {
        "campaign": "transient", "point": point, "settings": settings_of(rec), "contact": rec.scene.get("contact", {}),
        "change_time": change, "tilt_before": tilt_before, "tilt_after": tilt_after,
        # The level below which the service called the run at rest (its scene's flow criteria).
        "rest_kinetic_energy": rest_kinetic_energy(rec.scene),
        "samples_per_frame": int(np.median(rec.profiles["samples"])),
        # What the run cost: wall seconds between its first and its last
        # recorded command, and the simulated tau between them.
        "wall_time": command_wall_span(rec),
        "traces": traces,
        "profiles": {"start_time": significant(starts, 8), "end_time": significant(ends, 8),
                     "frames": counts.tolist(), "z": significant(z[keep], 6),
                     **{q: significant(v[:, keep]) for q, v in profiles.items()}},
        "simulated_time": rec.end_time(),
    }


def flowline_summary(point, recording):
    rec = open_recording(recording)
    segments = tilt_segments(rec)
    summary = {
        "campaign": "flowline", "point": point,
        "settings": settings_of(rec),
        "contact": rec.scene.get("contact", {}),
        "segments": [s.__dict__ for s in segments],
        "simulated_time": rec.end_time(),
    }
    try:
        b = stop_bracket([(s.tilt, s.stopped) for s in segments])
        summary["bracket"] = {"stopped": b.stopped, "flowing": b.flowing, "middle": b.middle, "error": b.error}
    except ValueError as e:
        summary["bracket"] = None
        summary["bracket_problem"] = str(e)
    rest = [s for s in segments if s.stopped]
    summary["height_at_rest"] = rest[-1].height if rest else None
    return summary


# theta_m: flow is bulk motion that lasts, not a surface rattle. The onset is
# the tilt from which the kinetic energy per particle stays above a level for
# ONSET_SUSTAINED tau; two levels show how much the choice matters.
ONSET_LEVELS = criteria.ONSET_LEVELS  # [m g d]
ONSET_SUSTAINED = criteria.ONSET_SUSTAINED  # [tau]


def onset_summary(point, recording):
    """A static pile tilted slowly: its static height (over the rest since the
    last tilt before the ramp), the last ramp (the one up), the tilt of
    first motion (above the run's rest level for 3 samples) and
    theta_m at each ONSET_LEVELS (None when it never started), both counted
    from the first moment the pile is at rest on the ramp."""
    rec = open_recording(recording)
    t = np.asarray(rec.traces["time"], dtype=float)
    ke = np.asarray(rec.traces["kinetic_energy_per_particle"], dtype=float)
    tilt = rec.tilt_series(t)
    ramps = [c for c in rec.commands if c.kind == "set_tilt" and "ramp_rate_deg_per_tau" in c.request["set_tilt"]]
    if not ramps:
        raise ValueError(f"{recording}: no tilt ramp, nothing to take theta_m from")
    # The last ramp is the one up to the onset (onset_flowed.toml first ramps
    # a flowing pile down to rest).
    ramp = ramps[-1]
    ramp_at = ramp.applied_step * rec.time_step
    sample_dt = float(np.median(np.diff(t)))
    sustained = max(1, int(round(ONSET_SUSTAINED / sample_dt)))
    # The static height: over the rest before the ramp, since the last tilt
    # command before it (onset.toml: the 5 tau at 15 deg).
    changes = [c.applied_step * rec.time_step for c in rec.commands
               if c.kind == "set_tilt" and c.applied_step * rec.time_step < ramp_at]
    before = (t < ramp_at) & (t >= (max(changes) if changes else -np.inf))
    # Motion left over from the step to the ramp's start (the pile settling
    # after an instant tilt) is not the onset: the ramp counts from the first
    # sample at which the pile is at rest on it.
    rest_level = rest_kinetic_energy(rec.scene)
    settled = np.flatnonzero((t >= ramp_at) & (ke < rest_level))
    on_ramp = t >= (t[settled[0]] if settled.size else np.inf)
    return {
        "campaign": "onset", "point": point, "settings": settings_of(rec), "contact": rec.scene.get("contact", {}),
        "ramp": {"start_time": ramp_at, "start_tilt": float(rec.tilt_series([ramp_at])[0]),
                 "rate_deg_per_tau": float(ramp.request["set_tilt"]["ramp_rate_deg_per_tau"]),
                 "target": float(ramp.request["set_tilt"]["tilt_deg"])},
        "static_height": float(np.mean(rec.traces["height"][before])) if before.any() else None,
        "settled_on_ramp_tilt": float(tilt[settled[0]]) if settled.size else None,
        "first_motion_tilt": onset_tilt(tilt[on_ramp], ke[on_ramp], rest_level),
        "theta_m": {f"{level:g}": onset_tilt(tilt[on_ramp], ke[on_ramp], level, sustained) for level in ONSET_LEVELS},
        "sustained_tau": ONSET_SUSTAINED,
        "kinetic_end": float(ke[-1]),
        "simulated_time": rec.end_time(),
    }


def sweep_summary(point, recording):
    """A pile swept slowly up and down in tilt: its traces in TRACE_BLOCK
    means and the bulk's stress frame by frame (bulk_stress_series, the bulk
    of the pile's median height), each frame with the lowest and highest
    tilt its steps integrated with."""
    rec = open_recording(recording)
    t = np.asarray(rec.traces["time"], dtype=float)
    height = float(np.median(rec.traces["height"]))
    trace = {"block": TRACE_BLOCK}
    for key, series in (("tilt_deg", rec.tilt_series(t)), ("kinetic_energy_per_particle", None),
                        ("mean_velocity_x", None), ("height", None)):
        starts, means = block_means(t, rec.traces[key] if series is None else series, TRACE_BLOCK)
        trace[key] = significant(means, 6)
    trace["start_time"] = significant(starts, 7)  # the same blocks for every series
    ends, shear, normal = bulk_stress_series(rec, height)
    pr = rec.profiles
    return {"campaign": "sweep", "point": point, "settings": settings_of(rec), "contact": rec.scene.get("contact", {}),
            "rest_kinetic_energy": rest_kinetic_energy(rec.scene), "height": height,
            "simulated_time": rec.end_time(), "trace": trace,
            "bulk_stress": {"end_time": significant(ends, 7), "shear": significant(shear, 6),
                            "normal": significant(normal, 6),
                            "min_tilt_deg": significant(np.asarray(pr["min_tilt_deg"], dtype=float), 6),
                            "max_tilt_deg": significant(np.asarray(pr["max_tilt_deg"], dtype=float), 6)}}


KINDS = {"flowline": flowline_summary, "steady": steady_point_summary, "profiles": profiles_point_summary,
         "onset": onset_summary, "sweep": sweep_summary, "transient": transient_summary}


def write_summary(kind, point, recording, out_path):
    if kind not in KINDS:
        raise ValueError(f"summarize: unknown summary kind '{kind}' (expected {', '.join(KINDS)})")
    summary = KINDS[kind](point, recording)
    summary["definitions"] = DEFINITIONS  # which definitions of the measures made it (chute.analysis.measures)
    out = pathlib.Path(out_path)
    tmp = out.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(summary, indent=1, sort_keys=True) + "\n")
    tmp.replace(out)  # never a half-written summary
    return summary


if __name__ == "__main__":
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    write_summary(*sys.argv[1:])
