"""Crankshaft run-down on the test bench (shared/benchmarks/README.md, section 2).

At t = 0 the engine turns at 3000 rpm; the feed is cut (throttle ``g = 0``)
and the brake is disconnected, so friction alone slows crankshaft and
flywheel: ``J dw/dt = -tau_friction``, with J = 0.25 kg m2 and the nominal
viscous friction ``tau = b w``, b = 0.02 N m s/rad, so that
``w = w0 exp(-b t / J)``.

What to look at: ``main()`` checks the run against
``engine_coastdown_nominal.csv`` (1e-4 relative at every row) and against
the closed form, and plots it beside the Coulomb and Stribeck variants,
which bring the crankshaft to rest in finite time.

``build(friction=..., **overrides)`` picks the friction law
(``"viscous"``, ``"coulomb"``, ``"stribeck"``) and sets parameters by path
(``build(**{"friction.b": 0.03})`` or ``build(crankshaft__J=0.3)``);
parameter paths: ``crankshaft.J``, ``friction.b``, ``friction.tau_c``,
``friction.wear`` ... ``throttle.k`` is the feed factor (0 here).
"""

import math

import numpy as np

from benchtwin import Component, connect, simulate
from benchtwin.components import set_parameters
from benchtwin.errors import DataFileError, InputError
from benchtwin.io.reference import read_reference, shared_dir
from benchtwin.library.control import Constant
from benchtwin.library.engine import (CoulombFriction, Crankshaft, SimplifiedEngine,
                                      StribeckFriction, ViscousFriction, andrade_viscosity)

J, B, OMEGA0 = 0.25, 0.02, 100 * math.pi  # kg m2, N m s/rad, rad/s (3000 rpm)
T_END, DT = 60.0, 0.05
COLUMNS = ["time_s", "omega_rad_s"]
# a 2-litre four-cylinder four-stroke (bore 86 mm, stroke 86 mm)
N_CYL, STROKE, V_D = 4, 0.086, 2.0e-3
P_ME = 1.0e6  # Pa, indicated mean effective pressure at full feed
TAU_C = 5.0   # N m, Coulomb torque of the "coulomb" variant
# Stribeck variant: contact pressure and clearance; the contact area is chosen so that
# the hydrodynamic limit equals the nominal viscous b
P_CONTACT, H0, T_OIL = 5e5, 5e-6, 363.15


def stribeck_area(b=B, T_oil=T_OIL, h0=H0):
    """Contact area per cylinder (m2) whose hydrodynamic friction is viscous ``b``."""
    mu = andrade_viscosity(T_oil)
    return b * math.pi ** 2 * h0 / (N_CYL * mu * STROKE ** 2)


def build(friction="viscous", omega0=OMEGA0, **overrides):
    """The run-down: crankshaft, engine at zero feed, friction; no brake.

    Parameters
    ----------
    friction : 'viscous' (the benchmark), 'coulomb' (``tau_c sign(w) + b w``, sticks
        at rest) or 'stribeck' (Hersey-Stribeck piston-cylinder friction whose
        hydrodynamic limit is ``b``).
    omega0 : rad/s, initial speed
    **overrides : parameter values by path (``"friction.b"`` or ``friction__b``)
    """
    s = Component("engine_coastdown")
    s.crankshaft = Crankshaft("crankshaft", J=J, w_start=omega0)
    s.engine = SimplifiedEngine("engine", V_d=V_D, p_me=P_ME)
    s.throttle = Constant("throttle", k=0.0)  # fuel cut: g = 0
    if friction == "viscous":
        s.friction = ViscousFriction("friction", b=B)
    elif friction == "coulomb":
        s.friction = CoulombFriction("friction", tau_c=TAU_C, b=B)
    elif friction == "stribeck":
        s.friction = StribeckFriction("friction", n_cylinders=N_CYL, stroke=STROKE,
                                      area=stribeck_area(), p_contact=P_CONTACT, h0=H0,
                                      T_oil=T_OIL)
    else:
        raise InputError(f"engine_coastdown.build(): unknown friction {friction!r}",
                         hint="use 'viscous', 'coulomb' or 'stribeck'")
    connect(s.engine.flange, s.crankshaft.flange_a)
    connect(s.friction.flange, s.crankshaft.flange_b)
    connect(s.throttle.y, s.engine.g)
    apply_overrides(s, overrides)
    return s


