"""Depth profiles averaged over a window of frames, with an error bar per bin.

A recording's /profiles holds one frame per window of the run (each frame
already averages its samples over the base area). Successive frames of a
flow are correlated, so each bin's mean over the frames gets its error by
block averaging (chute.analysis.stats), as the traces' averages do. The stress ratio
-sigma_xz / sigma_zz uses the whole stress (contact plus kinetic) and is
averaged frame by frame (as is the shear stress -sigma_xz, for the
rheology); frames whose bin holds no normal stress (above the
pile) do not count for that bin.

A bin's series is short (a hundred or so frames), so its blocks go down to
8 (chute.analysis.stats' default is 16) to reach block lengths past the correlation
time. The errors are right for frames about as correlated as the flow
rule's (inefficiency ~3, python/tests/test_profile_average.py); frames
correlated over 10-20 of them would get errors 20-35 % short.
"""
from dataclasses import dataclass

import numpy as np

from chute.analysis.measures import bulk_bins
from chute.analysis.profiles import stress_ratio
from chute.analysis.stats import block_average

# The profiles of the paper's figures 3, 4, 5 and 6.
QUANTITIES = ("volume_fraction", "velocity_x", "strain_rate", "temperature", "temperature_x")


def total_stress(profiles, component):
    """The whole stress (contact plus kinetic) of every frame and bin, e.g. "xz"."""
    return (np.asarray(profiles[f"stress_contact_{component}"], dtype=float)
            + np.asarray(profiles[f"stress_kinetic_{component}"], dtype=float))


def frame_stress_ratio(profiles):
    """-sigma_xz / sigma_zz of every frame and bin (NaN where sigma_zz <= 0)."""
    zz = total_stress(profiles, "zz")
    # The engine counts compression positive: sigma_zz > 0 inside the pile.
    return np.where(zz > 0.0, stress_ratio(total_stress(profiles, "xz"), zz), np.nan)


def common_bins(z_rows, what):
    """One grid for frames whose bins are the same bins, some frames holding
    more of them than others (a restart made the profiler again over a
    taller pile; the shorter frames are padded with NaN): the union of the
    bin centres and a function that puts a frames x bins array on it (NaN
    where a frame has no such bin). A ValueError("<what>: the profile bins
    change ...") where the frames' bins are not one grid (shifted, or of
    another width)."""
    rows = [np.asarray(r, dtype=float) for r in z_rows]
    valid = [np.flatnonzero(np.isfinite(r)) for r in rows]
    centres = [r[v] for r, v in zip(rows, valid)]
    union = np.unique(np.concatenate(centres))
    widths = {float(w) for c in centres for w in np.diff(c)} | {float(w) for w in np.diff(union)}
    if len(widths) > 1:
        raise ValueError(f"{what}: the profile bins change (bin spacings {sorted(widths)})")
    columns = [np.searchsorted(union, c) for c in centres]

    def place(values):
        values = np.asarray(values, dtype=float)
        out = np.full((len(rows), union.size), np.nan)
        for k, (v, c) in enumerate(zip(valid, columns)):
            out[k, c] = values[k, v]
        return out

    return union, place


@dataclass(frozen=True)
class AveragedProfile:
    window: tuple       # (start of the first frame, end of the last) [tau]
    frames: int
    frame_length: float  # spacing of the frames [tau]
    z: np.ndarray       # bin centres above the base surface [d]
    mean: dict          # quantity -> per-bin mean
    error: dict         # quantity -> per-bin standard error (NaN where it cannot be had)

    def as_dict(self, top):
        """The bins with centres up to `top` [d], as lists for a JSON summary."""
        keep = self.z <= top

        def listed(a):
            return [None if not np.isfinite(x) else float(x) for x in a[keep]]

        return {"window": list(self.window), "frames": self.frames, "frame_length": self.frame_length,
                "z": listed(self.z), "mean": {q: listed(m) for q, m in self.mean.items()},
                "error": {q: listed(e) for q, e in self.error.items()}}


def _bin_average(series, dt):
    """(mean, error) of one bin's frames; (NaN, NaN) with fewer than 32 finite frames."""
    x = series[np.isfinite(series)]
    if x.size < 32:
        return np.nan, np.nan
    b = block_average(x, dt=dt, min_blocks=8)
    return b.mean, b.error


