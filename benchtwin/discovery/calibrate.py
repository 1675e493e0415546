"""Weighted least squares on the measured signals, by Levenberg-Marquardt.

The residual of sample ``i`` of column ``c`` is ``(y_model - y_meas) / sigma``
with ``sigma`` the noise level estimated from the data, so the cost is a
chi-square and its minimum is about the number of samples when the model
is adequate. The Jacobian comes from the integrators' forward sensitivities
(:class:`~benchtwin.discovery.model.Trajectory`), exactly, not by finite
differences.

At the optimum the Fisher information ``F = J^T J`` gives the covariance
``s^2 F^-1`` (``s^2`` the reduced chi-square, so a misfit widens the
intervals honestly), 95 % confidence intervals, correlations, and flags for
parameters the data cannot pin down: a relative standard error above 50 %,
or a direction of ``F`` whose eigenvalue is below ``1e-10`` of the largest
(the parameter takes part in a combination only the product or ratio of
which the data sees).

References
----------
Marquardt, D. W. (1963). An algorithm for least-squares estimation of
nonlinear parameters. SIAM J. Appl. Math. 11(2), 431-441. doi:10.1137/0111030
"""

from dataclasses import dataclass, field

import numpy as np

from ..errors import SimulationError

#: relative standard error above which a parameter is called poorly determined
REL_STD_POOR = 0.5
#: eigenvalue ratio of the Fisher information below which a direction is unidentifiable
EIG_RATIO = 1e-10
#: correlation above which two parameters are reported as confounded
CORR_HIGH = 0.99


@dataclass
class Estimate:
    """One estimated quantity, in its own unit."""

    path: str
    kind: str
    owner: str
    value: float
    std: float
    ci95: tuple
    flag: str            # 'identifiable', 'poorly_determined', 'not_identifiable', 'at_bound'
    correlated_with: list = field(default_factory=list)
    unit: str = ""

    def as_dict(self):
        return {"path": self.path, "kind": self.kind, "owner": self.owner,
                "value": self.value, "std": self.std, "ci95": list(self.ci95),
                "identifiability": self.flag, "correlated_with": self.correlated_with,
                "unit": self.unit}


@dataclass
class Fit:
    """The outcome of one calibration."""

    theta: np.ndarray
    estimates: list
    chi2: float              # weighted sum of squares on the calibration samples
    n: int                   # calibration samples (all columns)
    k: int                   # estimated quantities
    prediction: object       # Prediction at the optimum (all samples)
    iterations: int
    converged: bool
    message: str = ""

    @property
    def bic(self):
        """Bayesian information criterion with known noise: ``chi2 + k ln n``."""
        return float(self.chi2 + self.k * np.log(max(self.n, 1)))

    def values(self):
        return {e.path: e.value for e in self.estimates}


def residual_vector(pred, data, sigma, mask, columns):
    """Stacked weighted residuals on the masked samples."""
    return np.concatenate([((pred.y[c] - data[c]) / sigma[c])[mask] for c in columns])


