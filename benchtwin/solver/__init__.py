"""From a component tree to results: flatten, structure, compile, simulate.

The pipeline, one pass a step, each taking one object and returning a new one::

    flat = flatten(system)          # FlatModel: variables, residuals with origin
                                    # (build() passes definitions=True)
    sdae = structure(flat)          # StructuredDAE: aliases gone, index 1, BLT
    csys = CompiledSystem(sdae)     # CasADi Functions and integrators
    res = Simulator(csys).simulate(t_end, inputs=..., params=...)
"""

import logging

from ..components.component import Component
from ..errors import InputError, StructuralError, wrong_kind
from .compile import CompiledSystem, tunable_paths
from .flatten import FlatModel, flatten
from .inputs import warn_open_inputs
from .results import Result, did_you_mean
from .simulate import Simulator
from .steady import steady_state as _steady
from .structure import StructuredDAE, structure

__all__ = ["flatten", "structure", "CompiledSystem", "Simulator", "Result", "FlatModel",
           "StructuredDAE", "build", "simulate", "steady_state"]

#: each build's sizes and stage times at INFO level (``logging.basicConfig(level="INFO")``)
_log = logging.getLogger("benchtwin.build")


def build(system, compile_c=False, merge_common=None, keep_potentials=False, tunable=None):
    """Flatten, analyse and compile ``system``; cached on the system object, per set of
    options.

    Flattening substitutes each component class's explicit definitions of its
    internal variables (``flatten(system, definitions=True)``): fewer unknowns for
    the structural passes, the same results, every variable still reported.

    ``compile_c=True`` also generates and compiles C code for the DAE through
    CasADi (:meth:`CompiledSystem.compile_c`; needs a C compiler): seconds
    more to build, faster steps for long runs. ``merge_common=False`` skips
    merging common subexpressions (see :func:`structure`): the fastest build,
    slower residuals. ``keep_potentials=True`` keeps the network potentials
    (pressures) algebraic: 10-30 % slower steps, robust at rtol 1e-10 on large
    networks; a simulation that fails without it rebuilds with it by itself.
    ``tunable`` (parameter paths, or component paths for all of their parameters):
    only these stay symbols that a run may change; every other parameter is
    evaluated into the equations at its value, as Modelica tools do with
    ``Evaluate=true`` (see :class:`CompiledSystem`). ``None`` (the default): every
    parameter is tunable.

    Where the time went: :attr:`CompiledSystem.build_seconds`, also logged at INFO level
    by the ``benchtwin.build`` logger.
    """
    if not isinstance(system, Component):
        raise wrong_kind("build()", "a Component", system,
                         hint="this one is built already: simulate it, or build the "
                              "Component it came from" if isinstance(system, CompiledSystem)
                         else "pass the system object itself, e.g. build(system)")
    from .structure import USE_CSE  # read now: a test or benchmark may have changed it
    merge = USE_CSE if merge_common is None else merge_common
    tunable = tunable_paths(tunable)
    key = (bool(merge), bool(keep_potentials), None if tunable is None else frozenset(tunable))
    builds = system.__dict__.setdefault("_compiled", {})
    revision = system.__dict__.get("_revision", 0)
    if system.__dict__.get("_compiled_revision", revision) != revision:
        # a part, a connection or a parameter value changed since these were built
        builds.clear()
    system.__dict__["_compiled_revision"] = revision
    cached = builds.get(key)
    if cached is None:
        # another tunable set of the same structure compiles the same StructuredDAE
        sdae = next((c.sdae for k, c in builds.items() if k[:2] == key[:2]), None)
        if sdae is None:
            for child in system.children.values():
                child.check_balance()
            sdae = _structured(system, merge_common, keep_potentials)
        cached = CompiledSystem(sdae, tunable=tunable)
        builds[key] = cached
        if _log.isEnabledFor(logging.INFO):
            _log.info("built %s: %d states, %d algebraic unknowns; %s", system.name,
                      cached.nx, cached.nz, ", ".join(
                          f"{stage} {s:.3f} s" for stage, s in cached.build_seconds.items()))
    if compile_c and getattr(cached, "compiled_library", None) is None:
        cached.compile_c()
    return cached


def _structured(system, merge_common, keep_potentials):
    """``structure(flatten(system))`` with each class's explicit definitions substituted
    (``flatten(..., definitions=True)``). A system the passes reject is flattened
    again as written and analysed once more, so that the diagnosis names its
    equations as the components state them."""
    flat = flatten(system, definitions=True)
    if not flat.variables and not flat.definitions:
        raise InputError(f"system {system.label} has no variables: there is nothing to "
                         "simulate",
                         hint="assign its components as attributes of the system "
                              "(system.pump = Pump(...)) and connect them")
    if flat.definitions:
        try:
            return structure(flat, merge_common=merge_common, keep_potentials=keep_potentials)
        except StructuralError:
            flat = flatten(system)
    return structure(flat, merge_common=merge_common, keep_potentials=keep_potentials)


