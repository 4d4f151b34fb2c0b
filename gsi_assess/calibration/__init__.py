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

Names are imported on first use, so that the command line can register ``calibrate`` and
``dyno`` without importing the fitting stack.
"""

from __future__ import annotations

from gsi_assess.lazy import lazy_exports

_EXPORTS = {
    "CalibratedModel": "fit", "Calibration": "fit", "CalibrationRefused": "fit", "FitSettings": "fit",
    "GearFit": "fit", "calibrate": "fit",
    "RampTest": "recording", "Recording": "recording", "read_recording": "recording", "read_recordings": "recording",
    "SelectionSettings": "selection", "TestSelection": "selection", "select": "selection",
}

__all__ = sorted(_EXPORTS)

__getattr__ = lazy_exports(__name__, _EXPORTS)
