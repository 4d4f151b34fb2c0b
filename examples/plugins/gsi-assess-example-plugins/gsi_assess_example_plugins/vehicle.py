"""Vehicle plugin: a vehicle a dossier names (``vehicle: example-car``) instead of describing it.

``load()`` returns the dossier's own ``vehicle`` and ``model`` sections (validated by gsi-assess
exactly like inline ones). Relative file names in them — here the ``lookup`` backend's fuel map
``data/fuel_map.csv`` — are **package resources** of this package: gsi-assess finds them inside the
installed package and records them in results.json as ``{"package": ..., "path": ..., "sha256": ...}``.
"""

from __future__ import annotations

import yaml

from gsi_assess import VehicleSpec, hookimpl, plugin_resource

from . import PACKAGE


def load_example_car() -> dict:
    """The ``vehicle`` and ``model`` sections of ``example_car.yaml``, in dossier format."""
    return yaml.safe_load(plugin_resource(PACKAGE, "example_car.yaml").read_text())


@hookimpl
def gsi_assess_vehicles():
    return [VehicleSpec(
        name="example-car",
        load=load_example_car,
        description="compact car with the VW 1.9 TDI 66 kW; MEASURED fuel map (ORNL, a subset); body assumed",
        package=PACKAGE,
    )]
