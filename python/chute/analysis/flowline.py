"""The flow line and the flow rule of Silbert, Landry and Grest (2003).

The paper's questions, answered from runs: where a flowing pile of height h
stops (theta_r(h), equivalently h_stop(theta)), where a static one starts
(theta_m(h)), the fit of Pouliquen's eq. (7)

    tan theta_r(h) = tan theta_1 + (tan theta_2 - tan theta_1) exp(-h / l)

and the flow rule Fr = v / sqrt(g h) = beta h / h_stop(theta) (eq. 9).
Units d = m = g = 1; angles in degrees.

Each measurement keeps what it rests on: a stop angle is a bracket (the
lowest tilt that kept flowing and the highest that stopped), a fit carries
its covariance and confidence intervals.
"""
from dataclasses import dataclass

import numpy as np
from scipy import optimize, stats

from chute.analysis import criteria, measures
from chute.analysis.stats import block_average


def _tan(theta_deg):
    return np.tan(np.radians(theta_deg))


def tan_theta_r(h, theta_1, theta_2, length):
    """Eq. (7): tan theta_r at height h for the flow line (theta_1, theta_2, l)."""
    return _tan(theta_1) + (_tan(theta_2) - _tan(theta_1)) * np.exp(-np.asarray(h, dtype=float) / length)


def theta_r(h, theta_1, theta_2, length):
    """Eq. (7) as an angle in degrees."""
    return np.degrees(np.arctan(tan_theta_r(h, theta_1, theta_2, length)))


def h_stop(theta, theta_1, theta_2, length):
    """Eq. (7) inverted: the height at which a pile flowing at theta stops.

    Infinite at and below theta_1 (every pile stops), zero at and above
    theta_2 (no pile stops).
    """
    t = _tan(np.asarray(theta, dtype=float))
    t1, t2 = _tan(theta_1), _tan(theta_2)
    with np.errstate(divide="ignore", invalid="ignore"):
        h = length * np.log((t2 - t1) / (t - t1))
    h = np.where(t <= t1, np.inf, h)
    return np.where(t >= t2, 0.0, h)


@dataclass(frozen=True)
class Bracket:
    """An angle known to lie between a tilt that stopped and one that flowed."""
    stopped: float   # the highest tilt at which the pile stopped [deg]
    flowing: float   # the lowest tilt at which it kept flowing [deg]

    @property
    def middle(self):
        return 0.5 * (self.stopped + self.flowing)

    @property
    def error(self):
        """The standard deviation of an angle spread evenly over the bracket."""
        return (self.flowing - self.stopped) / np.sqrt(12.0)

    def __str__(self):
        return f"({self.stopped:g}, {self.flowing:g}] deg"


def stop_bracket(steps):
    """theta_r of one pile from the paper's procedure.

    `steps` are (tilt, stopped) pairs, in any order, from lowering the tilt
    of a flowing pile step by step: `stopped` says whether the pile came to
    rest at that tilt. Returns the Bracket between the highest tilt that
    stopped and the lowest that flowed. A ValueError names what is wrong:
    no tilt stopped, none flowed, or a tilt that stopped above one that
    flowed (the procedure was not monotonic, or the runs were too short to
    tell).
    """
    steps = [(float(t), bool(s)) for t, s in steps]
    stopped = [t for t, s in steps if s]
    flowing = [t for t, s in steps if not s]
    if not stopped:
        raise ValueError(f"stop_bracket: no tilt stopped the pile (tilts {sorted(flowing)})")
    if not flowing:
        raise ValueError(f"stop_bracket: the pile stopped at every tilt (tilts {sorted(stopped)})")
    if max(stopped) >= min(flowing):
        raise ValueError(f"stop_bracket: the pile stopped at {max(stopped):g} deg but flowed at "
                         f"{min(flowing):g} deg, which is lower: not a single stop angle")
    return Bracket(max(stopped), min(flowing))


def stop_time(times, kinetic, rest_kinetic_energy=criteria.REST_KINETIC_ENERGY):
    """The time from which the kinetic energy per particle stays below the rest level.

    None when the last sample is above it (the pile had not stopped).
    """
    times = np.asarray(times, dtype=float)
    kinetic = np.asarray(kinetic, dtype=float)
    if times.shape != kinetic.shape or times.ndim != 1:
        raise ValueError(f"stop_time: times {times.shape} and kinetic {kinetic.shape} differ")
    return _at_rest_from(times, kinetic < rest_kinetic_energy)


