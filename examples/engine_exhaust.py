"""Exhaust composition over an engine cycle: thermal NO and CO from the physical cylinder.

The single-cylinder bench of ``engine_cycle.py`` (2000 rpm, part throttle),
run lean at lambda = 1.1 (the kinetics' equilibrium closure needs free
O2), feeds :class:`ExhaustKinetics`: its temperature is the burned-zone
temperature of the single-zone cylinder state (energy split between burned
gas and end gas, :func:`burned_gas_temperature`), its pressure the cylinder
pressure. The kinetics follow one parcel of burned gas from the spark (an
event resets NO and CO to zero there, the fresh charge's values) through
combustion and expansion to the exhaust stroke.

What to look at, and what ``main()`` asserts, on the last cycle:

* NO forms in the hot burned gas, approaching its equilibrium from below;
  the extended Zeldovich rate vanishes exactly where NO equals its
  equilibrium, so the NO maximum lies on the equilibrium curve;
* afterwards the expansion cools the gas faster than NO can decompose: NO
  freezes far above its (falling) equilibrium;
* CO, whose oxidation is fast while hot, tracks its (partial) equilibrium
  with the radicals and the NO present, lagging by exactly its relaxation
  time: ``x_CO / x_CO,e - 1 = -tau d ln(x_CO,e)/dt`` to first order, with
  ``1 / tau`` the linearized rate; as the gas cools ``tau`` grows from
  microseconds to milliseconds and CO freezes far above its equilibrium.
"""

import casadi as ca
import numpy as np

from benchtwin import Component, build as compile_system, connect, simulate
from benchtwin.library.engine import ExhaustKinetics, equilibrium_fractions
from benchtwin.library.engine.coupling import burned_gas_temperature
from benchtwin.library.engine.exhaust import co_rate
from benchtwin.library.engine.gas import R_UNIVERSAL

try:  # the bench of the engine-cycle example: as a package module, or from a script
    from .engine_cycle import CYCLE_S, THROTTLE
    from .engine_cycle import build as build_engine
except ImportError:
    from benchtwin.examples.engine_cycle import CYCLE_S, THROTTLE
    from benchtwin.examples.engine_cycle import build as build_engine

LAMBDA = 1.1                   # air excess ratio (phi = 1 / lambda)
CYCLES = 3                     # the last one is evaluated (residual gas has settled)
POINTS_PER_CYCLE = 2880        # output every 0.25 deg
RTOL, ATOL = 1e-8, 1e-12       # atol well below the mole fractions (1e-5 .. 1e-2)
T_HOT = 2200.0                 # K: the hot phase, where CO is fast


class ExhaustBench(Component):
    """The engine-cycle bench plus exhaust kinetics fed by its burned-gas state.

    Outputs ``T_burned`` (K) and ``p_burned`` (Pa) drive the kinetics.
    """

    def __init__(self, name, lambda_=LAMBDA):
        super().__init__(name)
        self.lambda_ = lambda_
        self.engine = build_engine()
        self.kinetics = ExhaustKinetics("kinetics", phi=1.0 / lambda_)
        self.T_burned = self.output("T_burned", unit="K", start=900.0, nominal=1000.0,
                                    description="burned-zone temperature")
        self.p_burned = self.output("p_burned", unit="Pa", start=1e5, nominal=1e6,
                                    description="cylinder pressure")
        connect(self.T_burned, self.kinetics.T)
        connect(self.p_burned, self.kinetics.p)
        cyl, kin = self.engine.cyl, self.kinetics
        # a new parcel of burned gas at every spark: the fresh charge has no NO, no CO
        self.event(cyl.phi - cyl.spark, direction=+1,
                   reinit={kin.x_NO: 0.0, kin.x_CO: 0.0}, label="spark: new burned gas")

    def equations(self):
        cyl = self.engine.cyl
        # the unburned charge: the fuel not yet burned with its air (lambda AFR_st per kg)
        y_u = cyl.m_fuel * (1.0 + self.lambda_ * cyl.AFR_st) / cyl.m
        return [
            self.T_burned == burned_gas_temperature(cyl.gas, cyl.T, cyl.xb, cyl.T_unburned,
                                                    y_u),
            self.p_burned == cyl.p,
        ]


def build(lambda_=LAMBDA):
    """The bench with exhaust kinetics at air excess ratio ``lambda_``."""
    return ExhaustBench("engine_exhaust", lambda_)


_compiled = {}


def run(cycles=CYCLES, lambda_=LAMBDA, rtol=RTOL, atol=ATOL, **kw):
    """``cycles`` engine cycles, output every 0.25 deg."""
    if lambda_ not in _compiled:
        _compiled[lambda_] = compile_system(build(lambda_))
    return simulate(_compiled[lambda_], cycles * CYCLE_S, dt=CYCLE_S / POINTS_PER_CYCLE,
                    rtol=rtol, atol=atol,
                    inputs={"engine.throttle.position": THROTTLE,
                            "engine.injector.lambda_target": lambda_}, **kw)


