"""One point's recording reduced to the small summary that is committed.

    /usr/bin/python3 campaigns/summarize.py KIND POINT RECORDING.h5 OUT.json

KIND "steady": the averages of chute.steady over the run's last two thirds
(depth-averaged and surface v_x, height, bulk phi, kinetic energy, each
with its block-averaged error and correlation time) and the flow state.

For the flow line: the pile's tilt segments (tilt, whether and when it came
to rest, its kinetic energy at the end, its height) and the bracket of
theta_r between the highest tilt that stopped and the lowest that flowed.
The settings that made it (scene, preset, time step, seed) go with it.
"""
import json
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / "client" / "python"))

from chute.flowline import stop_bracket, tilt_segments  # noqa: E402
from chute.recording import open_recording  # noqa: E402
from chute.steady import steady_summary  # noqa: E402

SETTINGS = ("length_x", "length_y", "pile_count", "seed", "base", "accuracy", "time_step", "skin",
            "polydispersity", "trace_interval")
INTEGERS = ("pile_count", "seed", "trace_interval")  # 64-bit integers are strings in proto3 JSON


def settings_of(rec):
    return {k: int(rec.scene[k]) if k in INTEGERS and k in rec.scene else rec.scene.get(k) for k in SETTINGS}


def steady_point_summary(point, recording):
    rec = open_recording(recording)
    s = steady_summary(rec)
    return {"campaign": "steady", "point": point, "settings": settings_of(rec),
            "tilt_deg": float(rec.scene.get("tilt_deg", 0.0)), "contact": rec.scene.get("contact", {}),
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


KINDS = {"flowline": flowline_summary, "steady": steady_point_summary}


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
