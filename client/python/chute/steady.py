"""Steady-flow averages of a recording, with block-averaged error bars.

For the flow rule (Fr against h / h_stop) and the phase diagram: over a
window at the end of a run, the depth-averaged velocity (the mean v_x of
all mobile particles: mass-weighted, Pouliquen's definition), the surface
velocity (v_x at the top of the pile, the paper's), the height, the bulk
volume fraction and the kinetic energy, each with its error and the
correlation time of its series; and whether the flow was at rest, steady
or still accelerating over the window.
"""
from dataclasses import asdict, dataclass

import numpy as np

from chute.profiles import bulk_bins
from chute.stats import block_average


@dataclass(frozen=True)
class Estimate:
    mean: float
    error: float
    correlation_time: float   # tau
    samples: int


def _estimate(series, dt):
    b = block_average(series, dt=dt)
    return Estimate(b.mean, b.error, b.correlation_time, b.samples)


def surface_velocity(z, phi, v_x, height, depth=2.0):
    """v_x averaged, weighted by the volume fraction, over the bins whose centres
    lie in the top `depth` of the pile: [height - depth, height]."""
    z, phi, v_x = (np.asarray(a, dtype=float) for a in (z, phi, v_x))
    top = (z >= height - depth) & (z <= height)
    w = phi[top]
    if not np.any(top) or w.sum() <= 0:
        raise ValueError(f"surface_velocity: no filled bin in [{height - depth:g}, {height:g}] d")
    return float(np.sum(w * v_x[top]) / w.sum())


def bulk_volume_fraction(z, phi, height, low=0.2, high=0.8):
    """The mean volume fraction of the bins between low h and high h."""
    inside = bulk_bins(z, height, low, high)
    phi = np.asarray(phi, dtype=float)
    if not np.any(inside):
        raise ValueError(f"bulk_volume_fraction: no bin in [{low * height:g}, {high * height:g}] d")
    return float(phi[inside].mean())


@dataclass(frozen=True)
class SteadySummary:
    window: tuple             # (start, end) [tau]
    state: str                # "at_rest", "steady", "intermittent", "accelerating" or "decelerating"
    kinetic_trend: float      # relative change of the kinetic energy over the window (linear fit)
    kinetic_fluctuation: float  # standard deviation / mean of the kinetic energy over the window
    mean_velocity: Estimate   # depth-averaged (all particles) v_x [sqrt(g d)]
    surface_velocity: object  # Estimate, or None when at rest or without profiles
    height: Estimate          # [d]
    kinetic_energy: Estimate  # per particle [m g d]
    bulk_volume_fraction: object  # Estimate, or None

    def as_dict(self):
        return asdict(self)


def steady_summary(recording, skip_fraction=1.0 / 3.0, rest_kinetic_energy=1e-4, trend_limit=0.25,
                   intermittent_fluctuation=0.5):
    """Averages over the run's last (1 - skip_fraction), which the campaign
    makes long enough to be past the approach to the steady state.

    The state says whether the averages describe a steady flow: at rest
    (mean kinetic energy below the rest level), accelerating or
    decelerating (the kinetic energy's fitted change over the window beyond
    `trend_limit` of its mean, the service's own criterion), intermittent
    (avalanche-like: the kinetic energy's standard deviation beyond
    `intermittent_fluctuation` of its mean, the paper's O(1) fluctuations
    and the service's avalanche criterion), else steady.
    """
    tr = recording.traces
    t = np.asarray(tr["time"], dtype=float)
    end = float(t[-1])
    start = end * skip_fraction
    inside = t >= start
    if inside.sum() < 32:
        raise ValueError(f"steady_summary: {inside.sum()} trace samples in [{start:g}, {end:g}] tau, need 32")
    dt = float(np.median(np.diff(t[inside])))
    ke = np.asarray(tr["kinetic_energy_per_particle"], dtype=float)[inside]
    ts = t[inside]
    slope = np.polyfit(ts - ts.mean(), ke, 1)[0]
    trend = float(slope * (ts[-1] - ts[0]) / ke.mean()) if ke.mean() > 0 else 0.0
    fluctuation = float(ke.std() / ke.mean()) if ke.mean() > 0 else 0.0
    if ke.mean() < rest_kinetic_energy:
        state = "at_rest"
    elif abs(trend) > trend_limit:
        state = "accelerating" if trend > 0 else "decelerating"
    elif fluctuation > intermittent_fluctuation:
        state = "intermittent"
    else:
        state = "steady"
    height = _estimate(np.asarray(tr["height"], dtype=float)[inside], dt)
    surface = phi_bulk = None
    pr = recording.profiles
    # A pile sunk into a coarse base's holes (height below 1 d over the base
    # spheres' tops) has no surface layer or bulk to speak of.
    if state != "at_rest" and height.mean >= 1.0 and "velocity_x" in pr and len(pr["velocity_x"]):
        frame_end = np.asarray(pr["end_time"], dtype=float)
        frames = np.flatnonzero(np.asarray(pr["start_time"], dtype=float) >= start - 1e-9)
        if frames.size >= 32:
            frame_dt = float(np.median(np.diff(frame_end[frames])))
            try:
                v_s = [surface_velocity(pr["z"][k], pr["volume_fraction"][k], pr["velocity_x"][k], height.mean)
                       for k in frames]
                phis = [bulk_volume_fraction(pr["z"][k], pr["volume_fraction"][k], height.mean) for k in frames]
                surface = _estimate(v_s, frame_dt)
                phi_bulk = _estimate(phis, frame_dt)
            except ValueError:
                # A pile lifted off into a dilute state has no dense top at its
                # mean height in some frames: no surface layer to speak of.
                surface = phi_bulk = None
    return SteadySummary((start, end), state, trend, fluctuation,
                         _estimate(np.asarray(tr["mean_velocity_x"], dtype=float)[inside], dt), surface, height,
                         _estimate(ke, dt), phi_bulk)
