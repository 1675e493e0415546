"""Time integration: spans between input breakpoints, events located and applied.

CasADi's own zero-crossing support is experimental (IDAS ignores
crossings), so the event loop lives here: after each span the declared
zero-crossing functions are evaluated on the output grid; at the first
sign change the crossing is located by the Illinois method, integrating
from the last grid point over shorter and shorter steps, the updates and
re-initializations are applied, and integration restarts there.
"""

import time as _clock
import warnings

import casadi as ca
import numpy as np

from ..components.variables import time as time_symbol
from ..errors import (BoundWarning, EventWarning, InitializationError, InputError,
                      RebuildWarning, SimulationError, wrong_kind)
from .buffers import call_into_numpy, first_output
from .initialize import algebraic_solver, consistent_initial
from .inputs import check_times, make_signals
from .messages import collected, failure_summary, name_rows, solver_reason
from .results import Result
from .sx import constant_entries


#: most output points a grid made from ``dt`` may have: a horizon of 1e12 s at dt = 1 s
#: would need 8 TB for its time column alone
MAX_OUTPUT_POINTS = 10_000_000

#: how far (a fraction of its nominal value) a bounded variable may pass its bound before
#: a result is flagged: the width of the smooth flow laws' rounding (1e-4 kg/s on a
#: 1 kg/s coolant flow), below which a "reversed" flow is rounding, not physics
BOUND_SLACK = 1e-4


def check_positive(**values):
    """Raise :class:`InputError` naming the first of ``values`` (None: not given) that is
    not a positive finite number; IDAS and CVODES refuse them deep inside CasADi."""
    for name, value in values.items():
        if value is None:
            continue
        try:
            ok = float(value) > 0 and np.isfinite(float(value))
        except (TypeError, ValueError):
            ok = False
        if not ok:
            usual = " (1e-6 to 1e-10 are usual)" if name in ("rtol", "atol") else ", in s"
            raise InputError(f"{name} must be a positive number, got {value!r}",
                             hint=f"give {name} > 0{usual}")


class _Described:
    """Equations as text, printed only when indexed (an error names one of thousands)."""

    def __init__(self, equations):
        self.equations = equations

    def __len__(self):
        return len(self.equations)

    def __getitem__(self, k):
        return self.equations[k].describe()


