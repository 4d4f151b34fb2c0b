"""The protocol every vehicle-model backend implements, and the optional capabilities a model may offer.

A backend's ``build`` returns a :class:`VehicleModel`. Beyond that protocol a model may
offer *capabilities*, attributes the pipeline looks for by name and uses where present:

``cold_start`` (:class:`ColdStartModel`)
    The model can simulate a run from a cold start. Without it a dossier asking for
    ``start: cold`` is refused when it is validated: a warm-engine model "may not be used
    to predict the absolute fuel consumption for a cold test" (the GSI-methodology study,
    section 3.2).

``validity_domain`` (:class:`~gsi_assess.models.validity.ValidityDomain`)
    Where the model's fuel rate is backed by the data it was built from (a map's grid,
    the recordings a surface was fitted to, or a range the dossier declares). Without it
    the domain is unknown and the results say so.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class VehicleModel(Protocol):
    """Fuel rate of a vehicle in a given gear, vectorised over samples.

    The simulation kernel asks a model only about *traction* samples (positive
    tractive force, clutch closed); idling, de-clutched and overrun samples are
    handled by the kernel from :attr:`idle_fuel_rate_kg_s` and the vehicle's
    cut-off speed, so every backend behaves the same there.
    """

    backend: str
    """Name of the backend that built the model, e.g. ``quadratic``."""

    idle_fuel_rate_kg_s: float
    """Fuel rate with the engine idling and no load [kg/s]."""

    def fuel_rate_kg_s(self, gear: int, speed_m_s: np.ndarray, force_n: np.ndarray) -> np.ndarray:
        """Fuel rate [kg/s] in ``gear`` (1-based) at road speed ``speed_m_s`` [m/s]
        with tractive force ``force_n`` [N] at the wheels (both arrays of one shape)."""
        ...

    def describe(self) -> dict:
        """JSON-ready description of the model for results and reports."""
        ...


@dataclass(frozen=True)
class ColdStartConditions:
    """The test conditions of a cold start (a dossier's ``cycles[i]``): R83 soaks the vehicle at 20–30 °C."""

    soak_temperature_c: float
    """Temperature of the engine, oil and coolant when the run starts [°C]."""
    ambient_temperature_c: float
    """Temperature of the test cell during the run [°C]."""


@runtime_checkable
class ColdStartModel(Protocol):
    """The ``cold_start`` capability: a model of the engine's warm-up after a cold start.

    The kernel computes every gear's warm-engine physics once per cycle
    (:func:`gsi_assess.simulate.gear_fields`); on a cycle with ``start: cold`` the
    pipeline then asks this model for the fuel of each schedule it reports, from
    that schedule's warm-engine trace. A warm-up depends on the history of the run
    (the heat the engine has released so far), so it is evaluated per schedule,
    not per gear.

    Optional, used where present (:class:`gsi_assess.cold_start.MapColdStart` has them all):

    ``warm_up(trace, dt_s, conditions)``
        the whole run as a :class:`gsi_assess.thermal.WarmUp` (temperatures, heat flows): results
        and report then carry the temperature trace and the energy balance;
    ``check(conditions)``
        raises ``ValueError`` for conditions the model cannot simulate (refused at validation);
    ``fitted(trace, dt_s, conditions, phase_index, phase_names, targets, method)``
        ``(fitted model, fit report)``: the warm-up fitted to measured cold/hot fuel ratios of the
        run whose warm trace is given (a dossier's ``cycles[i].warmup_fit``).
    """

    def fuel_rate_kg_s(self, trace: Mapping[str, np.ndarray], dt_s: float,
                       conditions: ColdStartConditions) -> np.ndarray:
        """Fuel rate [kg/s] of every interval of one schedule's run from a cold start.

        :param trace: the schedule's warm-engine trace, one value per interval
            (:func:`gsi_assess.simulate.trace`): ``time_s`` [s] (interval start),
            ``speed_m_s`` [m/s], ``force_n`` [N], ``gear`` (0 = none engaged),
            ``engine_speed_rad_s`` [rad/s], ``torque_nm`` (net engine torque [N·m]),
            ``fuel_rate_kg_s`` (warm engine [kg/s]) and ``reserve_nm`` [N·m].
        :param dt_s: interval length [s].
        :param conditions: soak and test-cell temperatures.
        :returns: an array like ``trace["fuel_rate_kg_s"]`` [kg/s], never negative.
        """
        ...

    def describe(self) -> dict:
        """JSON-ready description of the cold-start model (results.json ``model.cold_start``)."""
        ...


COLD_START_LIMITATION = ("may not be used to predict the absolute fuel consumption for a cold test")
"""The study's words on a warm-engine model (section 3.2), quoted where a cold start is refused."""


def cold_start_model(model: Any) -> ColdStartModel | None:
    """The model's ``cold_start`` capability, or None when it simulates a warm engine only."""
    from ..contract import model_capability

    return model_capability(model, "cold_start")


def road_to_engine(overall_ratio: float, wheel_radius_m: float, speed_m_s, force_n) -> tuple[np.ndarray, np.ndarray]:
    """(engine speed [rad/s], net engine torque [N·m]) from road speed [m/s] and tractive force [N] in a
    gear of ``overall_ratio`` (engine / wheel speed), at 100 % driveline efficiency (net torque)."""
    return (np.asarray(speed_m_s, dtype=float) * overall_ratio / wheel_radius_m,
            np.asarray(force_n, dtype=float) * wheel_radius_m / overall_ratio)
