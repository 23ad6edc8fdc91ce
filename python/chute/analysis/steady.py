"""Steady-flow averages of a recording, with block-averaged error bars.

For the flow rule (Fr against h / h_stop) and the phase diagram: over a
window at the end of a run, the depth-averaged velocity (the mean v_x of
all mobile particles: mass-weighted, Pouliquen's definition), the surface
velocity (v_x at the top of the pile, the paper's), the height, the bulk
volume fraction and the kinetic energy, each with its error and the
correlation time of its series; and the flow state over the window. The
measures' definitions are chute.analysis.measures'.
"""
from dataclasses import asdict, dataclass

import numpy as np

from chute.analysis import criteria, measures
from chute.analysis.measures import bulk_volume_fraction, surface_velocity
from chute.analysis.stats import block_average


@dataclass(frozen=True)
class Estimate:
    mean: float
    error: float
    correlation_time: float   # tau
    samples: int


def _estimate(series, dt):
    b = block_average(series, dt=dt)
    return Estimate(b.mean, b.error, b.correlation_time, b.samples)


@dataclass(frozen=True)
class SteadySummary:
    window: tuple             # (start, end) [tau]
    state: str                # one of chute.analysis.measures.FLOW_STATES, over the window
    kinetic_trend: float      # relative change of the kinetic energy over the window (linear fit)
    kinetic_fluctuation: float  # scatter of the kinetic energy about that fit / its mean
    mean_velocity: Estimate   # depth-averaged (all particles) v_x [sqrt(g d)]
    surface_velocity: object  # Estimate, or None when at rest or without profiles
    height: Estimate          # [d]
    kinetic_energy: Estimate  # per particle [m g d]
    bulk_volume_fraction: object  # Estimate, or None

    def as_dict(self):
        return asdict(self)


def steady_summary(recording, skip_fraction=criteria.STEADY_SKIP_FRACTION,
                   rest_kinetic_energy=criteria.REST_KINETIC_ENERGY):
    """Averages over the run's last (1 - skip_fraction), which the campaign
    makes long enough to be past the approach to the steady state.

    The state says whether the averages describe a steady flow: the flow
    state of the window's kinetic energy by the project's one definition
    (chute.analysis.measures.classify_flow, the service's own), with the run's rest
    level. Whether the window is steady in the paper's sense (no
    significant trend, far enough from the last tilt change) is
    chute.analysis.stationarity's test.
    """
    tr = recording.traces
    t = np.asarray(tr["time"], dtype=float)
    end = float(t[-1])
    start = end * skip_fraction
    inside = t >= start
    if inside.sum() < criteria.MIN_WINDOW_SAMPLES:
        raise ValueError(f"steady_summary: {inside.sum()} trace samples in [{start:g}, {end:g}] tau, "
                         f"need {criteria.MIN_WINDOW_SAMPLES}")
    dt = float(np.median(np.diff(t[inside])))
    ke = np.asarray(tr["kinetic_energy_per_particle"], dtype=float)[inside]
    stats = measures.flow_statistics(ke)
    state = measures.classify_flow(ke, rest_kinetic_energy=rest_kinetic_energy)
    trend, fluctuation = stats.relative_trend, stats.relative_fluctuation
    height = _estimate(np.asarray(tr["height"], dtype=float)[inside], dt)
    surface = phi_bulk = None
    pr = recording.profiles
    # A pile sunk into a coarse base's holes (height below 1 d over the base
    # spheres' tops) has no surface layer or bulk to speak of.
    if state != "at_rest" and height.mean >= 1.0 and "velocity_x" in pr and len(pr["velocity_x"]):
        frame_end = np.asarray(pr["end_time"], dtype=float)
        frames = np.flatnonzero(np.asarray(pr["start_time"], dtype=float) >= start - 1e-9)
        if frames.size >= criteria.MIN_WINDOW_SAMPLES:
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
