"""Synthetic bench data: a richer model simulated on given inputs, plus sensor noise.

Used by the tests, the example and the benchmark to hide an effect in data
whose truth is known: ``cooling_data(thermostat=True)`` is the reference
cooling run with the library's thermostat in the loop, measured by sensors
with 0.15 K (temperatures), 0.5 % of reading (flow) and 0.2 rad/s (speed)
standard deviation, seeded.
"""

import numpy as np

#: sensor noise: absolute standard deviation by column suffix, or relative ('rel', value)
SENSOR_NOISE = {"_K": 0.15, "_m3_s": ("rel", 0.005), "_rad_s": 0.2}


def add_noise(frame, columns, seed=0, noise=None):
    """Add seeded Gaussian sensor noise to ``columns`` of a DataFrame (returns a copy)."""
    noise = noise or SENSOR_NOISE
    rng = np.random.default_rng(seed)
    out = frame.copy()
    for c in columns:
        for suffix, level in noise.items():
            if c.endswith(suffix):
                v = out[c].to_numpy(dtype=float)
                if isinstance(level, tuple):
                    sd = level[1] * np.abs(v)
                else:
                    sd = level
                out[c] = v + sd * rng.standard_normal(len(v))
                break
    return out


def cooling_data(seed=0, t_end=1800.0, step=1.0, noise=True, **build_kwargs):
    """The cooling benchmark's inputs through ``cooling_loop.build(**build_kwargs)``, measured.

    Parameters
    ----------
    seed : int
    t_end, step : float, s
        Record length and sample interval (the benchmark: 1800 s at 1 s). A
        shorter record keeps the benchmark's three load steps, at a third and
        two thirds of ``t_end``.
    noise : bool
    **build_kwargs : options and parameter overrides of the richer model
        (``thermostat=True``, ``hose_heat_loss=True, UA_hose=30.0``,
        ``**{"radiator.UA": 1200.0}``...).

    Returns
    -------
    pandas.DataFrame with the benchmark's columns
    """
    from ..examples import cooling_loop as cl
    frame = _benchmark_inputs(t_end, step, ("heat_W", "pump_speed_rpm", "air_mass_flow_kg_s"))
    res = cl.run(frame, system=cl.build(**build_kwargs), rtol=1e-8, atol=1e-8)
    table = cl.table(res)
    for col in cl.COLUMNS[4:]:
        frame[col] = np.asarray(table[col], dtype=float)
    if noise:
        frame = add_noise(frame, cl.COLUMNS[4:], seed)
    return frame


def _benchmark_inputs(t_end, step, columns):
    """The reference benchmark's input columns, its load steps at a third and two thirds of
    ``t_end``, sampled every ``step`` s (a DataFrame with ``time_s``)."""
    import pandas as pd
    from ..examples import cooling_loop as cl
    ref = cl.reference()
    t = np.arange(0.0, t_end + 0.5 * step, step)
    frame = pd.DataFrame({"time_s": t})
    stretch = float(ref.time_s.iloc[-1]) / t_end
    k = np.clip(np.searchsorted(ref.time_s.to_numpy(), t * stretch + 1e-9, side="right") - 1,
                0, len(ref) - 1)
    for col in columns:
        frame[col] = ref[col].to_numpy()[k]
    return frame


#: the measured columns of :func:`electric_pump_data`
ELECTRIC_PUMP_COLUMNS = ["T_engine_out_K", "T_radiator_out_K", "flow_m3_s", "current_A"]


def electric_pump_data(seed=0, t_end=1800.0, step=1.0, noise=True, current_resolution=0.1,
                       T_set=363.0, **build_kwargs):
    """The electric-pump loop (``electric_pump.build(**build_kwargs)``) on the benchmark's
    heat and air-flow steps, measured.

    Temperatures and flow carry the sensor noise of :data:`SENSOR_NOISE`; the motor
    current is logged as a driver reports it, without noise and rounded to
    ``current_resolution`` A (0 keeps every digit). The setpoint is a column too
    (``T_set_K``), as the regulator's input.

    Returns
    -------
    pandas.DataFrame: ``time_s, heat_W, air_mass_flow_kg_s, T_set_K`` and
    :data:`ELECTRIC_PUMP_COLUMNS`
    """
    from .. import Table, simulate
    from ..examples import electric_pump as ep
    frame = _benchmark_inputs(t_end, step, ("heat_W", "air_mass_flow_kg_s"))
    t = frame.time_s.to_numpy()
    frame["T_set_K"] = float(T_set)
    inputs = {"heat": Table(t, frame.heat_W.to_numpy(), "zoh"),
              "air_mass_flow": Table(t, frame.air_mass_flow_kg_s.to_numpy(), "zoh"),
              "T_set": float(T_set)}
    res = simulate(ep.build(T_set=T_set, **build_kwargs), t[-1], t=t, inputs=inputs,
                   rtol=1e-8, atol=1e-8)
    table = ep.table(res)
    for col in ELECTRIC_PUMP_COLUMNS:
        frame[col] = np.asarray(table[col], dtype=float)
    if current_resolution:
        frame["current_A"] = np.round(frame.current_A / current_resolution) * current_resolution
    if noise:
        frame = add_noise(frame, ELECTRIC_PUMP_COLUMNS[:3], seed)
    return frame


def fan_cooling_data(seed=0, t_end=400.0, noise=True, **build_kwargs):
    """The thermo-switched fan loop (``fan_cooling.build(**build_kwargs)``) on its own
    schedule, sampled every second: a model with events (each fan switch). Engine-out
    and radiator-out temperatures carry :data:`SENSOR_NOISE`.

    Returns
    -------
    pandas.DataFrame: ``time_s, ram_air_kg_s, heat_W, pump_speed_rpm, T_engine_out_K,
    T_radiator_out_K``
    """
    import pandas as pd
    from ..examples import fan_cooling as fc
    res = fc.run(system=fc.build(**build_kwargs), t_end=t_end, rtol=1e-9, atol=1e-9)
    frame = pd.DataFrame({"time_s": res.t, "ram_air_kg_s": res["ram_air"],
                          "heat_W": res["heat"], "pump_speed_rpm": res["pump_speed"],
                          "T_engine_out_K": res["engine_out.T"],
                          "T_radiator_out_K": res["radiator.T"]})
    if noise:
        frame = add_noise(frame, ["T_engine_out_K", "T_radiator_out_K"], seed)
    return frame


def coastdown_data(seed=0, t_end=60.0, step=0.05, noise=True, **build_kwargs):
    """The run-down through ``engine_coastdown.build(**build_kwargs)``, measured.

    The record ends where the crankshaft has stopped (the last sample with
    speed above a few noise levels), as a bench log does.
    """
    import pandas as pd
    from .. import simulate
    from ..examples import engine_coastdown as ec
    system = ec.build(**build_kwargs)
    t = np.arange(0.0, t_end + 0.5 * step, step)
    res = simulate(system, t[-1], t=t, rtol=1e-9, atol=1e-9)
    table = ec.table(res)
    frame = pd.DataFrame({"time_s": np.asarray(table["time_s"], float),
                          "omega_rad_s": np.asarray(table["omega_rad_s"], float)})
    moving = np.nonzero(frame.omega_rad_s.to_numpy() > 1.0)[0]
    if len(moving) < len(frame):
        frame = frame.iloc[:moving[-1] + 1].reset_index(drop=True)
    if noise:
        frame = add_noise(frame, ["omega_rad_s"], seed)
    return frame
