"""Fronts in depth profiles, for the start and the end of flow (Silbert et
al. 2003, section VI): the thermalisation front that rises from the base
when a static pile starts to flow, the trapping front that rises from the
base when a flow stops; and the settled pile's breathing, and when a pile
comes to rest. z is the height of a bin's centre above the base surface [d].
"""
from dataclasses import dataclass

import numpy as np
from scipy import stats


def layer_top(z, mask):
    """The top [d] of the run of True bins that starts at the lowest bin in the
    pile (z >= 0) and goes up without a gap: a layer counted from the base.
    0 when the lowest bin is False. Bins are of equal width."""
    z = np.asarray(z, dtype=float)
    mask = np.asarray(mask, dtype=bool)
    width = float(z[1] - z[0])
    top = 0.0
    for i in np.flatnonzero(z >= 0):
        if not mask[i]:
            break
        top = float(z[i]) + 0.5 * width
    return top


def hot_front(z, temperature_x, height, fraction):
    """The thermalisation front: the top of the layer from the base whose T_x is
    at least `fraction` of the largest T_x in the pile (0 <= z <= height)."""
    z, tx = np.asarray(z, dtype=float), np.nan_to_num(np.asarray(temperature_x, dtype=float))
    pile = (z >= 0) & (z <= height)
    return layer_top(z, tx >= fraction * tx[pile].max())


def trapped_front(z, velocity_x, level):
    """The trapping front: the top of the layer from the base whose |v_x| is
    below `level` (bins without particles count as moving)."""
    v = np.nan_to_num(np.asarray(velocity_x, dtype=float), nan=np.inf)
    return layer_top(z, np.abs(v) < level)


@dataclass(frozen=True)
class FrontSpeed:
    speed: float   # d / tau
    error: float   # the regression's standard error
    frames: int    # frames the line goes through


def front_speed(times, fronts, height, low=1.0, high=0.9):
    """A straight line through the front heights while the front lies strictly
    between `low` d (the base layer) and `high` x height; None with fewer than
    3 such frames."""
    times, fronts = np.asarray(times, dtype=float), np.asarray(fronts, dtype=float)
    moving = (fronts > low) & (fronts < high * height)
    if moving.sum() < 3:
        return None
    fit = stats.linregress(times[moving], fronts[moving])
    return FrontSpeed(float(fit.slope), float(fit.stderr), int(moving.sum()))


def rest_time(t, mean_velocity_x, still, still_for):
    """The first time from which |mean v_x| stays below `still` for `still_for`
    (within the series); None when the pile never comes to rest so. The mean
    v_x and not the kinetic energy: a settled pile's breathing keeps its
    kinetic energy above a rest level while nothing flows."""
    t, v = np.asarray(t, dtype=float), np.abs(np.asarray(mean_velocity_x, dtype=float))
    below = v < still
    for i in np.flatnonzero(below):
        if t[-1] < t[i] + still_for:
            return None
        if below[(t >= t[i]) & (t <= t[i] + still_for)].all():
            return float(t[i])
    return None


@dataclass(frozen=True)
class Breathing:
    kinetic_mean: float   # [m g d] per particle
    kinetic_max: float
    swing: float          # max - min of the height [d]
    period: float         # of the height's strongest Fourier component [tau]
    span: float           # tau of series


def breathing(t, height, kinetic_energy):
    """A settled pile's vertical breathing from its height and kinetic-energy
    traces (evenly sampled); None with fewer than 4 tau of series."""
    t, h, ke = (np.asarray(a, dtype=float) for a in (t, height, kinetic_energy))
    if t.size < 8 or t[-1] - t[0] < 4.0:
        return None
    spectrum = np.abs(np.fft.rfft(h - h.mean()))
    freqs = np.fft.rfftfreq(h.size, d=float(np.median(np.diff(t))))
    k = 1 + int(np.argmax(spectrum[1:]))
    return Breathing(float(ke.mean()), float(ke.max()), float(h.max() - h.min()), float(1.0 / freqs[k]),
                     float(t[-1] - t[0]))
