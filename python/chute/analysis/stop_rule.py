"""The one stop rule: whether a pile held at a tilt came to rest, kept
flowing, or cannot be told yet, for a lowered pile and a stop test alike.

A verdict is *marginal* when the run cannot tell: its kinetic energy per
particle is within a factor of criteria.MARGINAL_FACTOR of the rest level
(either side), it came to rest too late in its segment for the rest to be
shown, or it was still decelerating (its fitted change over the window
beyond criteria.TREND of its mean, significant or not: a deceleration
beyond that has not come to rest either way). A marginal verdict keeps a
provisional call, which the flow line uses and whose flip gives the flow
line's sensitivity to it: the side of the rest level it is on, except that
a pile within the factor and still decelerating is on its way to rest (a
decelerating pile far above the rest level flows now: held longer, such
piles went either way). Holding the pile longer at that tilt is what
settles it.

Units: kinetic energy per particle in m g d.
"""
import math
from dataclasses import dataclass, replace

import numpy as np

from chute.analysis import criteria
from chute.analysis.measures import flow_statistics
from chute.analysis.stats import block_average

STOPPED, FLOWING, MARGINAL = "stopped", "flowing", "marginal"


@dataclass(frozen=True)
class StopVerdict:
    verdict: str   # STOPPED, FLOWING or MARGINAL
    stopped: bool  # the call the flow line takes (provisional when marginal)
    reason: str

    @property
    def marginal(self):
        return self.verdict == MARGINAL

    def flipped(self):
        """The other provisional call of a marginal verdict."""
        if not self.marginal:
            raise ValueError(f"flipped: a {self.verdict} verdict is decided ({self.reason})")
        return replace(self, stopped=not self.stopped, reason=self.reason + ", flipped")


def trend_z(relative_change, kinetic_mean, kinetic_error):
    """The fitted change of the kinetic energy over its window, in standard errors.

    For a straight line fitted by least squares to n evenly spaced samples
    over a window T, var(slope) = 12 sigma^2 / (n T^2) for large n, while
    the mean's variance is sigma^2 / n; so the change over the window, T
    times the slope, has the standard error sqrt(12) times the mean's.
    With the mean's block-averaged error (which holds the correlation), the
    same factor gives the change's error from what a summary keeps.
    None when the error is unknown or zero.
    """
    if kinetic_error is None or not kinetic_error > 0 or relative_change is None:
        return None
    return relative_change * kinetic_mean / (math.sqrt(12.0) * kinetic_error)


def stop_verdict(kinetic, came_to_rest=True, trend=None, kinetic_error=None,
                 rest=criteria.REST_KINETIC_ENERGY, factor=criteria.MARGINAL_FACTOR):
    """The verdict of a pile whose kinetic energy per particle is `kinetic`
    at the end of its time at a tilt (a window's mean, or the last sample).

    `came_to_rest`: it stayed below the rest level long enough to show it
    (a lowering segment's criteria.MIN_REST; a stop test's window mean says
    so itself). `trend`: the fitted change over the window relative to its
    mean (None when not measured), with `kinetic_error` the mean's standard
    error, for its significance (trend_z).
    """
    if not (kinetic >= 0 and math.isfinite(kinetic)):
        raise ValueError(f"stop_verdict: the kinetic energy must be finite and >= 0, got {kinetic}")
    level = kinetic / rest
    if level < 1.0 / factor:
        if came_to_rest:
            return StopVerdict(STOPPED, True, f"at rest ({level:.2g} of the rest level)")
        return StopVerdict(MARGINAL, True, f"at rest ({level:.2g} of the rest level) only at the end, "
                                           "too late to show it")
    decelerating = trend is not None and trend < -criteria.TREND
    if level <= factor:
        # Above the rest level but falling through it: on its way to rest.
        return StopVerdict(MARGINAL, level < 1.0 or decelerating,
                           f"{level:.2f} times the rest level, within a factor of {factor:g}"
                           + (f", and decelerating ({100 * trend:+.0f} % over the window)" if decelerating else ""))
    if decelerating:
        # Far above the rest level it flows now, whatever it will do: called
        # flowing, and marginal because it may yet stop (held longer, the
        # piles of this kind went either way).
        z = trend_z(trend, kinetic, kinetic_error)
        said = "" if z is None else (f", {z:.1f} sigma" + ("" if z <= -criteria.TREND_Z else ", within its noise"))
        return StopVerdict(MARGINAL, False, f"{level:.3g} times the rest level and decelerating "
                                            f"({100 * trend:+.0f} % over the window{said})")
    return StopVerdict(FLOWING, False, f"flowing ({level:.3g} times the rest level)")


def series_verdict(t, kinetic, window, rest=criteria.REST_KINETIC_ENERGY, min_rest=criteria.MIN_REST):
    """The one stop rule at the end of a kinetic-energy series (per particle,
    sampled at times `t` [tau]): a run that was held at its tilt until it
    ended, judged as a stop test's window is. Over its last `window` tau:
    the mean with its block-averaged error, the fitted change relative to the
    mean (chute.analysis.measures.flow_statistics), and whether it stayed
    below the rest level for the last `min_rest` tau."""
    t, ke = np.asarray(t, dtype=float), np.asarray(kinetic, dtype=float)
    if t.shape != ke.shape or t.size < 3:
        raise ValueError(f"series_verdict: {t.size} times and {ke.size} energies; it needs the same number, >= 3")
    last = t >= t[-1] - window
    if np.count_nonzero(last) < 3:
        raise ValueError(f"series_verdict: fewer than 3 samples in the last {window:g} tau")
    dt = float(np.median(np.diff(t[last])))
    average = block_average(ke[last], dt, min_blocks=4) if np.count_nonzero(last) >= 8 else None  # needs 2 x 4 samples
    came_to_rest = bool(np.all(ke[t >= t[-1] - min_rest] < rest))
    return stop_verdict(float(ke[last].mean()), came_to_rest=came_to_rest,
                        trend=flow_statistics(ke[last]).relative_trend,
                        kinetic_error=average.error if average else None, rest=rest)