def _at_rest_from(times, at_rest):
    """The time from which every sample is at rest, or None when the last is not."""
    moving = np.flatnonzero(~at_rest)
    if moving.size and moving[-1] == at_rest.size - 1:
        return None
    return float(times[0] if not moving.size else times[moving[-1] + 1])


def rest_from(times, kinetic, mean_velocity_x, rest_kinetic_energy=criteria.REST_KINETIC_ENERGY,
              still_speed=criteria.STILL_SPEED, window=criteria.STILL_WINDOW):
    """The time from which the pile stays at rest by the service's two
    criteria (docs/measures.md): each sample below the rest level, or inside
    a still window (measures.still_windows: the samples of a `window` over
    which the mean v_x averages below `still_speed`; the pile moved less than
    still_speed x window in that time, so it rested through all of it; the
    service can say so only at the window's end). An arrested pile that
    rings keeps its kinetic energy about the rest level, so stop_time alone
    would call it stopped only once the ringing has died down. None when the
    last sample is not at rest."""
    t, ke, v = (np.asarray(a, dtype=float) for a in (times, kinetic, mean_velocity_x))
    if not (t.shape == ke.shape == v.shape) or t.ndim != 1:
        raise ValueError(f"rest_from: times {t.shape}, kinetic {ke.shape} and mean v_x {v.shape} differ")
    at_rest = ke < rest_kinetic_energy
    for first, last in measures.still_windows(t, v, still_speed, window):
        at_rest[first:last + 1] = True
    return _at_rest_from(t, at_rest)


def onset_tilt(tilts, kinetic, rest_kinetic_energy=criteria.REST_KINETIC_ENERGY, sustained=3):
    """theta_m: the tilt at which a static pile, tilted slowly, starts to flow.

    `tilts` and `kinetic` are samples along the ramp. The onset is the first
    tilt from which the kinetic energy per particle stays above the rest
    level for at least `sustained` samples (a single rattle is not flow).
    None when the pile never started.
    """
    tilts = np.asarray(tilts, dtype=float)
    kinetic = np.asarray(kinetic, dtype=float)
    if tilts.shape != kinetic.shape or tilts.ndim != 1:
        raise ValueError(f"onset_tilt: tilts {tilts.shape} and kinetic {kinetic.shape} differ")
    moving = kinetic >= rest_kinetic_energy
    run = 0
    for k, m in enumerate(moving):
        run = run + 1 if m else 0
        if run >= sustained:
            return float(tilts[k - sustained + 1])
    return None


@dataclass(frozen=True)
class FlowLine:
    """Eq. (7) fitted to stop angles, with 95 % confidence intervals."""
    theta_1: float
    theta_2: float
    length: float
    covariance: np.ndarray   # of (theta_1, theta_2, l)
    interval: tuple          # ((lo, hi) for theta_1, theta_2, l)
    chi2_per_dof: float

    def errors(self):
        return tuple(float(e) for e in np.sqrt(np.diag(self.covariance)))

    def h_stop(self, theta):
        return h_stop(theta, self.theta_1, self.theta_2, self.length)

    def h_stop_error(self, theta):
        """The standard error of h_stop(theta), propagated from the covariance."""
        return self._propagated(lambda *p: h_stop(theta, *p))

    def theta_r(self, h):
        return float(theta_r(h, self.theta_1, self.theta_2, self.length))

    def theta_r_error(self, h):
        """The standard error of theta_r(h), propagated from the covariance."""
        return self._propagated(lambda *p: theta_r(h, *p))

    def _propagated(self, f):
        """The standard error of f(theta_1, theta_2, l) by the covariance and central differences."""
        p = np.array([self.theta_1, self.theta_2, self.length])
        grad = np.empty(3)
        for k in range(3):
            step = 1e-6 * max(1.0, abs(p[k]))
            hi, lo = p.copy(), p.copy()
            hi[k] += step
            lo[k] -= step
            grad[k] = (f(*hi) - f(*lo)) / (2 * step)
        return float(np.sqrt(grad @ self.covariance @ grad))


