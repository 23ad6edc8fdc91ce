"""Whether a series is steady over a window: a tested claim, not a label.

A flow is called steady over an averaging window when two things hold:

1. The window starts late enough. The approach after the last change of
   tilt is fitted from the change on by a saturating exponential,
   x(t) = x_inf - A exp(-(t - t_change) / T), and the window starts at least
   `relaxations` (3) fitted relaxation times T after the change, and no
   earlier than where the approach's remnant A exp(-(t - t_change) / T)
   has fallen below `remnant_errors` (1) standard errors of the window's
   mean. Three relaxation times leave 5 % of the distance, which a long,
   quiet window resolves: a pure exponential of T = 10 tau, noise 0.2 in
   10, sampled every 0.1 tau over 400 tau, showed a trend from 3 T on in
   10 of 10 pours, its window mean biased by the remnant by 1.2 of its
   standard errors (python/tests/test_stationarity.py). From where the
   remnant is below one standard error, it biases the mean by less than
   T / L of one (L the window's length) and the slope by less than about
   1.7 T / L of the slope's error: a trend found there is not the approach.
   A run that ends before the window's start, or leaves less than
   `min_window` after it, has not reached its steady state; x_inf, T and
   the time that was reached say how far it got.
2. The window holds no significant trend. The series is cut into blocks of
   at least twice its correlation time (block averaging, chute.analysis.stats; at
   least `min_blocks` of them), a straight line is fitted to the block
   means by least squares, and the slope's standard error comes from their
   scatter about the line. Block means two correlation times long are not
   yet independent: their residuals' lag-1 autocorrelation r1 (taken as 0
   when negative) leaves n_eff = n (1 - r1) / (1 + r1) effective blocks,
   which set the scatter's degrees of freedom and the error (Santer et al.,
   J. Geophys. Res. 105, 7337, 2000). The trend is significant when the
   slope lies beyond Student's t quantile for n_eff - 2 degrees of freedom
   at the two-sided level of `z` (2) normal standard errors (95.4 %). A
   window of fewer than MIN_EFFECTIVE_BLOCKS effective blocks without a
   significant trend is "undecided": too few independent blocks to show
   that it holds none (the slow fluctuations of a thick flow can leave a
   1700-tau window with five).
   On stationary AR(1) noise (correlation times 1-10 tau, windows of 840
   and 1680 tau) this calls a trend in 3-6 % of pours; the error of the
   blocks' scatter alone, with z = 2, called one in 11-18 %
   (python/tests/test_stationarity.py).

Verdicts: "steady" (both hold), "trend" (the window is late enough but
drifts), "undecided" (late enough, no significant trend, too few effective
blocks to show there is none), "not_reached" (the window cannot start where
1. puts it within the run, or too little is left after that).
"""
from dataclasses import asdict, dataclass

import numpy as np
from scipy.optimize import curve_fit
from scipy.stats import norm
from scipy.stats import t as student

from chute.analysis.criteria import (MIN_BLOCKS, MIN_EFFECTIVE_BLOCKS, MIN_WINDOW, RELAXATIONS, REMNANT_ERRORS,
                                     TREND_Z)
from chute.analysis.stats import block_average, consecutive_means


def _approach_model(s, x_inf, amplitude, relaxation):
    return x_inf - amplitude * np.exp(-s / relaxation)


@dataclass(frozen=True)
class Approach:
    """x(t) = x_inf - amplitude exp(-(t - change_time) / relaxation_time)."""
    x_inf: float
    x_inf_error: float
    amplitude: float
    relaxation_time: float        # T [tau]
    relaxation_time_error: float


@dataclass(frozen=True)
class Trend:
    slope: float          # per tau
    slope_error: float    # with the block means' autocorrelation (n_eff)
    z: float              # slope / slope_error
    relative_change: float  # slope x window length / |window mean|
    blocks: int
    block_length: float   # tau
    effective_blocks: float  # n_eff = blocks (1 - r1) / (1 + r1)

    def significant(self, z=TREND_Z):
        """Whether |slope / error| lies beyond Student's t quantile for
        n_eff - 2 degrees of freedom at the two-sided level of z normal errors."""
        return abs(self.z) > float(student.ppf(norm.cdf(z), max(self.effective_blocks - 2.0, 1.0)))


@dataclass(frozen=True)
class Stationarity:
    verdict: str            # "steady", "trend", "undecided" or "not_reached"
    window: tuple           # (start, end) tested [tau]; None when not reached
    settled_time: float     # where a window may start: change + relaxations T, or where the remnant is small [tau]
    approach: object        # Approach, or None where the fit did not converge
    trend: object           # Trend, or None when not reached

    @property
    def steady(self):
        return self.verdict == "steady"

    def as_dict(self):
        return asdict(self)


def fit_approach(t, x, change_time):
    """The saturating exponential fitted to x(t) for t >= change_time (Approach),
    or None where it does not converge (a series without an approach to fit)."""
    t, x = np.asarray(t, dtype=float), np.asarray(x, dtype=float)
    after = t >= change_time
    t, x = t[after] - change_time, x[after]
    if t.size < 8:
        return None
    span = float(t[-1] - t[0])
    tail = x[t >= t[-1] - 0.2 * span]
    guess = (float(tail.mean()), float(tail.mean() - x[0]), max(span / 10.0, 1e-3))

    try:
        p, cov = curve_fit(_approach_model, t, x, p0=guess, bounds=([-np.inf, -np.inf, 1e-6], [np.inf, np.inf, 1e6]),
                           maxfev=20000)
    except (RuntimeError, ValueError):
        return None
    errors = np.sqrt(np.clip(np.diag(cov), 0.0, np.inf)) if np.all(np.isfinite(cov)) else np.full(3, np.inf)
    return Approach(float(p[0]), float(errors[0]), float(p[1]), float(p[2]), float(errors[2]))


