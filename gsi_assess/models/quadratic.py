"""The study's model: one quadratic fuel-rate surface per gear.

fuel rate [g/s] = c0 + c_v·v + c_f·F + c_vv·v² + c_vf·v·F + c_ff·F²,
with v the road speed [km/h] and F the tractive force at the wheels [N], as
the coefficients are given in a dossier. The model converts them to SI
(kg/s, m/s, N) once, so nothing else sees km/h or grams.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..units import G_PER_KG, KMH_PER_M_S

COEFFICIENT_NAMES = ("c0", "c_v", "c_f", "c_vv", "c_vf", "c_ff")
"""Order of the coefficients; their units are those of the dossier (g/s with v in km/h, F in N)."""


def coefficients_to_si(coefficients: dict[str, float]) -> np.ndarray:
    """Dossier coefficients → SI coefficients (kg/s with v in m/s, F in N), same order."""
    k = KMH_PER_M_S
    c = coefficients
    return np.array([
        c["c0"],
        c["c_v"] * k,
        c["c_f"],
        c["c_vv"] * k * k,
        c["c_vf"] * k,
        c["c_ff"],
    ]) / G_PER_KG


def coefficients_from_si(si: np.ndarray) -> dict[str, float]:
    """Inverse of :func:`coefficients_to_si`."""
    k = KMH_PER_M_S
    g = np.asarray(si) * G_PER_KG
    return {
        "c0": float(g[0]),
        "c_v": float(g[1] / k),
        "c_f": float(g[2]),
        "c_vv": float(g[3] / (k * k)),
        "c_vf": float(g[4] / k),
        "c_ff": float(g[5]),
    }


def design_matrix(speed_m_s: np.ndarray, force_n: np.ndarray) -> np.ndarray:
    """Columns 1, v, F, v², v·F, F² for a least-squares fit in SI units."""
    v = np.asarray(speed_m_s, dtype=float)
    f = np.asarray(force_n, dtype=float)
    return np.stack([np.ones_like(v), v, f, v * v, v * f, f * f], axis=-1)


@dataclass(frozen=True)
class QuadraticModel:
    """Per-gear quadratic surfaces in (road speed, tractive force)."""

    coefficients_si: dict[int, np.ndarray]
    """Gear → SI coefficients (kg/s; v in m/s, F in N) in :data:`COEFFICIENT_NAMES` order."""
    idle_fuel_rate_kg_s: float
    """Fuel rate at idle [kg/s]."""
    source: str = ""
    """Where the coefficients come from (shown in reports)."""
    backend: str = "quadratic"
    validity_domain: Any = None
    """Where the surfaces hold (:mod:`gsi_assess.models.validity`); None: unknown."""

    def fuel_rate_kg_s(self, gear: int, speed_m_s: np.ndarray, force_n: np.ndarray) -> np.ndarray:
        c = self.coefficients_si[gear]
        v, f = speed_m_s, force_n
        return c[0] + c[1] * v + c[2] * f + c[3] * v * v + c[4] * v * f + c[5] * f * f

    def describe(self) -> dict:
        return {
            "backend": self.backend,
            "source": self.source,
            "idle_fuel_g_s": self.idle_fuel_rate_kg_s * G_PER_KG,
            "surfaces": [
                {"gear": gear, **coefficients_from_si(c)} for gear, c in sorted(self.coefficients_si.items())
            ],
        }
