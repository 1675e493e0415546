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
    import pandas as pd
    from ..examples import cooling_loop as cl
    ref = cl.reference()
    t = np.arange(0.0, t_end + 0.5 * step, step)
    frame = pd.DataFrame({"time_s": t})
    stretch = float(ref.time_s.iloc[-1]) / t_end
    for col in ("heat_W", "pump_speed_rpm", "air_mass_flow_kg_s"):
        k = np.searchsorted(ref.time_s.to_numpy(), t * stretch + 1e-9, side="right") - 1
        frame[col] = ref[col].to_numpy()[np.clip(k, 0, len(ref) - 1)]
    res = cl.run(frame, system=cl.build(**build_kwargs), rtol=1e-8, atol=1e-8)
    table = cl.table(res)
    for col in cl.COLUMNS[4:]:
        frame[col] = np.asarray(table[col], dtype=float)
    if noise:
        frame = add_noise(frame, cl.COLUMNS[4:], seed)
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
