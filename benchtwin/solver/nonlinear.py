"""Solving g(w; q) = 0 for w: CasADi Newton, with a least-squares fallback.

Newton from the start guesses is fast; where it fails (a Jacobian singular
at the guess, as ``Q |Q|`` is at zero flow) the residual norm is minimized
with IPOPT, which regularizes the singular steps, and Newton polishes.
"""

import casadi as ca
import numpy as np


class NonlinearSolver:
    """Solver for ``g(w, q) = 0`` built once, called for many ``q``.

    Parameters
    ----------
    w : SX, unknowns; q : SX, known values; g : SX, residuals (len(w))
    w_scale : array, typical magnitudes of ``w`` (unknowns are scaled by it)
    """

    def __init__(self, w, q, g, w_scale):
        self.n = w.numel()
        self.scale = np.maximum(np.abs(np.asarray(w_scale, dtype=float)), 1e-12)
        zeta = ca.SX.sym("zeta", self.n)
        gs = ca.substitute(g, w, zeta * ca.DM(self.scale))
        self.G = ca.Function("G", [zeta, q], [gs])
        # a trial step may leave the domain (a square root of a negative pressure drop):
        # that NaN is an outcome the fallbacks below handle, not a message for the user
        self.newton = ca.rootfinder("newton", "newton", self.G, self._newton_options())
        self._newton_full = None  # built when first needed: each rootfinder derives a Jacobian
        self._ls = None
        self._q, self._zeta, self._g = q, zeta, gs

    @staticmethod
    def _newton_options(**extra):
        opts = {"abstol": 1e-12, "abstolStep": 1e-14, "max_iter": 60, "error_on_fail": False,
                "show_eval_warnings": False}
        opts.update(extra)
        return opts

    @property
    def newton_full(self):
        """Newton with full steps: the line search can stall on Q|Q| networks far from a
        root (a step that first raises the residual, then converges quadratically)."""
        if self._newton_full is None:
            self._newton_full = ca.rootfinder("newton_full", "newton", self.G,
                                              self._newton_options(line_search=False))
        return self._newton_full

    def _least_squares(self):
        if self._ls is None:
            qp = ca.SX.sym("qp", self._q.numel())
            g = ca.substitute(self._g, self._q, qp)
            nlp = {"x": self._zeta, "p": qp, "f": 0.5 * ca.sumsqr(g)}
            self._ls = ca.nlpsol("ls", "ipopt", nlp, {
                "ipopt.print_level": 0, "print_time": False, "ipopt.tol": 1e-16,
                "ipopt.max_iter": 500, "ipopt.sb": "yes"})
        return self._ls

    def solve(self, w0, q, tol=1e-9):
        """Return ``(w, residual_norm, method)``."""
        q = ca.DM(np.asarray(q, dtype=float))
        zeta0 = np.asarray(w0, dtype=float) / self.scale
        if self.n == 0:
            return np.zeros(0), 0.0, "none"
        method = "newton"
        zeta = self._try_newton(zeta0, q)
        res = self._norm(zeta, q) if zeta is not None else np.inf
        if not res < tol:
            z_full = self._try_newton(zeta0, q, self.newton_full)
            res_full = self._norm(z_full, q) if z_full is not None else np.inf
            if res_full < res:
                zeta, res = z_full, res_full
        if not res < tol:
            method = "least-squares + newton"
            sol = self._least_squares()(x0=zeta0, p=q)
            zeta_ls = np.array(sol["x"]).ravel()
            zeta = self._try_newton(zeta_ls, q)
            if zeta is None or not self._norm(zeta, q) < self._norm(zeta_ls, q):
                zeta = zeta_ls
            res = self._norm(zeta, q)
        return zeta * self.scale, res, method

    def _try_newton(self, zeta0, q, newton=None):
        try:
            z = np.array((newton or self.newton)(zeta0, q)).ravel()
        except RuntimeError:
            return None
        return z if np.all(np.isfinite(z)) else None

    def _norm(self, zeta, q):
        r = np.array(self.G(zeta, q)).ravel()
        return float(np.max(np.abs(r))) if r.size else 0.0
