"""The project's definitions of its measures, for the analysis.

The same as the engine's (engine/chute/flow_state.hpp and
engine/chute/pile_measures.hpp); docs/measures.md states each once, and
tests/data/measures.toml pins both languages to the same answers
(python/tests/test_measures_series.py here, tests/test_measures_series.cpp
for the engine).

- The flow state of a window of kinetic energy per particle, equally spaced
  in time: at rest below the rest level; accelerating or decelerating when
  the least-squares change over the window exceeds both `trend` of the mean
  and the scatter about the fit; otherwise steady (scatter under
  `steady_fluctuation` of the mean), avalanching (at least
  `avalanche_fluctuation`) or irregular (between). A pile is at rest too
  when it is still: its mean v_x averaged over STILL_WINDOW below
  STILL_SPEED, whatever its kinetic energy (an arrested pile that rings in
  long-wavelength modes keeps a kinetic energy above the rest level while
  nothing flows).
- The profile height: where phi falls to half its bulk value, searched from
  the top down. The trace's height (twice the particles' mean height above
  the base surface) is the other height, and the one the campaigns' windows
  use.
- The bulk: bins with centres in [BULK_RANGE[0] h, BULK_RANGE[1] h].
- The surface velocity: v_x weighted by phi over the bins with centres in
  [h - SURFACE_DEPTH, h] (empty bins have no weight).
- The depth-averaged velocity: sum phi v_x / sum phi over every bin.
"""
from dataclasses import dataclass

import numpy as np

# The criteria and windows of these definitions live with every other
# threshold in chute.analysis.criteria; they are named here too, as part of
# the definitions.
from chute.analysis.criteria import (AVALANCHE_FLUCTUATION, BULK_RANGE, REST_KINETIC_ENERGY,  # noqa: F401
                                     STEADY_FLUCTUATION, STILL_SPEED, STILL_WINDOW, SURFACE_DEPTH, TREND)

# The definitions' version, written into each campaign summary: 2 since the
# one definition per measure (1, or no field: Python's own before, with the
# bulk over 0.2 h-0.8 h and the flow state's fluctuation about the mean).
DEFINITIONS = 2


def rest_kinetic_energy(scene):
    """The rest level a run used: its scene's flow criteria, else the default."""
    return float(scene.get("flow_criteria", {}).get("rest_kinetic_energy", REST_KINETIC_ENERGY))


FLOW_STATES = ("at_rest", "steady", "accelerating", "decelerating", "avalanching", "irregular")


@dataclass(frozen=True)
class FlowStatistics:
    mean: float
    relative_fluctuation: float   # scatter about the least-squares line / mean
    relative_trend: float         # the line's change over the window / mean


def flow_statistics(kinetic_energy):
    """Mean, trend and scatter about the trend of samples equally spaced in time."""
    ke = np.asarray(kinetic_energy, dtype=float)
    if ke.size < 3:
        raise ValueError(f"a flow state needs at least 3 samples, got {ke.size}")
    mean = float(ke.mean())
    t = np.arange(ke.size) - 0.5 * (ke.size - 1)
    slope = float(np.sum(t * (ke - mean)) / np.sum(t * t))
    residual = float(np.mean((ke - mean - slope * t) ** 2))
    if mean <= 0.0:
        return FlowStatistics(mean, 0.0, 0.0)
    return FlowStatistics(mean, float(np.sqrt(residual)) / mean, slope * (ke.size - 1) / mean)


def classify_flow(kinetic_energy, rest_kinetic_energy=REST_KINETIC_ENERGY, steady_fluctuation=STEADY_FLUCTUATION,
                  trend=TREND, avalanche_fluctuation=AVALANCHE_FLUCTUATION):
    """One of FLOW_STATES for a window of kinetic energy per particle."""
    s = flow_statistics(kinetic_energy)
    if s.mean < rest_kinetic_energy:
        return "at_rest"
    # A trend counts when it beats the scatter about it too: an avalanching
    # pile's bursts make spurious trends in a window.
    if abs(s.relative_trend) > max(trend, s.relative_fluctuation):
        return "accelerating" if s.relative_trend > 0 else "decelerating"
    if s.relative_fluctuation < steady_fluctuation:
        return "steady"
    if s.relative_fluctuation >= avalanche_fluctuation:
        return "avalanching"
    return "irregular"


