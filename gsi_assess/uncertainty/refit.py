"""The ramp calibration as a weighted least-squares problem that can be refitted for almost nothing.

Each surface of a :class:`~gsi_assess.calibration.fit.Calibration` is an ordinary least-squares
fit of the quadratic design ``1, v, F, v², v·F, F²`` to the points of a set of ramp tests (every
mapped gear to its own tests; every extrapolated gear to all mapped gears' points carried
through engine speed × net torque). Splitting the normal equations by test,

    (Σ_t w_t X_tᵀ X_t) c = Σ_t w_t X_tᵀ y_t,

makes any reweighting of the tests a 6 × 6 solve: a Bayesian-bootstrap replicate draws the
weights w_t, a cross-validation fold sets some of them to 0, and all-ones gives back the
calibration itself (to rounding: the columns are scaled before the normal equations are formed,
so they stay well conditioned). The blocks ``X_tᵀ X_t`` are computed once for every pair of
(test, target gear), so the extrapolated gears are refitted from the same reweighted data as the
mapped ones — their correlation is kept.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..calibration.fit import Calibration, point_sets
from ..models.quadratic import design_matrix
from ..units import KMH_PER_M_S

COEFFICIENTS = 6
"""Terms of a quadratic surface: 1, v, F, v², v·F, F²."""


@dataclass(frozen=True, eq=False)
class RampBlock:
    """One ramp test's points, as the calibration fitted them (SI: m/s, N, kg/s)."""

    gear: int
    setpoint_kmh: float
    """Speed set-point rounded to 0.1 km/h, as the calibration groups set-points."""
    source: str
    sets: tuple[tuple[np.ndarray, np.ndarray, np.ndarray], ...]
    """(speed, force, fuel) of each point set (one, or rising and falling for direction 'both')."""


@dataclass(frozen=True, eq=False)
class IdleBlocks:
    """The idle recordings cut into blocks, for resampling the idle fuelling (sums per block)."""

    fuel_sum_kg_s: np.ndarray
    """Sum of the fuel-flow samples of each block [kg/s]."""
    samples: np.ndarray
    """Samples in each block."""