def fit_flow_line(heights, brackets, guess=(20.0, 28.0, 8.0)):
    """Fits eq. (7) to (h, Bracket) points: theta_r at each bracket's middle,
    weighted by its error (a bracket's width, spread evenly).

    Needs at least four points. The covariance is scaled by chi^2 per degree
    of freedom when that exceeds 1, so that points scattered beyond their
    brackets widen the intervals instead of being hidden.
    """
    h = np.asarray(heights, dtype=float)
    if len(brackets) != h.size:
        raise ValueError(f"fit_flow_line: {h.size} heights but {len(brackets)} brackets")
    if h.size < 4:
        raise ValueError(f"fit_flow_line: {h.size} points, need at least 4 for three parameters")
    theta = np.array([b.middle for b in brackets])
    sigma = np.array([b.error for b in brackets])
    if np.any(sigma <= 0):
        raise ValueError("fit_flow_line: every bracket needs a positive width")
    params, cov = optimize.curve_fit(theta_r, h, theta, p0=guess, sigma=sigma, absolute_sigma=True,
                                     bounds=([0.0, 0.0, 1e-3], [90.0, 90.0, 1e4]))
    dof = h.size - 3
    chi2 = float(np.sum(((theta - theta_r(h, *params)) / sigma) ** 2))
    chi2_per_dof = chi2 / dof if dof > 0 else float("nan")
    if dof > 0 and chi2_per_dof > 1.0:
        cov = cov * chi2_per_dof
    t = stats.t.ppf(0.975, max(dof, 1))
    errors = np.sqrt(np.diag(cov))
    interval = tuple((float(p - t * e), float(p + t * e)) for p, e in zip(params, errors))
    return FlowLine(float(params[0]), float(params[1]), float(params[2]), cov, interval, chi2_per_dof)


@dataclass(frozen=True)
class FroudeFit:
    """Fr = beta h / h_stop, fitted through the origin."""
    beta: float
    error: float        # standard error of beta
    points: int
    chi2_per_dof: float


def froude_number(velocity, height, gravity=1.0):
    """Fr = v / sqrt(g h)."""
    return np.asarray(velocity, dtype=float) / np.sqrt(gravity * np.asarray(height, dtype=float))


def fit_froude(height, h_stop_values, froude, froude_error=None, h_stop_error=None):
    """beta of Fr = beta h / h_stop by weighted least squares through the origin.

    `froude_error` (one per point) weights the points; without it they weigh
    the same and the error comes from their scatter. `h_stop_error` (one per
    point) adds each point's uncertainty in h / h_stop by effective variance,
    sigma^2 = sigma_Fr^2 + (beta sigma_x)^2, iterated to a fixed beta: a point
    whose h_stop is barely known then weighs little. The error is scaled by
    sqrt(chi^2 per degree of freedom) when that exceeds 1.
    """
    h = np.asarray(height, dtype=float)
    hs = np.asarray(h_stop_values, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):  # checked below
        x = h / hs
    y = np.asarray(froude, dtype=float)
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError(f"fit_froude: {x.shape} heights over h_stop but {y.shape} Froude numbers")
    if x.size < 2:
        raise ValueError(f"fit_froude: {x.size} points, need at least 2")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise ValueError("fit_froude: a point is not finite (h_stop = 0 or infinite?)")
    s = np.ones_like(y) if froude_error is None else np.asarray(froude_error, dtype=float)
    if s.shape != y.shape or np.any(s <= 0):
        raise ValueError("fit_froude: froude_error needs one positive value per point")
    sx = np.zeros_like(x)
    if h_stop_error is not None:
        if froude_error is None:
            raise ValueError("fit_froude: h_stop_error needs froude_error too")
        e = np.asarray(h_stop_error, dtype=float)
        if e.shape != y.shape or np.any(e < 0) or not np.all(np.isfinite(e)):
            raise ValueError("fit_froude: h_stop_error needs one finite value >= 0 per point")
        sx = x * e / hs
    beta = 0.0
    for _ in range(100):  # without h_stop errors the weights do not depend on beta: one pass
        w = 1.0 / (s ** 2 + (beta * sx) ** 2)
        previous, beta = beta, float(np.sum(w * x * y) / np.sum(w * x * x))
        if abs(beta - previous) <= 1e-12 * max(1.0, abs(beta)):
            break
    w = 1.0 / (s ** 2 + (beta * sx) ** 2)
    error = float(1.0 / np.sqrt(np.sum(w * x * x)))
    dof = x.size - 1
    chi2_per_dof = float(np.sum(w * (y - beta * x) ** 2) / dof)
    if froude_error is None:
        error *= np.sqrt(chi2_per_dof)  # unit weights: the scatter is the only error there is
    elif chi2_per_dof > 1.0:
        error *= np.sqrt(chi2_per_dof)
    return FroudeFit(beta, error, int(x.size), chi2_per_dof)