def last_cycle(res):
    """Index slice of the last whole cycle (the grid holds whole cycles from 0 deg)."""
    return slice(len(res.t) - 1 - POINTS_PER_CYCLE, len(res.t))


def combustion(res):
    """Index slice of the last cycle from the spark to exhaust valve opening."""
    sl = last_cycle(res)
    phi = np.linspace(0.0, 720.0, sl.stop - sl.start)
    P = res.parameters
    a, b = np.searchsorted(phi, [P["engine.cyl.spark"], P["engine.cyl.evo"]])
    return slice(sl.start + a + 1, sl.start + b)


def no_maximum(res):
    """Time (s), NO and equilibrium NO where the NO rate crosses zero from above (its maximum).

    The crossing of the rate (an output) is interpolated linearly between samples,
    and so are the fractions there.
    """
    sl = combustion(res)
    t, r = res.t[sl], res["der(kinetics.x_NO)"][sl]
    k = int(np.argmax(res["kinetics.x_NO"][sl]))
    i = k - 1 if r[k] < 0 else k  # the sign change of the rate next to the sampled maximum
    tc = t[i] - r[i] * (t[i + 1] - t[i]) / (r[i + 1] - r[i])
    at = lambda path: float(np.interp(tc, t, res[path][sl]))  # noqa: E731
    return tc, at("kinetics.x_NO"), at("kinetics.x_NO_eq")


_co_functions = {}


def co_relaxation(res, lambda_=LAMBDA):
    """Partial-equilibrium CO and its relaxation rate ``1 / tau`` (1/s) at every sample.

    The CO the kinetics relax to is the equilibrium with the radicals and
    the NO present (:func:`equilibrium_fractions` with ``x_NO``); ``1/tau``
    is minus the derivative of the CO rate (:func:`.exhaust.co_rate`, in
    mole fraction per second) with respect to the CO fraction.
    """
    if lambda_ not in _co_functions:
        T, p, x_no, x_co = (ca.SX.sym(n) for n in ("T", "p", "x_no", "x_co"))
        x = equilibrium_fractions(T, p, 1.0 / lambda_, x_NO=x_no)
        c_tot = p / (R_UNIVERSAL * T)
        rate = co_rate(x_co * c_tot, T, {k: v * c_tot for k, v in x.items()}) / c_tot
        _co_functions[lambda_] = ca.Function("co", [T, p, x_no, x_co],
                                             [x["CO"], -ca.jacobian(rate, x_co)])
    f = _co_functions[lambda_].map(len(res.t))
    x_pe, inv_tau = f(res["T_burned"], res["p_burned"], res["kinetics.x_NO"],
                      res["kinetics.x_CO"])
    return np.asarray(x_pe).ravel(), np.asarray(inv_tau).ravel()


def co_lag(res, lambda_=LAMBDA):
    """``(x_CO / x_CO,e - 1, -tau d ln(x_CO,e)/dt)`` at every sample: deviation and its
    first-order prediction for a linear relaxation towards a moving equilibrium."""
    x_pe, inv_tau = co_relaxation(res, lambda_)
    dev = res["kinetics.x_CO"] / x_pe - 1.0
    return dev, -np.gradient(np.log(x_pe), res.t) / inv_tau


def summary(res):
    """What the last cycle shows: NO at its maximum against equilibrium, frozen values."""
    sl = combustion(res)
    T = res["T_burned"][sl]
    x_no, x_no_eq = res["kinetics.x_NO"][sl], res["kinetics.x_NO_eq"][sl]
    x_co, x_co_eq = res["kinetics.x_CO"][sl], res["kinetics.x_CO_eq"][sl]
    tc, no_max, no_eq_at_max = no_maximum(res)
    rising = res.t[sl] < tc
    dev, lag = (v[sl] for v in co_lag(res))
    # the hot phase: hot gas, CO caught up with its moving equilibrium (lag below 10 %)
    hot = (T > T_HOT) & (np.abs(lag) < 0.1)
    phi_of = lambda t: float(np.interp(t, res.t, res["engine.cyl.phi"]))  # noqa: E731
    return {
        "T_burned_max_K": float(T.max()), "p_max_bar": float(res["p_burned"][sl].max() / 1e5),
        "NO_max": no_max, "NO_eq_at_max": no_eq_at_max, "NO_eq_peak": float(x_no_eq.max()),
        "phi_NO_max_deg": phi_of(tc),
        "NO_below_eq_while_rising": bool(np.all(x_no[rising] <= x_no_eq[rising])),
        "NO_evo": float(x_no[-1]), "NO_eq_evo": float(x_no_eq[-1]),
        "CO_evo": float(x_co[-1]), "CO_eq_evo": float(x_co_eq[-1]),
        "hot_deg": float(np.ptp(res["engine.cyl.phi"][sl][hot])),
        "CO_dev_max": float(np.max(np.abs(dev[hot]))),
        "CO_lag_residual": float(np.max(np.abs(dev[hot] - lag[hot]))),
        "CO_lag_bound": float(np.max(lag[hot] ** 2)),
    }


