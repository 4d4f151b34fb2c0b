"""The dossier's drivability limits: which ones a schedule misses, and why, in words (results and verdict)."""

from __future__ import annotations


def limit_misses(constraints, post_upshift_rpm: float | None, reserve_min_nm: float | None) -> list[tuple]:
    """The dossier's drivability limits a schedule misses: (``"post_upshift"`` [rpm] or ``"torque_reserve"``
    [N·m], the schedule's value, the limit)."""
    misses = []
    if constraints.min_post_upshift_rpm is not None and post_upshift_rpm is not None \
            and post_upshift_rpm < constraints.min_post_upshift_rpm - 1e-6:
        misses.append(("post_upshift", post_upshift_rpm, constraints.min_post_upshift_rpm))
    if constraints.min_torque_reserve_Nm is not None and reserve_min_nm is not None \
            and reserve_min_nm < constraints.min_torque_reserve_Nm:
        misses.append(("torque_reserve", reserve_min_nm, constraints.min_torque_reserve_Nm))
    return misses


def constraint_violations(constraints, infeasible: int, post_upshift_rpm: float | None,
                          reserve_min_nm: float | None) -> list[str]:
    """Why a schedule misses the dossier's drivability limits (empty when it meets them)."""
    violations = [f"{infeasible} infeasible samples"] if infeasible else []
    for kind, value, limit in limit_misses(constraints, post_upshift_rpm, reserve_min_nm):
        violations.append(f"post-upshift engine speed {value:.0f} rpm < {limit:g} rpm" if kind == "post_upshift"
                          else f"torque reserve {value:.1f} N·m < {limit:g} N·m")
    return violations
