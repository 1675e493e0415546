"""Newton's method on the algebraic equations with the integrators' own sparse Jacobian.

Consistent initialization used to build a CasADi rootfinder, whose symbolic
Jacobian cost as much as the integrator's (0.17 s on a 1,000-component
cooling ladder). The integrators' Jacobian function already holds
``d alg / d z``: here it is evaluated into scipy's sparse LU. Whatever this
cannot solve (a singular Jacobian at the guess, a stalled line search) is
left to :class:`.nonlinear.NonlinearSolver` and its fallbacks.
"""

import numpy as np
from scipy.sparse import csc_matrix
from scipy.sparse.linalg import splu

from .buffers import call_into_numpy

#: largest residual (in the equations' own units) at which a solution is taken
ACCEPT_RESIDUAL = 1e-9
#: or largest residual scaled by its row (each divided by its row's largest Jacobian entry
#: times the unknown's nominal value, so: the change of an unknown, in nominal values, it
#: stands for): the rounding floor of equations summing large terms (the loop equations
#: of a 10,000-component network: 2e-9 Pa, 7e-12 scaled), far below any integrator
#: tolerance; a Newton that fails stops orders above it (12 Pa, 1e-3 scaled)
ACCEPT_SCALED_RESIDUAL = 1e-10
#: scaled residual of a start taken as solved without a step: a hundredth of acceptance
ALREADY_SOLVED = 1e-2 * ACCEPT_SCALED_RESIDUAL


class SparseNewton:
    """Solve ``alg(x, z, p, u, t) = 0`` for ``z`` with the functions ``daeF`` and ``jacF``
    (inputs ``t, x, z, p, u`` of the span DAE: normalized time, states, algebraics,
    ``CompiledSystem.span_parameters`` and nothing)."""

    def __init__(self, daeF, jacF, nominal):
        self.daeF, self.jacF = daeF, jacF
        self.scale = np.maximum(np.abs(np.asarray(nominal, dtype=float)), 1e-12)
        sp = jacF.sparsity_out(jacF.index_out("jac_alg_z"))
        self.shape = (sp.size1(), sp.size2())
        self.colind, self.row = np.array(sp.colind()), np.array(sp.row())
        self._entry_scale = self.scale[np.repeat(np.arange(self.shape[1]),
                                                 np.diff(self.colind))]

    def _call(self, f, output, x, z, p_span):
        args = {"t": np.zeros(1), "x": x, "z": z, "p": p_span, "u": np.zeros(0)}
        return call_into_numpy(f, args, [output])[0][output]

    def solve(self, z0, x, p_span, max_iter=60, abstol=1e-12, steptol=1e-14,
              accept=ACCEPT_RESIDUAL, max_stalls=5):
        """Return ``(z, max |alg|, max scaled |alg|)``, or None where Newton cannot go on
        (the scaled residual: see :data:`ACCEPT_SCALED_RESIDUAL`).

        Steps are backtracked on the residuals' 2-norm, each row scaled by its largest
        Jacobian entry (times the unknown's nominal value) at the start: equations in
        pascals and in cubic metres per second then weigh alike (on the largest
        unscaled residual, Newton stalled at 12 Pa on a loop-form cooling circuit).
        Where no step lowers it, Newton is either at the residual's rounding floor
        (below ``accept``: done) or at a point whose Jacobian misleads it (a network of
        ``Q|Q|`` laws at zero flow): there the shortest trial step is taken anyway, at
        most ``max_stalls`` times, which moves it off that point (the rootfinder's
        full-step variant did the same job).
        """
        g = lambda z: self._call(self.daeF, "alg", x, z, p_span).ravel()  # noqa: E731
        z = np.asarray(z0, dtype=float).copy()
        r = g(z)
        norm = np.max(np.abs(r)) if r.size else 0.0
        row_scale = None

        def result(z, r, norm):
            scaled = float(np.max(np.abs(row_scale * r))) if row_scale is not None else \
                (0.0 if norm <= abstol else np.inf)
            return z, float(norm), scaled

        stalls = 0
        for _ in range(max_iter):
            if not np.isfinite(norm):
                return None
            if norm <= abstol:
                break
            data = self._call(self.jacF, "jac_alg_z", x, z, p_span).ravel(order="F")
            if row_scale is None:
                # each row's largest |entry| times its unknown's nominal (numpy on the CSC
                # arrays: scipy's sparse abs, multiply and max took 0.8 ms on 7 unknowns)
                size = np.zeros(self.shape[0])
                np.maximum.at(size, self.row, np.abs(data) * self._entry_scale)
                row_scale = 1.0 / np.where(size > 0, size, 1.0)
                merit = np.linalg.norm(row_scale * r)
                if norm < accept and np.max(np.abs(row_scale * r)) <= ALREADY_SOLVED:
                    # a start already at rounding (the algebraics after an event that
                    # moved none of them): no step can lower it, and the line search
                    # tried 17 before giving up (fan_cooling: 6 residual calls a solve)
                    return result(z, r, norm)
            jac = csc_matrix((data, self.row, self.colind), shape=self.shape)
            try:
                lu = splu(jac)
            except RuntimeError:  # singular at this point
                return None
            step = lu.solve(-r)
            if not np.all(np.isfinite(step)):
                return None
            lam = 1.0
            while True:  # backtracking on the scaled residual
                z_new = z + lam * step
                r_new = g(z_new)
                m_new = np.linalg.norm(row_scale * r_new)
                if np.isfinite(m_new) and m_new < merit:
                    break
                lam *= 0.5
                if lam < 1e-5:
                    break
            n_new = np.max(np.abs(r_new))
            if not (np.isfinite(m_new) and m_new < merit):
                stalls += 1
                if norm < accept or stalls > max_stalls or not np.isfinite(n_new):
                    return result(z, r, norm)
            small_step = np.max(np.abs(lam * step) / self.scale) <= steptol
            z, r, norm, merit = z_new, r_new, n_new, m_new
            if small_step:
                break
        return result(z, r, norm)
