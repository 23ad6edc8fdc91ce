"""The paper's claims about depth profiles, as functions of measured profiles.

For the profile families of Silbert et al. (2003), section IV: the Bagnold
velocity profile of thick piles,

    v_x(z) = A [h^alpha - (h - z)^alpha],   alpha = 3/2 (eq. 2),

fitted with alpha free so that its error bar says how Bagnold a profile is;
how linear a thin pile's profile is; whether the volume fraction is constant
through the bulk; and the stress ratio -sigma_xz / sigma_zz of each bulk bin
against tan(theta). z is the height above the base surface [d], h the pile
height [d]; "bulk" is the part of the pile away from the base and the free
surface (from `low` h to `high` h; by default chute.analysis.measures.BULK_RANGE).
"""
from dataclasses import dataclass

import numpy as np
from scipy import optimize, stats

from chute.analysis.measures import BULK_RANGE, bulk_bins


def bagnold_velocity(z, h, amplitude, alpha=1.5):
    """A [h^alpha - (h - z)^alpha], zero at the base, for 0 <= z <= h."""
    depth = np.clip(h - np.asarray(z, dtype=float), 0.0, None)
    return amplitude * (h ** alpha - depth ** alpha)


@dataclass(frozen=True)
class BagnoldFit:
    amplitude: float
    alpha: float
    alpha_error: float
    interval: tuple         # 95 % interval of alpha
    chi2_per_dof: float
    points: int


def fit_bagnold(z, v_x, h, v_error=None, low=0.0, high=1.0):
    """Fits A and alpha of the Bagnold profile to the bins whose centres lie in
    [low h, high h]; `v_error` weighs them (else they weigh the same and the
    scatter sets the error). A ValueError when fewer than 4 bins remain."""
    z, v = np.asarray(z, dtype=float), np.asarray(v_x, dtype=float)
    inside = bulk_bins(z, h, low, high)
    if inside.sum() < 4:
        raise ValueError(f"fit_bagnold: {inside.sum()} bins in [{low * h:g}, {high * h:g}] d, need 4")
    sigma = None if v_error is None else np.asarray(v_error, dtype=float)[inside]
    if sigma is not None and np.any(sigma <= 0):
        raise ValueError("fit_bagnold: v_error must be positive")
    zi, vi = z[inside], v[inside]
    guess_a = max(vi.max(), 1e-12) / h ** 1.5
    params, cov = optimize.curve_fit(lambda zz, a, al: bagnold_velocity(zz, h, a, al), zi, vi, p0=(guess_a, 1.5),
                                     sigma=sigma, absolute_sigma=sigma is not None, bounds=([0, 0.1], [np.inf, 5]))
    resid = vi - bagnold_velocity(zi, h, *params)
    dof = zi.size - 2
    chi2 = float(np.sum((resid / (1.0 if sigma is None else sigma)) ** 2)) / dof
    if sigma is not None and chi2 > 1.0:
        cov = cov * chi2
    error = float(np.sqrt(cov[1, 1]))
    t = stats.t.ppf(0.975, dof)
    return BagnoldFit(float(params[0]), float(params[1]), error, (params[1] - t * error, params[1] + t * error),
                      chi2, int(zi.size))


def linearity(z, v_x, h, low=0.1, high=0.9):
    """R^2 of a straight line through the bulk bins of v_x(z): 1 for a linear
    profile (the paper's thin piles), lower for a curved one."""
    z, v = np.asarray(z, dtype=float), np.asarray(v_x, dtype=float)
    inside = bulk_bins(z, h, low, high)
    if inside.sum() < 3:
        raise ValueError(f"linearity: {inside.sum()} bins in the bulk, need 3")
    r = stats.linregress(z[inside], v[inside]).rvalue
    return float(r * r)


def bulk_constancy(z, phi, phi_error, h, low=BULK_RANGE[0], high=BULK_RANGE[1]):
    """(mean phi over the bulk bins, chi^2 per dof of the bins against that
    mean): chi^2 per dof near 1 means constant within the errors."""
    z, phi, err = (np.asarray(a, dtype=float) for a in (z, phi, phi_error))
    inside = bulk_bins(z, h, low, high)
    if inside.sum() < 2 or np.any(err[inside] <= 0):
        raise ValueError("bulk_constancy: needs 2 bulk bins with positive errors")
    w = 1.0 / err[inside] ** 2
    mean = float(np.sum(w * phi[inside]) / np.sum(w))
    chi2 = float(np.sum(w * (phi[inside] - mean) ** 2)) / (inside.sum() - 1)
    return mean, chi2


def stress_ratio(sigma_xz, sigma_zz):
    """-sigma_xz / sigma_zz per bin (NaN where sigma_zz is zero: above the pile)."""
    xz, zz = np.asarray(sigma_xz, dtype=float), np.asarray(sigma_zz, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(zz != 0.0, -xz / zz, np.nan)


def stress_ratio_deviation(z, sigma_xz, sigma_zz, h, tilt_deg, low=BULK_RANGE[0], high=BULK_RANGE[1]):
    """The bulk bins' -sigma_xz / sigma_zz minus tan(theta): the paper's claim is
    that it vanishes in every bulk bin of a steady flow (the momentum balance
    of a uniform flow down an incline)."""
    inside = bulk_bins(z, h, low, high)
    return stress_ratio(sigma_xz, sigma_zz)[inside] - np.tan(np.radians(tilt_deg))


@dataclass(frozen=True)
class PowerLaw:
    exponent: float
    exponent_error: float
    prefactor: float
    chi2_per_dof: float
    points: int


def fit_power_law(x, y, y_error=None):
    """y = c x^p through the points with x > 0 and y > 0, fitted as a line in
    log-log with the errors of log y (y_error / y; the errors of x are left
    out); a chi^2 per dof above 1 widens the error. For the paper's
    T_x ~ strain_rate^2 (eq. 8) and Bagnold's sigma_xz ~ strain_rate^2."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    err = None if y_error is None else np.asarray(y_error, dtype=float)
    ok = (x > 0) & (y > 0) & np.isfinite(x) & np.isfinite(y)
    if err is not None:
        ok &= np.isfinite(err) & (err > 0)
    if ok.sum() < 3:
        raise ValueError(f"fit_power_law: {ok.sum()} usable points, need 3")
    lx, ly = np.log(x[ok]), np.log(y[ok])
    sigma = np.ones(lx.size) if err is None else err[ok] / y[ok]
    (p, c), cov = np.polyfit(lx, ly, 1, w=1.0 / sigma, cov="unscaled")
    chi2 = float(np.sum(((ly - (p * lx + c)) / sigma) ** 2)) / (lx.size - 2)
    if err is None or chi2 > 1.0:
        cov = cov * chi2
    return PowerLaw(float(p), float(np.sqrt(cov[0, 0])), float(np.exp(c)), chi2, int(lx.size))
