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
    wall_time_ns: int = None  # when the server accepted it (Unix ns), where the file has it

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
    units: dict = field(default_factory=dict)         # series name -> its unit, from the file ("1": a number)
    descriptions: dict = field(default_factory=dict)  # series name -> what it is, from the file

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

    def _tilt_pieces(self):
        """(from time, start tilt, target, rate or None) for the scene's tilt and
        each tilt command: a ramp runs from the tilt in force at its command,
        at its rate, clamped at its target, as the service applies it."""
        tilt0 = float(self.scene.get("tilt_deg", 0.0))
        pieces = [(0.0, tilt0, tilt0, None)]
        for c in self.commands:
            if c.kind != "set_tilt":
                continue
            at = c.applied_step * self.time_step
            rate = c.request["set_tilt"].get("ramp_rate_deg_per_tau")
            pieces.append((at, _piece_value(pieces[-1], at), float(c.request["set_tilt"].get("tilt_deg", 0.0)),
                           None if rate is None else float(rate)))
        return pieces

    def applied_tilts(self):
        """(time, tilt_deg) of the trace samples: the tilt each sample's step
        integrated with, as the run applied it (ramps included); None for a
        recording made before the traces carried it."""
        tilt = self.traces.get("tilt_deg")
        if tilt is None or len(tilt) == 0 or not np.all(np.isfinite(tilt)):
            return None
        return np.asarray(self.traces["time"], dtype=float), np.asarray(tilt, dtype=float)

    def tilt_series(self, times):
        """The tilt [deg] the run integrated with at each of `times` [tau].

        From the traces' applied tilts where the recording has them: at a
        time, the tilt of the first sample at or after it (the steps up to a
        sample integrate with its tilt), so a change shows at the trace
        interval's resolution. Recordings made before the traces carried the
        tilt replay the commands instead (a command applied at time t counts
        from t on; a ramp from its command at its rate to its target)."""
        times = np.asarray(times, dtype=float)
        applied = self.applied_tilts()
        if applied is not None:
            t, tilt = applied
            which = np.minimum(np.searchsorted(t, times - 1e-9, side="left"), t.size - 1)
            return tilt[which]
        pieces = self._tilt_pieces()
        starts = np.array([p[0] for p in pieces])
        which = np.searchsorted(starts, times + 1e-9, side="right") - 1
        return np.array([_piece_value(pieces[max(k, 0)], t) for k, t in zip(which, times)])

    def tilt_at(self, time):
        """The tilt [deg] in force at `time` [tau]."""
        return float(self.tilt_series([time])[0])

    def start_time(self):
        """The time the recorded run starts from [tau]: 0 for a run from its
        pour, the state's time for a fork (its first trace sample less one
        trace interval)."""
        t = np.asarray(self.traces.get("time", []), dtype=float)
        if t.size < 2:
            return 0.0
        start = float(t[0] - (t[1] - t[0]))
        return start if start > 0.5 * (t[1] - t[0]) else 0.0

    def end_time(self):
        """The time of the last trace sample, or of a stop command if that is later."""
        t = float(self.traces["time"][-1]) if len(self.traces.get("time", [])) else 0.0
        stops = [c.applied_step * self.time_step for c in self.commands if c.kind == "stop"]
        return max([t] + stops)


def _piece_value(piece, t):
    at, start, target, rate = piece
    if rate is None:
        return target
    moved = rate * max(0.0, t - at)
    return min(start + moved, target) if target >= start else max(start - moved, target)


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
        groups = [("traces", rec.traces)] + ([("profiles", rec.profiles)] if "profiles" in f else [])
        for group, out in groups:
            for name, data in f[group].items():
                out[name] = np.asarray(data[()])
                for attr, into in (("units", rec.units), ("description", rec.descriptions)):
                    if attr in data.attrs:
                        into[name] = _text(data.attrs[attr])
        steps = f["commands/applied_step"][()]
        requests = f["commands/request"][()]
        walls = f["commands/wall_time_unix_ns"][()] if "commands/wall_time_unix_ns" in f else [None] * len(steps)
        rec.commands = [Command(int(s), json.loads(_text(r)), None if w is None else int(w))
                        for s, r, w in zip(steps, requests, walls)]
    return rec
