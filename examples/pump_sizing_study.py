"""Is the electric water pump big enough? Its loop over the service envelope, as a study.

The model of ``electric_pump.py`` (the reference cooling loop, its pump on a
24 V DC motor, a PI holding engine-out 363 K through the voltage), run at
steady service conditions drawn by a Latin hypercube: engine heat to the
coolant 20-60 kW, air through the radiator 0.8-1.6 kg/s, ambient air
288-313 K, and the radiator anywhere from new (UA 1800 W/K) to fouled by a
third (1200 W/K). Each case starts cold and runs 1800 s, long enough to
settle; the metrics are taken at its end.

This is the virtual-qualification question asked of a bench run before it is
made: where in service does the drive run out of voltage, and how hot does
the engine get there?

What to look at (``pump_sizing_study.png``): inside the envelope where 24 V
suffice, the regulator holds 363 K exactly and the motor draws more power
the hotter the conditions; past the boundary (much heat, little air, hot
ambient, a fouled radiator) the driver sits at 24 V and the engine runs
above the setpoint, in the worst corner past the 383 K limit. At 24 V the
pump turns at one speed whatever the temperatures (constant coolant
properties), so every saturated case draws the same power.

The coolant carries 50/50 water-glycol's boiling line, so each case also
reports its least boiling margin (``boiling_margin_K``: the boiling
temperature at a volume's lower port pressure minus its temperature, over
every volume and the whole run) and the pump's least suction-head margin
(``NPSH_margin_m``, with no NPSH required given: its margin to the vapour
pressure). The pump lifts the jacket above the tank's
1.5 bar, so the coolant boils first where the pressure is lowest: in the
worst corner the return hose, not the hotter jacket, passes its boiling point,
and that case also warns (``BoundWarning``). ``main()`` prints the share of
cases the drive holds, those past the limit, those that boil and the worst
case, and asserts both sides of the boundary.
"""

import numpy as np

from benchtwin.studies import Study
from benchtwin.studies.cases import latin_hypercube

try:  # run as benchtwin.examples.pump_sizing_study or as a script beside electric_pump.py
    from . import electric_pump
except ImportError:  # pragma: no cover
    import electric_pump

T_SET, V_MAX = electric_pump.T_SET, electric_pump.V_MAX
#: the service envelope: (low, high) per case column, parameters by path, inputs by name
ENVELOPE = {"heat": (20e3, 60e3), "air_mass_flow": (0.8, 1.6),
            "ambient.T": (288.15, 313.15), "radiator.UA": (1200.0, 1800.0)}
#: K: the engine-out limit of the qualification (110 degC)
T_LIMIT = 383.15
CASES = 48
T_END = 1800.0  # s: every case settles well before
#: the driver counts as saturated within this of V_MAX (V)
SATURATED_WITHIN = 1e-3


def electric_power(res):
    """Power the driver delivers at the end of the run (W)."""
    return float(electric_pump.electric_power(res)[-1])


def pump_speed(res):
    """Pump speed at the end of the run (rpm)."""
    return float(res["motor.rotor.w"][-1] * 60.0 / (2.0 * np.pi))


def boiling_margin(res):
    """The least boiling margin over the run and every coolant volume (K): the coolant's
    boiling temperature at the volume's lower port pressure minus its temperature.
    Below 0 the coolant boils somewhere, which the liquid model does not resolve."""
    return float(min(np.min(res[p]) for p in res.paths if p.endswith(".boiling_margin")))


def npsh_margin(res):
    """The pump's least suction-head margin over the run (m): below 0 it cavitates."""
    return float(np.min(res["pump.NPSH_margin"]))


METRICS = {"T_engine_out_K": "engine_out.T", "voltage_V": "driver.v",
           "electric_power_W": electric_power, "pump_speed_rpm": pump_speed,
           "boiling_margin_K": boiling_margin, "NPSH_margin_m": npsh_margin}


def build(**overrides):
    """The electric-pump loop (see :func:`electric_pump.build`), its coolant with 50/50
    water-glycol's boiling line (``cooling_loop.BOILING_COOLANT``)."""
    return electric_pump.build(medium=electric_pump.cooling_loop.BOILING_COOLANT, **overrides)