@dataclass(frozen=True)
class Segment:
    """One tilt of a lowering protocol, as the recording shows it."""
    tilt: float          # [deg]
    start: float         # [tau]
    end: float           # [tau]
    stopped: bool        # at rest at the end, for at least the rest time
    stop_time: object    # tau after the segment's start at which it came to rest, or None
    kinetic_end: float   # kinetic energy per particle at the end [m g d]
    height: float        # mean pile height over the segment's last tenth [d]
    samples: int
    # Over the segment's last third, for the stop rule (chute.analysis.stop_rule):
    # the kinetic energy's mean and its block-averaged error, and its fitted
    # change over that window relative to the mean (None when too few samples).
    kinetic_mean: object = None
    kinetic_error: object = None
    kinetic_trend: object = None
    # tau after the segment's start at which the pile was first still (the
    # service's other criterion of rest, chute.analysis.measures.still_windows:
    # an arrested pile that rings), or None. Told beside the verdict, which
    # it does not change. None also where the recording has no mean v_x.
    still_time: object = None


def tilt_segments(recording, rest_kinetic_energy=None, min_rest=criteria.MIN_REST):
    """The recording cut at its tilt changes: the scene's tilt from the
    run's start (0, or a fork's state's time), then each applied tilt until
    the next one or the end.

    A segment counts as stopped when its kinetic energy per particle falls
    below the rest level (the scene's flow criterion, by default
    chute.analysis.criteria.REST_KINETIC_ENERGY) and stays there for at least
    `min_rest` tau until the segment ends.
    """
    traces = recording.traces
    t = np.asarray(traces["time"], dtype=float)
    ke = np.asarray(traces["kinetic_energy_per_particle"], dtype=float)
    height = np.asarray(traces["height"], dtype=float)
    velocity = np.asarray(traces["mean_velocity_x"], dtype=float) if "mean_velocity_x" in traces else None
    if rest_kinetic_energy is None:
        rest_kinetic_energy = measures.rest_kinetic_energy(recording.scene)
    changes = [(recording.start_time(), float(recording.scene.get("tilt_deg", 0.0)))] + recording.tilt_changes()
    end = recording.end_time()
    segments = []
    for k, (start, tilt) in enumerate(changes):
        stop = changes[k + 1][0] if k + 1 < len(changes) else end
        inside = (t > start) & (t <= stop)
        if not np.any(inside):
            continue
        ts, ks, hs = t[inside], ke[inside], height[inside]
        rest_from = stop_time(ts, ks, rest_kinetic_energy)
        stopped = rest_from is not None and stop - rest_from >= min_rest
        last = ts >= stop - 0.1 * (stop - start)
        still = None
        if velocity is not None:
            first_still = next(measures.still_windows(ts, velocity[inside]), None)
            still = None if first_still is None else float(ts[first_still[1]] - start)
        segments.append(Segment(tilt, start, stop, bool(stopped),
                                None if rest_from is None else rest_from - start, float(ks[-1]),
                                float(hs[last].mean()) if np.any(last) else float(hs[-1]), int(ts.size),
                                *_end_window(ts, ks, stop - (stop - start) / 3.0), still))
    return segments


def _end_window(times, kinetic, since):
    """(mean, error, relative trend) of the kinetic energy from `since` on."""
    window = kinetic[times >= since]
    if window.size < criteria.MIN_WINDOW_SAMPLES:
        return None, None, None
    block = block_average(window)
    return float(block.mean), float(block.error), float(measures.flow_statistics(window).relative_trend)
