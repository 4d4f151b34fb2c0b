"""``gsi-assess gtr15``: run GTR 15 Annex 2 gear calculations on cases in the reference layout.

``gsi-assess gtr15 --cases DIR [--case N ...] --csv`` prints ``case,time_s,gear``
for every second of every selected case (gear 0 = neutral, as in the reference
outputs). Without ``--csv`` it prints one summary line per case.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TextIO

from gsi_assess.errors import UserError

__all__ = ["register_cli", "run"]


def register_cli(subparsers: "argparse._SubParsersAction[argparse.ArgumentParser]") -> None:
    """Add the ``gtr15`` subcommand to an argparse ``subparsers`` object."""
    p = subparsers.add_parser(
        "gtr15",
        help="WLTP (GTR 15 Annex 2) gears of manual-gearbox vehicles for cases in the reference layout",
        description=(
            "Compute the UN GTR 15 Annex 2 gear for every second of each case in DIR, a directory "
            "in the reference 'matlab/src' layout."),
    )
    p.add_argument("--cases", required=True, type=Path, metavar="DIR",
                   help="directory holding case.txt, vehicle.txt, engine.txt, gearbox.txt, trace.txt, "
                        "phase.txt, scale.txt")
    p.add_argument("--case", type=int, action="append", metavar="N", dest="case_numbers",
                   help="only case N (repeat for several); default: all cases")
    p.add_argument("--csv", action="store_true",
                   help="print case,time_s,gear for every second (gear 0 = neutral)")
    p.set_defaults(handler=run)


def run(args: argparse.Namespace, out: TextIO | None = None) -> int:
    """Run the ``gtr15`` subcommand; returns the exit code. Raises UserError for user errors."""
    from .algorithm import calculate_gears
    from .cases import load_cases

    out = out or sys.stdout
    numbers = getattr(args, "case_numbers", None)
    if numbers:
        bad = [n for n in numbers if n < 1]
        if bad:
            raise UserError(f"case numbers start at 1, got {bad[0]}", field="--case")
    cases = load_cases(args.cases, only=numbers)
    if not cases:
        raise UserError("case.txt holds no case", file=Path(args.cases) / "case.txt")
    order = list(dict.fromkeys(numbers)) if numbers else list(cases)
    if args.csv:
        out.write("case,time_s,gear\n")
    for no in order:
        case = cases[no]
        try:
            res = calculate_gears(case.vehicle, case.trace_kmh, case.phase_lengths_s, case.settings)
        except UserError as exc:
            raise UserError(f"case {no}: {exc.message}", file=exc.file or Path(args.cases) / "case.txt",
                            field=exc.field, line=exc.line, hint=exc.hint) from None
        if args.csv:
            prefix = f"{no},"
            out.write("".join(f"{prefix}{t},{int(g)}\n" for t, g in enumerate(res.gears.tolist())))
        else:
            out.write(
                f"case {no} (vehicle {case.vehicle_no}, {case.cycle_class}): {len(res.gears)} s, "
                f"average gear {res.average_gear:.4f}, sum v*gear {res.v_x_gear_sum:.1f}, "
                f"v_max {res.v_max_cycle_kmh:.1f} km/h, n_max {res.n_max_rpm:.2f} rpm, "
                f"ng_vmax {res.ng_vmax}\n")
    return 0