class CalibrationDesign:
    """The per-test normal equations of every surface of a calibration.

    :param calibration: the calibration to refit.
    :param idle_block_s: length of the blocks the idle recordings are resampled in [s].
    """

    def __init__(self, calibration: Calibration, idle_block_s: float = 5.0) -> None:
        self.calibration = calibration
        vehicle = calibration.vehicle
        self.vehicle = vehicle
        self.gears = sorted(calibration.gears)
        self.mapped = calibration.mapped_gears
        self.extrapolated = calibration.extrapolated_gears
        direction = calibration.selection_settings.direction
        blocks: list[RampBlock] = []
        seen: set[int] = set()
        for g in self.mapped:
            for sel in calibration.gears[g].selections:
                if id(sel) in seen:
                    continue
                seen.add(id(sel))
                blocks.append(RampBlock(gear=g, setpoint_kmh=round(sel.test.setpoint_m_s * KMH_PER_M_S, 1),
                                        source=sel.test.label,
                                        sets=tuple(point_sets([sel], direction))))
        self.blocks = blocks
        self.test_gear = np.array([b.gear for b in blocks], dtype=int)
        self.test_setpoint_kmh = np.array([b.setpoint_kmh for b in blocks])
        self.sets = len(blocks[0].sets) if blocks else 1
        ratio = {g: vehicle.overall_ratio(g) for g in self.gears}
        self._ratio = ratio
        self.scale: dict[int, np.ndarray] = {}
        self.gram: dict[int, np.ndarray] = {}
        self.rhs: dict[int, np.ndarray] = {}
        for e in self.gears:
            carried = [[self.carry(b.gear, e, v, f) + (y,) for v, f, y in b.sets] for b in blocks]
            stacked = np.concatenate([design_matrix(v, f) for sets in carried for v, f, _ in sets])
            scale = np.max(np.abs(stacked), axis=0)
            scale[scale == 0] = 1.0
            gram = np.zeros((len(blocks), self.sets, COEFFICIENTS, COEFFICIENTS))
            rhs = np.zeros((len(blocks), self.sets, COEFFICIENTS))
            for t, sets in enumerate(carried):
                for k, (v, f, y) in enumerate(sets):
                    x = design_matrix(v, f) / scale
                    gram[t, k] = x.T @ x
                    rhs[t, k] = x.T @ y
            self.scale[e], self.gram[e], self.rhs[e] = scale, gram, rhs
        self.idle = _idle_blocks(calibration, idle_block_s)

    # ------------------------------------------------------------------ geometry
    def carry(self, source: int, target: int, speed_m_s, force_n) -> tuple[np.ndarray, np.ndarray]:
        """Road speed [m/s] and force [N] in gear ``target`` at the engine speed and net torque that
        ``speed_m_s`` and ``force_n`` give in gear ``source``."""
        r_s, r_t = self._ratio[source], self._ratio[target]
        return np.asarray(speed_m_s) * r_s / r_t, np.asarray(force_n) * r_t / r_s

    def members(self, gear: int) -> np.ndarray:
        """Tests the calibration fitted ``gear``'s surface to (its own, or every mapped test)."""
        if gear in self.mapped:
            return self.test_gear == gear
        return np.isin(self.test_gear, self.mapped)

    # ------------------------------------------------------------------ refits
    def solve(self, gear: int, weights: np.ndarray) -> np.ndarray:
        """SI coefficients of ``gear``'s surface refitted with test ``weights`` (R, tests) → (R, 6).

        Tests with weight 0 do not count; the caller decides which tests belong to the fit."""
        w = np.atleast_2d(np.asarray(weights, dtype=float))
        gram = np.einsum("rt,tkij->rkij", w, self.gram[gear])
        rhs = np.einsum("rt,tki->rki", w, self.rhs[gear])
        coef = np.linalg.solve(gram, rhs[..., None])[..., 0]
        return coef.mean(axis=1) / self.scale[gear]

    def coefficients(self, weights: np.ndarray) -> dict[int, np.ndarray]:
        """Every gear's surface refitted with test ``weights`` (R, tests): gear → (R, 6) SI coefficients."""
        w = np.atleast_2d(np.asarray(weights, dtype=float))
        return {g: self.solve(g, w * self.members(g)) for g in self.gears}

    def point_coefficients(self) -> dict[int, np.ndarray]:
        """The calibration's own coefficients (gear → (6,) SI)."""
        return {g: np.asarray(self.calibration.gears[g].coefficients_si, dtype=float) for g in self.gears}

    # ------------------------------------------------------------------ replicates
    def bootstrap_weights(self, rng: np.random.Generator, replicates: int) -> np.ndarray:
        """Bayesian-bootstrap weights of the ramp tests (R, tests): independent Exp(1), i.e. Dirichlet(1, …, 1)
        up to a common factor, which a least-squares fit does not see."""
        return rng.exponential(1.0, size=(replicates, len(self.blocks)))

    def idle_replicates(self, rng: np.random.Generator, replicates: int) -> np.ndarray:
        """Idle fuelling of each replicate [kg/s] (R,): the idle recordings' blocks Bayesian-bootstrapped,
        or the calibration's value for every replicate where it was given rather than measured."""
        point = self.calibration.idle_fuel_kg_s
        if self.idle is None:
            return np.full(replicates, point)
        w = rng.exponential(1.0, size=(replicates, len(self.idle.samples)))
        return (w @ self.idle.fuel_sum_kg_s) / (w @ self.idle.samples)


def _idle_blocks(calibration: Calibration, block_s: float) -> IdleBlocks | None:
    """The idle recordings in blocks of ``block_s``; None where the idle fuelling was given."""
    if not calibration.idle_tests or not calibration.idle_source.startswith("mean of the idle"):
        return None
    sums, counts = [], []
    for test in calibration.idle_tests:
        fuel = np.asarray(test.fuel_kg_s, dtype=float)
        step = float(np.median(np.diff(test.time_s))) if len(test.time_s) > 1 else 1.0
        size = max(1, int(round(block_s / step)))
        for start in range(0, len(fuel), size):
            part = fuel[start:start + size]
            sums.append(float(part.sum()))
            counts.append(len(part))
    return IdleBlocks(fuel_sum_kg_s=np.array(sums), samples=np.array(counts, dtype=float))
