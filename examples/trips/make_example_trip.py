"""Write the synthetic recorded trip of this folder: trip_10hz.csv and trip_1hz.csv.

Run from the repository root:  python examples/trips/make_example_trip.py

The trip is made up, not measured (see README.md here):

* the route: the Low and Medium phases of WLTC class 3b (t = 0 ... 1022 s) from
  gsi-assess's own cycles/wltc_class3b.csv, made smooth between its 1-Hz points with
  the modified Akima cubic (scipy's ``Akima1DInterpolator``, method ``makima``; any dip
  below 0 km/h next to a stop is cut off). Deliberately not the PCHIP cubic that
  ``load_trip`` resamples with, so the 1-Hz file does not reproduce the 10-Hz one by
  construction;
* the driver: follows that trace with a slowly varying speed deviation of up to
  about ±3 % (three sinusoids, periods 23, 47 and 89 s; standstill stays 0);
* the road: a rolling grade of up to about ±3.5 %, a function of the distance
  driven (so it stands still when the car does);
* the logger: reads speed to 0.01 km/h and grade to 0.01 %; the 10-Hz file has
  every sample of the 10-Hz truth, the 1-Hz file every tenth of them.

The output is deterministic (no random numbers), so re-running it reproduces the
files byte for byte.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.interpolate import Akima1DInterpolator

from gsi_assess.cycle_data import load_csv_cycle

HERE = Path(__file__).resolve().parent
END_S = 1022
"""End of WLTC class 3b Medium phase [s]."""


def truth(hz: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Time [s], speed [km/h] and grade [%] of the trip at ``hz``."""
    cycle = load_csv_cycle("wltc_class3b")
    keep = cycle.time_s <= END_S
    route = Akima1DInterpolator(cycle.time_s[keep], cycle.speed_kmh[keep], method="makima")
    time = np.arange(END_S * hz + 1) / hz
    deviation = (0.015 * np.sin(2 * np.pi * time / 23.0 + 0.4)
                 + 0.010 * np.sin(2 * np.pi * time / 47.0 + 2.1)
                 + 0.008 * np.sin(2 * np.pi * time / 89.0 + 4.0))
    speed = np.maximum(route(time), 0.0) * (1.0 + deviation)
    distance_m = np.concatenate(([0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) / 3.6 / hz)))
    grade = 2.5 * np.sin(2 * np.pi * distance_m / 1500.0) + 1.0 * np.sin(2 * np.pi * distance_m / 430.0 + 1.0)
    return time, speed, grade


def write(path: Path, time, speed, grade, hz: int) -> None:
    with open(path, "w", newline="\n", encoding="utf-8") as handle:
        handle.write(f"# Synthetic recorded trip at {hz} Hz, made by make_example_trip.py (see README.md): not a\n"
                     "# measurement. Route: WLTC class 3b Low + Medium; driver deviation up to about 3 %;\n"
                     "# rolling road grade in percent, positive uphill.\n")
        handle.write("time_s,speed_kmh,grade_pct\n")
        for t, v, g in zip(time, speed, grade):
            handle.write(f"{t:.1f},{v:.2f},{g:.2f}\n")


def main() -> None:
    time, speed, grade = truth(10)
    write(HERE / "trip_10hz.csv", time, speed, grade, 10)
    write(HERE / "trip_1hz.csv", time[::10], speed[::10], grade[::10], 1)


if __name__ == "__main__":
    main()
