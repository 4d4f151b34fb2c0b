"""Unit conversions at the edges.

Inside the code every quantity is SI (m/s, N, N·m, rad/s, kg, kg/s, s, m).
Dossiers, CSV files and reports use the units of the trade (km/h, rpm, g,
g/km, l/100 km); these helpers are the only place the factors live.
"""

from __future__ import annotations

import math

KMH_PER_M_S = 3.6
"""km/h in one m/s."""

RPM_PER_RAD_S = 60.0 / (2.0 * math.pi)
"""rpm in one rad/s."""

G_PER_KG = 1000.0
"""grams in one kilogram."""

M_PER_KM = 1000.0
"""metres in one kilometre."""

M3_PER_L = 1.0e-3
"""cubic metres in one litre."""

MOLAR_MASS_C_G_MOL = 12.0107
"""Molar mass of carbon [g/mol] (IUPAC standard atomic weight, conventional value)."""

MOLAR_MASS_CO2_G_MOL = 44.0095
"""Molar mass of CO2 [g/mol] (12.0107 + 2 × 15.9994)."""

STANDARD_GRAVITY_M_S2 = 9.80665
"""Standard acceleration of gravity [m/s²] (CGPM 1901)."""


def kmh_to_m_s(speed_kmh):
    """Speed [km/h] → [m/s]; works on floats and numpy arrays."""
    return speed_kmh / KMH_PER_M_S


def m_s_to_kmh(speed_m_s):
    """Speed [m/s] → [km/h]."""
    return speed_m_s * KMH_PER_M_S


def rpm_to_rad_s(speed_rpm):
    """Rotational speed [rpm] → [rad/s]."""
    return speed_rpm / RPM_PER_RAD_S


def rad_s_to_rpm(speed_rad_s):
    """Rotational speed [rad/s] → [rpm]."""
    return speed_rad_s * RPM_PER_RAD_S