def apply_overrides(system, overrides):
    """Set parameter values by path (``"a.b"`` or ``a__b``), range-checked."""
    set_parameters(system, overrides, where="engine_coastdown.build()")


def reference(path=None):
    """The reference (or a measured) run-down as a DataFrame with :data:`COLUMNS`."""
    return read_reference(path if path is not None else shared_dir() / "engine_coastdown_nominal.csv", COLUMNS)


def run(data=None, system=None, rtol=1e-10, atol=1e-8, **kw):
    """Simulate over the time points of ``data`` (DataFrame or CSV path), or 0..60 s
    every 0.05 s; a measured run-down that ends early is simulated only as far."""
    import pandas as pd
    system = system if system is not None else build()
    if data is None:
        return simulate(system, T_END, dt=DT, rtol=rtol, atol=atol, **kw)
    df = data if isinstance(data, pd.DataFrame) else reference(data)
    t = df["time_s"].to_numpy(dtype=float)
    return simulate(system, t[-1], t0=t[0], t=t, rtol=rtol, atol=atol, **kw)


def table(res):
    """The benchmark's CSV columns from a result."""
    import pandas as pd
    return pd.DataFrame({"time_s": res.t, "omega_rad_s": res["crankshaft.w"]})


def analytic(t, omega0=OMEGA0, b=B, J_=J):
    """Viscous run-down ``w0 exp(-b t / J)``."""
    return omega0 * np.exp(-b * np.asarray(t) / J_)


def coulomb_stop_time(omega0=OMEGA0, b=B, tau_c=TAU_C, J_=J):
    """Stop time of ``J dw/dt = -tau_c - b w``: ``(J / b) ln(1 + b w0 / tau_c)``."""
    return J_ / b * math.log(1 + b * omega0 / tau_c)


def plot(res, path, variants=None):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(res.t, res["crankshaft.w"], label="viscous (benchmark)")
    try:
        ref = reference()
        ax.plot(ref.time_s, ref.omega_rad_s, "k:", lw=1, label="reference CSV")
    except DataFileError:
        pass
    for name, r in (variants or {}).items():
        ax.plot(r.t, r["crankshaft.w"], "--", label=name)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("crankshaft speed [rad/s]")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    ref = reference()
    res = run(ref)
    out = table(res)
    rel = np.max(np.abs(out.omega_rad_s / ref.omega_rad_s - 1.0))
    assert rel < 1e-4, rel
    exact = np.max(np.abs(res["crankshaft.w"] / analytic(res.t) - 1.0))
    assert exact < 1e-7, exact
    coulomb = run(system=build(friction="coulomb"))
    stop = [te for te, _, label in coulomb.events if label.startswith("stop")]
    assert len(stop) == 1 and abs(stop[0] - coulomb_stop_time()) < 1e-4, stop
    assert np.all(coulomb["crankshaft.w"][coulomb.t > stop[0]] == 0.0)
    stribeck = run(system=build(friction="stribeck"))
    plot(res, "engine_coastdown.png", {"Coulomb + viscous": coulomb,
                                        "Hersey-Stribeck": stribeck})
    print(f"max deviation from the reference {rel:.2e} (relative), from w0 exp(-bt/J) "
          f"{exact:.2e}; Coulomb stop at {stop[0]:.4f} s (closed form "
          f"{coulomb_stop_time():.4f} s); plot in engine_coastdown.png")


if __name__ == "__main__":
    main()
