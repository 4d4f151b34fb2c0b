"""Plausibility checks with the physics behind them.

Each check turns an input or a result that a real road vehicle could hardly have into a
:class:`~gsi_assess.results.ResultWarning` (results.json ``warnings`` and the report's cover),
or into an error (exit 2) where the value is physically impossible. Each names its basis here
and in the README ("What the checks look at"). Inputs are checked when the dossier is resolved,
so ``gsi-assess validate`` reports them too; results after the simulation.

=========================  ===================================================================
code                       what is checked
=========================  ===================================================================
ROAD_LOAD_DRAG_AREA        F2 against the drag area it implies, C_d·A = 2·F2/ρ
ROAD_LOAD_ROLLING          F0 against the rolling resistance it implies, c = F0/(m·g)
MAP_CELL_BELOW_IDLE        lookup map cells below the idle fuelling
MAP_FUEL_FALLS_WITH_TORQUE lookup map: fuel falling as torque rises at a fixed speed
CO2_OUTSIDE_BAND           g CO₂/km (and l/100 km) against the EU limit-value line for the mass
EFFICIENCY_IMPOSSIBLE      wheel work over fuel energy above any engine's peak efficiency
=========================  ===================================================================
"""

from __future__ import annotations

import numpy as np

from .errors import UserError
from .results import ResultWarning
from .units import G_PER_KG, KMH_PER_M_S, RPM_PER_RAD_S, STANDARD_GRAVITY_M_S2

# ------------------------------------------------------------------ road load
GAS_CONSTANT_AIR_J_KG_K = 287.05
"""Specific gas constant of dry air [J/(kg·K)]."""
REFERENCE_AIR_DENSITY_KG_M3 = 100_000.0 / (GAS_CONSTANT_AIR_J_KG_K * 293.15)
"""Air density at the road-load reference conditions, 100 kPa and 20 °C [kg/m³] (ideal gas: 1.188)."""

LIGHT_VEHICLE_MAX_MASS_KG = 3500.0
"""M1/N1 vehicles (the scope of UN/ECE R83) weigh at most this [kg]; heavier ones get the heavy bands."""

DRAG_AREA_BAND_M2 = {"light": (0.25, 5.0), "heavy": (2.0, 10.0)}
"""Plausible C_d·A [m²]. Light: from the most aerodynamic production car (VW XL1, C_d 0.19 × 1.5 m² ≈ 0.29)
to a 3.5-t box van (C_d ≈ 0.6 × 7 m² ≈ 4.2); a typical car 0.5–0.8, a Berlingo-size van about 1.0.
Heavy: buses and trucks 3–7 m²."""

DRAG_AREA_IMPOSSIBLE_M2 = 2.55 * 4.0 * 1.2
"""No road vehicle exceeds this C_d·A [m²]: the EU's maximum width 2.55 m and height 4.0 m (Directive
96/53/EC) with the drag coefficient of a flat plate, 1.2."""

ROLLING_BAND = (0.004, 0.030)
"""Plausible F0/(m·g) [-]. Passenger and van tyres roll at 0.0065–0.012 (EU tyre label classes A–E,
Regulation (EU) 2020/740; 6.5–12 N/kN); F0 from a coast-down also holds bearing and driveline drag,
so the band is widened on both sides."""

SQUARED_KMH_PER_M_S = KMH_PER_M_S**2
"""12.96: a coefficient in N/(m/s)² is 12.96 times too large when read as N/(km/h)²."""

# ------------------------------------------------------------------ results
ENGINE_PEAK_EFFICIENCY = 0.45
"""Wheel work / fuel energy over a cycle cannot exceed the peak brake efficiency of the engine; no
production light-duty engine exceeds 0.45 (best diesels about 0.43, best petrol engines about 0.41)."""

LOWER_HEATING_VALUE_J_KG = {"diesel": 43.1e6, "petrol": 43.2e6}
"""Lower heating value [J/kg] (JEC Well-to-Wheels study: diesel 43.1, petrol 43.2 MJ/kg)."""

CO2_REFERENCE_LINES = {
    # Regulation (EC) 443/2009 Annex I (new passenger cars): 130 + 0.0457 (M − M0), M0 = 1372 kg.
    "M1": (130.0, 0.0457, 1372.0, "Regulation (EC) 443/2009 Annex I, passenger cars"),
    # Regulation (EU) 510/2011 Annex I (new light commercial vehicles): 175 + 0.093 (M − M0), M0 = 1706 kg.
    "N1": (175.0, 0.093, 1706.0, "Regulation (EU) 510/2011 Annex I, light commercial vehicles"),
}
"""EU limit-value lines of NEDC CO₂ [g/km] against mass in running order M [kg]: the average new
vehicle of that mass was required to emit this. Real vehicles of a mass lie within a factor of about
two of the line (the most frugal and the most powerful)."""

