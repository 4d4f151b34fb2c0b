"""The error of the model's form, measured on the ramp data by its lack of fit and by cross-validation.

The scatter of the data (the bootstrap of :mod:`.refit`) says how much the surfaces would move
with other tests of the same kind; it says nothing about how well a quadratic surface can follow
the engine, nor about the extrapolated gears, whose surfaces rest on an assumption (fuel rate a
function of engine speed and net torque alone). Both are measured here, per gear, as a relative
**error field** over road speed and force, (model − data) / model:

mapped gears — lack of fit inside, leave-one-set-point-out beyond
    At every speed set-point the field is the surface's misfit to that set-point's points,
    averaged in force bins (where there are data, the surface's error is its misfit to them);
    between set-points it is interpolated linearly in speed, within a set-point linearly in force.
    Beyond the outermost set-points the surface extrapolates: there the field is the error of
    predicting the outermost set-point from the others (the surface refitted without it), placed
    one set-point spacing beyond the edge, where the full surface is as far from its data as the
    refitted one was. Beyond that it is held constant. The cross-validation needs 4 set-points
    (3 remain); with 3 the field is the lack of fit alone, held constant beyond the edges.

extrapolated gears — leave one mapped gear out
    A mapped gear h is extrapolated from the other mapped gears exactly as the calibration
    extrapolates the unmapped ones, and compared with h's own points. The relative errors, in
    h's road speed and force (i.e. at h's engine speeds and net torques), are the field applied
    to an extrapolated gear e at the same engine speed and net torque, using the mapped gear at
    the edge e lies beyond (the lowest mapped gear for gears below, the highest for gears above,
    the nearer neighbour for a gear in between) and multiplied by the number of gear steps from
    that edge (an extrapolation two gears out is taken to err twice as much). Needs two mapped
    gears.

Each field is one realisation of the surface's error, of the size and shape the data show. It is
applied to one gear at a time and to every schedule alike (paired), so an error that every
schedule meets at the same operating points cancels in the saving and one that only some
schedules meet does not; the gears' contributions are combined as independent
(root-sum-square), since the sign of one gear's error is not taken to say anything about
another's.

What no field can show is an error the data share with the model: a bias of the measurement
itself (e.g. the fuel signal's dynamics at low load, which averaging the ramps cancels only to
first order). That is listed among what the intervals do not cover.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..models.quadratic import design_matrix
from ..units import KMH_PER_M_S
from .refit import CalibrationDesign

FORCE_BINS = 20
"""Force bins per set-point the out-of-sample errors are averaged in (points are already bins for direction
'average'; for sample directions this averages the noise out)."""

MIN_SETPOINTS_FOR_CV = 4
"""Set-points a mapped gear needs for leave-one-set-point-out: the refit keeps at least 3."""


@dataclass(frozen=True, eq=False)
class ErrorField:
    """Relative error of a surface (model − data) / model as a function of road speed and force in one gear."""

    gear: int
    """The gear whose road speed and force the field is expressed in."""
    setpoints_m_s: np.ndarray
    """Speed set-points, increasing [m/s]."""
    force_n: tuple[np.ndarray, ...]
    """Per set-point: force of each (binned) point, increasing [N]."""
    relative: tuple[np.ndarray, ...]
    """Per set-point: relative error at each of those forces [-]."""

    def at(self, speed_m_s: np.ndarray, force_n: np.ndarray) -> np.ndarray:
        """The relative error at road speeds [m/s] and forces [N] in :attr:`gear` (linear, held beyond the data)."""
        speed = np.asarray(speed_m_s, dtype=float)
        force = np.asarray(force_n, dtype=float)
        values = np.stack([np.interp(force, f, r) for f, r in zip(self.force_n, self.relative)])
        if len(self.setpoints_m_s) == 1:
            return values[0]
        position = np.interp(speed, self.setpoints_m_s, np.arange(len(self.setpoints_m_s), dtype=float))
        lower = np.minimum(np.floor(position).astype(int), len(self.setpoints_m_s) - 2)
        frac = position - lower
        cols = np.arange(speed.size)
        flat_lower = values.reshape(len(self.setpoints_m_s), -1)[lower.ravel(), cols]
        flat_upper = values.reshape(len(self.setpoints_m_s), -1)[lower.ravel() + 1, cols]
        return (flat_lower * (1.0 - frac.ravel()) + flat_upper * frac.ravel()).reshape(speed.shape)

    def rms(self) -> float:
        """Root-mean-square of the relative errors over every point [-] (a summary for the results)."""
        allrel = np.concatenate(self.relative)
        return float(np.sqrt(np.mean(allrel ** 2))) if allrel.size else 0.0


def _binned(force: np.ndarray, relative: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mean relative error in up to :data:`FORCE_BINS` equally populated force bins, by increasing force."""
    order = np.argsort(force, kind="stable")
    force, relative = force[order], relative[order]
    if len(force) <= FORCE_BINS:
        return force, relative
    groups = np.array_split(np.arange(len(force)), FORCE_BINS)
    return (np.array([force[g].mean() for g in groups]), np.array([relative[g].mean() for g in groups]))


