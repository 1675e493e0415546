"""A compiled system seen through the measured data: outputs at the sample times.

:class:`Trajectory` builds one CasADi ``Function`` from the free parameters
``theta`` to the model's predictions of every measured column at every
sample time, chaining the compiled system's span integrators between input
breakpoints. Its Jacobian is exact: CasADi differentiates the integrators
with forward sensitivities (CVODES/IDAS), which is what Gauss-Newton needs.

Inputs are zero-order held, as the CSV convention says: a sample at a
breakpoint already sees the new input, so algebraic outputs there (a flow
that jumps with the pump speed) are computed from the state with the new
input, through a Newton solve of the algebraic equations inside the graph.

A model with events (a thermo-switch, a relay, a step inside the model) cannot be
chained so: the span integrators would run straight past its switches (a fan's
thermo-switch never switched, and on data from the model itself the nominal fit was 21 K
off). Its predictions come from the simulator, which locates every event, and its
Jacobian from forward differences, one simulation per free quantity (sensor offsets,
which are linear, excepted): several times slower. The fit is then also harder: a
limit cycle's phase drifts with the parameters, so its misfit has many local minima.
"""

import math
import warnings
from dataclasses import dataclass, field, replace

import casadi as ca
import numpy as np

from ..errors import InputError, SimulationError
from ..solver.compile import span_idas_options, state_tolerance_scale
from ..solver.initialize import consistent_initial
from ..solver.messages import collected, failure_summary, solver_reason


#: integrator steps per span before giving up
MAX_STEPS = 5000


@dataclass
class Free:
    """One quantity the calibration estimates.

    Attributes
    ----------
    path : str
        A parameter path (``radiator.UA``), a state path (kind ``initial``)
        or a measured column (kind ``offset``: an additive sensor offset).
    kind : {'parameter', 'initial', 'offset'}
    value : float or None
        Start value, in the quantity's unit (None: the model's value).
    scale : float or None
        Typical magnitude; the optimizer works on ``value / scale``.
    lower, upper : float
        Bounds, in the quantity's unit.
    owner : str
        ``'nominal'`` or the id of the effect that introduced it.
    tied : tuple of str
        Further parameters set to the same value (one loss coefficient for
        both hoses, say).
    """

    path: str
    kind: str = "parameter"
    value: float = None
    scale: float = None
    lower: float = -math.inf
    upper: float = math.inf
    owner: str = "nominal"
    unit: str = ""
    description: str = ""
    tied: tuple = ()         # further parameter paths that take the same value

    def with_value(self, value):
        return replace(self, value=float(value))


@dataclass
class Channel:
    """How a CSV column relates to a model quantity: ``column = gain * path``."""

    column: str
    path: str
    gain: float = 1.0


@dataclass
class Prediction:
    """Model values at the sample times: ``y[column]`` arrays, plus the free values used."""

    t: np.ndarray
    y: dict
    theta: np.ndarray
    jac: dict = field(default_factory=dict)  # column -> (n_samples, n_theta), if computed