def calibrate(traj, data, sigma, mask=None, theta0=None, max_iter=40, tol=1e-6,
              give_up=None):
    """Fit the free quantities of ``traj`` to ``data``.

    Parameters
    ----------
    traj : Trajectory
    data : dict column -> ndarray
        Measured values at ``traj.t``.
    sigma : dict column -> ndarray or float
        Noise standard deviation per sample (or per column).
    mask : bool ndarray, optional
        Samples used in the fit (others are held out); all by default.
    theta0 : ndarray, optional
        Scaled start values (default: the model's values).
    max_iter : int
    tol : float
        Stop when the relative decrease of chi-square is below ``tol``.
    give_up : callable(iteration, chi2) -> bool, optional
        Stop early (a candidate racing others that is clearly worse).

    Returns
    -------
    Fit
    """
    columns = [ch.column for ch in traj.outputs]
    n_t = len(traj.t)
    mask = np.ones(n_t, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
    sig = {c: np.broadcast_to(np.asarray(sigma[c], dtype=float), (n_t,)) for c in columns}
    lo, hi = traj.bounds()
    theta = np.clip(traj.theta0() if theta0 is None else np.asarray(theta0, float), lo, hi)
    k = len(theta)

    def jac_stack(pred):
        return np.vstack([(pred.jac[c] / sig[c][:, None])[mask] for c in columns])

    pred = traj.predict(theta, jacobian=k > 0)
    r = residual_vector(pred, data, sig, mask, columns)
    cost = float(r @ r)
    if k == 0:
        return Fit(theta, [], cost, r.size, 0, pred, 0, True, "nothing to estimate")
    J = jac_stack(pred)
    lam = 1e-3
    converged, message, it = False, "", 0
    for it in range(1, max_iter + 1):
        A = J.T @ J
        g = J.T @ r
        # projected step: a quantity at a bound that the gradient pushes outwards stays there
        active = ((theta <= lo) & (g > 0)) | ((theta >= hi) & (g < 0))
        idx = np.nonzero(~active)[0]
        if idx.size == 0:
            converged, message = True, "every quantity at a bound"
            break
        Ai, gi = A[np.ix_(idx, idx)], g[idx]
        d = np.sqrt(np.maximum(np.diag(Ai), 1e-30))
        improved = False
        for _ in range(12):
            M = Ai + lam * np.diag(d ** 2)
            try:
                step_i = -np.linalg.solve(M, gi)
            except np.linalg.LinAlgError:
                step_i = -np.linalg.lstsq(M, gi, rcond=None)[0]
            step = np.zeros(k)
            step[idx] = step_i
            trial = np.clip(theta + step, lo, hi)
            try:
                p_try = traj.predict(trial)
                r_try = residual_vector(p_try, data, sig, mask, columns)
                c_try = float(r_try @ r_try)
            except SimulationError:
                c_try = np.inf
            if c_try < cost:
                improved = True
                break
            lam *= 10.0
        if not improved:
            converged, message = True, "no step decreases chi-square further"
            break
        decrease = cost - c_try
        small_step = np.max(np.abs(trial - theta) / np.maximum(np.abs(theta), 1e-3)) < 1e-8
        theta = trial
        lam = max(lam / 10.0, 1e-9)
        pred = traj.predict(theta, jacobian=True)
        r = residual_vector(pred, data, sig, mask, columns)
        cost = float(r @ r)
        J = jac_stack(pred)
        if decrease < tol * cost or decrease < 1e-3 or small_step:
            converged, message = True, "chi-square no longer decreases"
            break
        if give_up is not None and give_up(it, cost):
            message = "stopped early: clearly worse than another candidate"
            break
    else:
        message = f"stopped after {max_iter} iterations"
    estimates = _estimates(traj, theta, J, cost, r.size, lo, hi)
    return Fit(theta, estimates, cost, r.size, k, pred, it, converged, message)


def _estimates(traj, theta, J, cost, n, lo, hi):
    """Values, covariance, confidence intervals and identifiability flags."""
    k = len(theta)
    F = J.T @ J
    s2 = cost / max(n - k, 1)
    # scale-free view of F for the eigen-analysis (columns normalised)
    norms = np.sqrt(np.maximum(np.diag(F), 1e-300))
    Fn = F / np.outer(norms, norms)
    w, V = np.linalg.eigh(Fn)
    weak = w < EIG_RATIO * max(w.max(), 1e-300)
    cov = s2 * np.linalg.pinv(F, rcond=1e-12)
    std = np.sqrt(np.maximum(np.diag(cov), 0.0))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(std, std)
    scale = traj.scale
    out = []
    for j, f in enumerate(traj.free):
        value = float(theta[j] * scale[j])
        sd = float(std[j] * scale[j])
        flag = "identifiable"
        if any(weak[i] and abs(V[j, i]) > 0.1 for i in range(k)) or norms[j] < 1e-150:
            flag = "not_identifiable"
            sd = float("inf")
        elif sd > REL_STD_POOR * max(abs(value), 1e-12 if f.kind != "offset" else 0.0) \
                and f.kind != "offset":
            flag = "poorly_determined"
        elif np.isclose(theta[j], lo[j]) or np.isclose(theta[j], hi[j]):
            flag = "at_bound"
        partners = [traj.free[i].path for i in range(k)
                    if i != j and np.isfinite(corr[j, i]) and abs(corr[j, i]) > CORR_HIGH]
        if partners and flag == "identifiable":
            flag = "poorly_determined"
        ci = (value - 1.96 * sd, value + 1.96 * sd)
        out.append(Estimate(f.path, f.kind, f.owner, value, sd, ci, flag, partners, f.unit))
    return out
