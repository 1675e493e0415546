"""The unnamed term: sparse regression on the residual of the affected balance.

When no catalogued effect explains a signal that is a state of the model
(a volume's temperature, the crankshaft speed), the balance of that state
is missing something: ``der(x) = f(x, z, p, u) + g``. The residual

    r(t) = d y_meas / dt - f(y_meas, z_model, p, u)

(derivative of the measured signal by a local least-squares slope, the
calibrated model's other variables) is regressed on a library of terms in
the model's own variables (a constant, the state, the inputs, their squares
and pairwise products) by sequentially thresholded least squares (STLSQ):
fit, drop the terms whose normalised coefficient is below a threshold,
refit, repeat; the threshold is chosen by BIC. The term found is then put
into the model's balance as parameters and refitted on the measured outputs
with exact sensitivities, so its score is comparable with the catalogue's.
It is reported as an expression, flagged ``unnamed``: a missing effect the
catalogue does not know, for an engineer to name.

References
----------
Brunton, S. L., Proctor, J. L. and Kutz, J. N. (2016). Discovering governing
equations from data by sparse identification of nonlinear dynamical
systems. PNAS 113(15), 3932-3937. doi:10.1073/pnas.1517517113
"""

from dataclasses import replace
from itertools import combinations_with_replacement

import casadi as ca
import numpy as np

from ..errors import BenchtwinError
from .model import Free

THRESHOLDS = (0.01, 0.03, 0.1, 0.3)
MAX_VARIABLES = 3


def slope(t, y, half=7):
    """Derivative of ``y`` by the least-squares slope over ``2 half + 1`` samples.

    Examples
    --------
    >>> t = np.linspace(0, 10, 101)
    >>> bool(np.allclose(slope(t, 3 * t + 1)[7:-7], 3.0))
    True
    """
    n = len(y)
    out = np.empty(n)
    for i in range(n):
        a, b = max(0, i - half), min(n, i + half + 1)
        tt, yy = t[a:b] - t[a:b].mean(), y[a:b]
        out[i] = float(tt @ (yy - yy.mean())) / max(float(tt @ tt), 1e-300)
    return out


def stlsq(theta, r, threshold):
    """Sequentially thresholded least squares; returns coefficients (zeros off the support)."""
    norms = np.linalg.norm(theta, axis=0)
    norms = np.where(norms > 0, norms, 1.0)
    A = theta / norms
    support = np.ones(A.shape[1], dtype=bool)
    xi = np.zeros(A.shape[1])
    for _ in range(20):
        xi = np.zeros(A.shape[1])
        if not support.any():
            break
        xi[support] = np.linalg.lstsq(A[:, support], r, rcond=None)[0]
        keep = np.abs(xi) >= threshold * np.max(np.abs(xi))
        if np.array_equal(keep, support):
            break
        support = keep
    return xi / norms


class InjectedTerm:
    """``der(state) += sum_k c_k term_k``: an unnamed term put into one balance."""

    def __init__(self, state, names, exprs_of, coefficients):
        self.state = state                  # state path
        self.names = list(names)            # text of each term
        self.exprs_of = exprs_of            # callable(sdae) -> list of SX terms
        self.coefficients = np.asarray(coefficients, float)
        self.paths = [f"unnamed.c{k}" for k in range(len(names))]

    def compile(self, csys):
        from ..solver import CompiledSystem
        s = csys.sdae
        syms = [ca.SX.sym(p) for p in self.paths]
        terms = self.exprs_of(s)
        i = s.x_paths.index(self.state)
        ode = list(s.ode)
        ode[i] = ode[i] + sum(c * e for c, e in zip(syms, terms))
        new = replace(s, p=list(s.p) + syms, p_paths=list(s.p_paths) + self.paths,
                      p_values=np.concatenate([s.p_values, self.coefficients]), ode=ode)
        return CompiledSystem(new)

    def free(self):
        return [Free(p, value=float(c), scale=max(abs(float(c)), 1e-12), owner="unnamed",
                     description=f"coefficient of {n}")
                for p, c, n in zip(self.paths, self.coefficients, self.names)]

    def expression(self, values=None):
        cs = self.coefficients if values is None else [values.get(p, c) for p, c in
                                                       zip(self.paths, self.coefficients)]
        parts = [f"{c:+.4g}" + ("" if n == "1" else f"*{n}") for c, n in zip(cs, self.names)]
        return f"der({self.state}) += " + " ".join(parts)