class Simulator:
    """Simulate a compiled system many times without rebuilding it.

    Parameters
    ----------
    compiled : CompiledSystem
    """

    def __init__(self, compiled):
        if not hasattr(compiled, "info") or not hasattr(compiled, "integrator"):
            raise wrong_kind("Simulator()", "a CompiledSystem", compiled,
                             hint="pass build(system), or call simulate(system, ...)")
        self.c = compiled
        self.s = compiled.info
        self._method = None  # the integration method of the run under way
        #: each event's crossing direction (+1 up, -1 down, 0 either), for :func:`_crossing`
        self._directions = np.array([ev.direction for ev in self.s.events], dtype=int)

    def parameter_vector(self, params=None):
        """Default parameter values with ``params`` ({path: value}) applied, range-checked."""
        p = self.s.p_values.copy()
        if params:
            if not hasattr(params, "items"):
                raise InputError(f"params must map parameter paths to values, got "
                                 f"{type(params).__name__}",
                                 hint='give a dict, e.g. params={"wall.G": 4.0}')
            index = {path: k for k, path in enumerate(self.s.p_paths)}
            for path, val in params.items():
                if path not in index and isinstance(path, str) and "__" in path:
                    path = path.replace("__", ".")  # as set_parameters reads it
                if path not in index:
                    import difflib
                    close = difflib.get_close_matches(str(path), list(index), n=3)
                    raise InputError(f"no parameter named {path!r}",
                                     hint=(f"did you mean {' or '.join(close)}? " if close
                                           else "") + "see `benchtwin check` for the list")
                k = index[path]
                if k < self.s.n_parameters:
                    val = self.s.check_parameter(k, val)
                p[k] = float(val)
        return p

    def simulate(self, t_end, t0=0.0, dt=None, t=None, inputs=None, params=None, x0=None,
                 rtol=1e-8, atol=1e-10, solver=None, max_step=None, method=None):
        """Integrate from ``t0`` to ``t_end`` (s).

        Parameters
        ----------
        t_end : float, s
        dt : float, s, optional
            Output interval (default: 500 intervals).
        t : array, s, optional
            Output times instead of ``dt``.
        inputs : dict path -> number, Table or callable f(t)
        params : dict path -> value
        x0 : dict state path -> initial value (overrides start)
        rtol, atol : tolerances of the integrator
            ``atol`` is in the units of the states; an algebraic unknown's absolute
            tolerance is ``atol`` times its nominal value. The local error test bounds
            the RMS over the states, as for an ODE, however many unknowns structure kept
            algebraic (:func:`~benchtwin.solver.compile.state_tolerance_scale`).
        solver : 'idas' or 'cvodes' (default: cvodes for an ODE, idas for a DAE)
        method : 'bdf' (default) or 'adams'
            'adams' (ODEs only): Adams-Moulton without Jacobians, for non-stiff systems
            (the crank-angle-resolved engine runs 1.6x faster with it at 16 cylinders);
            a stiff system takes many more steps with it.

        Returns
        -------
        Result

        Where the integrator's corrector stops converging (at tight tolerances on large
        networks), the system is rebuilt once with its potentials kept as algebraic
        unknowns (``structure(..., keep_potentials=True)``) and the run repeated with a
        :class:`RebuildWarning`; runs at that tolerance or tighter then use it directly.
        """
        check_positive(rtol=rtol, atol=atol, dt=dt, max_step=max_step)
        if not float(rtol) < 1.0:  # a relative tolerance of 100 % or more tests nothing
            raise InputError(f"rtol must be below 1, got {rtol!r}",
                             hint="a relative tolerance: 1e-6 to 1e-10 are usual")
        self._check_solver(solver)
        args = (t_end, t0, dt, t, inputs, params, x0, rtol, atol, solver, max_step, method)
        robust = self.__dict__.get("_robust")
        if robust is not None and rtol <= robust[0]:
            return robust[1].simulate(*args)
        try:
            return self._simulate(*args)
        except SimulationError as exc:
            fallback = self._robust_simulator(exc)
            if fallback is None:
                raise
            reason = next(m for m in self._CONVERGENCE_FAILURES if m in str(exc))
            warnings.warn(RebuildWarning(
                f"the integrator's corrector stopped converging ({reason}, rtol = {rtol:g}); "
                f"rebuilt with the potentials kept as algebraic unknowns ({fallback.c.nz} "
                f"instead of {self.c.nz}) and ran again: the result is valid, runs at this "
                f"tolerance or tighter use that build from now on"), stacklevel=2)
            result = fallback.simulate(*args)
            self._robust = (rtol, fallback)
            return result

    #: integrator messages of a corrector that stopped converging: what a potential
    #: swamped by rounding causes (other failures are not retried)
    _CONVERGENCE_FAILURES = ("IDA_CONV_FAIL", "CV_CONV_FAILURE", "IDA_ERR_FAIL", "CV_ERR_FAILURE")

    def _robust_simulator(self, exc):
        """A simulator of the same flat model built with ``keep_potentials``, if ``exc``
        is a convergence failure that it may cure; else None."""
        sdae = getattr(self.c, "sdae", None)
        if sdae is None or sdae.flat is None or sdae.stats.get("keep_potentials") or \
                not any(m in str(exc) for m in self._CONVERGENCE_FAILURES) or \
                not self.c.span_dae.is_a("SXFunction"):  # compiled C code: left as it is
            return None
        robust = self.c.__dict__.get("_robust_compiled")
        if robust is None:
            from .compile import CompiledSystem
            from .structure import structure
            robust = CompiledSystem(structure(sdae.flat, sdae.stats.get("merged_common"),
                                              keep_potentials=True),
                                    tunable=getattr(self.c, "tunable", None))
            self.c._robust_compiled = robust
        if robust.nz == self.c.nz:
            return None  # nothing was substituted into a potential: the same system
        return Simulator(robust)

    def _check_solver(self, solver):
        """Refuse a ``solver`` other than 'idas' and 'cvodes', and CVODES for a DAE (CasADi
        says so in a plugin-loading error or an assertion)."""
        if solver is None:
            return
        if solver not in ("idas", "cvodes"):
            raise InputError(f"solver must be 'idas' or 'cvodes', got {solver!r}",
                             hint="leave it out: CVODES for an ODE, IDAS for a DAE")
        if solver == "cvodes" and self.c.nz:
            raise InputError(
                f"solver 'cvodes' integrates ODEs only; this system keeps {self.c.nz} "
                "algebraic unknowns", hint="use solver='idas', or leave it out")

    def _simulate(self, t_end, t0, dt, t, inputs, params, x0, rtol, atol, solver, max_step,
                  method):
        wall = _clock.perf_counter()
        self._method = method  # the event locator integrates with the same method
        grid = self.output_times(t0, t_end, dt, t)
        signals = make_signals(self.s.u_paths, inputs, self.s.u_start, grid, self.s.units)
        p = self.parameter_vector(params)
        x = self.s.x_start.copy()
        if x0:
            idx = {path: k for k, path in enumerate(self.s.x_paths)}
            for path, val in x0.items():
                if path not in idx:
                    raise InputError(f"{path!r} is not a state; states: {', '.join(self.s.x_paths)}")
                try:
                    x[idx[path]] = float(val)
                except (TypeError, ValueError):
                    raise InputError(f"x0[{path!r}] must be a number, got {val!r}",
                                     hint="give the initial value in the state's unit") from None
                if not np.isfinite(x[idx[path]]):
                    raise InputError(f"x0[{path!r}] is {val!r}, not a finite number",
                                     hint="give the initial value in the state's unit")
        u_at = lambda tt: np.array([sg.at(tt) for sg in signals])  # noqa: E731
        x, p, due = self._due_at_start(x, self.s.z_start, p, u_at(grid[0]), grid[0], signals)
        z, report = consistent_initial(self.c, x, self.s.z_start, p, u_at(grid[0]), grid[0])
        z_solved = True  # z solves the algebraic equations at the start of the next span
        if self.s.events:
            self._warn_past_at_start(x, z, p, grid[0], signals)
        bps = set()
        for sg in signals:
            bps.update(b for b in sg.breakpoints() if grid[0] < b < grid[-1])
        edges = sorted(bps | {grid[-1]})
        X = np.zeros((self.c.nx, len(grid)))
        Z = np.zeros((self.c.nz, len(grid)))
        P = np.zeros((self.c.np, len(grid)))
        X[:, 0], Z[:, 0], P[:, 0] = x, z, p
        events = due
        k = 0  # index of the last grid point filled
        ta = grid[0]
        # output points a piece of integration may span (unbounded without events).
        # Everything integrated past an event is integrated again from it, so with events
        # every cycle (a spark) whole-span pieces made a run quadratic in its length; after
        # an event a piece spans twice the points the last one took to its event, and
        # twice as many again each time it reaches its end without one
        lookahead = FIRST_LOOKAHEAD if self.s.events else None
        ceiling = None  # the look-ahead's bound after a failed piece, until the next event
        for tb in edges:
            while True:
                # output points after k up to tb (the grid is sorted): one binary search,
                # not a Python pass over a crank-degree grid of thousands of points
                end = int(np.searchsorted(grid, tb + 1e-12 * max(1, abs(tb)), side="right"))
                stop = max(end, k + 1)
                truncated = lookahead is not None and stop - (k + 1) > lookahead
                if truncated:
                    stop = k + 1 + lookahead
                idx = np.arange(k + 1, stop)
                pts = np.concatenate([[ta], grid[idx]])
                t_piece = pts[-1] if truncated else tb
                if not truncated and pts[-1] < tb:
                    pts = np.append(pts, tb)
                if len(pts) < 2 or pts[-1] - pts[0] <= 0:
                    # an event right at the last output point: nothing is left to integrate,
                    # and that point holds the state after the event (right-continuous, as
                    # at an event inside the run)
                    while k + 1 < len(grid) and grid[k + 1] <= ta + 1e-12 * max(1.0, abs(ta)):
                        if not z_solved and self.c.nz:
                            z, _ = consistent_initial(self.c, x, z, p, u_at(ta), ta)
                            z_solved = True
                        k += 1
                        X[:, k], Z[:, k], P[:, k] = x, z, p
                    break
                ua = np.array([sg.at(ta) for sg in signals])
                ub = np.array([sg.before(tb) if not sg.linear else sg.at(t_piece)
                               for sg in signals])
                try:
                    xs, zs = self._integrate(pts, x, z, p, ua, ub, rtol, atol, solver,
                                             max_step, z_solved=z_solved)
                except SimulationError:
                    if lookahead is None or len(idx) <= 1 or ceiling is not None:
                        # no event ahead, or the shorter pieces failed again before
                        # meeting one: the model's own failure
                        raise
                    # the piece may have run past an event into states the model cannot
                    # follow (the fan loop's thermostat, its fan still off 10 s after the
                    # switch-on temperature): shorter pieces meet the event first
                    lookahead = ceiling = max(1, len(idx) // 8)
                    continue
                hit = self._first_crossing(pts, x, z, xs, zs, p, ua, ub, rtol, atol)
                if hit is None:
                    n_out = len(idx)
                    X[:, k + 1:k + 1 + n_out] = xs[:, :n_out]
                    Z[:, k + 1:k + 1 + n_out] = zs[:, :n_out]
                    P[:, k + 1:k + 1 + n_out] = p[:, None]
                    k += n_out
                    x, z = xs[:, -1], zs[:, -1]
                    z_solved = False
                    if truncated:
                        ta = t_piece
                        # (below a failed piece's eighth until an event is found)
                        lookahead = 2 * lookahead if ceiling is None \
                            else min(2 * lookahead, ceiling)
                        continue
                    ta = tb
                    if tb in bps and self.c.nz:
                        # inputs jump at tb: the algebraics jump with them, so the row
                        # at tb holds right-continuous values, as the inputs do
                        z, _ = consistent_initial(self.c, x, z, p, u_at(tb), tb)
                        z_solved = True
                        if abs(grid[k] - tb) <= 1e-12 * max(1.0, abs(tb)):
                            Z[:, k] = z
                    break
                j, ev_index, te, xe, ze, g_before = hit  # crossing after pts[j]
                n_out = int(np.searchsorted(grid[idx], te, side="left"))  # points before te
                lookahead = max(MIN_LOOKAHEAD, 2 * (n_out + 1))
                ceiling = None
                X[:, k + 1:k + 1 + n_out] = xs[:, :n_out]
                Z[:, k + 1:k + 1 + n_out] = zs[:, :n_out]
                P[:, k + 1:k + 1 + n_out] = p[:, None]
                k += n_out
                fired = []
                while ev_index is not None:
                    x, p = self._apply_event(ev_index, xe, ze, p, te, signals)
                    xe = x
                    fired.append(ev_index)
                    events.append((te, self.s.events[ev_index].origin,
                                   self.s.events[ev_index].label))
                    if self.c.nz:
                        # the algebraics jump with the update: other conditions are
                        # tested on them, and IDAS's own consistency pass, started from
                        # the values before the jump, failed on a diode switched from 0
                        # to 9 A (IDA_CONV_FAIL)
                        ze = self._after_event(xe, ze, p, te, u_at(te), events[-1])
                    ev_index = self._simultaneous(fired, g_before, xe, ze, p, te, u_at(te))
                z, z_solved = ze, bool(self.c.nz)
                ta = te
                if len(events) > 10000:
                    raise SimulationError("more than 10000 events: the model chatters",
                                          hint=f"check the event of {events[-1][1]}")
        U = np.array([sg.at(grid) for sg in signals]).reshape(len(signals), len(grid))
        self.check_bounds(X, Z, P, U, grid)
        stats = dict(self.s.stats, wall_s=_clock.perf_counter() - wall, events=len(events))
        # states, inputs and parameters are at hand; every other variable is computed
        # from them by the output map, once, when a result first asks for one
        direct = dict(zip(self.s.x_paths, X))
        direct.update(zip(self.s.u_paths, U))
        direct.update(zip(self.s.p_paths, P))
        return Result(grid, lambda: self._outputs(X, Z, P, U, grid),
                      self.c.result_paths,
                      dict(self.s.units), dict(zip(self.s.p_paths, p)), report, events, stats,
                      direct=direct)

    # -- pieces -------------------------------------------------------------
    def check_bounds(self, X, Z, P, U, grid, where=None, stacklevel=4):
        """Warn (:class:`BoundWarning`) where a bounded variable leaves its bounds by more
        than :data:`BOUND_SLACK` of its nominal value, naming the first few, at their
        first time past it (or ``where``, for a single point: "in the steady state").
        ``X, Z, P, U``: states, algebraics, parameters, inputs, one column per time of
        ``grid`` (s)."""
        check = self._bounds_check(len(grid))
        if check is None:
            return
        bounds, linear, lo, hi, computed, excess, values = check
        # most bounded variables are unknowns or constant multiples of one (a flow is
        # rho times a volume flow): checked on the trajectories in numpy; the others by one
        # CasADi map call, which costs 2-3 us a grid point (a 47-component ladder's
        # simulation takes 2 ms)
        a_x, a_z, offset = linear
        Y = a_x @ X + a_z @ Z + offset
        over = np.maximum(lo - Y, 0.0) + np.maximum(Y - hi, 0.0)
        over[np.isnan(over)] = 1.0  # a NaN is a violation too
        total = np.zeros(len(bounds))
        total[:len(Y)] = over.sum(axis=1)
        args = dict(x=X, z=Z, p=P, u=U, t=grid)
        if computed:
            # one number per bound (its excess summed over the grid, in C++)
            total[len(Y):] = call_into_numpy(excess, args, ["excess"])[0]["excess"].ravel()
        if not np.any(total > 0):
            return
        if computed:
            traj = call_into_numpy(values, args, ["y", "excess"])[0]
            Y, over = np.concatenate([Y, traj["y"]]), np.concatenate([over, traj["excess"]])
        broken, meaning = [], {}
        for k in np.flatnonzero(total > 0):
            path, b_lo, b_hi, nominal, sign, what = bounds[k]
            i = int(np.argmax(over[k] > 0))  # the first point past the bound
            b_lo, b_hi = (b_lo, b_hi) if sign > 0 else (-b_hi + 0.0, -b_lo + 0.0)  # no "-0"
            at = where or f"at t = {grid[i]:.6g} s"
            broken.append(f"{path} = {sign * Y[k, i]:.3g} {at} (bounds [{b_lo:g}, {b_hi:g}])")
            if what and len(broken) <= 5:
                # the variable's own description says what passing the bound means
                meaning.setdefault(path.rsplit(".", 1)[-1], what)
        more = f" and {len(broken) - 5} more" if len(broken) > 5 else ""
        means = "".join(f" {name}: {what}." for name, what in meaning.items())
        warnings.warn(BoundWarning(
            "the result leaves declared bounds: " + "; ".join(broken[:5]) + more + "." +
            means + " The model's equations assume those bounds: check its parameters and start "
            "values, or widen the bounds; a flow bound comes from allow_flow_reversal=False "
            "(that part's flow reversed, so its one-way equations do not hold: allow "
            "reversal there)"), stacklevel=stacklevel)

    def _bounds_check(self, n):
        """What :meth:`check_bounds` evaluates on ``n`` grid points, cached on the
        compiled system; None without bounds. Returns ``(bounds, (a_x, a_z, offset), lo,
        hi, computed, excess, values)``: the first bounds hold for ``a_x x + a_z z +
        offset`` (sparse matrices and a column; lower and upper limits with slack ``lo``,
        ``hi``, columns); the ``computed`` rest for output expressions, whose excess
        summed over the points (``excess``) and values and excess at each point
        (``values``) are mapped Functions. Only the maps depend on ``n``: the rest is
        made once (60 ms of a 1,000-component one-way ladder's first run)."""
        cache = self.c.__dict__.setdefault("_bounds_maps", {})
        if n not in cache:
            if "bounds" not in cache:
                cache["bounds"] = self._make_bounds_check()
            check = cache["bounds"]
            if check is None or check[-1] is None:
                cache[n] = None if check is None else check[:-1] + (None, None)
            else:
                f = check[-1]
                cache[n] = check[:-1] + (f.map("bound_excess_map", "serial", n, [], [1], {}),
                                         f.map(n))  # the excess summed; every point
        return cache[n]

    def _make_bounds_check(self):
        """``(bounds, linear, lo, hi, computed, f)`` of :meth:`_bounds_check`, with the
        Function ``f`` of the computed bounds (None if there are none) in place of its
        maps; None without bounds."""
        declared = getattr(self.s, "bounds", [])
        if not declared:
            return None  # (the output index below cost 20 ms at 10,000 components)
        c = self.c
        outputs = getattr(getattr(c, "sdae", None), "outputs", None)
        if outputs is not None:
            # the expressions ``out`` was made of, in x, z, p, u and time: no symbolic call
            # of ``out`` for every output (70,000 at 10,000 components) to pick a few
            ins = [c.x, c.z, c.p, c.u, time_symbol]
            bounds = [b for b in declared if b[0] in outputs]
            picked = [outputs[b[0]] for b in bounds]
        else:
            t = ca.SX.sym("t")
            ins = [c.x, c.z, c.p, c.u, t]
            rows_of = {path: k for k, path in enumerate(c.output_paths)}
            bounds = [b for b in declared if b[0] in rows_of]
            # the bounded rows picked in C++ and split once (an element read from Python
            # is 6 us)
            picked = ca.vertsplit(c.out(c.x, c.z, c.p, c.u, t)[[rows_of[b[0]] for b in bounds]]) \
                if bounds else []
        if not bounds:
            return None
        bounds, exprs = _distinct_bounds(bounds, picked)
        linear, a_x, a_z, offset = _constant_linear(exprs, c.x, c.z, ins)
        direct = [b for b, k in zip(bounds, linear) if k]
        computed = [(b, e) for b, e, k in zip(bounds, exprs, linear) if not k]
        bounds = direct + [b for b, _ in computed]

        def limits(bs):
            return ([b[1] - BOUND_SLACK * abs(b[3]) for b in bs],
                    [b[2] + BOUND_SLACK * abs(b[3]) for b in bs])
        lo, hi = (np.array(v, dtype=float)[:, None] for v in limits(direct))
        f = None
        if computed:
            y = ca.vertcat(*[e for _, e in computed])
            y_lo, y_hi = (ca.DM(v) for v in limits([b for b, _ in computed]))
            over = ca.fmax(y_lo - y, 0) + ca.fmax(y - y_hi, 0)
            over = ca.if_else(over == over, over, 1.0)  # a NaN is a violation too
            f = ca.Function("bounded", ins, [y, over], ["x", "z", "p", "u", "t"],
                            ["y", "excess"])
        return bounds, (a_x, a_z, offset), lo, hi, bool(computed), f

    @staticmethod
    def output_times(t0, t_end, dt, t):
        """The output grid (s) of a run from ``t0`` to ``t_end`` every ``dt`` (500 intervals
        without it), or the times ``t``; raises :class:`InputError` for a horizon or times
        that cannot be run."""
        if t is not None:
            try:
                g = np.asarray(t, dtype=float)
            except (TypeError, ValueError):
                raise InputError("output times t must be numbers of seconds",
                                 hint="give t as a list or array of times in s") from None
            if g.ndim != 1 or len(g) < 2:
                raise InputError("output times t must be increasing, with at least two points")
            check_times(g, "output times t", lambda k: f"t[{k}]")
            try:
                end = float(t_end)
            except (TypeError, ValueError):
                end = None
            if end is None or abs(end - g[-1]) > 1e-9 * max(1.0, abs(g[-1])):
                # the times decide where the run ends: a t_end beside them was ignored
                raise InputError(f"t_end = {t_end!r} but the output times t end at {g[-1]:g} s",
                                 hint="give t_end = t[-1], e.g. simulate(system, t[-1], t=t)")
            return g
        try:
            t0, t_end = float(t0), float(t_end)
        except (TypeError, ValueError):
            raise InputError(f"t0 and t_end must be numbers of seconds, got t0 = {t0!r}, "
                             f"t_end = {t_end!r}", hint="give the horizon in s") from None
        if not (np.isfinite(t0) and np.isfinite(t_end)):
            raise InputError(f"t0 ({t0}) and t_end ({t_end}) must be finite numbers of seconds")
        if not t_end > t0:
            raise InputError(f"t_end ({t_end}) must be after t0 ({t0})")
        n = int(round((t_end - t0) / dt)) if dt else 500
        if n > MAX_OUTPUT_POINTS:
            raise InputError(
                f"{n + 1:,} output points from t0 = {t0:g} to t_end = {t_end:g} s every "
                f"dt = {dt:g} s: more than {MAX_OUTPUT_POINTS + 1:,}",
                hint="give a larger dt, or t=[...] with the times you need")
        return np.linspace(t0, t_end, max(n, 1) + 1)

    def _integrate(self, pts, x, z, p, ua, ub, rtol, atol, solver, max_step, z_solved=False):
        if self.c.nx == 0:
            return self._quasi_static(pts, z, p, ua, ub, atol)
        t0, span = pts[0], pts[-1] - pts[0]
        tau = (pts - t0) / span
        ms = max_step / span if max_step else None
        F = self.c.integrator(tau, rtol, atol, solver, ms, self._method)
        args = {"x0": x, "p": self.c.span_parameters(p, ua, ub, t0, span)}
        if self.c.nz:
            args["z0"] = z
        outputs = ("xf", "zf") if self.c.nz else ("xf",)
        try:
            # what the solver prints while failing is read into the error, not shown
            with collected() as said:
                try:
                    sol, self.c.integrator_stats = call_into_numpy(F, args, outputs)
                except RuntimeError as exc:
                    if not (z_solved and "IDACalcIC" in str(exc)):
                        raise
                    # IDAS's own consistency pass can fail where z already solves the
                    # equations to their rounding (tight tolerances on a large network,
                    # its line search finds no smaller residual): start from z as it is
                    said.seek(0)
                    said.truncate()
                    F = self.c.integrator(tau, rtol, atol, solver, ms,
                                          self._method, calc_ic=False)
                    sol, self.c.integrator_stats = call_into_numpy(F, args, outputs)
        except RuntimeError as exc:
            info = self.c.info
            reason = name_rows(solver_reason(said.getvalue(), t0, span), info.x_paths,
                               _Described(info.alg_origins))
            raise SimulationError(
                f"the integrator failed between t = {pts[0]:.6g} s and {pts[-1]:.6g} s"
                + (f", {reason}" if reason else "") + f" ({failure_summary(str(exc))})",
                hint="tighten or loosen rtol/atol, check parameters for unphysical values, "
                     "or give max_step") from None
        xs = sol["xf"]
        zs = sol["zf"] if self.c.nz else np.zeros((0, xs.shape[1]))
        if not np.all(np.isfinite(xs)):
            raise SimulationError(f"the solution became NaN or infinite near t = {pts[0]:.6g} s",
                                  hint="check parameters and start values")
        return xs, zs

    def _quasi_static(self, pts, z, p, ua, ub, atol):
        """A system without states: its algebraic equations solved at each point."""
        solver = algebraic_solver(self.c)
        span = pts[-1] - pts[0]
        zs = np.zeros((self.c.nz, len(pts) - 1))
        for j, tt in enumerate(pts[1:]):
            u = ua + (tt - pts[0]) / span * (ub - ua)
            z, res, _ = solver.solve(z, np.concatenate([p, u, [tt]]))
            if not res < max(atol, 1e-8) * 1e3:
                raise SimulationError(f"the algebraic equations have no solution near t = {tt:.6g} s "
                                      f"(residual {res:.3g})",
                                      hint="check inputs and parameters at that time")
            zs[:, j] = z
        return np.zeros((0, len(pts) - 1)), zs

    def _g(self, x, z, p, u, t):
        return first_output(self.c.events, x, z, p, u, [t]).ravel()

    def _first_crossing(self, pts, x0, z0, xs, zs, p, ua, ub, rtol, atol):
        if not self.s.events:
            return None
        span = pts[-1] - pts[0]
        X, Z = np.column_stack([x0, xs]), np.column_stack([z0, zs])
        U = ua[:, None] + (pts - pts[0]) / span * (ub - ua)[:, None]
        directions = self._directions
        # the conditions at the output points by mapped calls of SCAN_POINTS + 1 points
        # (a call per point cost 0.1 ms through the bindings, most of a crank-angle run
        # with 7,000 output points), up to the first chunk that holds a crossing only:
        # what comes after it is integrated again once the event is applied
        for start in range(0, len(pts) - 1, SCAN_POINTS):
            # the last chunk padded with its last point (no interval crosses onto itself),
            # so every call has the one size whose map is built once
            cols = np.minimum(np.arange(start, start + SCAN_POINTS + 1), len(pts) - 1)
            g = self._g_columns(X[:, cols], Z[:, cols], p, U[:, cols], pts[cols])
            local = _first_crossed_interval(g, directions)
            if local is not None:
                break
        else:
            return None
        j, ga, gb = start + local, g[:, local - 1], g[:, local]
        crossed = np.flatnonzero(_crossing(ga, gb, directions)).tolist()
        xa = x0 if j == 1 else xs[:, j - 2]
        za = z0 if j == 1 else zs[:, j - 2]
        return self._locate(pts[j - 1], pts[j], xa, za, ga, gb, crossed, p, ua, ub, pts[0],
                            span, rtol, atol)

    def _g_columns(self, xs, zs, p, us, ts):
        """Event conditions (rows) at each column of the states ``xs``, algebraics ``zs``
        and inputs ``us`` and at times ``ts``, one mapped call."""
        n = len(ts)
        P = np.repeat(np.asarray(p, dtype=float).reshape(-1, 1), n, axis=1)
        return first_output(self.c.event_map(n), xs, zs, P, us, ts)

    def _locate(self, ta, tb, xa, za, ga, gb, crossed, p, ua, ub, t_span0, span, rtol, atol):
        """Illinois iteration on the earliest crossing in (ta, tb], to a bracket of
        ``1e-10 * max(1, |tb|)`` s; the state returned is the one just past it."""
        def state_at(tt):
            if tt <= ta:
                return xa, za
            pts = np.array([ta, tt])
            xs, zs = self._integrate(pts, xa, za, p, uu(ta), uu(tt), rtol, atol, None, None)
            return xs[:, -1], zs[:, -1]

        uu = lambda s: ua + (s - t_span0) / span * (ub - ua)  # noqa: E731
        i = crossed[0]
        lo, hi, glo, ghi = ta, tb, ga[i], gb[i]
        side = 0
        tol = 1e-10 * max(1.0, abs(tb))
        last = (None, None, None)  # the last point integrated: (t, x, z)
        for _ in range(100):
            if ghi == glo:
                tm = 0.5 * (lo + hi)
            else:
                root = hi - ghi * (hi - lo) / (ghi - glo)  # the secant's
                if root - lo < 0.5 * tol:
                    # the crossing lies within half the tolerance of an end: a point
                    # just inside the tolerance from that end closes the bracket (the
                    # clamped step below would take a thousandth of it, time and again)
                    tm = lo + 0.999 * tol
                elif hi - root < 0.5 * tol:
                    tm = hi - 0.999 * tol
                else:
                    tm = min(max(root, lo + 1e-3 * (hi - lo)), hi - 1e-3 * (hi - lo))
            xm, zm = state_at(tm)
            last = (tm, xm, zm)
            gm = self._g(xm, zm, p, uu(tm), tm)
            crosses = _crossing(ga, gm, self._directions)
            earlier = [k for k in crossed if crosses[k]]
            if earlier:
                if earlier[0] != i:  # another event crosses first: bracket that one
                    i = earlier[0]
                    glo = ga[i]
                hi, ghi = tm, gm[i]
                if side == -1:
                    glo *= 0.5  # Illinois: halve the retained end's value, cumulatively
                side = -1
            else:
                lo, glo = tm, gm[i]
                ga = gm
                xa, za, ta = xm, zm, tm
                if side == 1:
                    ghi *= 0.5
                side = 1
            if hi - lo < tol:
                break
        # the state just past the crossing: the last one integrated, unless that fell short
        xe, ze = last[1:] if last[0] == hi else state_at(hi)
        return 0, i, hi, xe, ze, ga

    def _warn_past_at_start(self, x, z, p, t0, signals):
        """Warn (:class:`EventWarning`) of events on states already past their condition at
        ``t0`` (:func:`events_past`): they fire on crossings, so not until it crosses
        again (a thermo-switch started off in coolant above its switch-on temperature)."""
        u = np.array([sg.at(t0) for sg in signals])
        past = events_past(self.c, x, z, p, u, t0, skip=self.c.time_events)
        if past:
            named, setting = describe_events_past(self.c, past)
            warnings.warn(EventWarning(
                f"at t0 = {t0:g} s the run starts past the condition of {named}: events fire "
                f"when their condition crosses zero, so not until it crosses again. Start "
                f"the discrete values as the event would set them{setting}, or the states "
                f"on the near side of it"), stacklevel=5)

    def _due_at_start(self, x, z, p, u, t0, signals):
        """Fire the time events already due at ``t0``; returns the states and parameters
        after them and the events fired, ``[(t0, origin, label)]``.

        A step or a table declares its discrete start for a run from t = 0; a run from
        a later ``t0`` (bench data with their own clock) would never see a switch before
        it cross, so each one due is applied here, as often as it is due (a table's
        every past switch). An event of direction +1 is due where its condition is at
        or above zero, -1 at or below; one of either direction (0) where its condition
        has crossed between t = 0 and a later ``t0`` (its sign at t0 is the other one's,
        or zero). Events on states (a switch on a temperature) are left to the start
        values the model was given."""
        fired = []
        if not self.c.time_events:  # the usual case: no condition to evaluate
            return x, p, fired
        d = self._directions
        later = t0 > 0  # a run from t = 0 or before has nothing to catch up in order
        fired_at = {}  # event -> its condition's value when it fired
        for _ in range(10000):
            g = self._g(x, z, p, u, t0)
            # the conditions at t = 0 with the discrete values as they are now (a time
            # event's condition reads only time and parameters)
            g_ref = self._g(x, z, p, u, 0.0) if later else None
            due = [k for k in self.c.time_events
                   if ((d[k] > 0 and g[k] >= 0) or (d[k] < 0 and g[k] <= 0)
                       or (d[k] == 0 and g_ref is not None
                           and (g_ref[k] < 0 <= g[k] or g_ref[k] > 0 >= g[k])))
                   # fired once already on this very condition: an on and an off event
                   # both past would otherwise undo each other for ever (a table's next
                   # switch is a new condition)
                   and fired_at.get(k) != g[k]]
            if g_ref is not None:
                # in the order they crossed, each condition taken as linear in time
                due.sort(key=lambda k: -g_ref[k] * t0 / (g[k] - g_ref[k])
                         if g[k] != g_ref[k] else 0.0)
            for k in due:
                x_new, p_new = self._apply_event(k, x, z, p, t0, signals)
                if np.array_equal(p_new, p) and np.array_equal(x_new, x):
                    continue  # already in effect (a step at t0 = 0 starts on)
                x, p = x_new, p_new
                fired_at[k] = g[k]
                fired.append((t0, self.s.events[k].origin, self.s.events[k].label))
                break
            else:
                return x, p, fired
        raise SimulationError(f"the time events at t0 = {t0:g} s keep firing",
                              hint=f"check the event of {fired[-1][1]}")

    def _simultaneous(self, fired, g_before, x, z, p, t, u):
        """The next event to fire at ``t`` after those ``fired``: one whose condition has
        crossed from just before ``t`` (``g_before``) to ``t`` with their updates applied
        (two tables switching at one time, an update that arms another event), or None.
        Each event fires once an instant."""
        if len(fired) >= len(self.s.events):
            return None
        g_now = self._g(x, z, p, u, t)
        again = [k for k in np.flatnonzero(_crossing(g_before, g_now, self._directions))
                 if k not in fired]
        return int(again[0]) if again else None

    def _after_event(self, x, z, p, t, u, event):
        """The algebraic unknowns consistent with ``x`` and ``p`` just after ``event``."""
        try:
            return consistent_initial(self.c, x, z, p, u, t)[0]
        except InitializationError as exc:
            raise SimulationError(
                f"after the event {event[2]!r} of {event[1]} at t = {t:.6g} s, "
                f"{exc.message}",
                hint="check the event's update (a switch to 0 conductance in series with an "
                     "inductance has no solution) and the parameters of the component "
                     "named") from None

    def _apply_event(self, i, x, z, p, t, signals):
        return apply_event(self.c, i, x, z, p, np.array([sg.at(t) for sg in signals]), t)

    def _outputs(self, X, Z, P, U, grid):
        n = len(grid)
        F = self.c.output_map(n)
        Uin = U if U.size else np.zeros((0, n))
        Y = first_output(F, X, Z, P, Uin, grid)
        return np.vstack([Y.reshape(-1, n), Uin, P])


def _constant_linear(exprs, x, z, ins):
    """Which ``exprs`` are ``a . [x; z] + b`` with constant ``a`` and ``b``, and those
    rows as ``(mask, A_x, A_z, offset column)`` (scipy sparse, numpy): one CasADi
    Jacobian and two sparsity tests for all of them, not one call per expression."""
    import scipy.sparse as sp

    y, xz = ca.vertcat(*exprs), ca.vertcat(x, z)
    everything = ca.vertcat(*[ca.vec(v) for v in ins])
    jac = ca.jacobian(y, xz)
    base = ca.substitute(y, xz, ca.DM.zeros(xz.shape))
    # a row whose coefficients or remainder depend on anything is not constant-linear
    rows, cols, constant, values = constant_entries(jac)
    varying = np.zeros(len(exprs), dtype=bool)
    varying[ca.jacobian_sparsity(base, everything).get_triplet()[0]] = True
    varying[rows[~constant]] = True
    keep = np.flatnonzero(~varying)
    a = sp.csr_matrix((values, (rows, cols)), shape=jac.shape)[keep]
    offset = np.array(ca.evalf(ca.substitute(base, everything, ca.DM.zeros(everything.shape))))
    return ~varying, a[:, :x.numel()], a[:, x.numel():], offset.ravel()[keep][:, None]


def apply_event(csys, i, x, z, p, u, t):
    """States and parameters after event ``i``'s update at ``(x, z, p, u, t)`` (copies)."""
    pk, xk, f = csys.event_updates[i]
    newp, newx = f(x, z, p, u, t)
    p = np.array(p, dtype=float)
    x = np.array(x, dtype=float)
    p[pk] = np.array(newp).ravel()
    x[xk] = np.array(newx).ravel()
    return x, p


def events_past(csys, x, z, p, u, t, skip=()):
    """``[(event index, condition value)]`` of the events whose condition at ``(x, z, p,
    u, t)`` is past its zero in its direction and whose update would change the states or
    discrete values there: a point no crossing led to (a thermo-switch off above its
    switch-on temperature). Not an event without update, nor one whose update is already
    in effect (a heater started on below its switch-on temperature); not those ``skip``
    (time events, which the start catches up)."""
    if not csys.info.events:
        return []
    g = first_output(csys.events, x, z, p, u, [t]).ravel()
    skip = set(skip)
    out = []
    for k, e in enumerate(csys.info.events):
        if k in skip or not ((e.direction > 0 and g[k] > 0) or (e.direction < 0 and g[k] < 0)):
            continue
        new_x, new_p = apply_event(csys, k, x, z, p, u, t)
        if not (np.array_equal(new_p, p) and np.array_equal(new_x, x)):
            out.append((k, float(g[k])))
    return out


def describe_events_past(csys, past, p=None):
    """``(names, setting)`` for messages on :func:`events_past`'s events: "'switch on' of
    switch (condition 54.3)", and how to set the discrete values they would change,
    with their values in ``p`` if given ("switch.on = 0; params={'switch.on': ...}")."""
    info = csys.info
    named = "; ".join(f"'{info.events[k].label}' of {info.events[k].origin} "
                      f"(condition {v:.3g})" for k, v in past[:5])
    paths = list(dict.fromkeys(info.p_paths[j] for k, _ in past
                               for j in np.atleast_1d(csys.event_updates[k][0])))
    if not paths:
        return named, ""
    held = "" if p is None else ", ".join(
        f"{path} = {float(p[info.p_paths.index(path)]):g}" for path in paths) + "; "
    return named, f" ({held}params={{{paths[0]!r}: ...}})"


def _distinct_bounds(bounds, exprs):
    """One bound per component and distinct expression: a two-port's ``m_flow``,
    ``port_a.m_flow`` and ``port_b.m_flow`` are one unknown (the last negated) after
    alias elimination, so their three bounds become one interval on it. Components
    stay apart, so a report names the one whose assumption fails. Returns ``(bounds,
    exprs)`` with bounds ``(path, lo, hi, nominal, sign, description)``: the interval
    holds for the expression, and ``path`` (the first one met) is ``sign`` times it."""
    merged = {}
    for (path, lo, hi, nominal, owner, description), e in zip(bounds, exprs):
        sign = 1.0
        op = e.op()  # one call through the bindings where four were made
        if op == ca.OP_NEG:
            e, sign, lo, hi = e.dep(0), -1.0, -hi, -lo
            op = e.op()
        key = (e.element_hash() if op != ca.OP_CONST else path, owner)
        if key in merged:
            first, e0, lo0, hi0, nom0, sign0, what = merged[key]
            merged[key] = (first, e0, max(lo, lo0), min(hi, hi0), nom0, sign0, what)
        else:
            merged[key] = (path, e, lo, hi, nominal, sign, description)
    out = [(p, lo, hi, nom, sg, what) for p, _, lo, hi, nom, sg, what in merged.values()]
    return out, [m[1] for m in merged.values()]


#: output points of the first piece of integration of a system with events, and the fewest
#: a piece spans after an event (see ``_simulate``)
FIRST_LOOKAHEAD = 2048
MIN_LOOKAHEAD = 64

#: output points an event scan evaluates per call (:meth:`Simulator._first_crossing`)
SCAN_POINTS = 512


def _crossing(a, b, directions):
    """Elementwise: does a condition going from ``a`` to ``b`` cross zero the way its event
    asks (direction +1 upward, -1 downward, 0 either; broadcast against ``a`` and ``b``)?
    It crosses when it leaves a nonzero value for zero or the other sign."""
    d = np.asarray(directions)
    return ((d >= 0) & (a < 0) & (b >= 0)) | ((d <= 0) & (a > 0) & (b <= 0))


def _first_crossed_interval(g, directions):
    """The first ``j`` at which some condition (row of ``g``) crosses between columns
    ``j - 1`` and ``j`` (see :func:`_crossing`), or None."""
    hit = _crossing(g[:, :-1], g[:, 1:], np.reshape(directions, (-1, 1)))
    hits = np.nonzero(np.any(hit, axis=0))[0]
    return int(hits[0]) + 1 if hits.size else None
