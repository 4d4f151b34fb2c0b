"""Vehicle-model backend plugin: ``willans``, a Willans-line engine described by a few physical constants.

A Willans line says that an engine's fuel power grows linearly with the power it delivers plus what
its friction and accessories take::

    fuel rate [kg/s] = (ω · (T_b + T_fr(ω)) + P_acc) / (η_i · LHV)

with engine speed ω [rad/s], brake torque T_b = T_net / η_dl [N·m] (the net torque at the wheels,
referred to the engine, over the driveline efficiency), friction torque T_fr = FMEP(ω) · V_d / (4π)
[N·m] of a four-stroke engine of displacement V_d [m³] whose friction mean effective pressure rises
linearly with speed, accessory power P_acc [W], indicated efficiency η_i [-] and the fuel's lower
heating value LHV [J/kg]. Every parameter is a physical figure the dossier gives with its unit.

The backend contract (:class:`gsi_assess.ModelBackendSpec`): ``params_model`` validates the dossier's
``model`` section (which always has ``backend``), and ``build(params, vehicle, context)`` returns a
model with ``backend``, ``idle_fuel_rate_kg_s`` [kg/s], ``fuel_rate_kg_s(gear, speed_m_s, force_n)``
[kg/s] and ``describe()``. numpy is imported where the fuel rate is computed, not with the hook.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

from pydantic import ConfigDict, Field

from gsi_assess import ModelBackendSpec, ParamsModel, hookimpl

if TYPE_CHECKING:
    import numpy as np

    from gsi_assess import Vehicle

PA_PER_BAR = 1e5
M3_PER_L = 1e-3
J_PER_MJ = 1e6
RAD_S_PER_RPM = 2.0 * math.pi / 60.0


class WillansParams(ParamsModel):
    """A Willans-line engine: fuel power linear in indicated power (brake + friction) plus accessories."""

    model_config = ConfigDict(json_schema_extra={"examples": [{
        "backend": "willans", "displacement_l": 1.896, "indicated_efficiency": 0.44, "fmep_bar": 0.9,
        "fmep_bar_per_1000rpm": 0.2, "accessory_power_W": 500, "driveline_efficiency": 0.92,
        "lower_heating_value_MJ_kg": 42.937}]})

    backend: Literal["willans"] = Field("willans", description="The vehicle-model backend (this one).")
    displacement_l: float = Field(gt=0, description="Swept volume of the engine [l].")
    indicated_efficiency: float = Field(gt=0, lt=1, description="Indicated efficiency η_i [-]: indicated power / "
                                                                "fuel power (the Willans slope; 0.40-0.46 for a "
                                                                "direct-injection diesel).")
    fmep_bar: float = Field(ge=0, description="Friction mean effective pressure at 0 rpm [bar] (0.8-1.0 bar for a "
                                              "small diesel).")
    fmep_bar_per_1000rpm: float = Field(0.0, ge=0, description="Rise of the friction mean effective pressure per "
                                                               "1000 rpm [bar].")
    accessory_power_W: float = Field(0.0, ge=0, description="Power of the engine-driven accessories [W].")
    driveline_efficiency: float = Field(gt=0, le=1, description="Net torque at the wheels (referred to the engine) "
                                                                "/ brake torque [-].")
    lower_heating_value_MJ_kg: float = Field(gt=0, description="Lower heating value of the fuel [MJ/kg] (EN 590 "
                                                               "diesel about 42.7-43.0).")
    source: str = Field("", description="Where the figures come from.")


@dataclass(frozen=True)
class WillansModel:
    """The fuel rate of a Willans-line engine in a vehicle's gears (SI inside)."""

    params: WillansParams
    vehicle: "Vehicle"
    backend: str = "willans"

    def _friction_torque_nm(self, omega_rad_s: "np.ndarray") -> "np.ndarray":
        """Friction torque [N·m] at engine speed [rad/s]: FMEP · V_d / (4π) for a four-stroke engine."""
        p = self.params
        rpm = omega_rad_s / RAD_S_PER_RPM
        fmep_pa = (p.fmep_bar + p.fmep_bar_per_1000rpm * rpm / 1000.0) * PA_PER_BAR
        return fmep_pa * p.displacement_l * M3_PER_L / (4.0 * math.pi)

    def engine_fuel_rate_kg_s(self, omega_rad_s: "np.ndarray", net_torque_nm: "np.ndarray") -> "np.ndarray":
        """Fuel rate [kg/s] at engine speed [rad/s] and net engine torque [N·m] (negative torque: none delivered)."""
        import numpy as np

        p = self.params
        brake_nm = np.maximum(np.asarray(net_torque_nm, dtype=float), 0.0) / p.driveline_efficiency
        indicated_w = omega_rad_s * (brake_nm + self._friction_torque_nm(omega_rad_s))
        return (indicated_w + p.accessory_power_W) / (p.indicated_efficiency * p.lower_heating_value_MJ_kg * J_PER_MJ)

    def fuel_rate_kg_s(self, gear: int, speed_m_s: "np.ndarray", force_n: "np.ndarray") -> "np.ndarray":
        """Fuel rate [kg/s] in ``gear`` (1-based) at road speed [m/s] with tractive force [N] at the wheels."""
        import numpy as np

        v = self.vehicle
        omega = np.asarray(speed_m_s, dtype=float) * v.engine_speed_per_road_speed(gear)
        net_torque = np.asarray(force_n, dtype=float) * v.wheel_radius_m / v.overall_ratio(gear)
        return self.engine_fuel_rate_kg_s(omega, net_torque)

    @property
    def idle_fuel_rate_kg_s(self) -> float:
        """Fuel rate at idle speed with no load [kg/s]."""
        import numpy as np

        return float(self.engine_fuel_rate_kg_s(np.asarray(self.vehicle.idle_speed_rad_s), np.asarray(0.0)))

    def describe(self) -> dict:
        """The model's parameters for results.json (``model`` or ``model_comparison[i].model``)."""
        return {**self.params.model_dump(mode="json"), "idle_fuel_g_s": self.idle_fuel_rate_kg_s * 1000.0}


def build_willans(params: WillansParams, vehicle: "Vehicle", context) -> WillansModel:
    """The model for ``vehicle``; ``context`` (the run context at field ``model``) is not needed here."""
    return WillansModel(params, vehicle)


@hookimpl
def gsi_assess_vehicle_models():
    return [ModelBackendSpec("willans", WillansParams, build_willans,
                             "Willans-line engine: fuel power linear in brake + friction power (physical constants)")]