def simulate(system, t_end, compile_c=False, tunable=None, **kw):
    """Simulate ``system`` (a Component or a CompiledSystem); see :meth:`Simulator.simulate`.

    ``compile_c=True`` integrates with C code generated and compiled through
    CasADi, ``tunable`` evaluates every other parameter into the equations (see
    :func:`build`; for a CompiledSystem it was decided when it was built).
    """
    if not isinstance(system, (CompiledSystem, Component)):
        raise wrong_kind("simulate()", "a Component or a CompiledSystem", system,
                         hint="pass the system object itself, e.g. simulate(system, 10.0)")
    if isinstance(system, CompiledSystem):
        csys = system
        if tunable is not None:
            raise InputError(
                "simulate(): tunable applies when a system is built; this one is compiled "
                f"already (tunable={csys.tunable!r})",
                hint="pass tunable to benchtwin.build(...), or simulate the Component")
        if compile_c and getattr(csys, "compiled_library", None) is None:
            csys.compile_c()
    else:
        csys = build(system, compile_c=compile_c, tunable=tunable)
    return Simulator(csys).simulate(t_end, **kw)


def steady_state(system, inputs=None, params=None, t=0.0, guess=None):
    """Steady state of ``system`` with constant ``inputs`` ({path: value}).

    ``guess`` starts the solver somewhere other than the declared start values: a
    :class:`Result` (its last point, e.g. a run towards the operating point) or
    ``{path: value}`` for any states and algebraic unknowns (the rest keep their starts).
    A circuit started cold and at rest, whose steady state is hot and running, needs one.
    """
    import numpy as np
    if not isinstance(system, (CompiledSystem, Component)):
        raise wrong_kind("steady_state()", "a Component or a CompiledSystem", system,
                         hint="pass the system object itself, e.g. steady_state(system)")
    csys = system if isinstance(system, CompiledSystem) else build(system)
    sim = Simulator(csys)
    p = sim.parameter_vector(params)
    inputs = dict(inputs or {})
    paths = list(csys.info.u_paths)
    unknown = sorted(set(inputs) - set(paths))
    if unknown:  # a misspelt input was left at its default before
        raise InputError(f"steady_state(): no input named {unknown[0]!r}; the system's inputs "
                         f"are {', '.join(paths) or 'none'}", hint="use one of those names")
    u = []
    for path, default in zip(paths, csys.info.u_start):
        value = inputs.get(path, default)
        try:
            u.append(float(value))
        except (TypeError, ValueError):
            raise InputError(f"steady_state(): input {path} must be a constant number, "
                             f"got {value!r}", hint="give its value in its unit") from None
    warn_open_inputs(paths, inputs, csys.info.u_start, csys.info.units, "in the steady state",
                     stacklevel=3)
    x_guess, z_guess = _steady_guess(csys, guess)
    state = _steady(csys, p, np.array(u), t, x_guess=x_guess, z_guess=z_guess)
    # what a run's result is checked for, the steady state is too: a one-way flow that
    # reversed, a coolant past its boiling point
    sim.check_bounds(state.x[:, None], state.z[:, None], np.asarray(p, float)[:, None],
                     np.array(u, dtype=float).reshape(-1, 1), np.array([float(t)]),
                     where="in the steady state", stacklevel=3)
    _warn_events_past(csys, state, p, u, t)
    return state


def _warn_events_past(csys, state, p, u, t):
    """Warn (:class:`EventWarning`) of events the steady state lies past (:func:`events_past`):
    the discrete values it was solved with would not have lasted."""
    import warnings

    from ..errors import EventWarning
    from .simulate import describe_events_past, events_past
    past = events_past(csys, state.x, state.z, p, u, t)
    if not past:
        return
    named, setting = describe_events_past(csys, past, p)
    warnings.warn(EventWarning(
        f"the steady state is past the condition of {named}: a run reaching it would have "
        f"fired {'that event' if len(past) == 1 else 'those events'}, so it holds only for "
        f"the discrete values it was solved with. Simulate towards it instead (a switch may "
        f"cycle, with no steady state at all), or give the discrete values the event would "
        f"set{setting}"), stacklevel=3)


def _steady_guess(csys, guess):
    """``(x, z)`` start vectors from a Result's last point or ``{path: value}``."""
    import numpy as np
    if guess is None:
        return None, None
    info = csys.info
    if isinstance(guess, Result):
        known = set(guess.paths)
        values = {path: guess.final(path) for path in list(info.x_paths) + list(info.z_paths)
                  if path in known}
    elif isinstance(guess, dict):
        values = dict(guess)
        unknown = sorted(set(values) - set(info.x_paths) - set(info.z_paths))
        if unknown:
            raise InputError(f"steady_state(): guess names {unknown[0]!r}, which is neither a "
                             "state nor an algebraic unknown of the system"
                             + did_you_mean(unknown[0], list(info.x_paths) + list(info.z_paths)),
                             hint="give guesses for states and algebraic unknowns by path, "
                                  "or pass a simulation's Result")
    else:
        raise wrong_kind("steady_state(guess=...)", "a Result or a dict {path: value}", guess)
    x = np.array(info.x_start, dtype=float)
    z = np.array(info.z_start, dtype=float)
    for vec, paths in ((x, info.x_paths), (z, info.z_paths)):
        for k, path in enumerate(paths):
            if path in values:
                try:
                    vec[k] = float(values[path])
                except (TypeError, ValueError):
                    raise InputError(f"steady_state(): guess[{path!r}] must be a number, got "
                                     f"{values[path]!r}") from None
    return x, z