def unnamed_term(workflow, current):
    """Regress the residual of the worst state balance; refit and score the term.

    Returns
    -------
    dict or None
        ``balance``, ``signal``, ``expression``, ``terms``, ``coefficients``
        (with 95 % intervals after the output-error refit), ``flag``
        ('unnamed'), ``delta_bic``, ``adopted``, ``trial``; None when no
        discrepant signal is a state of the model.
    """
    subject, meas = workflow.subject, workflow.meas
    csys = current.variant.csys
    if getattr(csys, "sdae", None) is None:
        return None
    info = csys.info
    ranked = sorted(current.analysis.discrepant(),
                    key=lambda c: -current.analysis.signals[c].rms / current.analysis.signals[c].noise)
    target = next(((c, ch) for c in ranked for ch in subject.outputs
                   if ch.column == c and ch.path in info.x_paths), None)
    if target is None:
        return None
    column, channel = target
    i = info.x_paths.index(channel.path)
    X, Z, U, P = _trajectory(workflow, current)
    t = meas.t
    y = meas.outputs[column] / channel.gain
    cal = workflow.cal_mask
    Xm = X.copy()
    Xm[i] = y
    F = csys.dae.map(len(t))
    ode, _ = F(Xm, Z, ca.repmat(ca.DM(P), 1, len(t)), U if U.size else ca.DM(0, len(t)),
               ca.DM(t).T)
    r = slope(t, y) - np.array(ode)[i]
    # library variables: the state itself, the other measured states, the varying inputs
    variables = [(channel.path, "x", i, y)]
    for ch in subject.outputs:
        if ch.path in info.x_paths and ch.path != channel.path:
            k = info.x_paths.index(ch.path)
            variables.append((ch.path, "x", k, meas.outputs[ch.column] / ch.gain))
    for k, path in enumerate(info.u_paths):
        if U.size and np.ptp(U[k]) > 0:
            variables.append((path, "u", k, U[k]))
    variables = variables[:MAX_VARIABLES]
    # terms in deviations from the start state (temperatures above the start), inputs as they are
    refs = [0.0 if kind == "u" or np.min(v) <= 0.1 * np.max(np.abs(v)) else float(info.x_start[idx])
            for _, kind, idx, v in variables]
    names, cols, parts = ["1"], [np.ones(len(t))], [()]
    for deg in (1, 2):
        for combo in combinations_with_replacement(range(len(variables)), deg):
            names.append("*".join(_name(variables[j][0], refs[j]) for j in combo))
            cols.append(np.prod([variables[j][3] - refs[j] for j in combo], axis=0))
            parts.append(combo)
    Theta = np.column_stack(cols)
    edge = np.zeros(len(t), bool)
    edge[7:-7] = True  # the slope is one-sided at the ends
    use = cal & edge
    best = None
    for lam in THRESHOLDS:
        xi = stlsq(Theta[use], r[use], lam)
        rss = float(np.sum((Theta[use] @ xi - r[use]) ** 2))
        k = int(np.count_nonzero(xi))
        n = int(use.sum())
        bic = n * np.log(max(rss / n, 1e-300)) + k * np.log(n)
        if best is None or bic < best[0]:
            best = (bic, xi, lam)
    _, xi, lam = best
    keep = np.nonzero(xi)[0]
    if keep.size == 0:
        return None
    sel_names = [names[k] for k in keep]
    sel_parts = [parts[k] for k in keep]

    def exprs_of(sdae, variables=variables, refs=refs, sel_parts=sel_parts):
        syms = [(sdae.x[idx] if kind == "x" else sdae.u[idx]) for _, kind, idx, _ in variables]
        out = []
        for combo in sel_parts:
            e = ca.SX(1.0)
            for j in combo:
                e = e * (syms[j] - refs[j])
            out.append(e)
        return out

    result = {"flag": "unnamed", "balance": f"der({channel.path})", "signal": column,
              "library": names, "threshold": lam, "adopted": False}
    coef = xi[keep]
    warm = {e.path: e.value for e in current.fit.estimates}
    trial = term = None
    # output-error refit with exact sensitivities; terms whose 95 % interval holds zero are
    # dropped and the rest refitted (the second, output-error stage of the thresholding)
    for _ in range(4):
        term = InjectedTerm(channel.path, sel_names, lambda sd, p=list(sel_parts): exprs_of(
            sd, sel_parts=p), coef)
        result.setdefault("regression_expression", term.expression())
        try:
            trial = workflow.trial("unnamed", workflow.variant(current.variant.effects, term),
                                   warm, current.round + 1)
        except (BenchtwinError, RuntimeError) as exc:
            result["note"] = f"refit failed: {str(exc).splitlines()[0]}"
            return result
        est = [e for e in trial.fit.estimates if e.owner == "unnamed"]
        weak = [j for j, e in enumerate(est) if not abs(e.value) > 1.96 * e.std]
        if not weak or len(weak) == len(est):
            break
        strong = [j for j in range(len(est)) if j not in weak]
        sel_names = [sel_names[j] for j in strong]
        sel_parts = [sel_parts[j] for j in strong]
        coef = np.array([est[j].value for j in strong])
    trial.delta_bic = current.bic - trial.bic
    values = trial.fit.values()
    result.update(
        expression=term.expression(values), terms=sel_names,
        coefficients=[e.as_dict() for e in trial.fit.estimates if e.owner == "unnamed"],
        delta_bic=trial.delta_bic, rms=trial.analysis.rms(),
        adopted=bool(trial.delta_bic >= workflow.min_gain), trial=trial)
    workflow.say(f"  unnamed term in der({channel.path}): {result['expression']} "
                 f"(dBIC {trial.delta_bic:.1f})")
    return result


