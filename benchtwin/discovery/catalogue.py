"""The effect catalogue: named physical hypotheses the workflow can add.

``catalogue(subject)`` lists every effect that attaches to the subject (the
subject's profile may restrict the list). Each entry is an
:class:`~.effects.base.Effect`: an id, the physics it states, where it
attaches in the component graph and the few parameters it brings.

Cooling: ``thermostat``, ``radiator_fouling``, ``pump_wear``,
``pipe_heat_loss``, ``air_recirculation``. Engine: ``coulomb_friction``,
``stribeck_friction``, ``windage``. Sensors: ``sensor_offset:COLUMN``.
"""

from .effects import COOLING, ENGINE, sensor_effects


def all_effects(subject=None):
    """Every catalogue effect (sensor offsets need a subject for their columns)."""
    out = list(COOLING) + list(ENGINE)
    if subject is not None:
        out += sensor_effects(subject)
    return out


def by_id(effect_id, subject=None):
    for e in all_effects(subject):
        if e.id == effect_id:
            return e
    raise KeyError(f"no effect {effect_id!r} in the catalogue; it holds "
                   f"{', '.join(e.id for e in all_effects(subject))}")


def catalogue(subject):
    """``[(effect, attachment)]`` of the effects that apply to ``subject``."""
    allowed = subject.effects
    out = []
    for e in all_effects(subject):
        if allowed is not None and not any(e.id == a or e.id.startswith(a + ":") for a in allowed):
            continue
        where = e.attach(subject)
        if where is not None:
            out.append((e, where))
    return out
