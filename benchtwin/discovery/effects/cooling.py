"""Effects cooling engineers meet on the bench: thermostat, fouling, wear, losses.

Each attaches where the system has the part it concerns (found by class,
not by name): a radiator for fouling and hot-air recirculation, a pump for
wear, hoses with a heat port option for heat loss, a thermostat option at
the engine outlet.
"""

from ...components.component import component_at
from ..model import Free
from .base import Attachment, Effect, accepts_option, connected_to, find_components, \
    parameter_value


class Thermostat(Effect):
    id = "thermostat"
    title = "wax thermostat at the engine outlet"
    physics = ("a wax element shuts the radiator path until the coolant reaches T_open and "
               "opens it fully at T_full; below that the flow goes through the bypass, so "
               "the engine warms up faster and the radiator outlet stays cold")
    signals = ("temperature", "flow")

    def attach(self, subject):
        if not accepts_option(subject.module, "thermostat"):
            return None
        system = subject.build({"thermostat": True})
        found = find_components(system, ["Thermostat"])
        if not found:
            return None
        path, th = found[0]
        ports = {n: connected_to(system, th.ports[n]) for n in ("port_a", "port_b", "port_c")}
        return Attachment(
            f"{path} between {', '.join(ports['port_a']) or '?'} (inlet), "
            f"{', '.join(ports['port_b']) or '?'} (radiator path) and "
            f"{', '.join(ports['port_c']) or '?'} (bypass)",
            [path], [f"{path}.{n}" for n in ports])

    def options(self, subject):
        return {"thermostat": True}

    def free(self, subject, info):
        paths = [p for p in info.p_paths if p.endswith(".T_open") or p.endswith(".T_full")]
        start = {p: float(info.p_values[info.p_paths.index(p)]) for p in paths}
        out = []
        for p in paths:
            lo, hi = (300.0, 375.0) if p.endswith("T_open") else (310.0, 395.0)
            out.append(Free(p, value=start[p], scale=start[p], lower=lo, upper=hi,
                            owner=self.id, unit="K"))
        return out


class RadiatorFouling(Effect):
    id = "radiator_fouling"
    title = "fouled radiator"
    physics = ("deposits on the fins and in the tubes add a fouling resistance, so the "
               "radiator's conductance UA falls below the clean value (never above it); "
               "heat rejection drops and the loop runs hotter at every load")
    signals = ("temperature",)

    def _radiator(self, subject):
        found = [(p, c) for p, c in find_components(subject.nominal, ["Radiator"])
                 if "UA" in c.parameters]
        return found[0] if found else (None, None)

    def attach(self, subject):
        path, _ = self._radiator(subject)
        return None if path is None else Attachment(f"{path}: conductance {path}.UA", [path])

    def free(self, subject, info):
        path, comp = self._radiator(subject)
        ua = parameter_value(comp, "UA")
        return [Free(f"{path}.UA", value=0.9 * ua, scale=ua, lower=0.05 * ua, upper=ua,
                     owner=self.id, unit="W/K", description="fouled conductance")]

    def readout(self, values, subject):
        path, comp = self._radiator(subject)
        clean = parameter_value(comp, "UA")
        ua = values.get(f"{path}.UA", clean)
        return {"fouling_fraction": 1.0 - ua / clean,
                "fouling_resistance_K_W": 1.0 / ua - 1.0 / clean}


class PumpWear(Effect):
    id = "pump_wear"
    title = "worn pump impeller"
    physics = ("impeller and wear-ring wear lower the shut-off head H0 below the new "
               "pump's; the loop flow falls at every speed and the coolant heats more "
               "across the engine")
    signals = ("flow", "temperature")

    def _pump(self, subject):
        found = [(p, c) for p, c in find_components(subject.nominal, ["Pump", "ShaftPump"])
                 if "H0" in c.parameters]
        return found[0] if found else (None, None)

    def attach(self, subject):
        path, _ = self._pump(subject)
        return None if path is None else Attachment(f"{path}: shut-off head {path}.H0", [path])

    def free(self, subject, info):
        path, comp = self._pump(subject)
        h0 = parameter_value(comp, "H0")
        return [Free(f"{path}.H0", value=0.95 * h0, scale=h0, lower=0.2 * h0, upper=h0,
                     owner=self.id, unit="m", description="worn shut-off head")]

    def readout(self, values, subject):
        path, comp = self._pump(subject)
        h0 = parameter_value(comp, "H0")
        return {"head_loss_fraction": 1.0 - values.get(f"{path}.H0", h0) / h0}


