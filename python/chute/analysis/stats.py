"""Time averages with honest error bars.

Successive samples of a flow are correlated, so the naive standard error
std / sqrt(n) is too small. Block averaging (Flyvbjerg and Petersen, J. Chem.
Phys. 91, 461, 1989) groups the series into blocks of b samples: once b is
well beyond the correlation time the block means are independent and their
standard error is the error of the mean. Here b doubles from 1 while at
least `min_blocks` blocks remain, and the error is the largest standard
error seen (the plateau, taken from above: an error bar errs on the wide
side).

The statistical inefficiency s = n SEM^2 / var(x) says how many samples make
one independent one; the integrated correlation time is tau = s dt / 2.
"""
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class BlockAverage:
    mean: float
    error: float            # standard error of the mean
    inefficiency: float     # s: samples per independent sample (>= 1)
    correlation_time: float  # s * dt / 2, in the units of dt
    samples: int
    block_errors: tuple     # (block size, standard error) for each size tried

    def __str__(self):
        return f"{self.mean:.6g} +- {self.error:.2g}"


def consecutive_means(samples, per):
    """The means of the whole consecutive blocks of `per` samples (a tail
    shorter than a block is left out)."""
    x = np.asarray(samples, dtype=float)
    blocks = x.size // per
    return x[: blocks * per].reshape(blocks, per).mean(axis=1)


def block_average(samples, dt=1.0, min_blocks=16):
    """Mean and standard error of a correlated, stationary series.

    `dt` is the spacing of the samples (it only scales the correlation
    time). Needs at least 2 * min_blocks samples: fewer cannot show whether
    the error has reached its plateau, and a ValueError says so.
    """
    x = np.asarray(samples, dtype=float)
    if x.ndim != 1:
        raise ValueError(f"block_average: expected a 1-D series, got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError("block_average: the series holds a NaN or an infinity")
    n = x.size
    if n < 2 * min_blocks:
        raise ValueError(f"block_average: {n} samples, need at least {2 * min_blocks} "
                         f"(min_blocks = {min_blocks})")
    variance = x.var(ddof=1)
    errors = []
    b = 1
    while n // b >= min_blocks:
        means = consecutive_means(x, b)
        errors.append((b, float(means.std(ddof=1) / np.sqrt(means.size))))
        b *= 2
    error = max(e for _, e in errors)
    inefficiency = max(1.0, n * error ** 2 / variance) if variance > 0 else 1.0
    return BlockAverage(float(x.mean()), error, inefficiency, inefficiency * dt / 2.0, n, tuple(errors))


def long_block_error(samples, per, about_line=False, min_blocks=4):
    """The error of a window's mean read from its longest blocks: the
    scatter of the means of whole consecutive blocks of `per` samples, over
    sqrt(blocks). It checks block_average, whose largest blocks still leave
    16 of them: a correlation slower than those escapes block_average and
    shows here (a single exponential correlation of a tenth of the window
    leaves block_average at about 0.45 of the exact error, six long blocks
    at about 0.6: one window cannot bound a correlation that slow, only
    independent pours can). `about_line`: the scatter about the series'
    fitted straight line instead of its mean, so that a trend itself does
    not count. Few long blocks make it uncertain by about
    1 / sqrt(2 (blocks - 1)), 32 % for 6. Returns (error, blocks), or
    (None, blocks) when fewer than `min_blocks` whole blocks fit."""
    x = np.asarray(samples, dtype=float)
    if x.ndim != 1 or not np.all(np.isfinite(x)):
        raise ValueError("long_block_error: expected a finite 1-D series")
    if per < 1:
        raise ValueError(f"long_block_error: a block of {per} samples")
    blocks = x.size // per
    if blocks < min_blocks:
        return None, blocks
    if about_line:
        # Two degrees of freedom go into the line: the residual means
        # scatter by sqrt(sum / (blocks - 2)).
        i = np.arange(x.size, dtype=float) - 0.5 * (x.size - 1)
        means = consecutive_means(x - np.polyval(np.polyfit(i, x, 1), i), per)
        scatter = np.sqrt(np.sum(means ** 2) / (blocks - 2))
    else:
        scatter = consecutive_means(x, per).std(ddof=1)
    return float(scatter / np.sqrt(blocks)), blocks


def deviation(a_mean, a_error, b_mean, b_error):
    """(a - b), that difference in units of its combined error, and in percent of b."""
    difference = a_mean - b_mean
    combined = float(np.hypot(a_error, b_error))
    sigmas = difference / combined if combined > 0 else float("inf") * np.sign(difference)
    percent = 100.0 * difference / b_mean if b_mean != 0 else float("nan")
    return difference, sigmas, percent


def combine(averages, spread=0.0):
    """The mean of independent estimates (for example seeds), with the error of that mean.

    The error is the largest of the propagated one, the scatter of the
    estimates themselves and, where the spread between such estimates is
    known from elsewhere (`spread`: their standard deviation, for example
    pooled_spread over other points), spread / sqrt(k). So seeds that
    disagree beyond their error bars widen the result instead of being
    hidden, and one or two seeds that happen to agree do not pass for more.
    """
    means = np.array([a.mean for a in averages])
    errors = np.array([a.error for a in averages])
    k = len(averages)
    if k == 0:
        raise ValueError("combine: no estimates")
    if not spread >= 0.0:
        raise ValueError(f"combine: spread {spread} is not a standard deviation")
    propagated = float(np.sqrt(np.sum(errors ** 2)) / k)
    scatter = float(means.std(ddof=1) / np.sqrt(k)) if k > 1 else 0.0
    return float(means.mean()), max(propagated, scatter, spread / np.sqrt(k))


def pooled_spread(groups):
    """The standard deviation within groups, pooled over the groups: for
    example the spread between pours, from every point run with two or more.
    Returns (sqrt(sum of squared deviations from each group's mean / sum of
    (size - 1)), those degrees of freedom); (None, 0) when no group has two
    values."""
    squares, dof = 0.0, 0
    for values in groups:
        x = np.asarray(values, dtype=float)
        if x.size < 2:
            continue
        squares += float(np.sum((x - x.mean()) ** 2))
        dof += x.size - 1
    return (float(np.sqrt(squares / dof)), dof) if dof else (None, 0)
