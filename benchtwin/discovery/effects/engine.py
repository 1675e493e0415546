"""Effects engine engineers meet in a run-down: dry friction, Stribeck, windage.

They attach to the flange where the model's friction acts (the flange a
:class:`ViscousFriction`-like part is joined to, or the crankshaft
inertia's): extra friction elements are grafted in parallel there, or the
example's own ``friction=`` option swaps the friction law.
"""

from ...components import ROTATIONAL, Component
from ..model import Free
from .base import Attachment, Effect, accepts_option, connected_to, find_components

FRICTION_CLASSES = ("ViscousFriction", "CoulombFriction", "StribeckFriction", "Damper")
INERTIA_CLASSES = ("Inertia", "Crankshaft")


def friction_flange(system):
    """``(port, description)`` of the flange friction acts on, or ``(None, None)``."""
    for path, comp in find_components(system, FRICTION_CLASSES):
        port = comp.ports.get("flange") or comp.ports.get("flange_a")
        if port is not None:
            return port, f"{port.path} (with {path})"
    for _path, comp in find_components(system, INERTIA_CLASSES):
        port = comp.ports.get("flange_a") or comp.ports.get("flange")
        if port is not None:
            return port, f"{port.path}"
    return None, None


class QuadraticDrag(Component):
    """Windage and oil churning: ``tau = c w |w|`` resisting rotation; c in N.m.s2/rad2 (>= 0)."""

    def __init__(self, name, *, c):
        super().__init__(name)
        self.flange = self.port("flange", ROTATIONAL, description="shaft side")
        self.c = self.parameter("c", c, unit="N.m.s2/rad2", min=0.0,
                                description="quadratic drag coefficient")

    def equations(self):
        w = self.flange.w
        return [self.flange.tau == self.c * w * abs(w)]


class _Grafted(Effect):
    """An element joined in parallel at the friction flange."""

    part = ""

    def attach(self, subject):
        port, text = friction_flange(subject.nominal)
        if port is None:
            return None
        return Attachment(f"{self.part} in parallel at {text}", [self.part], [port.path])

    def graft(self, system, subject):
        port, _ = friction_flange(system)
        root = system
        root.add(self.element())
        from ...components import connect
        connect(getattr(root, self.part).flange, port)


class CoulombFrictionEffect(_Grafted):
    id = "coulomb_friction"
    title = "dry (Coulomb) friction"
    physics = ("boundary lubrication at rings, cam followers and seals adds a torque tau_c "
               "that does not fall with speed: tau = tau_c sign(w); a run-down then ends in "
               "finite time, decelerating nearly linearly at low speed")
    signals = ("speed",)
    part = "dry_friction"

    def element(self):
        from ...library.engine.friction import CoulombFriction
        return CoulombFriction(self.part, tau_c=0.5, b=0.0)

    def free(self, subject, info):
        return [Free(f"{self.part}.tau_c", value=0.5, scale=1.0, lower=0.0, upper=200.0,
                     owner=self.id, unit="N.m", description="Coulomb friction torque")]


class WindageEffect(_Grafted):
    id = "windage"
    title = "windage and oil churning"
    physics = ("air and oil mist dragged by crankshaft and flywheel give a torque "
               "tau = c w |w| that grows with the square of speed and matters only fast")
    signals = ("speed",)
    part = "windage"

    def element(self):
        return QuadraticDrag(self.part, c=1e-5)

    def free(self, subject, info):
        return [Free(f"{self.part}.c", value=1e-5, scale=1e-4, lower=0.0, upper=1.0,
                     owner=self.id, unit="N.m.s2/rad2", description="quadratic drag coefficient")]


class StribeckFrictionEffect(Effect):
    id = "stribeck_friction"
    title = "mixed (Stribeck) friction"
    physics = ("as speed falls the oil film thins (Hersey number H = mu U / (p h) drops) and "
               "the friction coefficient rises from the hydrodynamic k_h H towards the "
               "boundary value f_b: f = f_b exp(-(H/H_t)^n) + k_h H; the run-down "
               "decelerates harder at low speed than viscous friction predicts")
    signals = ("speed",)

    def attach(self, subject):
        if not accepts_option(subject.module, "friction"):
            return None
        try:
            system = subject.build({"friction": "stribeck"})
        except Exception:  # noqa: BLE001 -- the option exists but not this value
            return None
        found = find_components(system, ["StribeckFriction"])
        if not found:
            return None
        path, comp = found[0]
        to = connected_to(system, comp.ports["flange"])
        return Attachment(f"{path} (Hersey-Stribeck law) on {', '.join(to) or '?'}, replacing "
                          "the viscous law", [path], [f"{path}.flange"])

    def options(self, subject):
        return {"friction": "stribeck"}

    def free(self, subject, info):
        out = []
        for name, lo, hi in (("f_b", 0.0, 1.0), ("H_t", 1e-8, 1.0)):
            paths = [p for p in info.p_paths if p.endswith(f".{name}")
                     and "stribeck" in p.lower() or p.endswith(f"friction.{name}")]
            for p in paths[:1]:
                v = float(info.p_values[info.p_paths.index(p)])
                out.append(Free(p, value=v, scale=abs(v) or 1.0, lower=lo, upper=hi,
                                owner=self.id, unit="1"))
        return out


EFFECTS = [CoulombFrictionEffect(), StribeckFrictionEffect(), WindageEffect()]