CO2_BAND_FACTORS = (0.4, 3.0)
"""Plausible g CO₂/km as factors of the reference line: wide enough for cycles other than the NEDC
(a motorway cycle may emit 1.5× the NEDC's), narrow enough to catch a unit slip of F2 (≈ 3–4×) or of
the fuel flow (3.6×)."""

DRIVER_MASS_KG = 75.0
"""Mass in running order = kerb mass + 75 kg (driver), Regulation (EU) 1230/2012."""
REFERENCE_MASS_EXTRA_KG = 100.0
"""R83 reference mass = kerb mass + 100 kg; the test mass defaults to it."""


def _band_text(band, unit, digits=2) -> str:
    return f"{band[0]:.{digits}f}–{band[1]:.{digits}f} {unit}"


def _where(loaded, field: str) -> tuple[str, int | None]:
    """Field path and dossier line of a vehicle field, inline or from a vehicle plugin."""
    d = loaded.dossier
    if isinstance(d.vehicle, str):
        return f"<vehicle {d.vehicle}>.{field}", loaded.document.line_of(("vehicle",))
    return f"vehicle.{field}", loaded.document.line_of(tuple(["vehicle", *field.split(".")]))


def road_load_checks(loaded, section) -> list[ResultWarning]:
    """ROAD_LOAD_DRAG_AREA and ROAD_LOAD_ROLLING; an impossible drag area is a :class:`UserError`."""
    warnings = []
    mass = section.test_mass_kg
    klass = "light" if mass <= LIGHT_VEHICLE_MAX_MASS_KG else "heavy"
    f2_si = section.road_load.f2_N_per_kmh2 * SQUARED_KMH_PER_M_S
    cda = 2.0 * f2_si / REFERENCE_AIR_DENSITY_KG_M3
    band = DRAG_AREA_BAND_M2[klass]
    field, line = _where(loaded, "road_load.f2_N_per_kmh2")
    hint = ""
    if cda > band[1] and band[0] <= cda / SQUARED_KMH_PER_M_S <= band[1]:
        hint = (f"; F2 looks like N/(m/s)²: in N/(km/h)² it would be "
                f"{section.road_load.f2_N_per_kmh2 / SQUARED_KMH_PER_M_S:.4g} (÷ 12.96)")
    elif cda < band[0] and band[0] <= cda * SQUARED_KMH_PER_M_S <= band[1]:
        hint = (f"; F2 looks converted twice: {section.road_load.f2_N_per_kmh2 * SQUARED_KMH_PER_M_S:.4g} "
                f"N/(km/h)² would be plausible (× 12.96)")
    basis = (f"F2 = ½·ρ·C_d·A with ρ = {REFERENCE_AIR_DENSITY_KG_M3:.3f} kg/m³ (100 kPa, 20 °C); plausible C_d·A "
             f"{band[0]:g}–{band[1]:g} m² for {klass} vehicles")
    if cda > DRAG_AREA_IMPOSSIBLE_M2:
        raise UserError(f"F2 = {section.road_load.f2_N_per_kmh2:g} N/(km/h)² implies a drag area C_d·A = 2·F2/ρ = "
                        f"{cda:.1f} m², more than any road vehicle can have (at most {DRAG_AREA_IMPOSSIBLE_M2:.1f} "
                        f"m²: 2.55 m wide × 4.0 m high × C_d 1.2){hint}", file=loaded.path, field=field, line=line,
                        hint="F2 is in N/(km/h)²: divide a value in N/(m/s)² by 12.96")
    if not band[0] <= cda <= band[1]:
        warnings.append(ResultWarning(
            code="ROAD_LOAD_DRAG_AREA", field=field, line=line,
            message=(f"F2 = {section.road_load.f2_N_per_kmh2:g} N/(km/h)² implies a drag area C_d·A of {cda:.2f} m², "
                     f"outside the {band[0]:g}–{band[1]:g} m² of {klass} road vehicles{hint}."),
            value=cda, unit="m²", expected=list(band), basis=basis))
    c_rr = section.road_load.f0_N / (mass * STANDARD_GRAVITY_M_S2)
    if not ROLLING_BAND[0] <= c_rr <= ROLLING_BAND[1]:
        field, line = _where(loaded, "road_load.f0_N")
        hint = ""
        for factor, unit in ((STANDARD_GRAVITY_M_S2, "kgf"), (10.0, "daN")):
            if ROLLING_BAND[0] <= c_rr * factor <= ROLLING_BAND[1]:
                hint = f"; F0 looks like {unit}: {section.road_load.f0_N * factor:.4g} N would be plausible"
                break
        warnings.append(ResultWarning(
            code="ROAD_LOAD_ROLLING", field=field, line=line,
            message=(f"F0 = {section.road_load.f0_N:g} N is {c_rr:.4f} of the test mass's weight "
                     f"({mass:g} kg × g), outside the {ROLLING_BAND[0]:g}–{ROLLING_BAND[1]:g} that tyres and "
                     f"bearings give{hint}."),
            value=c_rr, unit="-", expected=list(ROLLING_BAND),
            basis="F0 ≈ c_rr·m·g; tyre rolling resistance 0.0065–0.012 (EU tyre label), widened for bearing and "
                  "driveline drag"))
    return warnings