def average_profiles(recording, start, end=np.inf, quantities=QUANTITIES):
    """The profiles of the frames that lie wholly in [start, end] [tau], averaged
    bin by bin, plus "shear_stress" (-sigma_xz) and "stress_ratio". A ValueError when fewer than 32 frames
    lie there or their bins are not one grid (common_bins: frames that hold
    more of the same bins are put on their union)."""
    pr = recording.profiles
    if "z" not in pr or not len(pr["z"]):
        raise ValueError(f"{recording.path}: no profile frames")
    t0 = np.asarray(pr["start_time"], dtype=float)
    t1 = np.asarray(pr["end_time"], dtype=float)
    frames = np.flatnonzero((t0 >= start - 1e-9) & (t1 <= end + 1e-9))
    if frames.size < 32:
        raise ValueError(f"{recording.path}: {frames.size} profile frames in [{start:g}, {end:g}] tau, need 32")
    z, place = common_bins([pr["z"][k] for k in frames], f"{recording.path} inside [{start:g}, {end:g}] tau")
    # A frame's start and end are its first and last samples' times, so the
    # spacing of the frames is the length of one.
    frame_length = float(np.median(np.diff(t1[frames])))
    series = {q: place(np.asarray(pr[q], dtype=float)[frames]) for q in quantities}
    series["shear_stress"] = place(-total_stress(pr, "xz")[frames])
    series["stress_ratio"] = place(frame_stress_ratio(pr)[frames])
    mean, error = {}, {}
    for q, s in series.items():
        pairs = [_bin_average(s[:, i], frame_length) for i in range(z.size)]
        mean[q] = np.array([m for m, _ in pairs])
        error[q] = np.array([e for _, e in pairs])
    return AveragedProfile((float(t0[frames[0]]), float(t1[frames[-1]])), int(frames.size), frame_length, z, mean,
                           error)


def frames_in_blocks(recording, edges, quantities=QUANTITIES):
    """The profile frames grouped into the time blocks [edges[k], edges[k+1]]
    [tau] and averaged frame by frame in each (frames that lie wholly in a
    block count; empty blocks are left out), for transients: the start and
    the end of flow. Returns (starts, ends, frames per block, z, {quantity:
    blocks x bins}), with "stress_ratio" among the quantities."""
    pr = recording.profiles
    if "z" not in pr or not len(pr["z"]):
        raise ValueError(f"{recording.path}: no profile frames")
    t0 = np.asarray(pr["start_time"], dtype=float)
    t1 = np.asarray(pr["end_time"], dtype=float)
    z, place = common_bins(pr["z"], f"{recording.path} during the run")
    series = {q: place(pr[q]) for q in quantities}
    series["stress_ratio"] = place(frame_stress_ratio(pr))
    starts, ends, counts, rows = [], [], [], {q: [] for q in series}
    for a, b in zip(edges[:-1], edges[1:]):
        inside = np.flatnonzero((t0 >= a - 1e-9) & (t1 <= b + 1e-9))
        if not inside.size:
            continue
        starts.append(float(t0[inside[0]]))
        ends.append(float(t1[inside[-1]]))
        counts.append(int(inside.size))
        for q, s in series.items():
            block = s[inside]
            finite = np.isfinite(block).sum(axis=0)
            with np.errstate(invalid="ignore"):
                rows[q].append(np.where(finite > 0, np.nansum(block, axis=0) / np.maximum(finite, 1), np.nan))
    return np.array(starts), np.array(ends), np.array(counts), z, {q: np.array(r) for q, r in rows.items()}


def _bulk_series(recording, height, frame_rows):
    """(frames' end times, {name: the bulk's mean of each row of frame_rows[name]})
    over measures.bulk_bins of each frame's own bins, NaN where a frame has
    none; a ValueError when the recording has no frames or no frame has a
    bulk bin."""
    pr = recording.profiles
    if "z" not in pr or not len(pr["z"]):
        raise ValueError(f"{recording.path}: no profile frames")
    rows = {name: rows(pr) for name, rows in frame_rows.items()}
    out = {name: [] for name in rows}
    for k, z in enumerate(np.asarray(pr["z"], dtype=float)):
        inside = bulk_bins(z, height) & np.isfinite(z)
        for name, values in rows.items():
            out[name].append(float(values[k][inside].mean()) if inside.any() else np.nan)
    if not any(np.isfinite(v).any() for v in out.values()):
        raise ValueError(f"{recording.path}: no frame has a bin in the bulk of a {height:g} d pile")
    return np.asarray(pr["end_time"], dtype=float), {name: np.array(v) for name, v in out.items()}


def bulk_stress_series(recording, height):
    """Frame by frame, the bulk's mean whole stress of a pile of `height` [d]
    (measures.bulk_bins of each frame's own bins): (the frames' end times
    [tau], -sigma_xz, sigma_zz) [m g / d^2], for the stress's fluctuations
    in time. A ValueError when the recording has no frames or no frame has
    a bulk bin."""
    ends, series = _bulk_series(recording, height, {"shear": lambda pr: -total_stress(pr, "xz"),
                                                    "normal": lambda pr: total_stress(pr, "zz")})
    return ends, series["shear"], series["normal"]


def bulk_volume_fraction_series(recording, height):
    """Frame by frame, the bulk's mean volume fraction of a pile of `height`
    [d], over the same bins as bulk_stress_series: (the frames' end times
    [tau], phi)."""
    ends, series = _bulk_series(recording, height,
                                {"phi": lambda pr: np.asarray(pr["volume_fraction"], dtype=float)})
    return ends, series["phi"]