class Trajectory:
    """Predictions of the measured columns as a CasADi function of the free quantities.

    Parameters
    ----------
    csys : CompiledSystem
    t : ndarray, s
        Sample times (the first one is the initial time).
    u : ndarray (n_inputs, n_samples)
        Input values per sample in model units, in the order of ``csys.info.u_paths``.
    outputs : list of Channel
    free : list of Free
    params : dict path -> value, optional
        Fixed parameter values other than the model's defaults.
    rtol, atol : float
        Integrator tolerances.
    """

    def __init__(self, csys, t, u, outputs, free, params=None, rtol=1e-7, atol=1e-9):
        self.csys = csys
        info = csys.info
        self.t = np.asarray(t, dtype=float)
        self.u = np.asarray(u, dtype=float).reshape(csys.nu, len(self.t))
        self.outputs = list(outputs)
        self.free = list(free)
        self.rtol, self.atol = rtol, atol
        self.jacobian_method = "sensitivities"
        self.p_base = info.p_values.astype(float).copy()
        p_index = {p: k for k, p in enumerate(info.p_paths)}
        for path, v in (params or {}).items():
            k = _index(p_index, path, "parameter")
            info.check_tunable(k, v)
            self.p_base[k] = float(v)
        self.x_base = info.x_start.astype(float).copy()
        out_index = {p: k for k, p in enumerate(csys.output_paths)}
        self.sel = [_index(out_index, ch.path, "variable") for ch in self.outputs]
        x_index = {p: k for k, p in enumerate(info.x_paths)}
        col_index = {ch.column: k for k, ch in enumerate(self.outputs)}
        self._where = []
        for f in self.free:
            if f.kind == "parameter":
                k = _index(p_index, f.path, "parameter")
                info.check_tunable(k)  # an evaluated parameter has no sensitivity
                self._where.append(("p", k))
            elif f.kind == "initial":
                self._where.append(("x", _index(x_index, f.path, "state")))
            elif f.kind == "offset":
                self._where.append(("y", _index(col_index, f.path, "measured column")))
            else:
                raise InputError(f"free quantity {f.path!r}: unknown kind {f.kind!r}")
        self._tied = [[_index(p_index, q, "parameter") for q in f.tied] for f in self.free]
        for k in {k for tied in self._tied for k in tied}:
            info.check_tunable(k)
        self.scale = np.array([self._scale(j) for j in range(len(self.free))])
        #: a model with events (a thermo-switch, a relay) is simulated, events located,
        #: rather than chained through span integrators that would integrate straight
        #: past its switches
        self.has_events = bool(info.events)
        if self.has_events:
            self.jacobian_method = "finite differences (the model has events)"
            self._zguess = None
        else:
            self._build()

    # -- values ------------------------------------------------------------
    def _scale(self, j):
        f = self.free[j]
        if f.scale:
            return abs(float(f.scale))
        v = self._default(j)
        return abs(v) if v != 0 else 1.0

    def _default(self, j):
        """The model's own value of free quantity ``j`` (unless it has a start value)."""
        f = self.free[j]
        if f.value is not None:
            return float(f.value)
        kind, k = self._where[j]
        if kind == "p":
            return float(self.p_base[k])
        if kind == "x":
            return float(self.x_base[k])
        return 0.0

    def theta0(self):
        """Scaled start values of the free quantities."""
        return np.array([self._default(j) for j in range(len(self.free))]) / self.scale

    def bounds(self):
        lo = np.array([f.lower for f in self.free]) / self.scale
        hi = np.array([f.upper for f in self.free]) / self.scale
        return lo, hi

    def values(self, theta):
        """Free quantities in their own units."""
        return np.asarray(theta, dtype=float) * self.scale

    # -- the CasADi graph -----------------------------------------------------
    def _build(self):
        c = self.csys
        self._zguess = self._initial_z()
        n_th = len(self.free)
        theta = ca.MX.sym("theta", n_th)
        pbase = ca.MX.sym("pbase", c.np)
        xbase = ca.MX.sym("xbase", c.nx)
        zguess = ca.MX.sym("zguess", c.nz)
        phys = theta * ca.DM(self.scale) if n_th else ca.MX(0, 1)
        p_items = [pbase[k] for k in range(c.np)]
        x_items = [xbase[k] for k in range(c.nx)]
        offsets = {}
        for j, (kind, k) in enumerate(self._where):
            if kind == "p":
                p_items[k] = phys[j]
                for other in self._tied[j]:
                    p_items[other] = phys[j]
            elif kind == "x":
                x_items[k] = phys[j]
            else:
                offsets[k] = phys[j]
        p = ca.vertcat(*p_items) if p_items else ca.MX(0, 1)
        x = ca.vertcat(*x_items) if x_items else ca.MX(0, 1)
        yfun = self._output_function()
        root = self._root_function() if c.nz else None
        columns = []
        z = zguess
        z_scale = ca.DM(self.csys.z_scale())
        for a, b, last in self._spans():
            ta = self.t[a]
            ua = ca.DM(self.u[:, a])
            if c.nz:
                z = root(z, ca.vertcat(x, p, ua, ta))
            columns.append(yfun(x, z, p, ua, ta))
            inner = list(range(a + 1, b + 1 if last else b))
            tb = self.t[b]
            if tb <= ta:
                continue
            tau = [(self.t[i] - ta) / (tb - ta) for i in inner]
            if not tau or tau[-1] < 1.0 - 1e-12:
                tau.append(1.0)
            F = self._integrator(np.concatenate([[0.0], tau]))
            args = {"x0": x, "p": c.span_parameters(p, ua, ua, ta, tb - ta)}
            if c.nz:
                args["z0"] = z / z_scale
            sol = F(**args)
            xf = sol["xf"]
            zf = sol["zf"] * ca.repmat(z_scale, 1, len(tau)) if c.nz else ca.MX(0, len(tau))
            m = len(inner)
            if m:
                ym = yfun.map(m)(xf[:, :m], zf[:, :m], ca.repmat(p, 1, m), ca.repmat(ua, 1, m),
                                 ca.DM(self.t[inner]).T)
                columns.append(ym)
            x = xf[:, -1]
            if c.nz:
                z = zf[:, -1]
        Y = ca.horzcat(*columns)  # (n_out, n_samples)
        gains = ca.DM([ch.gain for ch in self.outputs])
        Y = Y * ca.repmat(gains, 1, len(self.t))
        for k, off in offsets.items():
            Y[k, :] = Y[k, :] + off
        Yv = ca.vec(Y.T)  # column by column: all samples of output 0, then output 1...
        ins = [theta, pbase, xbase, zguess]
        self._f = ca.Function("predict", ins, [Yv])
        self._fj = ca.Function("predict_jac", ins, [Yv, ca.jacobian(Yv, theta)])

    def _scaled_dae(self):
        """``span_dae`` in the algebraic unknowns divided by their nominal values.

        IDAS takes one scalar ``abstol`` here: CasADi 3.8 does not carry ``abstolv`` over
        to its forward-sensitivity integrators (their error weights come out zero and
        IDACalcIC refuses them). Unscaled, that one abstol (1e-9) also weighed IDAS's
        Newton corrections on pressures in Pa, flows in m3/s and currents in A alike, and
        on the electric-pump loop the corrector failed (IDA_CONV_FAIL). Scaled, each
        algebraic unknown's tolerance is abstol times its nominal value, as in the
        simulator (:meth:`CompiledSystem.idas_tolerances`).
        """
        c = self.csys
        f = c.span_dae
        scale = ca.DM(self.csys.z_scale())
        sym = ca.SX.sym if f.is_a("SXFunction") else ca.MX.sym
        t, x, zeta = sym("t"), sym("x", c.nx), sym("zeta", c.nz)
        p, u = sym("p", f.size1_in(3)), sym("u", f.size1_in(4))
        out = f(t, x, zeta * scale, p, u)
        return ca.Function("span_dae_scaled", [t, x, zeta, p, u], out, ca.dyn_in(), ca.dyn_out())

    def _integrator(self, grid):
        """Span integrator on normalized ``grid`` over :meth:`_scaled_dae`; cached on the
        compiled system.

        Built here rather than by ``csys.integrator`` to bound the steps: a
        failing sensitivity run should fail fast and fall back.
        """
        c = self.csys
        cache = c.__dict__.setdefault("_discovery_integrators", {})
        key = (tuple(np.round(grid, 12)), self.rtol, self.atol)
        F = cache.get(key)
        if F is None:
            solver = "idas" if c.nz else "cvodes"
            opts = {"reltol": self.rtol, "abstol": self.atol, "max_num_steps": MAX_STEPS}
            if solver == "idas":
                opts["calc_ic"] = True
                opts.update(span_idas_options(grid, c.index_reduced))
                k = state_tolerance_scale(c.nx, c.nz, c.index_reduced)
                opts.update(reltol=self.rtol * k, abstol=self.atol * k)
            dae = self._scaled_dae() if c.nz else c.span_dae
            F = ca.integrator("span", solver, dae, 0.0, list(grid[1:]), opts)
            cache[key] = F
        return F

    def _output_function(self):
        c = self.csys
        x, z = ca.SX.sym("x", c.nx), ca.SX.sym("z", c.nz)
        p, u, t = ca.SX.sym("p", c.np), ca.SX.sym("u", c.nu), ca.SX.sym("t")
        y = c.out(x, z, p, u, t)
        return ca.Function("y", [x, z, p, u, t], [ca.vertcat(*[y[k] for k in self.sel])])

    def _root_function(self):
        """Newton on the algebraic equations at a span start, scaled by the nominals."""
        c = self.csys
        info = c.info
        zs = np.maximum(np.abs(info.z_nominal), 1e-12)
        zeta = ca.SX.sym("zeta", c.nz)
        x, p, u, t = (ca.SX.sym("x", c.nx), ca.SX.sym("p", c.np), ca.SX.sym("u", c.nu),
                      ca.SX.sym("t"))
        q = ca.vertcat(x, p, u, t)
        _, alg = c.dae(x, zeta * ca.DM(zs), p, u, t)
        # rows scaled by their Jacobian norms at the initial point: pressures in Pa and
        # flows in m3/s differ by 1e8, which stalls Newton's line search otherwise
        jac = ca.Function("alg_jac", [zeta, q], [ca.jacobian(alg, zeta)])
        q0 = np.concatenate([self.x_base, self.p_base, self.u[:, 0], [self.t[0]]])
        rows = np.linalg.norm(np.array(jac(self._zguess / zs, q0)), axis=1)
        rows = np.where(rows > 0, rows, 1.0)
        g = ca.Function("g", [zeta, q], [alg / ca.DM(rows)])
        newton = ca.rootfinder("alg0", "newton", g, {"abstol": 1e-12, "abstolStep": 1e-14,
                                                     "max_iter": 50, "error_on_fail": False})
        zg, q = ca.MX.sym("zg", c.nz), ca.MX.sym("q", g.size1_in(1))
        return ca.Function("z_at", [zg, q], [newton(zg / ca.DM(zs), q) * ca.DM(zs)])

    def _spans(self):
        """(first row, next breakpoint row, is last) for each span of constant inputs."""
        n = len(self.t)
        if self.u.size:
            change = np.nonzero(np.any(np.diff(self.u, axis=1) != 0, axis=0))[0] + 1
        else:
            change = np.zeros(0, dtype=int)
        starts = [0] + [int(k) for k in change]
        out = []
        for j, a in enumerate(starts):
            last = j == len(starts) - 1
            out.append((a, n - 1 if last else starts[j + 1], last))
        return out

    def _initial_z(self):
        c = self.csys
        if not c.nz:
            return np.zeros(0)
        z0, _ = consistent_initial(c, self.x_base, c.info.z_start, self.p_base, self.u[:, 0],
                                   self.t[0])
        return z0

    # -- evaluation ----------------------------------------------------------
    def predict(self, theta, jacobian=False):
        """Predictions at ``theta`` (scaled free values); a :class:`Prediction`.

        With ``jacobian`` the sensitivities come from the integrators' forward
        sensitivity equations. Where those fail (a nearly shut valve makes
        them stiffer than the states themselves) the Trajectory switches, for
        good, to forward differences of the states with step 1e-3 in the
        scaled quantities, and says so in :attr:`jacobian_method`.
        """
        theta = np.asarray(theta, dtype=float)
        n, k = len(self.t), len(self.free)
        J = None
        if jacobian and k and self.jacobian_method == "sensitivities":
            try:
                # a failed sensitivity integration prints every input of the inner
                # integrators (hundreds of lines): collected, and dropped on failure
                with collected():
                    yv, jv = self._fj(theta, self.p_base, self.x_base, self._zguess)
                yv = np.array(yv).ravel()
                J = np.array(ca.DM(jv)).reshape(len(yv), k)
            except RuntimeError:
                self.jacobian_method = "finite differences (sensitivities failed)"
        if J is None:
            yv = self._values(theta)
            if jacobian and k:
                h = 1e-3
                J = np.empty((len(yv), k))
                for j in range(k):
                    kind, col = self._where[j]
                    if kind == "y":  # a sensor offset: linear, its column moves with it
                        J[:, j] = 0.0
                        J[col * n:(col + 1) * n, j] = self.scale[j]
                        continue
                    J[:, j] = self._difference(theta, j, h, yv)
        if not np.all(np.isfinite(yv)):
            raise SimulationError("the simulation on the measured inputs gave NaN",
                                  hint="check the parameter values and bounds")
        y = {ch.column: yv[i * n:(i + 1) * n] for i, ch in enumerate(self.outputs)}
        jac = {}
        if jacobian:
            J = J if J is not None else np.zeros((len(yv), 0))
            jac = {ch.column: J[i * n:(i + 1) * n] for i, ch in enumerate(self.outputs)}
        return Prediction(self.t, y, theta, jac)

    def _difference(self, theta, j, h, yv):
        """Forward difference of the predictions in quantity ``j``; backward where the
        step forward does not simulate (a thermostat near where the loop's solver gave
        up), so that one such point does not end the fit."""
        step = theta.copy()
        step[j] += h
        try:
            return (self._values(step) - yv) / h
        except SimulationError:
            step[j] = theta[j] - h
            return (yv - self._values(step)) / h

    def _values(self, theta):
        if self.has_events:
            return self._simulated(theta)
        try:
            with collected() as said:
                return np.array(self._f(theta, self.p_base, self.x_base,
                                        self._zguess)).ravel()
        except RuntimeError as exc:
            # the spans' integrators run in normalized time: the solver's own time is not
            # the record's, so only what it says of the failure is kept
            reason = solver_reason(said.getvalue())
            raise SimulationError("simulation on the measured inputs failed"
                                  + (f": {reason}" if reason else "")
                                  + f" ({failure_summary(str(exc))})",
                                  hint="check the parameter values and bounds") from None

    def event_times(self, theta):
        """Times (s) of the events a simulation at ``theta`` meets over the record (a
        model with events only)."""
        self._simulated(theta)
        return [t for t, _, _ in self._last_events]

    def _simulated(self, theta):
        """The predictions at ``theta`` from the simulator, which locates events; one
        vector, column by column as the graph of :meth:`_build` gives them."""
        from ..solver.inputs import Table
        from ..solver.simulate import Simulator
        c, info = self.csys, self.csys.info
        phys = np.asarray(theta, dtype=float) * self.scale
        p, x0, offsets = self.p_base.copy(), {}, {}
        for j, (kind, k) in enumerate(self._where):
            if kind == "p":
                p[k] = phys[j]
                p[self._tied[j]] = phys[j]
            elif kind == "x":
                x0[info.x_paths[k]] = phys[j]
            else:
                offsets[k] = phys[j]
        params = {path: float(v) for path, v, v0 in zip(info.p_paths, p, info.p_values)
                  if v != v0}
        sim = self.__dict__.get("_simulator")
        if sim is None:
            # the measured inputs, the same for every theta: made once
            self._inputs = {path: (float(row[0]) if np.all(row == row[0]) else
                                   Table(self.t, row, "zoh"))
                            for path, row in zip(info.u_paths, self.u)}
            sim = self._simulator = Simulator(c)
        inputs = self._inputs
        with warnings.catch_warnings():
            # a candidate's bounds or open inputs are the workflow's business, not the
            # user's: each trial would warn again
            warnings.simplefilter("ignore")
            res = sim.simulate(self.t[-1], t0=self.t[0], t=self.t, inputs=inputs,
                               params=params, x0=x0, rtol=self.rtol, atol=self.atol)
        self._last_events = res.events
        rows = []
        for i, ch in enumerate(self.outputs):
            rows.append(np.asarray(res[ch.path], dtype=float) * ch.gain + offsets.get(i, 0.0))
        return np.concatenate(rows)


def _index(index, path, what):
    try:
        return index[path]
    except KeyError:
        import difflib
        close = difflib.get_close_matches(path, list(index), n=4)
        raise InputError(f"the model has no {what} {path!r}"
                         + (f"; did you mean {', '.join(close)}?" if close else ""),
                         hint=f"name a {what} of the model (see `benchtwin check`)") from None