def table(res):
    import pandas as pd
    return pd.DataFrame({"time_s": res.t, "phi_deg": res["engine.cyl.phi"],
                         "T_burned_K": res["T_burned"], "T_cyl_K": res["engine.cyl.T"],
                         "p_cyl_Pa": res["p_burned"], "x_NO": res["kinetics.x_NO"],
                         "x_NO_eq": res["kinetics.x_NO_eq"], "x_CO": res["kinetics.x_CO"],
                         "x_CO_eq": res["kinetics.x_CO_eq"]})


def plot(res, path):
    """Temperatures, NO and CO (kinetic and equilibrium) over the last cycle."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    sl = last_cycle(res)
    phi = np.linspace(0.0, 720.0, sl.stop - sl.start)
    win = (phi > 330) & (phi < 560)
    fig, ax = plt.subplots(3, 1, figsize=(7.5, 8), sharex=True)
    ax[0].plot(phi[win], res["T_burned"][sl][win], label="burned zone")
    ax[0].plot(phi[win], res["engine.cyl.T"][sl][win], label="single zone (mean)")
    ax[0].plot(phi[win], res["engine.cyl.T_unburned"][sl][win], label="end gas")
    ax[0].set_ylabel("temperature [K]")
    ax[0].legend(fontsize=8)
    for a, sp, label in ((ax[1], "NO", "NO"), (ax[2], "CO", "CO")):
        a.semilogy(phi[win], res[f"kinetics.x_{sp}"][sl][win] * 1e6, label=f"{label}, kinetics")
        a.semilogy(phi[win], res[f"kinetics.x_{sp}_eq"][sl][win] * 1e6, "--",
                   label=f"{label}, equilibrium")
        a.set_ylabel(f"{label} [ppm]")
        a.legend(fontsize=8)
    lo = max(1.0, 1e6 * res["kinetics.x_NO"][sl][win].max() * 1e-3)
    ax[1].set_ylim(lo, None)
    ax[2].set_ylim(1e6 * res["kinetics.x_CO_eq"][sl][win].max() * 1e-4, None)
    ax[2].set_xlabel("crank angle [deg] (firing TDC at 360, exhaust valve opens at "
                     f"{res.parameters['engine.cyl.evo']:.0f})")
    for a in ax:
        a.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def check(res):
    """Assert what the cycle shows; return the summary."""
    s = summary(res)
    # NO maximum on the equilibrium curve: the rate is zero exactly at equilibrium; the
    # linear interpolation of the crossing over one output step bounds the difference
    step = CYCLE_S / POINTS_PER_CYCLE
    slope = np.max(np.abs(np.gradient(res["kinetics.x_NO_eq"][combustion(res)], step)))
    assert abs(s["NO_max"] - s["NO_eq_at_max"]) < slope * step, s
    # NO forms in the hot gas from below its equilibrium and then freezes: at exhaust
    # valve opening it is far above its equilibrium, hardly below its maximum
    assert s["NO_below_eq_while_rising"] and 1e-4 < s["NO_max"] < s["NO_eq_peak"], s
    assert s["NO_evo"] > 10 * s["NO_eq_evo"] and s["NO_evo"] > 0.9 * s["NO_max"], s
    # CO in the hot phase: its equilibrium less the first-order lag; what is left is of
    # second order in tau d/dt (plus the derivative's finite difference over 0.25 deg)
    assert s["hot_deg"] > 20.0, s
    assert s["CO_lag_residual"] < s["CO_lag_bound"] + 1e-4, s
    # ... and frozen above equilibrium once cool
    assert s["CO_evo"] > 2 * s["CO_eq_evo"], s
    return s


def main():
    res = run()
    s = check(res)
    plot(res, "engine_exhaust.png")
    print(f"burned gas peaks at {s['T_burned_max_K']:.0f} K, {s['p_max_bar']:.1f} bar")
    print(f"NO: maximum {1e6 * s['NO_max']:.0f} ppm at {s['phi_NO_max_deg']:.1f} deg, "
          f"equilibrium there {1e6 * s['NO_eq_at_max']:.0f} ppm (peak equilibrium "
          f"{1e6 * s['NO_eq_peak']:.0f} ppm); frozen at {1e6 * s['NO_evo']:.0f} ppm at EVO "
          f"(equilibrium {1e6 * s['NO_eq_evo']:.2g} ppm)")
    print(f"CO: over {s['hot_deg']:.0f} deg of the hot phase within {100 * s['CO_dev_max']:.1f} % "
          f"of its partial equilibrium, which is its relaxation lag to "
          f"{s['CO_lag_residual']:.1e}; "
          f"{1e6 * s['CO_evo']:.0f} ppm at EVO (equilibrium {1e6 * s['CO_eq_evo']:.2g} ppm)")
    print(f"{res.stats['wall_s'] / CYCLES * 1e3:.0f} ms wall per cycle; plot in engine_exhaust.png")
    return s


if __name__ == "__main__":
    main()
