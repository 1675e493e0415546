"""The effect catalogue's entries, one module per field (cooling, engine, sensors)."""

from .base import Attachment, Effect
from .cooling import EFFECTS as COOLING
from .engine import EFFECTS as ENGINE
from .sensors import SensorOffset, sensor_effects

__all__ = ["Effect", "Attachment", "COOLING", "ENGINE", "SensorOffset", "sensor_effects"]
