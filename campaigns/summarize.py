"""One point's recording reduced to the small summary that is committed.

    /usr/bin/python3 campaigns/summarize.py CAMPAIGN POINT RECORDING.h5 OUT.json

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

SETTINGS = ("length_x", "length_y", "pile_count", "seed", "base", "accuracy", "time_step", "skin",
            "polydispersity", "trace_interval")
INTEGERS = ("pile_count", "seed", "trace_interval")  # 64-bit integers are strings in proto3 JSON


def flowline_summary(point, recording):
    rec = open_recording(recording)
    segments = tilt_segments(rec)
    summary = {
        "campaign": "flowline", "point": point,
        "settings": {k: int(rec.scene[k]) if k in INTEGERS and k in rec.scene else rec.scene.get(k)
                     for k in SETTINGS},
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


def write_summary(campaign, point, recording, out_path):
    if campaign != "flowline":
        raise ValueError(f"summarize: no summary is defined for campaign '{campaign}'")
    summary = flowline_summary(point, recording)
    out = pathlib.Path(out_path)
    tmp = out.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(summary, indent=1, sort_keys=True) + "\n")
    tmp.replace(out)  # never a half-written summary
    return summary


if __name__ == "__main__":
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    write_summary(*sys.argv[1:])