def cases(n=CASES, seed=1):
    """``n`` Latin-hypercube cases over :data:`ENVELOPE`."""
    return latin_hypercube(n, seed, **ENVELOPE)


def run(n=CASES, seed=1, executor="inline", workers=None):
    """Run the study; returns its results table (one row per case, metrics and status).

    ``executor="process"`` spreads the cases over ``workers`` processes; the
    default runs them here, which for a few dozen short cases is quicker than
    starting a pool.
    """
    study = Study(build(), cases(n, seed), T_END, dt=10.0, inputs={"T_set": T_SET},
                  metrics=METRICS)
    results = study.run(executor=executor, workers=workers, progress=False)
    failed = results[results["status"] != "ok"]
    if len(failed):
        raise RuntimeError(f"{len(failed)} cases failed, first {failed.index[0]}: "
                           f"{failed['error'].iloc[0]}")
    return results.assign(saturated=results["voltage_V"] >= V_MAX - SATURATED_WITHIN)


def table(results):
    """The results table with the case number as a column (``benchtwin simulate``'s CSV)."""
    columns = list(ENVELOPE) + list(METRICS) + ["saturated"]
    return results[columns].reset_index()


def plot(results, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4.2))
    held = ~results["saturated"]
    # heat and ambient: the two conditions the limit depends on most
    x = results["heat"] / 1e3
    y = results["ambient.T"]
    sc = a1.scatter(x, y, c=results["T_engine_out_K"], cmap="coolwarm", s=40,
                    marker="o", edgecolors=np.where(held, "none", "k"))
    fig.colorbar(sc, ax=a1, label="engine out at the end [K]")
    a1.set_xlabel("heat to the coolant [kW]")
    a1.set_ylabel("ambient air [K]")
    a1.set_title("circled: driver at 24 V", fontsize=9)
    a2.scatter(results["electric_power_W"][held], results["pump_speed_rpm"][held],
               label="setpoint held", s=20)
    a2.scatter(results["electric_power_W"][~held], results["pump_speed_rpm"][~held],
               label="saturated at 24 V", s=20, marker="x")
    a2.set_xlabel("electric power [W]")
    a2.set_ylabel("pump speed [rpm]")
    a2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    results = run()
    plot(results, "pump_sizing_study.png")
    held = results[~results["saturated"]]
    short = results[results["saturated"]]
    assert len(held) and len(short), "the envelope should straddle the drive's limit"
    # integral action: wherever the voltage suffices, the setpoint is met
    assert np.all(np.abs(held["T_engine_out_K"] - T_SET) < 0.05), held["T_engine_out_K"]
    # past the limit the engine runs hot
    assert np.all(short["T_engine_out_K"] > T_SET), short["T_engine_out_K"]
    worst = results.loc[results["T_engine_out_K"].idxmax()]
    over = int((results["T_engine_out_K"] > T_LIMIT).sum())
    boiling = int((results["boiling_margin_K"] < 0).sum())
    cavitating = int((results["NPSH_margin_m"] < 0).sum())
    # the coolant boils only where the drive has run out of voltage
    assert not np.any(held["boiling_margin_K"] < 0), held["boiling_margin_K"]
    print(f"the drive holds {T_SET} K in {len(held)} of {len(results)} service cases, "
          f"{over} run past the {T_LIMIT} K limit, {boiling} boil somewhere "
          f"(least margin {results['boiling_margin_K'].min():.1f} K), {cavitating} "
          f"cavitate (least NPSH margin {results['NPSH_margin_m'].min():.1f} m); "
          f"worst: {worst['T_engine_out_K']:.1f} K at {worst['heat'] / 1e3:.0f} kW, "
          f"{worst['air_mass_flow']:.2f} kg/s of air at {worst['ambient.T']:.0f} K, "
          f"UA {worst['radiator.UA']:.0f} W/K; plot in pump_sizing_study.png")


if __name__ == "__main__":
    main()
