"""Fronts in depth profiles, for the start and the end of flow (Silbert et
al. 2003, section VI): the melting plug's bottom and the T_x peak (the
heat front) that rise from the base when a static pile starts to flow, the
trapping front that rises from the base when a flow stops; and the settled pile's breathing, and when a pile
comes to rest. z is the height of a bin's centre above the base surface [d].
"""
from dataclasses import dataclass

import numpy as np
from scipy import stats

from chute.analysis import criteria, measures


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


def front_speed(times, fronts, height, low=1.0, high=0.9, resolution=0.0):
    """A straight line through the front heights while the front lies strictly
    between `low` d (the base layer) and `high` x height; None with fewer than
    3 such frames. The error is the regression's, but not below what the
    fronts' `resolution` [d] (a bin) allows over the span of the frames: a
    few frames on a grid of bins can lie on a line exactly."""
    times, fronts = np.asarray(times, dtype=float), np.asarray(fronts, dtype=float)
    moving = (fronts > low) & (fronts < high * height)
    if moving.sum() < 3:
        return None
    fit = stats.linregress(times[moving], fronts[moving])
    span = float(times[moving].max() - times[moving].min())
    return FrontSpeed(float(fit.slope), max(float(fit.stderr), resolution / span), int(moving.sum()))


def rest_time(t, mean_velocity_x, still_speed=criteria.STILL_SPEED, window=criteria.STILL_WINDOW):
    """The first time at which the pile has been still over the `window`
    before it (the end of the first of measures.still_windows):
    when the service's flow state first says at rest whatever the kinetic
    energy. None when that never happens within the series. The mean v_x
    and not the kinetic energy: an arrested pile that rings keeps its
    kinetic energy above a rest level while nothing flows."""
    for _, last in measures.still_windows(t, mean_velocity_x, still_speed, window):
        return float(np.asarray(t, dtype=float)[last])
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


def drift_variance(velocity_x):
    """Each frame's share of T_x that is not thermal: the spread of the mean
    velocity while it drifts within the frame. A frame's T_x is <v_x^2> -
    <v_x>^2 over all its samples, so a bin whose mean velocity grows by dv
    across the frame adds dv^2 / 12 (a uniform drift) to it. dv is taken
    from the neighbouring frames (centred, one-sided at the ends), bin by
    bin. `velocity_x` is frames x bins, the frames evenly spaced."""
    v = np.asarray(velocity_x, dtype=float)
    if v.shape[0] < 2:
        return np.zeros_like(v)
    dv = np.gradient(v, axis=0)  # per frame: centred inside, one-sided at the ends
    return dv ** 2 / 12.0


def plug_bottom(z, velocity_x, height, surface_velocity, within=criteria.PLUG_WITHIN):
    """The bottom [d] of the plug: the layer from the free surface down that
    moves within `within` of the surface velocity. Below it the pile shears;
    at the start of flow that boundary is the front the paper's plug melts
    from. `height` when there is no plug, 0 when the whole pile is one."""
    z, v = np.asarray(z, dtype=float), np.asarray(velocity_x, dtype=float)
    if surface_velocity <= 0:
        return float(height)
    inside = np.flatnonzero((z >= 0) & (z <= height))[::-1]  # from the top down
    bottom = float(height)
    width = float(z[1] - z[0])
    for i in inside:
        if not np.isfinite(v[i]) or v[i] < (1.0 - within) * surface_velocity:
            break
        bottom = float(z[i]) - 0.5 * width
    return max(bottom, 0.0)


def temperature_peak(z, temperature_x, height, below_surface=3.0):
    """The height [d] of the largest T_x inside the pile, away from the free
    surface's hot, dilute layer (0.5 d <= z <= height - below_surface): at the
    start of flow, the heat front travelling up the pile."""
    z, tx = np.asarray(z, dtype=float), np.nan_to_num(np.asarray(temperature_x, dtype=float), nan=-np.inf)
    inside = np.flatnonzero((z >= 0.5) & (z <= height - below_surface))
    return float(z[inside[np.argmax(tx[inside])]])