def is_still(mean_velocity_x, still_speed=STILL_SPEED):
    """Whether a pile whose mean v_x is sampled equally spaced in time over a
    still window is still: |the samples' mean| below `still_speed`."""
    v = np.asarray(mean_velocity_x, dtype=float)
    if v.size < 3:
        raise ValueError(f"stillness needs at least 3 samples, got {v.size}")
    return bool(abs(v.mean()) < still_speed)


def still_windows(times, mean_velocity_x, still_speed=STILL_SPEED, window=STILL_WINDOW):
    """The still windows of a trace, in time order: (first, last) sample
    indices of each window (t_last - window, t_last] over which the pile is
    still (is_still, at least 3 samples), for every last sample at least a
    window after the first one: where the service's flow state says at rest
    whatever the kinetic energy."""
    t, v = np.asarray(times, dtype=float), np.asarray(mean_velocity_x, dtype=float)
    for last in np.flatnonzero(t >= t[0] + window):
        first = int(np.searchsorted(t, t[last] - window, side="right"))
        if last + 1 - first >= 3 and is_still(v[first:last + 1], still_speed):
            yield first, int(last)


def _arrays(*arrays):
    return (np.asarray(a, dtype=float) for a in arrays)


def bulk_bins(z, height, low=BULK_RANGE[0], high=BULK_RANGE[1]):
    """The bins whose centres lie between low h and high h (the bulk by default)."""
    z = np.asarray(z, dtype=float)
    return (z >= low * height) & (z <= high * height)


def profile_height(z, phi, bulk_volume_fraction):
    """Where phi falls through half of `bulk_volume_fraction`, searched from the
    top down, interpolated linearly between bin centres; 0 if it never does."""
    z, phi = _arrays(z, phi)
    level = 0.5 * bulk_volume_fraction
    for b in range(z.size - 1, 0, -1):
        if phi[b - 1] >= level and phi[b] < level:
            return float(z[b - 1] + (phi[b - 1] - level) / (phi[b - 1] - phi[b]) * (z[b] - z[b - 1]))
    return 0.0


def bulk_volume_fraction(z, phi, height):
    """The mean phi of the bulk bins of a pile of `height`."""
    inside = bulk_bins(z, height)
    if not np.any(inside):
        raise ValueError(f"bulk_volume_fraction: no bin in [{BULK_RANGE[0] * height:g}, "
                         f"{BULK_RANGE[1] * height:g}] d")
    return float(np.asarray(phi, dtype=float)[inside].mean())


def pile_profile_height(z, phi):
    """The profile height with its bulk found in two passes, as the engine's
    measure_pile: a first height from phi_max / 2, the bulk inside it, then
    the height at half that bulk. Returns (height, phi_bulk)."""
    z, phi = _arrays(z, phi)
    bulk = bulk_volume_fraction(z, phi, profile_height(z, phi, float(phi.max())))
    return profile_height(z, phi, bulk), bulk


def _weighted_velocity(phi, v_x, bins):
    """v_x weighted by phi over `bins`; empty bins carry no weight (and may hold
    no velocity: NaN). None when none of them holds particles."""
    filled = bins & (phi > 0)
    if not np.any(filled):
        return None
    return float(np.sum(phi[filled] * v_x[filled]) / phi[filled].sum())


def surface_layer(z, height):
    """The bins whose centres lie in the surface layer [h - SURFACE_DEPTH, h]."""
    z = np.asarray(z, dtype=float)
    return (z >= height - SURFACE_DEPTH) & (z <= height)


def surface_velocity(z, phi, v_x, height):
    """v_x weighted by phi over the surface layer of a pile of `height`."""
    z, phi, v_x = _arrays(z, phi, v_x)
    value = _weighted_velocity(phi, v_x, surface_layer(z, height))
    if value is None:
        raise ValueError(f"surface_velocity: no filled bin in [{height - SURFACE_DEPTH:g}, {height:g}] d")
    return value


def depth_averaged_velocity(phi, v_x):
    """sum phi v_x / sum phi over every bin: the mass-weighted mean of the pile."""
    phi, v_x = _arrays(phi, v_x)
    value = _weighted_velocity(phi, v_x, np.ones(phi.shape, dtype=bool))
    if value is None:
        raise ValueError("depth_averaged_velocity: the profile holds no particles")
    return value