class PipeHeatLoss(Effect):
    id = "pipe_heat_loss"
    title = "heat loss from the hoses to ambient"
    physics = ("uninsulated hoses lose Q = UA (T - T_ambient) to the engine bay; the "
               "coolant cools along the hot hose and the return hose, more when hot")
    signals = ("temperature",)

    def _hoses(self, subject):
        """Parts whose heat port the option connects (and the nominal model leaves open)."""
        if not accepts_option(subject.module, "hose_heat_loss"):
            return None, []
        system = subject.build({"hose_heat_loss": True})
        nominal = {c.path for c in subject.nominal.walk() if "heat_port" in c.ports
                   and connected_to(subject.nominal, c.ports["heat_port"])}
        hoses = [c for c in system.walk() if "heat_port" in c.ports and "UA" in c.parameters
                 and c.path not in nominal and connected_to(system, c.ports["heat_port"])]
        return system, hoses

    def attach(self, subject):
        system, hoses = self._hoses(subject)
        if not hoses:
            return None
        to = [p for p in connected_to(system, hoses[0].ports["heat_port"])
              if not p.endswith("heat_port")]
        return Attachment(f"{', '.join(h.path + '.heat_port' for h in hoses)} to "
                          f"{to[0] if to else '?'} through one conductance UA per hose",
                          [h.path for h in hoses], [h.path + ".heat_port" for h in hoses])

    def options(self, subject):
        return {"hose_heat_loss": True}

    def free(self, subject, info):
        _, hoses = self._hoses(subject)
        paths = [f"{c.path}.UA" for c in hoses]
        return [Free(paths[0], value=10.0, scale=10.0, lower=0.0, upper=1e3, owner=self.id,
                     unit="W/K", description="hose-to-ambient conductance (each hose)",
                     tied=tuple(paths[1:]))]


class AirRecirculation(Effect):
    id = "air_recirculation"
    title = "hot-air recirculation at the radiator"
    physics = ("part of the air leaving the radiator is drawn back to its face, so the "
               "cooling air arrives warmer than ambient by dT_air and every operating "
               "point rejects less heat")
    signals = ("temperature",)

    def _source(self, subject):
        system = subject.nominal
        for path, rad in find_components(system, ["Radiator"]):
            if "T_air" not in rad.ports:
                continue
            for other in connected_to(system, rad.ports["T_air"]):
                owner = other.rsplit(".", 1)[0]
                comp = component_at(system, owner)
                if comp is not None and "T" in comp.parameters:
                    return path, owner, comp
        return None, None, None

    def attach(self, subject):
        rad, owner, _ = self._source(subject)
        if rad is None:
            return None
        return Attachment(f"{rad}.T_air: air inlet temperature from {owner}.T raised by "
                          f"recirculated air", [rad, owner], [f"{rad}.T_air"])

    def free(self, subject, info):
        _, owner, comp = self._source(subject)
        T = parameter_value(comp, "T")
        return [Free(f"{owner}.T", value=T + 1.0, scale=T, lower=T, upper=T + 40.0,
                     owner=self.id, unit="K", description="air temperature at the radiator face")]

    def readout(self, values, subject):
        _, owner, comp = self._source(subject)
        T = parameter_value(comp, "T")
        return {"dT_air_K": values.get(f"{owner}.T", T) - T}


EFFECTS = [Thermostat(), RadiatorFouling(), PumpWear(), PipeHeatLoss(), AirRecirculation()]