# ------------------------------------------------------------------ lookup maps
def map_checks(model, vehicle, *, source: str, field: str = "model.file") -> list[ResultWarning]:
    """MAP_CELL_BELOW_IDLE and MAP_FUEL_FALLS_WITH_TORQUE over the map cells an engine can run at.

    Cells that count: engine speed from idle up, torque from 0 up to the full-load curve (on the map's
    torque basis). At idle speed and zero torque the engine burns its idle fuelling; more speed means
    more friction and more torque more work, so no such cell can need less (steady state, one thermal
    state). For the same reason fuel cannot fall as torque rises at a fixed speed.
    """
    m = model.fuel_map
    rpm = m.speed_rad_s * RPM_PER_RAD_S
    idle = model.idle_fuel_rate_kg_s
    full = vehicle.full_load if model.full_load is None else model.full_load
    limit = np.asarray(model.map_torque_nm(full(m.speed_rad_s)))[:, None]
    usable = (m.speed_rad_s[:, None] >= vehicle.idle_speed_rad_s * (1 - 1e-9)) & (m.torque_nm[None, :] >= 0) \
        & (m.torque_nm[None, :] <= limit * (1 + 1e-9))
    warnings = []
    low = usable & (m.fuel_kg_s < idle * (1 - 1e-9))
    if low.any():
        i, j = np.unravel_index(np.argmin(np.where(low, m.fuel_kg_s, np.inf)), low.shape)
        line = None if m.cell_lines is None else int(m.cell_lines[i, j])
        worst = m.fuel_kg_s[i, j] * G_PER_KG
        warnings.append(ResultWarning(
            code="MAP_CELL_BELOW_IDLE", field=f"{field} (fuel_g_s)", file=source, line=line,
            message=(f"{int(low.sum())} map cell(s) above idle speed and at positive torque need less fuel than "
                     f"idling ({idle * G_PER_KG:.4g} g/s); the lowest, {worst:.4g} g/s at {rpm[i]:g} rpm and "
                     f"{m.torque_nm[j]:g} N·m (line {line}), is {(1 - worst / (idle * G_PER_KG)) * 100:.0f} % "
                     f"below; the simulation uses the idle fuelling there."),
            value=worst, unit="g/s", expected=[idle * G_PER_KG, None],
            basis="at idle speed and zero torque the engine burns its idle fuelling; more speed or torque needs more"))
    step = np.diff(m.fuel_kg_s, axis=1)
    both = usable[:, 1:] & usable[:, :-1]
    falls = both & (step < -1e-12)
    if falls.any():
        i, j = np.unravel_index(np.argmin(np.where(falls, step, np.inf)), falls.shape)
        line = None if m.cell_lines is None else int(m.cell_lines[i, j + 1])
        drop = -step[i, j] * G_PER_KG
        warnings.append(ResultWarning(
            code="MAP_FUEL_FALLS_WITH_TORQUE", field=f"{field} (fuel_g_s)", file=source, line=line,
            message=(f"In {int(falls.sum())} place(s) of the map the fuel falls as torque rises at a fixed engine "
                     f"speed; the largest fall, {drop:.4g} g/s from {m.torque_nm[j]:g} to {m.torque_nm[j + 1]:g} N·m "
                     f"at {rpm[i]:g} rpm (line {line})."),
            value=drop, unit="g/s", expected=[None, 0.0],
            basis="at a fixed speed more torque is more work: steady-state fuel cannot fall"))
    return warnings


# ------------------------------------------------------------------ results
def model_checks(model, vehicle) -> list[ResultWarning]:
    """The checks of the model's own data: a lookup map's cells (any model with a ``fuel_map`` read from a file)."""
    from .contract import model_capability

    source = model_capability(model, "map_file")
    if model_capability(model, "fuel_map") is not None and source:
        return map_checks(model, vehicle, source=source)
    return []


