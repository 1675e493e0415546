"""CasADi functions of a :class:`StructuredDAE`, and integrators built once.

Parameters and inputs are symbols, so one compiled system serves every
parameter set. Integrators run on normalized time ``tau`` in [0, 1] over a
span ``[t0, t0 + dt]``, with ``t0``, ``dt`` and the input values at both
ends of the span as integrator parameters: a span of any length reuses the
integrator built for its (normalized) output grid.
"""

import math
from dataclasses import dataclass, field
from time import perf_counter

import casadi as ca
import numpy as np

from ..components.gcpause import gc_paused
from ..components.ports import Port
from ..components.variables import symbol_path, time
from ..errors import InputError, ModelDefinitionError, ParameterRangeError
from .buffers import call_into_numpy
from .like_terms import collect_like_terms
from .sx import column as _vec


@dataclass
class EventInfo:
    origin: str
    label: str
    direction: int


class EquationInfo:
    """One algebraic equation as text, for messages; printed on first use.

    Printing every residual of a 10,000-component system costs a quarter of a
    second, and only an error message ever reads one. Pickling prints it.
    """

    __slots__ = ("_equation", "_text")

    def __init__(self, equation=None, text=None):
        self._equation, self._text = equation, text

    @property
    def text(self):
        if self._text is None:
            self._text = self._equation.describe()
        return self._text

    def describe(self):
        return self.text

    def __getstate__(self):
        return {"text": self.text}

    def __setstate__(self, state):
        self._equation, self._text = None, state["text"]


@dataclass
class SystemInfo:
    """Plain (picklable) description of a compiled system: names, starts, ranges."""

    name: str
    x_paths: list
    x_start: np.ndarray
    x_nominal: np.ndarray
    z_paths: list
    z_start: np.ndarray
    z_nominal: np.ndarray
    p_paths: list
    p_values: np.ndarray
    n_parameters: int
    p_ranges: list          # (owner label, name, unit, min, max) per parameter
    u_paths: list
    u_start: np.ndarray
    units: dict
    events: list            # EventInfo
    alg_origins: list       # EquationInfo
    stats: dict = field(default_factory=dict)
    #: (path, min, max, nominal, owner path, description) of every bounded variable
    bounds: list = field(default_factory=list)
    #: indices of the parameters evaluated into the equations at build (``tunable``)
    evaluated: frozenset = field(default_factory=frozenset)
    #: paths of the physical ports connected to nothing (their flow is zero)
    open_ports: list = field(default_factory=list)

    def open_ports_note(self, origin_text):
        """What to add to a message about an equation of ``origin_text`` ("r (combined):
        0 = ...") when its component has ports connected to nothing, else ""."""
        owner = origin_text.split(":")[0].split(" (")[0].strip()
        ports = [p for p in self.open_ports if p.rsplit(".", 1)[0] == owner]
        if not ports:
            return ""
        return (f"; {', '.join(ports)} {'is' if len(ports) == 1 else 'are'} connected to "
                "nothing, so no heat, current or fluid flows there: an unconnected port "
                "often leaves an equation no solution")

    def check_parameter(self, k, value):
        """Range-check parameter ``k`` and check that it may change (see
        :meth:`check_tunable`); returns the value as float."""
        owner, name, unit, lo, hi = self.p_ranges[k]
        try:
            value = float(value)
        except (TypeError, ValueError):
            raise ParameterRangeError(f"{owner}: {name} must be a number, got {value!r}") from None
        if not math.isfinite(value):
            raise ParameterRangeError(f"{owner}: {name} must be a finite number, got {value}",
                                      hint=f"give {name} in {unit}")
        self.check_tunable(k, value)
        if not (lo <= value <= hi):
            raise ParameterRangeError(
                f"{owner}: {name} must be in [{lo}, {hi}] {unit}, got {value}",
                hint=f"pass a value of {name} within its valid range")
        return value

    def check_tunable(self, k, value=None):
        """Raise :class:`InputError` if parameter ``k`` was evaluated into the equations
        when the system was built (``tunable``) and ``value`` differs from the value it was
        evaluated at (``None``: any use that would vary it, such as calibration)."""
        if k not in getattr(self, "evaluated", ()):
            return
        built = float(self.p_values[k])
        if value is not None and float(value) == built:
            return
        owner, name, unit = self.p_ranges[k][:3]
        raise InputError(
            f"{owner}: {name} was evaluated into the equations when the system was built "
            f"(at {built:g} {unit}); it cannot change without a rebuild",
            hint=f"build with {self.p_paths[k]!r} in tunable=[...], or with tunable=None "
                 "(every parameter a symbol)")