def _points(design: CalibrationDesign, tests: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All points (speed, force, fuel) of the tests selected by the boolean mask ``tests``, every set."""
    parts = [pts for b, keep in zip(design.blocks, tests) if keep for pts in b.sets]
    return tuple(np.concatenate([p[k] for p in parts]) for k in range(3))


def _field(design: CalibrationDesign, gear: int, predict, reference: np.ndarray) -> ErrorField:
    """The error field of ``predict`` (set-point mask → SI coefficients) against gear ``gear``'s own points,
    relative to ``reference`` coefficients (the calibrated surface)."""
    setpoints = sorted(set(design.test_setpoint_kmh[design.test_gear == gear]))
    forces, rels = [], []
    for sp in setpoints:
        held_out = (design.test_gear == gear) & (design.test_setpoint_kmh == sp)
        coef = predict(held_out)
        v, f, y = _points(design, held_out)
        x = design_matrix(v, f)
        model = x @ reference
        f_bin, r_bin = _binned(f, (x @ coef - y) / model)
        forces.append(f_bin)
        rels.append(r_bin)
    return ErrorField(gear=gear, setpoints_m_s=np.array(setpoints) / KMH_PER_M_S, force_n=tuple(forces), relative=tuple(rels))


def _fold_error(design: CalibrationDesign, gear: int, setpoint_kmh: float, reference: np.ndarray):
    """Binned (force, relative error) of predicting one set-point of ``gear`` from its other set-points."""
    own = design.test_gear == gear
    held_out = own & (design.test_setpoint_kmh == setpoint_kmh)
    coef = design.solve(gear, (own & ~held_out).astype(float))[0]
    v, f, y = _points(design, held_out)
    x = design_matrix(v, f)
    return _binned(f, (x @ coef - y) / (x @ reference))


def setpoint_field(design: CalibrationDesign, gear: int) -> tuple[ErrorField, bool]:
    """Error field of mapped ``gear``: lack of fit at its set-points, and (with 4 or more set-points) the
    leave-the-edge-set-point-out error one spacing beyond each edge. Returns (field, edges cross-validated)."""
    reference = design.point_coefficients()[gear]
    fit = _field(design, gear, lambda held_out: reference, reference)
    setpoints = sorted(set(design.test_setpoint_kmh[design.test_gear == gear]))
    if len(setpoints) < MIN_SETPOINTS_FOR_CV:
        return fit, False
    low = _fold_error(design, gear, setpoints[0], reference)
    high = _fold_error(design, gear, setpoints[-1], reference)
    speeds = [2 * setpoints[0] - setpoints[1], *setpoints, 2 * setpoints[-1] - setpoints[-2]]
    return ErrorField(gear=gear, setpoints_m_s=np.array(speeds) / KMH_PER_M_S,
                      force_n=(low[0], *fit.force_n, high[0]), relative=(low[1], *fit.relative, high[1])), True


def gear_field(design: CalibrationDesign, gear: int) -> ErrorField | None:
    """Leave-one-gear-out error field of mapped ``gear``: extrapolated from the other mapped gears and
    compared with its own points (None with a single mapped gear)."""
    others = np.isin(design.test_gear, [g for g in design.mapped if g != gear])
    if not others.any():
        return None
    coef = design.solve(gear, others.astype(float))[0]
    reference = design.point_coefficients()[gear]
    return _field(design, gear, lambda held_out: coef, reference)


@dataclass(frozen=True, eq=False)
class GearErrorModel:
    """How the model-form error of one gear is obtained, and the field that gives it."""

    gear: int
    kind: str
    """``mapped`` or ``extrapolated``."""
    method: str
    """How the field was measured, in words (for results and the report)."""
    field: ErrorField | None
    """None where the error cannot be measured (the reason is :attr:`missing`)."""
    source_gear: int | None = None
    """Extrapolated gears: the mapped gear whose leave-one-gear-out field is used."""
    steps: int = 1
    """Extrapolated gears: gear steps from the mapped edge (the field is multiplied by it)."""
    missing: str = ""

    def relative_error(self, design: CalibrationDesign, speed_m_s: np.ndarray, force_n: np.ndarray) -> np.ndarray:
        """Relative error [-] of this gear's surface at its road speeds [m/s] and forces [N] (0 where unmeasured)."""
        if self.field is None:
            return np.zeros(np.shape(speed_m_s))
        v, f = design.carry(self.gear, self.field.gear, speed_m_s, force_n)
        return self.steps * self.field.at(v, f)


def error_models(design: CalibrationDesign) -> dict[int, GearErrorModel]:
    """The model-form error model of every gear of the calibration."""
    out: dict[int, GearErrorModel] = {}
    for g in design.mapped:
        field, edges = setpoint_field(design, g)
        count = len(set(design.test_setpoint_kmh[design.test_gear == g]))
        method = f"lack of fit at its {count} speed set-points"
        out[g] = GearErrorModel(
            gear=g, kind="mapped", field=field,
            method=method + ("; beyond them, the error of predicting the outermost set-point from the others"
                             if edges else ""),
            missing="" if edges else (f"only {count} speed set-points: leaving the outermost out leaves too few to "
                                      f"fit a surface quadratic in speed, so the error beyond them is not measured "
                                      f"(the lack of fit at the edge is held)"))
    mapped = design.mapped
    leave_gear = {h: gear_field(design, h) for h in mapped} if len(mapped) > 1 else {}
    for e in design.extrapolated:
        if not leave_gear:
            out[e] = GearErrorModel(gear=e, kind="extrapolated", field=None, method="leave one mapped gear out",
                                    missing="only one gear is mapped: no mapped gear can be left out to measure "
                                            "how well an extrapolation predicts it")
            continue
        if e < mapped[0]:
            source, steps = mapped[0], mapped[0] - e
        elif e > mapped[-1]:
            source, steps = mapped[-1], e - mapped[-1]
        else:
            below = max(g for g in mapped if g < e)
            above = min(g for g in mapped if g > e)
            source, steps = (below, e - below) if e - below <= above - e else (above, above - e)
        others = ", ".join(str(g) for g in mapped if g != source)
        out[e] = GearErrorModel(
            gear=e, kind="extrapolated", field=leave_gear[source], source_gear=source, steps=steps,
            method=(f"gear {source} extrapolated from gear(s) {others} and compared with its own data, at the same "
                    f"engine speed and net torque" + (f", times {steps} gear steps" if steps > 1 else "")))
    return dict(sorted(out.items()))