def mass_in_running_order_kg(section) -> float:
    """Mass in running order [kg]: kerb mass + 75 kg, else the test mass less the 25 kg by which R83's
    reference mass (kerb + 100 kg) exceeds it."""
    if section.kerb_mass_kg is not None:
        return section.kerb_mass_kg + DRIVER_MASS_KG
    return section.test_mass_kg - (REFERENCE_MASS_EXTRA_KG - DRIVER_MASS_KG)


def co2_band_g_km(category: str, mass_kg: float) -> tuple[tuple[float, float], float, str, str]:
    """(plausible band [g CO₂/km], reference value [g/km], line used, its source) for a vehicle category and
    mass in running order [kg]; N1 for categories starting with N, M1 otherwise."""
    key = "N1" if category.upper().startswith("N") else "M1"
    base, slope, m0, source = CO2_REFERENCE_LINES[key]
    ref = base + slope * (mass_kg - m0)
    return (ref * CO2_BAND_FACTORS[0], ref * CO2_BAND_FACTORS[1]), ref, key, source


def result_checks(result, plan, artefacts) -> list[ResultWarning]:
    """CO2_OUTSIDE_BAND and EFFICIENCY_IMPOSSIBLE for every cycle's reported schedules (one warning per
    cycle and check, naming every schedule concerned)."""
    section = plan.vehicle_section
    fuel = plan.vehicle.fuel
    mass = mass_in_running_order_kg(section)
    category = result.assessment.get("vehicle", {}).get("category", "") or ""
    band, ref, line_key, source = co2_band_g_km(category, mass)
    litres_per_g_co2 = 1.0 / (fuel.co2_per_fuel * fuel.density_kg_per_l * G_PER_KG)  # l of fuel per g of CO2
    l_band = (band[0] * litres_per_g_co2 * 100, band[1] * litres_per_g_co2 * 100)
    lhv = LOWER_HEATING_VALUE_J_KG[fuel.kind]
    warnings = []
    for key, cycle in result.cycles.items():
        outside = [(n, s) for n, s in cycle.schedules.items() if not band[0] <= s.co2_g_km["total"] <= band[1]]
        if outside:
            n, s = max(outside, key=lambda x: abs(np.log(x[1].co2_g_km["total"] / ref)))
            listed = ", ".join(f"{name} {sch.co2_g_km['total']:.0f} g/km ({sch.fuel_l_per_100km['total']:.1f} "
                               f"l/100 km)" for name, sch in outside)
            warnings.append(ResultWarning(
                code="CO2_OUTSIDE_BAND", field=f"cycles.{key}.schedules.{n}.co2_g_km.total",
                message=(f"On {key}, {listed}: outside the plausible {_band_text(band, 'g CO₂/km', 0)} "
                         f"({_band_text(l_band, 'l/100 km', 1)} of {fuel.kind}) for an {line_key} vehicle of "
                         f"{mass:.0f} kg in running order."),
                value=s.co2_g_km["total"], unit="g/km", expected=[band[0], band[1]],
                basis=(f"{CO2_BAND_FACTORS[0]:g}–{CO2_BAND_FACTORS[1]:g} × the EU limit-value line for the mass "
                       f"({source}): {ref:.0f} g/km at {mass:.0f} kg")))
        fields = artefacts[key].fields
        wheel_j = float((np.maximum(fields.force_n, 0.0) * fields.speed_m_s)[fields.traction].sum() * fields.dt_s)
        impossible = [(n, wheel_j / (s.fuel_g["total"] / G_PER_KG * lhv)) for n, s in cycle.schedules.items()
                      if s.fuel_g["total"] > 0 and wheel_j / (s.fuel_g["total"] / G_PER_KG * lhv) > ENGINE_PEAK_EFFICIENCY]
        if impossible:
            n, eta = max(impossible, key=lambda x: x[1])
            warnings.append(ResultWarning(
                code="EFFICIENCY_IMPOSSIBLE", field=f"cycles.{key}.schedules.{n}.fuel_g.total",
                message=(f"On {key}, {', '.join(f'{name} {e * 100:.0f} %' for name, e in impossible)}: the wheel "
                         f"work ({wheel_j / 1e6:.2f} MJ) is more of the fuel's energy than any engine converts "
                         f"(at most {ENGINE_PEAK_EFFICIENCY * 100:.0f} %): the fuel is implausibly low."),
                value=eta * 100, unit="%", expected=[0.0, ENGINE_PEAK_EFFICIENCY * 100],
                basis=(f"positive tractive work over fuel mass × lower heating value ({lhv / 1e6:g} MJ/kg) cannot "
                       f"exceed the peak brake efficiency of the engine")))
    return warnings