def tunable_paths(tunable):
    """``tunable`` as a list of paths (one path may be given as a string), or None."""
    if tunable is None:
        return None
    return [tunable] if isinstance(tunable, str) else list(tunable)


def evaluated_parameters(info, tunable):
    """Indices of the parameters a build evaluates into its equations: every parameter
    (not a discrete, which events set) that ``tunable`` (:func:`tunable_paths`) does not
    name, by its own path or the path of a component above it. ``tunable=None``: none."""
    if tunable is None:
        return frozenset()
    wanted = set(tunable_paths(tunable))
    paths = info.p_paths[:info.n_parameters]
    kept, named = set(), set()
    for k, path in enumerate(paths):
        prefix = path
        while True:
            if prefix in wanted:
                kept.add(k)
                named.add(prefix)
                break
            if "." not in prefix:
                break
            prefix = prefix.rsplit(".", 1)[0]
    unknown = sorted(wanted - named - set(info.p_paths[info.n_parameters:]))
    if unknown:
        import difflib
        owners = {p.rsplit(".", 1)[0] for p in paths if "." in p}
        close = difflib.get_close_matches(unknown[0], sorted(set(paths) | owners), n=4)
        raise InputError(
            f"tunable names no parameter of the model, nor a component with parameters: "
            f"{', '.join(map(repr, unknown))}"
            + (f"; did you mean {', '.join(close)}?" if close else ""),
            hint="name parameters by path (see `benchtwin check`), or components to keep "
                 "all of their parameters tunable")
    return frozenset(range(len(paths))) - kept


def system_info(s):
    """The :class:`SystemInfo` of a StructuredDAE."""
    ranges = [(_owner_label(d), d.name, d.unit, d.min, d.max) for d in s.parameter_decls]
    return SystemInfo(
        s.name, list(s.x_paths), s.x_start, s.x_nominal, list(s.z_paths), s.z_start,
        s.z_nominal, list(s.p_paths), s.p_values, s.n_parameters, ranges, list(s.u_paths),
        s.u_start, dict(s.units), [EventInfo(e.origin, e.label, e.direction) for e in s.events],
        [EquationInfo(e) for e in s.alg_origins], dict(s.stats),
        [(v.path, v.min, v.max, v.nominal, getattr(v.owner, "path", ""), v.description)
         for v in s.flat.declared_variables() if v.min > -math.inf or v.max < math.inf],
        open_ports=[cs.ports[0].path for cs in s.flat.sets
                    if len(cs.ports) == 1 and not cs.open and isinstance(cs.ports[0], Port)])


def _owner_label(decl):
    """How errors name a parameter's component: its path without the parameter's name
    (read from the flattened path; walking up the tree for each of 30,000 parameters
    cost a fifth of a second)."""
    path = decl.path or ""
    if "." in path:
        return path.rsplit(".", 1)[0]
    return getattr(decl.owner, "label", "?")


#: evaluate the DAE's parameter-only subexpressions (``rho g dz``, ``rho V cp``, ...) once
#: per run instead of at every residual call: CasADi's ``extract_parametric`` turns them
#: into inputs of ``span_dae`` (:meth:`CompiledSystem.span_parameters` fills them)
HOIST_PARAMETERS = True

#: with parameters evaluated (``tunable``), merge common subexpressions again: terms that
#: differed only in their parameter symbols are equal once those are numbers (a supply and
#: a return hose of one ``K`` carrying one flow). Only where structure merged them first.
#: Off: :data:`COLLECT_LIKE_TERMS` makes such a hose pair one product before anything is
#: evaluated, and what this then merges is 1.5 % of the one-way ladder's operations at 999
#: components, for 0.05-0.13 s of compile; `ab.py` at 9,999 one-way components with
#: ``--tunable rad0.UA,pump.H0``: 852 against 849 ms (it was 8.4 % faster before)
MERGE_AFTER_EVALUATION = False


