"""Rotational mechanics (connector: speed ``w`` rad/s, torque ``tau`` N.m)."""

from .components import Damper, Fixed, IdealGear, Inertia, Spring, SpringDamper  # noqa: F401
from .interfaces import PartialCompliant, PartialTwoFlange  # noqa: F401
from .sensors import SpeedSensor, TorqueSensor  # noqa: F401
from .sources import ConstantSpeed, Torque  # noqa: F401
