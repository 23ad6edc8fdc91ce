"""One point's recording reduced to the small summary that is committed.

    /usr/bin/python3 campaigns/summarize.py KIND POINT RECORDING.h5 OUT.json

KIND "steady": the averages of chute.steady over the run's last two thirds
(depth-averaged and surface v_x, height, bulk phi, kinetic energy, each
with its block-averaged error and correlation time), the flow state, the
tilt over the window and the kinetic energy when the pile was lowered to it.

For the flow line: the pile's tilt segments (tilt, whether and when it came
to rest, its kinetic energy at the end, its height) and the bracket of
theta_r between the highest tilt that stopped and the lowest that flowed.
The settings that made it (scene, preset, time step, seed) go with it.

KIND "onset": a static pile tilted slowly (a ramp): its static height, the
tilt of its first motion and theta_m, the tilt from which it flows.
"""
import json
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / "client" / "python"))

import numpy as np  # noqa: E402

from chute.flowline import onset_tilt, stop_bracket, tilt_segments  # noqa: E402
from chute.recording import open_recording  # noqa: E402
from chute.steady import steady_summary  # noqa: E402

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
    rec = open_recording(recording)
    s = steady_summary(rec)
    start, end = s.window
    tilt = rec.tilt_at(start)
    change_times = [at for at, _ in rec.tilt_changes()]
    changes = [at for at in change_times if start < at < end]
    if changes:
        raise ValueError(f"{recording}: the tilt changes at {changes[0]:g} tau, inside the averaging window "
                         f"[{start:g}, {end:g}] tau")
    return {"campaign": "steady", "point": point, "settings": settings_of(rec),
            "tilt_deg": tilt, "start_tilt_deg": float(rec.scene.get("tilt_deg", 0.0)),
            "kinetic_energy_when_lowered": kinetic_energy_before(rec, change_times),
            "contact": rec.scene.get("contact", {}),
            "simulated_time": rec.end_time(), **s.as_dict()}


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
ONSET_LEVELS = (1e-3, 1e-2)  # [m g d]
ONSET_SUSTAINED = 5.0        # [tau]


def onset_summary(point, recording):
    """A static pile tilted slowly: its static height, the ramp, the tilt of
    first motion (above the rest level, 1e-4 m g d, for 3 samples) and
    theta_m at each ONSET_LEVELS (None when it never started), both counted
    from the first moment the pile is at rest on the ramp."""
    rec = open_recording(recording)
    t = np.asarray(rec.traces["time"], dtype=float)
    ke = np.asarray(rec.traces["kinetic_energy_per_particle"], dtype=float)
    tilt = rec.tilt_series(t)
    ramps = [c for c in rec.commands if c.kind == "set_tilt" and "ramp_rate_deg_per_tau" in c.request["set_tilt"]]
    if not ramps:
        raise ValueError(f"{recording}: no tilt ramp, nothing to take theta_m from")
    ramp_at = ramps[0].applied_step * rec.time_step
    sample_dt = float(np.median(np.diff(t)))
    sustained = max(1, int(round(ONSET_SUSTAINED / sample_dt)))
    before = t < ramp_at
    # Motion left over from the step to the ramp's start (the pile settling
    # after an instant tilt) is not the onset: the ramp counts from the first
    # sample at which the pile is at rest on it.
    rest_level = float(rec.scene.get("flow_criteria", {}).get("rest_kinetic_energy", 1e-4))
    settled = np.flatnonzero((t >= ramp_at) & (ke < rest_level))
    on_ramp = t >= (t[settled[0]] if settled.size else np.inf)
    return {
        "campaign": "onset", "point": point, "settings": settings_of(rec), "contact": rec.scene.get("contact", {}),
        "ramp": {"start_time": ramp_at, "start_tilt": float(rec.tilt_series([ramp_at])[0]),
                 "rate_deg_per_tau": float(ramps[0].request["set_tilt"]["ramp_rate_deg_per_tau"]),
                 "target": float(ramps[0].request["set_tilt"]["tilt_deg"])},
        "static_height": float(np.mean(rec.traces["height"][before])) if before.any() else None,
        "settled_on_ramp_tilt": float(tilt[settled[0]]) if settled.size else None,
        "first_motion_tilt": onset_tilt(tilt[on_ramp], ke[on_ramp], rest_level),
        "theta_m": {f"{level:g}": onset_tilt(tilt[on_ramp], ke[on_ramp], level, sustained) for level in ONSET_LEVELS},
        "sustained_tau": ONSET_SUSTAINED,
        "kinetic_end": float(ke[-1]),
        "simulated_time": rec.end_time(),
    }


KINDS = {"flowline": flowline_summary, "steady": steady_point_summary, "onset": onset_summary}


def write_summary(kind, point, recording, out_path):
    if kind not in KINDS:
        raise ValueError(f"summarize: unknown summary kind '{kind}' (expected {', '.join(KINDS)})")
    summary = KINDS[kind](point, recording)
    out = pathlib.Path(out_path)
    tmp = out.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(summary, indent=1, sort_keys=True) + "\n")
    tmp.replace(out)  # never a half-written summary
    return summary


if __name__ == "__main__":
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    write_summary(*sys.argv[1:])