#: collect like terms of the algebraic residuals' sums over their parameter coefficients
#: (:mod:`.like_terms`): ``K1 Q|Q| + K2 Q|Q|`` becomes ``(K1 + K2) Q|Q|``, and the terms
#: free of unknowns one sum, hoisted as one. The 999-component ladder's span DAE: 21.2k
#: -> 18.0k operations one-way, 36.1k -> 32.9k two-way (its series segments, which carry
#: one flow, make one product). One-way, 6-10 % faster at 999 components (`ab.py`) and,
#: over five tolerances at 9,999, 1.04x the hand-written floor against 1.22x without
#: (`ladder_steps.py --time 3`); two-way 2 % at 999. Costs 0.05 s of compile at 999
#: components, 0.5-0.6 s at 9,999
COLLECT_LIKE_TERMS = True


def _free_symbols_error(sdae, known):
    """The :class:`ModelDefinitionError` for equations that use symbols the system does not
    declare: which symbols, whose they are, and which equations use them."""
    from ..components.variables import lookup
    known_h = {e.element_hash() for v in known for e in ca.vertsplit(ca.vec(v))}
    free = [e for e in ca.symvar(ca.vertcat(*sdae.ode, *sdae.alg))
            if e.element_hash() not in known_h]
    users = [e.describe() for e in sdae.flat.equations
             if any(ca.depends_on(e.residual, f) for f in free)][:4]
    owned = []
    for f in free[:6]:
        decl = lookup(f)
        owner = getattr(decl, "owner", None)
        owned.append(f"{f} (declared by {owner.label!r}, which is not part of this system)"
                     if owner is not None else f"{f} (declared by no component)")
    return ModelDefinitionError(
        "equations use symbols this system does not declare: " + ", ".join(owned)
        + ("; used in: " + "; ".join(users) if users else ""),
        hint="write equations with the component's own declarations (self.variable(...)) "
             "or ports connected to it, not casadi.SX.sym or another system's symbols")


def _stage_seconds(sdae):
    """``{"flatten": s, "structure": s}`` of ``sdae``, as far as it recorded them."""
    out = {}
    flat = getattr(sdae, "flat", None)
    if flat is not None and getattr(flat, "seconds", 0.0):
        out["flatten"] = flat.seconds
    passes = sdae.stats.get("seconds")
    if passes:
        out["structure"] = sum(passes.values())
    return out


def _hoist_parameters(exprs, p):
    """``(exprs', (d_symbols, d_expressions))``: ``exprs`` with every subexpression that
    depends on parameters ``p`` alone (and is more than one parameter) replaced by a new
    symbol; ``d_expressions`` give those symbols' values in terms of ``p``."""
    if p.numel() == 0:
        return exprs, (ca.SX(0, 1), ca.SX(0, 1))
    new, symbols, values = ca.extract_parametric(exprs, p)
    return new, (_vec(symbols), _vec(values))


#: sparse linear solver inside IDAS/CVODES Newton steps (CasADi plugin name). CasADi's
#: own sparse QR orders columns (AMD) before factorizing; its "csparse" LU keeps the
#: natural order, and on a 1,000-component network the factors fill to 15x the
#: Jacobian (36 ms a factorization against 0.7 ms)
LINEAR_SOLVER = "qr"


