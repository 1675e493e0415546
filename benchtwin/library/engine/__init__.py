"""Engine library: crank mechanism, friction, brake, simplified engine.

Mechanical side and bench (crankshaft, friction, brake, simplified engine);
the cylinder, gas path and exhaust parts add their names below.
"""

from .brake import AsynchronousMachine, DynamicBrake
from .crankshaft import (Crankshaft, Driveshaft, Flywheel, Reducer, VehicleLoad,
                         cylinder_phases, piston_acceleration, piston_position,
                         piston_series, piston_velocity)
from .friction import (ChenFlynnFriction, CoulombFriction, StribeckFriction, ViscousFriction,
                       andrade_fit, andrade_viscosity, chen_flynn_fmep, hersey_number,
                       mep_to_torque, stribeck_coefficient)
from .simplified import SimplifiedEngine, reference_pressure, run_up_time

# gas side: cylinders, gas path, mixture, exhaust
from .cylinder import CYCLE, PartialCylinder, cylinder_volume
from .cylinder_diagram import DiagramCylinder, IndicatorDiagram
from .cylinder_physical import PhysicalCylinder
from .exhaust import ExhaustKinetics, equilibrium_fractions, no_rate, zeldovich_constants
from .gas import AIR, BURNED, ENGINE_GAS, GasMixture, IdealGas
from .knock import douaud_eyzat_delay, knock_onset
from .manifold import GasBoundary, Manifold, PrescribedGasBoundary
from .mixture import FuelInjector, LambdaInjector
from .throttle import Orifice, Throttle
from .valves import choked_mass_flow, orifice_mass_flow, valve_lift

# coupling to the cooling circuit and the exhaust
from .coupling import FuelHeatRejection, burned_gas_temperature

__all__ = [
    # mechanical side and bench
    "Crankshaft", "Flywheel", "Reducer", "Driveshaft", "VehicleLoad", "cylinder_phases",
    "piston_position", "piston_velocity", "piston_acceleration", "piston_series",
    "ViscousFriction", "CoulombFriction", "StribeckFriction", "ChenFlynnFriction",
    "andrade_viscosity", "andrade_fit", "hersey_number", "stribeck_coefficient",
    "chen_flynn_fmep", "mep_to_torque", "AsynchronousMachine", "DynamicBrake",
    "SimplifiedEngine", "reference_pressure", "run_up_time",
    # gas side: cylinders, gas path, mixture, exhaust
    "PartialCylinder", "DiagramCylinder", "IndicatorDiagram", "PhysicalCylinder", "CYCLE",
    "cylinder_volume", "IdealGas", "GasMixture", "AIR", "BURNED", "ENGINE_GAS", "Manifold",
    "GasBoundary", "PrescribedGasBoundary", "Throttle", "Orifice", "FuelInjector",
    "LambdaInjector", "ExhaustKinetics", "equilibrium_fractions", "no_rate",
    "zeldovich_constants", "douaud_eyzat_delay", "knock_onset", "orifice_mass_flow",
    "choked_mass_flow", "valve_lift",
    # coupling to the cooling circuit and the exhaust
    "FuelHeatRejection", "burned_gas_temperature",
]
