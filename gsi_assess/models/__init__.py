"""Vehicle-model backends: fuel rate per gear from road speed and tractive force."""

from .base import VehicleModel

__all__ = ["VehicleModel"]
