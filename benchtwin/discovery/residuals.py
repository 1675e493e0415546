"""Residual analysis: noise from the data, whiteness, and where the model is off.

* **Noise.** Second differences ``y[i+1] - 2 y[i] + y[i-1]`` of a smooth
  signal sampled fast are almost pure noise, with variance ``6 sigma^2``
  for white noise. A robust spread (median absolute deviation) per block of
  samples ignores the kinks at input steps, and a fit of the block
  variances to ``a^2 + (b y)^2`` captures sensors whose noise grows with the
  reading (a flow meter's percentage of reading) as well as constant noise.
* **Whiteness.** Ljung-Box portmanteau test on the standardized residual.
* **Windows.** Where the moving mean of the standardized residual exceeds
  one noise standard deviation, merged into time spans and labelled with
  the operating region (levels of the inputs, transients after a step,
  warm-up at the start).

References
----------
Ljung, G. M. and Box, G. E. P. (1978). On a measure of lack of fit in time
series models. Biometrika 65(2), 297-303. doi:10.1093/biomet/65.2.297
"""

import math
from dataclasses import dataclass, field

import numpy as np

#: a signal is "at the noise level" when its RMS residual is within this factor of the noise
AT_NOISE = 1.2
#: Ljung-Box p-value below which a residual is called coloured
WHITE_ALPHA = 1e-3
#: the least noise a column is credited with, per unit of the fits' rtol, relative to its
#: largest reading: a noise-free column (a logged controller output, a synthetic
#: record) cannot be matched closer than the integrator's accuracy, and weighted by a
#: sigma of 1e-12 its last 1e-7 of solver error outweighed every noisy column (the
#: electric-pump loop's noise-free current made the workflow adopt a sensor offset
#: and an unnamed term that were not there). 100: the record and the fit, both integrated
#: at rtol 1e-7, differed by 12 rtol of the current's largest reading (4e-5 of 35 A);
#: at 10 that residual was not white and read as a discrepancy
ACCURACY_FLOOR = 100.0


def resolution(y):
    """The step of a quantized record (its logger's resolution), or 0.0.

    A record is taken as quantized when at least a fifth of its successive samples
    repeat exactly and nine tenths of the other differences are whole multiples of the
    smallest one (a bench logger writing 0.1 K steps, a CSV rounded to 2 decimals).

    >>> resolution(np.round(np.linspace(300.0, 301.0, 400), 2))
    0.01
    >>> resolution(np.linspace(300.0, 301.0, 400))
    0.0
    """
    y = np.asarray(y, dtype=float)
    y = y[np.isfinite(y)]
    if len(y) < 20:
        return 0.0
    d = np.abs(np.diff(y))
    tiny = 1e-12 * max(np.max(np.abs(y)), 1.0)
    moved = d[d > tiny]
    if len(moved) < 5 or np.mean(d <= tiny) < 0.2:
        return 0.0
    q = float(np.min(moved))
    steps = moved / q
    if np.mean(np.abs(steps - np.round(steps)) < 1e-3) < 0.9:
        return 0.0
    return float(np.round(q, 8 - int(np.floor(np.log10(q)))))  # 0.00999999999999 -> 0.01


def noise_floor(y, rtol):
    """The least standard deviation ``noise_model`` gives ``y``, and why.

    The larger of the record's quantization noise (``resolution / sqrt(12)``) and the
    fits' accuracy (:data:`ACCURACY_FLOOR` ``* rtol *`` the largest reading).

    Returns
    -------
    (float, str)
        The floor, in the column's units, and ``"resolution"`` or ``"solver accuracy"``.
    """
    y = np.asarray(y, dtype=float)
    finite = y[np.isfinite(y)]
    scale = float(np.max(np.abs(finite))) if len(finite) else 1.0
    accuracy = ACCURACY_FLOOR * float(rtol) * max(scale, 1e-300)
    quantum = resolution(finite) / math.sqrt(12.0)
    if quantum > accuracy:
        return quantum, "resolution"
    return accuracy, "solver accuracy"