def _name(path, ref):
    return path if ref == 0 else f"({path} - {ref:.6g})"


def _trajectory(workflow, trial):
    """States, algebraics, inputs and parameters of ``trial``'s model at the sample times."""
    from ..solver import Simulator
    from ..solver.inputs import Table
    csys = trial.variant.csys
    info = csys.info
    meas = workflow.meas
    U = workflow.subject.input_matrix(meas, csys)
    params, x0 = {}, {}
    for e in trial.fit.estimates:
        if e.kind == "parameter":
            params[e.path] = e.value
            for f in trial.variant.free:
                if f.path == e.path:
                    for q in f.tied:
                        params[q] = e.value
        elif e.kind == "initial":
            x0[e.path] = e.value
    inputs = {p: Table(meas.t, U[k], "zoh") for k, p in enumerate(info.u_paths)}
    res = Simulator(csys).simulate(meas.t[-1], t0=meas.t[0], t=meas.t, inputs=inputs,
                                   params=params,
                                   x0=x0, rtol=1e-8, atol=1e-8)
    n = len(meas.t)
    X = np.array([res[p] for p in info.x_paths]).reshape(len(info.x_paths), n)
    Z = np.array([res[p] if p in res else np.full(n, z0)
                  for p, z0 in zip(info.z_paths, info.z_start)]).reshape(len(info.z_paths), n)
    P = np.array(info.p_values, float).copy()
    for k, v in params.items():
        P[info.p_paths.index(k)] = v
    return X, Z, U, P