class CompiledSystem:
    """The DAE as CasADi ``Function`` objects.

    Parameters
    ----------
    sdae : StructuredDAE
    tunable : iterable of str, optional
        The parameters a run may change without a rebuild, by path (``"rad0.UA"``) or by
        the path of a component, for all of its parameters (``"rad0"``). Every other
        parameter is evaluated into the equations the integrators call, at its value, as
        Modelica tools do with ``Evaluate=true``: CasADi folds it into constants and drops
        the terms it zeroes, so each residual costs fewer operations (the 1,000-component
        cooling ladder: 32.9k -> 30.9k two-way, 18.0k -> 16.0k one-way) and the same
        trajectories follow. Changing an evaluated parameter raises :class:`InputError`
        naming it. ``None`` (the default): every parameter is tunable. Discrete
        parameters, which events set, are always kept.

    Attributes
    ----------
    dae : Function (x, z, p, u, t) -> (ode, alg)
    out : Function (x, z, p, u, t) -> y, every variable of ``outputs``
    events : Function (x, z, p, u, t) -> conditions
    z_init : Function (x, z, p, u, t) -> z_guess, start guesses refined (see StructuredDAE.z_init)
    """

    @gc_paused
    def __init__(self, sdae, tunable=None):
        started = perf_counter()
        self.sdae = sdae
        self.info = system_info(sdae)
        #: what was asked (paths), kept for a rebuild of the same system
        self.tunable = tunable_paths(tunable)
        evaluated = evaluated_parameters(self.info, self.tunable)  # checks the names first
        #: index reduction made states algebraic (dummy states): IDAS tests their error
        self.index_reduced = bool(sdae.stats.get("dummy_derivatives"))
        s = sdae
        self.nx, self.nz, self.np, self.nu = len(s.x), len(s.z), len(s.p), len(s.u)
        self.x = _vec(s.x)
        self.z = _vec(s.z)
        self.p = _vec(s.p)
        self.u = _vec(s.u)
        t = time
        ins = [self.x, self.z, self.p, self.u, t]
        names = ["x", "z", "p", "u", "t"]
        try:
            self.dae = ca.Function("dae", ins, [_vec(s.ode), _vec(s.alg)], names,
                                   ["ode", "alg"])
        except RuntimeError as exc:
            if "free" not in str(exc):
                raise
            raise _free_symbols_error(sdae, ins) from None
        self.output_paths = list(s.outputs)
        y = s.output_vector if getattr(s, "output_vector", None) is not None \
            and s.output_vector.numel() == len(s.outputs) else _vec(list(s.outputs.values()))
        self.out = ca.Function("out", ins, [y], names, ["y"])
        z_init = s.z_init if len(s.z_init) == len(s.z) else s.z
        self.z_init = ca.Function("z_init", ins, [_vec(z_init)], names, ["z_guess"])
        self.events = ca.Function("events", ins, [_vec([e.condition for e in s.events])],
                                  names, ["g"])
        #: events whose condition reads only time and parameters (a table's switch, a
        #: step): a run that starts after one is due fires it first (see Simulator)
        varying = ca.vertcat(self.x, self.z, self.u)
        self.time_events = [k for k, e in enumerate(s.events)
                            if not ca.depends_on(ca.SX(e.condition), varying)]
        self.event_updates = []
        # indices of the parameters and states an event sets (30,000 parameters hashed
        # for nothing cost 40 ms in a system without events)
        phash = {sym.element_hash(): k for k, sym in enumerate(s.p)} if s.events else {}
        xhash = {sym.element_hash(): k for k, sym in enumerate(s.x)} if s.events else {}
        for ev in s.events:
            pk = [phash[ca.SX(k).element_hash()] for k in ev.update]
            xk = [xhash.get(ca.SX(k).element_hash()) for k in ev.reinit]
            if None in xk:
                k = list(ev.reinit)[xk.index(None)]
                raise ModelDefinitionError(
                    f"{ev.origin}: the event {ev.label or ev.condition} reinitializes "
                    f"{symbol_path(ca.SX(k))}, which is not a state of the system "
                    "(structure made it algebraic)",
                    hint="reinit() sets states, variables whose der() is taken; set an "
                         "algebraic variable through the equations, or a discrete one by update")
            f = ca.Function("update", ins, [_vec(list(ev.update.values())),
                                           _vec(list(ev.reinit.values()))], names, ["p_new", "x_new"])
            self.event_updates.append((pk, xk, f))
        # indices of the parameters evaluated into the equations; what an event sets
        # stays a symbol, whatever ``tunable`` says
        self.info.evaluated = evaluated.difference(
            k for pk, _, _ in self.event_updates for k in pk)
        self._integrators = {}
        # normalized-time DAE for the span integrators
        tau = ca.SX.sym("tau")
        t0, dt = ca.SX.sym("t0"), ca.SX.sym("dt")
        u0, u1 = ca.SX.sym("u0", self.nu), ca.SX.sym("u1", self.nu)
        u_tau = u0 + tau * (u1 - u0)
        # evaluated parameters enter as numbers: CasADi folds them into constants and
        # drops terms they zero (an elevation of 0 m, a heat input of 0 W)
        ode, alg = self.dae(self.x, self.z, self._parameters_in_equations(), u_tau,
                            t0 + tau * dt)
        if MERGE_AFTER_EVALUATION and self.info.evaluated and sdae.stats.get("merged_common"):
            ode, alg = ca.vertsplit(ca.cse(ca.vertcat(ode, alg)), [0, self.nx, self.nx + self.nz])
        if COLLECT_LIKE_TERMS:
            # a loop equation's losses along one flow share one product, and its
            # elevation terms one sum, before the parameter sums are hoisted below
            varying = ca.vertcat(self.x, self.z, u0, u1, tau, t0, dt)
            alg = _vec(collect_like_terms(ca.vertsplit(alg), varying))
        d_sym = d_val = ca.SX(0, 1)
        if HOIST_PARAMETERS:
            (ode, alg), (d_sym, d_val) = _hoist_parameters([ode, alg], self.p)
        #: p -> the DAE's parameter-only subexpressions, computed once per run
        self.derived = ca.Function("derived", [self.p], [d_val], ["p"], ["d"])
        # CasADi's oracle layout for integrators: inputs t, x, z, p, u; outputs ode, alg, quad, zero
        self.span_dae = ca.Function(
            "span_dae", [tau, self.x, self.z, ca.vertcat(self.p, d_sym, u0, u1, t0, dt),
                         ca.SX(0, 1)],
            [dt * ode, alg, ca.SX(0, 1), ca.SX(0, 1)], ca.dyn_in(), ca.dyn_out())
        self._seconds = _stage_seconds(sdae)
        self._seconds["functions"] = perf_counter() - started

    @property
    def build_seconds(self):
        """Wall time of each stage that made this system, in s: ``flatten``, ``structure``
        (its passes in ``sdae.stats["seconds"]``; both belong to the StructuredDAE, which
        builds of other ``tunable`` sets share), ``functions`` (this object's CasADi
        Functions) and, once the first integrator is made, ``jacobians`` (the Jacobian
        and residual functions every IDAS/CVODES integrator of it shares). Where a build
        goes, as ``benchtwin check`` prints it."""
        return dict(self._seconds)

    def _parameters_in_equations(self):
        """``p`` as the span DAE sees it: the symbols, the evaluated ones replaced by
        their values."""
        evaluated = sorted(self.info.evaluated)
        if not evaluated:
            return self.p
        p = ca.SX(self.p)
        p[evaluated] = ca.DM(np.asarray(self.info.p_values, dtype=float)[evaluated])
        return p

    def span_parameters(self, p, u_a, u_b, t0, span):
        """The ``p`` input of ``span_dae`` and its integrators: ``[p, derived(p), u_a,
        u_b, t0, span]`` (parameters, their hoisted subexpressions, the inputs at both
        ends of the span, its start in s and its length in s). Numbers give a numpy
        vector; CasADi symbols (``MX``) a symbolic one, so sensitivities pass through."""
        if isinstance(p, (ca.MX, ca.SX)):
            return ca.vertcat(p, self.derived(p), u_a, u_b, t0, span)
        d = call_into_numpy(self.derived, {"p": p}, ["d"])[0]["d"].ravel() if self.nd else np.zeros(0)
        return np.concatenate([np.asarray(p, dtype=float).ravel(), d,
                               np.asarray(u_a, dtype=float).ravel(),
                               np.asarray(u_b, dtype=float).ravel(), [t0, span]])

    @property
    def result_paths(self):
        """Every path a :class:`~benchtwin.solver.results.Result` of this system holds: the
        computed variables, then the inputs and the parameters."""
        return self.output_paths + self.info.u_paths + self.info.p_paths

    @property
    def nd(self):
        """Number of hoisted parameter subexpressions (see :data:`HOIST_PARAMETERS`)."""
        return self.derived.numel_out(0)

    def compile_c(self, directory=None, flags=("-O1",), compiler=None):
        """Generate C code for the DAE and its Jacobian, compile it, and integrate with it.

        CasADi writes ``span_dae`` (what IDAS/CVODES call at every step) and its
        Jacobian as C; the system C compiler (``$CC``, else gcc or cc) builds a
        shared library that ``casadi.external`` loads in place of the SX
        virtual machine. Integrators are rebuilt on next use. Returns the
        compile time in s.

        Parameters
        ----------
        directory : str, optional
            Where the ``.c`` and ``.so`` go (default: a new temporary folder).
        flags : sequence of str
            Compiler flags; ``-O1`` compiles large models in seconds, ``-O2``/``-O3``
            take longer for a few percent more speed.
        compiler : str, optional

        Raises
        ------
        SimulationError
            When no C compiler is found or compilation fails (the message
            carries the compiler's output).
        """
        import os
        import shutil
        import subprocess
        import tempfile
        import time as _t

        from ..errors import SimulationError
        cc = compiler or os.environ.get("CC") or shutil.which("gcc") or shutil.which("cc")
        if not cc:
            raise SimulationError("compile_c: no C compiler found",
                                  hint="install gcc or set $CC, or simulate without compile_c")
        directory = directory or tempfile.mkdtemp(prefix="benchtwin_")
        tic = _t.perf_counter()
        f = self.span_dae
        name = f"bt_{abs(hash((id(self), tic))) % 10 ** 12}"
        cg = ca.CodeGenerator(f"{name}.c")
        cg.add(f)
        cg.add(f.jacobian())  # IDAS/CVODES ask the external for jac_span_dae
        cg.generate(directory + os.sep)
        src, lib = os.path.join(directory, f"{name}.c"), os.path.join(directory, f"{name}.so")
        out = subprocess.run([cc, *flags, "-fPIC", "-shared", src, "-o", lib, "-lm"],
                             capture_output=True, text=True)
        if out.returncode:
            raise SimulationError(f"compile_c: {cc} failed: {out.stderr.strip()[-2000:]}",
                                  hint="simulate without compile_c, or check the compiler")
        self.span_dae = ca.external("span_dae", lib)
        self._integrators = {}
        self._prebuilt_functions = None
        self.compiled_library = lib
        return _t.perf_counter() - tic

    # -- pickling: Functions travel, symbolic model objects do not --------------
    _FUNCTIONS = ("dae", "out", "events", "span_dae", "z_init", "derived")

    def __getstate__(self):
        state = {k: getattr(self, k) for k in self._FUNCTIONS}
        state.update(info=self.info, output_paths=self.output_paths,
                     event_updates=self.event_updates, time_events=self.time_events,
                     seconds=self.build_seconds,
                     sizes=(self.nx, self.nz, self.np, self.nu),
                     index_reduced=self.index_reduced, tunable=self.tunable)
        return state

    def __setstate__(self, state):
        for k in self._FUNCTIONS:
            setattr(self, k, state[k])
        self.info = state["info"]
        self.output_paths = state["output_paths"]
        self.event_updates = state["event_updates"]
        self.time_events = state.get("time_events", [])
        self.nx, self.nz, self.np, self.nu = state["sizes"]
        self.index_reduced = state.get("index_reduced", False)
        self.tunable = state.get("tunable")
        self._seconds = dict(state.get("seconds", {}))
        self.sdae = None
        self._maps = {}
        self.x = ca.SX.sym("x", self.nx)
        self.z = ca.SX.sym("z", self.nz)
        self.p = ca.SX.sym("p", self.np)
        self.u = ca.SX.sym("u", self.nu)
        self._integrators = {}
        self._prebuilt_functions = None

    def output_map(self, n):
        """``out`` mapped over ``n`` time points, built once per ``n``."""
        return self._mapped("out", n)

    def event_map(self, n):
        """``events`` mapped over ``n`` time points, built once per ``n``."""
        return self._mapped("events", n)

    def _mapped(self, name, n):
        cache = self.__dict__.setdefault("_maps", {})
        if (name, n) not in cache:
            cache[name, n] = getattr(self, name).map(n)
        return cache[name, n]

    @property
    def last_integrator_stats(self):
        """Statistics of the last span integrated (IDAS/CVODES steps, iterations,
        timings) as a dict, or None before any."""
        stats = self.__dict__.get("integrator_stats")
        return stats() if callable(stats) else stats

    @property
    def solver(self):
        """'idas' for a DAE, 'cvodes' for an ODE."""
        return "idas" if self.nz else "cvodes"

    def integrator(self, grid, rtol=1e-8, atol=1e-10, solver=None, max_step=None, method=None,
                   calc_ic=True):
        """Integrator over normalized ``grid`` (tau from 0 to 1), cached.

        ``method`` 'bdf' (default; stiff systems, Newton with the sparse Jacobian) or
        'adams' (CVODES only: Adams-Moulton with fixed-point iteration, no Jacobian; for
        non-stiff ODEs such as a crank-angle-resolved engine). ``calc_ic=False``: IDAS
        takes the algebraic start values as they are (already consistent)."""
        solver = solver or self.solver
        method = method or "bdf"
        if method not in ("bdf", "adams"):
            raise InputError(f"method must be 'bdf' or 'adams', got {method!r}")
        if method == "adams" and solver != "cvodes":
            raise InputError(
                f"method='adams' needs an ODE integrated by CVODES; this system has {self.nz} "
                "algebraic unknowns (IDAS integrates it, with BDF only)",
                hint="leave method at its default 'bdf' for this system")
        # the grid's bytes, not a tuple of its floats: a 9,000-point engine grid hashed
        # as floats cost more than a small integration
        key = (solver, np.round(np.asarray(grid, dtype=float), 12).tobytes(), rtol, atol,
               max_step, method, calc_ic)
        f = self._integrators.get(key)
        if f is None:
            opts = {"reltol": rtol, "abstol": atol, "max_num_steps": 100000,
                    "linear_solver": LINEAR_SOLVER}
            if max_step:
                opts["max_step_size"] = max_step
            if method == "adams":
                opts.update(linear_multistep_method="adams",
                            nonlinear_solver_iteration="functional")
            if solver == "idas":
                opts["calc_ic"] = bool(calc_ic)
                opts.update(span_idas_options(grid, self.index_reduced))
                del opts["abstol"]
                opts.update(self.idas_tolerances(rtol, atol))
            f = _integrator(solver, self.span_dae, grid, opts, self._prebuilt())
            self._integrators[key] = f
        return f

    def _prebuilt(self):
        """Functions every IDAS/CVODES integrator of ``span_dae`` builds, built once.

        Each integrator (a new output grid, tolerance or method) makes its own
        ``jacF``, the Jacobian of ``[ode; alg]`` with respect to ``[x; z]`` by
        CasADi's symbolic AD, and ``daeF``: 0.19 s of the 0.2 s it takes to create
        one for the 1,000-component ladder, 2.7 s at 10,000. The same factory calls
        made here, once, and handed over through CasADi's ``cache`` option give the
        identical functions, so an integrator for another grid takes 0.01 s. A
        compiled ``span_dae`` (:meth:`compile_c`) carries its own Jacobian: not used.
        """
        if not self.span_dae.is_a("SXFunction"):
            return {}
        made = self.__dict__.get("_prebuilt_functions")
        if made is None:
            started = perf_counter()
            f = self.span_dae
            made = {"jacF": f.factory("jacF", ["t", "x", "z", "p", "u"],
                                      ["jac:ode:x", "jac:alg:x", "jac:ode:z", "jac:alg:z"]),
                    "daeF": f.factory("daeF", ["t", "x", "z", "p", "u"], ["ode", "alg"])}
            self._prebuilt_functions = made
            self._seconds["jacobians"] = perf_counter() - started
        return made

    def idas_tolerances(self, rtol, atol):
        """IDAS's ``reltol`` and per-unknown ``abstolv`` for ``rtol`` and ``atol`` (in the
        states' units), as the simulator's integrators take them (the discovery model's
        span integrators take a scalar ``abstol`` on algebraic unknowns scaled by the same
        nominals instead: CasADi does not carry ``abstolv`` over to the forward-sensitivity
        integrators they need).

        An algebraic unknown's absolute tolerance is ``atol`` times its nominal value:
        1e-6 W on the near-zero heat flow of a starved radiator (nominal 1e4 W) set the
        step size of a whole cooling ladder (334 steps at 299 components, 134 with its
        tolerance scaled, the states alone needing 114). IDAS's Newton weighs the
        algebraic unknowns by it too: with a scalar 1e-9 the electric-pump loop's
        corrector failed (IDA_CONV_FAIL), with these tolerances it ran. Both are scaled so
        that rtol bounds the states' RMS (:func:`state_tolerance_scale`).
        """
        k = state_tolerance_scale(self.nx, self.nz, self.index_reduced)
        return {"reltol": rtol * k, "abstolv": list(self._abstol(atol) * k)}

    def z_scale(self):
        """The algebraic unknowns' nominal magnitudes (their units), 1.0 where a nominal is
        zero or not finite: what their absolute tolerances are relative to."""
        nominal = np.abs(np.asarray(self.info.z_nominal, dtype=float))
        nominal[~(nominal > 0) | ~np.isfinite(nominal)] = 1.0
        return nominal

    def _abstol(self, atol):
        """Absolute tolerances of ``[x, z]``: ``atol`` for states, ``atol`` times the nominal
        value for algebraic unknowns."""
        return np.concatenate([np.full(self.nx, float(atol)), float(atol) * self.z_scale()])


