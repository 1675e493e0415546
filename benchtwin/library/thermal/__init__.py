"""Lumped thermal parts (connector: temperature ``T`` K, heat flow ``Q_flow`` W into the part)."""

from .components import (FixedHeatFlow, FixedTemperature, HeatCapacitor,  # noqa: F401
                         PrescribedHeatFlow, PrescribedTemperature, ThermalConductor)
