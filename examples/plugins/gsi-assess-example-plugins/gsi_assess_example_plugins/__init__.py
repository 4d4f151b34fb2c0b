"""The gsi-assess plugin-author kit: one minimal, complete example of every kind of plugin.

Each module is one plugin (one entry point in ``pyproject.toml``) and contributes one item through
one hook; ``docs/plugins.md`` of gsi-assess walks through them:

============  ========================  =====================  ==========================================
module        hook                      item                   the dossier names it in
============  ========================  =====================  ==========================================
``vehicle``   ``gsi_assess_vehicles``   ``example-car``        ``vehicle``
``cycle``     ``gsi_assess_cycles``     ``hill_loop``          ``cycles[].name``
``backend``   ``gsi_assess_vehicle_     ``willans``            ``model.backend`` (here in
              models``                                         ``compare_models[].model.backend``)
``shift``     ``gsi_assess_shift_       ``rpm_band``           ``schedules[].strategy``
              strategies``
``search``    ``gsi_assess_search_      ``random_thresholds``  ``search[].strategy``
              strategies``
``writer``    ``gsi_assess_report_      ``schedule_csv``       ``outputs.writers``
              writers``
``driver``    ``gsi_assess_driver_      ``glance``             ``driver_response.model``
              models``
============  ========================  =====================  ==========================================

``data/`` holds the package resources (the vehicle's fuel map, the cycle's waypoints) with their
provenance note ``data/SOURCES.md``; ``examples/plugins/dossier.yaml`` of gsi-assess uses every item.
"""

__version__ = "0.1.0"

PACKAGE = __name__
"""Import name of this package: the package every resource of the kit is read from."""