#: IDAS's local error test on the states only (``suppress_algebraic``), as OpenModelica's
#: IDA does in DAE mode. Which unknowns stay algebraic is structure's choice (tearing, fill
#: limits), and with them in the test that choice set the step size: at 2,999 components,
#: rtol 1e-8, the two-way ladder took 2,172 steps where its symbolic build took 791, held
#: back by kept enthalpies (nominal 1e5 J/kg, referenced to 273.15 K, so the relative
#: tolerance on them is 5x a temperature's); on the states alone 767 and 789. The
#: algebraic unknowns of an index-1 DAE follow from the states; at rtol 1e-6 the error
#: against an rtol-1e-10 run is the same within a factor 2 (47-2,999 components, both
#: part kinds) and runs take 0-17 % less time. Not after index reduction: dummy states are
#: states of the model that the reduction made algebraic, and their error is tested (a
#: train of 30 geared inertias, rtol 1e-9: 13x rtol on the last shaft's speed without)
SUPPRESS_ALGEBRAIC = True


def error_test_options(index_reduced=False):
    """IDAS options of the local error test (see :data:`SUPPRESS_ALGEBRAIC`);
    ``index_reduced``: the DAE has dummy states."""
    return {"suppress_algebraic": bool(SUPPRESS_ALGEBRAIC) and not index_reduced}


