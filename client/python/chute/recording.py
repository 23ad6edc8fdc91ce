"""Reading a recording (chutectl record, a campaign point, a protocol's record).

A recording is an HDF5 file with groups /traces, /profiles, /commands and
/status, one row per streamed message, and the run's scene as JSON in
/scene. Units are d = m = g = 1 (time in tau = sqrt(d/g)).
"""
import json
from dataclasses import dataclass, field

import h5py
import numpy as np


@dataclass
class Command:
    applied_step: int
    request: dict          # the request as JSON (proto3 JSON field names)

    @property
    def kind(self):
        """The request's one command field, e.g. 'set_tilt', 'hold', 'stop'."""
        kinds = [k for k in self.request if k != "at_step"]
        return kinds[0] if kinds else ""


@dataclass
class Recording:
    path: str
    scene: dict
    traces: dict = field(default_factory=dict)     # name -> 1-D array, one row per sample
    profiles: dict = field(default_factory=dict)   # name -> array (frames, or frames x bins)
    commands: list = field(default_factory=list)   # Command, in the order applied

    @property
    def time_step(self):
        """dt of the run [tau], from its scene (the engine's effective value)."""
        return float(self.scene["time_step"])

    def tilt_changes(self):
        """(time, tilt_deg) of every applied tilt command, in order."""
        dt = self.time_step
        out = []
        for c in self.commands:
            if c.kind == "set_tilt":
                out.append((c.applied_step * dt, float(c.request["set_tilt"].get("tilt_deg", 0.0))))
        return out

    def end_time(self):
        """The time of the last trace sample, or of a stop command if that is later."""
        t = float(self.traces["time"][-1]) if len(self.traces.get("time", [])) else 0.0
        stops = [c.applied_step * self.time_step for c in self.commands if c.kind == "stop"]
        return max([t] + stops)


def _text(value):
    return value.decode() if isinstance(value, bytes) else str(value)


def open_recording(path):
    """Reads the whole recording into numpy arrays. A ValueError names what is
    missing when the file is not a recording."""
    with h5py.File(path, "r") as f:
        for group in ("traces", "commands", "scene"):
            if group not in f:
                raise ValueError(f"{path}: not a recording (no /{group})")
        scene = json.loads(_text(f["scene"][()]))
        rec = Recording(path=str(path), scene=scene)
        for name, data in f["traces"].items():
            rec.traces[name] = np.asarray(data[()])
        if "profiles" in f:
            for name, data in f["profiles"].items():
                rec.profiles[name] = np.asarray(data[()])
        steps = f["commands/applied_step"][()]
        requests = f["commands/request"][()]
        rec.commands = [Command(int(s), json.loads(_text(r))) for s, r in zip(steps, requests)]
    return rec