def remnant_time(t, x, change_time, approach, earliest, remnant_errors=REMNANT_ERRORS):
    """The earliest time >= `earliest` at which the approach's remnant
    |A| exp(-(t - change) / T) is at most `remnant_errors` standard errors
    of the mean of x over [that time, end]. The error is the block error of
    the scatter about the fitted approach over [earliest, end]; a later
    window has fewer samples and a larger error, so the condition holds
    there too. `earliest` itself where too few samples are left to tell."""
    t, x = np.asarray(t, dtype=float), np.asarray(x, dtype=float)
    inside = t >= earliest
    residual = x[inside] - _approach_model(t[inside] - change_time, approach.x_inf, approach.amplitude,
                                          approach.relaxation_time)
    try:
        error = block_average(residual, dt=float(np.median(np.diff(t[inside])))).error
    except ValueError:  # too few samples to tell their error
        return float(earliest)
    if error <= 0 or abs(approach.amplitude) <= remnant_errors * error:
        return float(earliest)
    fades = change_time + approach.relaxation_time * float(np.log(abs(approach.amplitude) / (remnant_errors * error)))
    return max(float(earliest), fades)


def fit_trend(t, x, min_blocks=MIN_BLOCKS):
    """A straight line through the block means of x(t) (Trend), blocks of at
    least twice the series' correlation time; None when the window holds
    fewer than min_blocks such blocks."""
    t, x = np.asarray(t, dtype=float), np.asarray(x, dtype=float)
    if t.size < 2:
        return None
    dt = float(np.median(np.diff(t)))
    # The correlation time of the scatter about the line: a trend itself
    # would read as a long correlation.
    line = np.polyfit(t - t.mean(), x, 1)
    try:
        b = block_average(x - np.polyval(line, t - t.mean()), dt=dt)
    except ValueError:  # too few samples to tell their correlation time
        return None
    per_block = max(1, int(np.ceil(2.0 * b.correlation_time / dt)))
    blocks = t.size // per_block
    if blocks < min_blocks:
        return None
    times, means = consecutive_means(t, per_block), consecutive_means(x, per_block)
    design = np.column_stack([np.ones(blocks), times - times.mean()])
    coefficients, *_ = np.linalg.lstsq(design, means, rcond=None)
    residuals = means - design @ coefficients
    squares = float(residuals @ residuals)
    # The block means' autocorrelation is the noise's: taken about a
    # parabola, so that a curved drift (an approach's remnant) does not pass
    # for correlated noise and hide itself.
    curved = means - np.polyval(np.polyfit(times - times.mean(), means, 2), times - times.mean())
    curved_squares = float(curved @ curved)
    r1 = max(0.0, float(curved[1:] @ curved[:-1]) / curved_squares) if curved_squares > 0 else 0.0
    effective = blocks * (1.0 - r1) / (1.0 + r1)
    # Fewer than three effective blocks leave no degree of freedom for the scatter.
    scatter2 = squares / max(effective - 2.0, 1.0)
    slope = float(coefficients[1])
    slope_error = float(np.sqrt(scatter2 / np.sum((times - times.mean()) ** 2)))
    z = slope / slope_error if slope_error > 0 else (0.0 if slope == 0 else np.inf * np.sign(slope))
    mean = float(np.mean(means))
    length = float(t[-1] - t[0])
    relative = slope * length / abs(mean) if mean != 0 else np.inf
    return Trend(slope, slope_error, float(z), float(relative), int(blocks), float(per_block * dt), float(effective))


def stationarity(t, x, change_time, window_start=None, relaxations=RELAXATIONS, min_window=MIN_WINDOW,
                 z=TREND_Z, min_blocks=MIN_BLOCKS, remnant_errors=REMNANT_ERRORS):
    """Whether x(t) is steady over [start, end of the series] (Stationarity).

    `change_time`: the last change of tilt [tau]. `window_start`: the start
    the caller would average from; the window starts no earlier than
    change + relaxations T (fitted) nor than where the remnant of the fitted
    approach is below remnant_errors standard errors of the window's mean
    (remnant_time), whichever is latest. Where the fit does
    not converge, the window starts at `window_start` (or the change) and
    only the trend decides.
    """
    t, x = np.asarray(t, dtype=float), np.asarray(x, dtype=float)
    if t.ndim != 1 or t.shape != x.shape:
        raise ValueError(f"stationarity: t and x must be 1-D of one length, got {t.shape} and {x.shape}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(x))):
        raise ValueError("stationarity: the series holds a NaN or an infinity")
    end = float(t[-1])
    approach = fit_approach(t, x, change_time)
    settled = change_time + relaxations * approach.relaxation_time if approach else change_time
    if approach and settled < end:
        settled = remnant_time(t, x, change_time, approach, settled, remnant_errors)
    start = max(settled, change_time if window_start is None else window_start)
    if end - start < min_window:
        return Stationarity("not_reached", None, float(settled), approach, None)
    inside = t >= start
    trend = fit_trend(t[inside], x[inside], min_blocks)
    if trend is None:
        return Stationarity("not_reached", (float(start), end), float(settled), approach, None)
    if trend.effective_blocks >= 3.0 and trend.significant(z):
        verdict = "trend"
    elif trend.effective_blocks < MIN_EFFECTIVE_BLOCKS:  # below 3 blocks, not even a trend can be shown
        verdict = "undecided"  # no trend found, but too few independent blocks to say there is none
    else:
        verdict = "steady"
    return Stationarity(verdict, (float(start), end), float(settled), approach, trend)