#: with the algebraic unknowns out of IDAS's error test, scale rtol and atol so that the
#: test bounds the RMS over the states alone (see :func:`state_tolerance_scale`)
STATE_RMS_TOLERANCE = True


def state_tolerance_scale(nx, nz, index_reduced=False):
    """Factor on IDAS's ``reltol`` and ``abstol`` for a DAE of ``nx`` states and ``nz``
    algebraic unknowns.

    IDAS's masked error norm (``suppress_algebraic``, :func:`error_test_options`) is
    SUNDIALS' ``N_VWrmsNormMask``: the sum over the states, divided by ``nx + nz``. So one
    rtol meant a looser test the more unknowns structure left algebraic (the states' RMS
    held to ``rtol sqrt((nx + nz) / nx)``: 1.29 rtol on the one-way 2,999-component ladder
    with linear forms, 1.47 rtol without, which alone gave the forms 30-55 % more steps).
    With the factor ``sqrt(nx / (nx + nz))`` rtol bounds the states' RMS, as for an ODE,
    whatever structure decided. 1 where the algebraic unknowns are tested (index
    reduction) or there are none."""
    if not (STATE_RMS_TOLERANCE and nx and nz
            and error_test_options(index_reduced)["suppress_algebraic"]):
        return 1.0
    return math.sqrt(nx / (nx + nz))


