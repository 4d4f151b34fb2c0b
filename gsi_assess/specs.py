"""The spec classes under their first name; they live in :mod:`gsi_assess.contract` (import them from
there or from :mod:`gsi_assess`). Kept so that plugins written against ``gsi_assess.specs`` still load."""

from .contract import (
    CycleSpec,
    ModelBackendSpec,
    ReportWriterSpec,
    SearchStrategySpec,
    ShiftStrategySpec,
    VehicleSpec,
)

__all__ = ["CycleSpec", "ModelBackendSpec", "ReportWriterSpec", "SearchStrategySpec", "ShiftStrategySpec",
           "VehicleSpec"]