def noise_model(y, block=None, floor=None):
    """Noise standard deviation per sample of ``y``, estimated from the data alone.

    Parameters
    ----------
    y : ndarray
        Samples of one signal.
    block : int, optional
        Samples per block for the local spread (default ``max(30, n / 30)``).
    floor : float, optional
        The least sigma returned, in ``y``'s units (see :func:`noise_floor`; default
        ``1e-12`` of the largest reading).

    Returns
    -------
    ndarray
        ``sigma_i = sqrt(a^2 + (b y_i)^2)``, same length as ``y``.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> t = np.linspace(0, 100, 2001)
    >>> y = 300 + 20 * np.tanh(t / 30) + 0.15 * rng.standard_normal(t.size)
    >>> s = noise_model(y)
    >>> bool(abs(s.mean() - 0.15) < 0.02)
    True
    """
    y = np.asarray(y, dtype=float)
    n = len(y)
    if floor is None:
        floor = 1e-12 * max(np.max(np.abs(y)), 1.0) if n else 1e-12
    if n < 8:
        return np.full(n, max(np.std(y), floor, 1e-12))
    d2 = y[2:] - 2 * y[1:-1] + y[:-2]
    block = block or max(30, n // 30)
    centres, var = [], []
    for a in range(0, len(d2), block):
        seg = d2[a:a + block]
        if len(seg) < 10:
            continue
        mad = np.median(np.abs(seg - np.median(seg)))
        var.append((1.4826 * mad) ** 2 / 6.0)
        centres.append(np.mean(y[a + 1:a + 1 + len(seg)] ** 2))
    var, centres = np.array(var), np.array(centres)
    if len(var) == 0 or not np.max(var) > 0:  # too short, or every block's spread is 0
        return np.full(n, floor)
    # var = a2 + b2 * y^2 with a2, b2 >= 0, fitted in relative terms (a quiet block
    # counts as much as a noisy one): least squares reweighted by the fitted variance,
    # not by each block's own noisy estimate, which would bias the fit low
    X = np.column_stack([np.ones_like(centres), centres])
    coef = np.array([np.median(var), 0.0])
    for it in range(6):
        fitted = np.maximum(X @ coef, 1e-12 * np.max(var))  # weights stay finite
        # blocks in a fast transient carry signal curvature too: leave out the ones far
        # above the fit (a block of 30 samples scatters by about 50 %, so 3.5 times is a
        # transient, not noise; a tighter cut would bias the estimate low)
        w = 1.0 / fitted if it == 0 else np.where(var > 3.5 * fitted, 0.0, 1.0 / fitted)
        A, rhs = X * w[:, None], var * w
        new = np.linalg.lstsq(A, rhs, rcond=None)[0]
        if new[0] < 0 or new[1] < 0:
            only_a = np.array([max(np.linalg.lstsq(A[:, :1], rhs, rcond=None)[0][0], 0.0), 0.0])
            only_b = np.array([0.0, max(np.linalg.lstsq(A[:, 1:], rhs, rcond=None)[0][0], 0.0)])
            new = min((only_a, only_b), key=lambda c: np.sum((A @ c - rhs) ** 2))
        coef = new
    sigma = np.sqrt(np.maximum(coef[0] + coef[1] * y ** 2, 0.0))
    return np.maximum(sigma, floor)


def rms_noise(sigma):
    """One number for a noise model: the RMS of the per-sample sigma."""
    return float(np.sqrt(np.mean(np.asarray(sigma) ** 2)))


def ljung_box(r, lags=None):
    """Ljung-Box statistic and p-value of the sequence ``r``.

    Parameters
    ----------
    r : ndarray
    lags : int, optional
        Number of autocorrelations summed (default ``min(20, n // 10)``).

    Returns
    -------
    (Q, p) : float, float
        The p-value uses the Wilson-Hilferty approximation of the chi-square
        distribution with ``lags`` degrees of freedom.

    Examples
    --------
    >>> rng = np.random.default_rng(1)
    >>> ljung_box(rng.standard_normal(2000))[1] > 0.01
    True
    >>> ljung_box(np.sin(np.linspace(0, 20, 2000)))[1] < 1e-6
    True
    """
    r = np.asarray(r, dtype=float)
    n = len(r)
    lags = lags or max(1, min(20, n // 10))
    r = r - r.mean()
    denom = float(r @ r)
    if denom <= 0:
        return 0.0, 1.0
    q = 0.0
    for k in range(1, lags + 1):
        rho = float(r[k:] @ r[:-k]) / denom
        q += rho * rho / (n - k)
    q *= n * (n + 2)
    return q, _chi2_sf(q, lags)


def _chi2_sf(x, k):
    """Upper tail of chi-square(k) by Wilson-Hilferty (accurate to ~1e-3 for k >= 5)."""
    if x <= 0:
        return 1.0
    z = ((x / k) ** (1 / 3) - (1 - 2 / (9 * k))) / math.sqrt(2 / (9 * k))
    return 0.5 * math.erfc(z / math.sqrt(2))


@dataclass
class SignalResidual:
    """How one measured column compares with the model."""

    column: str
    rms: float
    max: float
    noise: float
    ljung_box_p: float
    bias: float
    #: the column's sigma is its floor (:func:`noise_floor`), not noise measured in it
    floored: bool = False

    @property
    def white(self):
        return self.ljung_box_p >= WHITE_ALPHA

    @property
    def at_noise(self):
        return self.rms <= AT_NOISE * self.noise

    @property
    def adequate(self):
        # below a floor the residual is the solver's error or the logger's rounding,
        # which need not be white: only its size can be asked
        return self.at_noise if self.floored else self.white and self.at_noise


@dataclass
class Analysis:
    """Residual analysis of one model against the data."""

    signals: dict                  # column -> SignalResidual
    windows: list = field(default_factory=list)

    @property
    def adequate(self):
        return all(s.adequate for s in self.signals.values())

    def discrepant(self):
        return [c for c, s in self.signals.items() if not s.adequate]

    def rms(self):
        return {c: s.rms for c, s in self.signals.items()}

    def max(self):
        return {c: s.max for c, s in self.signals.items()}


def analyse(t, measured, predicted, sigma, inputs=None, mask=None, width=None, floored=()):
    """Compare predictions with measurements.

    Parameters
    ----------
    t : ndarray, s
    measured, predicted : dict column -> ndarray
    sigma : dict column -> ndarray
        Noise standard deviation per sample.
    inputs : dict column -> ndarray, optional
        Input samples, for labelling windows by operating region.
    mask : bool ndarray, optional
        Samples to analyse (default all).
    width : int, optional
        Samples in the moving mean that finds windows (default ``max(10, n / 60)``).
    floored : collection of str
        Columns whose sigma is their floor (:func:`noise_floor`): adequate when their
        residual is at that level, white or not.

    Returns
    -------
    Analysis
    """
    n = len(t)
    mask = np.ones(n, dtype=bool) if mask is None else np.asarray(mask, bool)
    signals, windows = {}, []
    width = width or max(10, n // 60)
    for c, ym in measured.items():
        e = predicted[c] - ym
        s = np.broadcast_to(np.asarray(sigma[c], float), (n,))
        em = e[mask]
        q, p = ljung_box(em / s[mask])
        signals[c] = SignalResidual(c, float(np.sqrt(np.mean(em ** 2))), float(np.max(np.abs(em))),
                                    rms_noise(s[mask]), float(p), float(np.mean(em)),
                                    c in floored)
        for a, b in _windows(e / s, width):
            windows.append({"signal": c, "start_s": float(t[a]), "end_s": float(t[b]),
                            "peak_residual": float(e[a:b + 1][np.argmax(np.abs(e[a:b + 1]))]),
                            "region": label_region(t, a, b, inputs or {}, measured)})
    windows.sort(key=lambda w: (w["start_s"], w["signal"]))
    return Analysis(signals, windows)


def _windows(z, width):
    """Index spans where the moving mean of the standardized residual ``z`` exceeds 1."""
    n = len(z)
    if n < 3:
        return []
    w = min(width, n)
    kernel = np.ones(w) / w
    m = np.convolve(z, kernel, mode="same")
    over = np.abs(m) > 1.0
    spans, a = [], None
    for i, o in enumerate(over):
        if o and a is None:
            a = i
        elif not o and a is not None:
            spans.append((a, i - 1))
            a = None
    if a is not None:
        spans.append((a, n - 1))
    # merge spans closer than one window width; drop spans shorter than half a width
    merged = []
    for a, b in spans:
        if merged and a - merged[-1][1] <= w:
            merged[-1] = (merged[-1][0], b)
        else:
            merged.append((a, b))
    return [(a, b) for a, b in merged if b - a + 1 >= max(2, w // 2)]


def label_region(t, a, b, inputs, measured):
    """Words for the operating region of samples ``a..b``.

    Each input's mean over the window is called low, mid or high against
    that input's range in the whole record; a window that starts within 10 %
    of the record after an input step is a transient, one at the start of
    the record a warm-up. Without inputs, the levels of the measured signals
    are used (a run-down at high or low speed).
    """
    words = []
    span = t[-1] - t[0]
    signals = inputs if inputs else measured
    for name, v in signals.items():
        lo, hi = float(np.min(v)), float(np.max(v))
        if hi - lo <= 1e-12 * max(abs(hi), 1.0):
            continue
        level = (float(np.mean(v[a:b + 1])) - lo) / (hi - lo)
        word = "low" if level < 1 / 3 else ("high" if level > 2 / 3 else "mid")
        words.append(f"{_base(name)} {word}")
    if inputs:
        steps = sorted({int(k) + 1 for v in inputs.values() for k in np.nonzero(np.diff(v))[0]})
        before = [s for s in steps if s <= a + 1]
        if not before and t[a] - t[0] < 0.1 * span:
            words.insert(0, "warm-up")
        elif before and t[a] - t[before[-1]] < 0.1 * span:
            words.insert(0, f"transient after the step at {t[before[-1]]:g} s")
        else:
            words.insert(0, "steady")
    return ", ".join(words)


def _base(column):
    for suffix in ("_W", "_rpm", "_kg_s", "_m3_s", "_K", "_rad_s", "_Pa", "_s"):
        if column.endswith(suffix):
            return column[:-len(suffix)]
    return column