#: largest time (a fraction of the span, normalized time) IDAS's consistency pass takes
#: as the first requested output (see :func:`consistency_pass_scale`)
CONSISTENCY_PASS_TIME = 1e-3


def consistency_pass_scale(grid):
    """IDAS option ``first_time`` for an integrator over normalized ``grid``: the first
    output time, at most :data:`CONSISTENCY_PASS_TIME`.

    IDAS's consistency pass (``calc_ic``) takes its fictitious step as a thousandth of
    the first time a solution is asked for, and CasADi passes the end of the whole span
    unless told. On that step the pass iterated 40-100 residual calls at a start already
    consistent to rounding (230 of a 47-component ladder's run, 541 at 2,999 components,
    50 more with a single output point); with a millionth of the span it takes 3-4, the
    same on every output grid tried, and IDAS then takes the same steps.
    """
    grid = np.asarray(grid, dtype=float)
    if len(grid) < 2 or not grid[1] > grid[0]:
        return {}
    return {"first_time": min(float(grid[1] - grid[0]), CONSISTENCY_PASS_TIME)}


def span_idas_options(grid, index_reduced=False):
    """The IDAS options every integrator of ``span_dae`` takes (the simulator's and the
    discovery model's): the consistency pass's time scale for the normalized ``grid`` and
    the error test (see :func:`consistency_pass_scale`, :func:`error_test_options`)."""
    return {**consistency_pass_scale(grid), **error_test_options(index_reduced)}


def _integrator(solver, dae, grid, opts, prebuilt):
    """``ca.integrator`` over ``grid`` with ``prebuilt`` functions in its cache (a CasADi
    without the ``cache`` option builds them itself)."""
    if prebuilt:
        try:
            return ca.integrator("span", solver, dae, 0.0, list(grid[1:]),
                                 dict(opts, cache=prebuilt))
        except RuntimeError as exc:
            if "cache" not in str(exc):
                raise
    return ca.integrator("span", solver, dae, 0.0, list(grid[1:]), opts)
