"""Discovery profiles of the bundled reference systems.

A profile says which parameters are uncertain in the nominal model (and are
calibrated in every candidate), and which catalogue effects are worth
trying. The uncertain parameters are the ones a bench engineer does not know
well but that do not stand in for a catalogue effect: the engine block's
heat capacity and its conductance to the coolant change transients only,
not where the loop settles, so fouling, wear or heat loss cannot hide in
them; the crankshaft's viscous coefficient changes the decay rate, not the
shape of the run-down, so dry or mixed friction cannot hide in it.
"""

from .model import Free


def cooling_loop_profile(module):
    return {
        "uncertain": [
            Free("jacket.UA", scale=1500.0, lower=100.0, upper=2e4, unit="W/K",
                 description="block-to-coolant conductance"),
            Free("jacket.C_block", scale=18400.0, lower=1e3, upper=2e5, unit="J/K",
                 description="engine block heat capacity"),
        ],
        "effects": ["thermostat", "radiator_fouling", "pump_wear", "pipe_heat_loss",
                    "air_recirculation", "sensor_offset"],
    }


def engine_coastdown_profile(module):
    from .. import build
    info = build(module.build()).info
    uncertain = [Free(p, lower=0.0, upper=10.0, unit="N.m.s/rad",
                      description="viscous friction coefficient")
                 for p in info.p_paths if p.endswith(".b")][:1]
    speed = [p for p in info.x_paths if p.endswith(".w")][:1]
    uncertain += [Free(p, kind="initial", unit="rad/s", description="speed at the first sample")
                  for p in speed]
    return {"uncertain": uncertain,
            "effects": ["coulomb_friction", "stribeck_friction", "windage"]}


#: the electric-pump loop is the benchmark's circuit around another pump: the same
#: uncertain block and the same cooling effects (pump wear attaches to its ShaftPump)
PROFILES = {"cooling_loop": cooling_loop_profile, "electric_pump": cooling_loop_profile,
            "engine_coastdown": engine_coastdown_profile}


def profile_for(name, module):
    """The profile of a bundled example, or the module's own ``DISCOVERY`` dict, or {}."""
    own = getattr(module, "DISCOVERY", None)
    if own:
        return dict(own)
    maker = PROFILES.get(name)
    return maker(module) if maker else {}
