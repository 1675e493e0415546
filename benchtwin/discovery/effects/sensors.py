"""Measurement effects: a sensor that reads consistently off.

A thermocouple with a cold-junction error, a sensor in a bad spot or a
drifted calibration reads ``T + offset``. The offset is estimated as an
additive term on that column only; the physics is untouched.
"""

from ..model import Free
from .base import Attachment, Effect, column_kind


class SensorOffset(Effect):
    """Additive offset on one measured temperature column."""

    signals = ("temperature",)
    physics = ("the sensor reads the true value plus a constant offset (calibration drift, "
               "cold-junction error, a sensor in a spot not at the bulk temperature)")

    def __init__(self, column):
        self.column = column
        self.id = f"sensor_offset:{column}"
        self.title = f"offset of the sensor {column}"

    def attach(self, subject):
        ch = [c for c in subject.outputs if c.column == self.column]
        if not ch:
            return None
        return Attachment(f"measurement {self.column} of {ch[0].path} (sensor, not the physics)",
                          [ch[0].path.rsplit(".", 1)[0]], [])

    def free(self, subject, info):
        return [Free(self.column, kind="offset", value=0.0, scale=1.0, lower=-10.0,
                     upper=10.0, owner=self.id, unit="K", description="sensor offset")]


def sensor_effects(subject):
    """One offset effect per measured temperature column."""
    return [SensorOffset(ch.column) for ch in subject.outputs
            if column_kind(ch.column) == "temperature"]
