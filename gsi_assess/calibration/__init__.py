"""Calibrating the vehicle model from pedal-ramp chassis-dynamometer tests (study sections 2.1, 4.1).

The procedure, one module per step:

1. :mod:`~gsi_assess.calibration.recording` reads ramp-test recordings (CSV, format in
   ``FORMAT.md`` beside this file) into :class:`RampTest` objects in SI units, deriving the
   fuel flow from tailpipe CO2 by carbon balance where needed;
2. :mod:`~gsi_assess.calibration.selection` keeps the usable part of each test (pedal between
   the no-traction threshold and saturation, ramp-end transients dropped) and handles the
   rising and falling ramps explicitly;
3. :mod:`~gsi_assess.calibration.fit` fits one quadratic surface per gear, extracts the
   full-load curve, extrapolates to unmapped gears through engine speed × net torque, and
   returns a :class:`Calibration` with its diagnostics;
4. :mod:`~gsi_assess.calibration.export` saves the model in the ``quadratic`` backend's file
   format and writes the constant-speed fuel-consumption table;
5. :mod:`~gsi_assess.calibration.dyno` is a virtual chassis dynamometer that generates
   recordings from a known engine, to test all of the above against a known truth.
"""

from .fit import Calibration, CalibratedModel, CalibrationRefused, FitSettings, GearFit, calibrate
from .recording import RampTest, Recording, read_recording, read_recordings
from .selection import SelectionSettings, TestSelection, select

__all__ = [
    "CalibratedModel",
    "Calibration",
    "CalibrationRefused",
    "FitSettings",
    "GearFit",
    "RampTest",
    "Recording",
    "SelectionSettings",
    "TestSelection",
    "calibrate",
    "read_recording",
    "read_recordings",
    "select",
]
