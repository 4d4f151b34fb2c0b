"""A run imports only what it uses: results.json alone needs no PDF, plotting or statistics stack."""

from __future__ import annotations

import json
import subprocess
import sys

DOSSIER = """format: gsi-assess-dossier
format_version: 1
assessment:
  report_number: IMPORTS
  authority: test
  technical_service: test
  laboratory: test
  manufacturer: test
  vehicle: {make: Citroen, type: Berlingo, variant: test, version: test, category: N1}
  report_date: 2026-12-12
vehicle: berlingo
cycles:
  - {name: nedc_automatic, hz: 1}
baseline: STD
schedules:
  - {name: STD, strategy: r83}
  - {name: C, strategy: speed_thresholds, upshift_kmh: [19.3, 30.0, 36.9, 50.0]}
search:
  - {strategy: grid, center_kmh: [15.1, 32.7, 50.1, 68.5], step_rpm: 100, fine_step_kmh: null}
  - {strategy: dp}
outputs:
  writers: [json]
"""

HEAVY = ("weasyprint", "pyhanko", "matplotlib", "scipy.stats", "jinja2", "pymoo", "dask", "distributed")

PROBE = """
import json, sys
from gsi_assess.cli import main
code = main([sys.argv[1], "-o", sys.argv[2]])
heavy = sorted(m for m in sys.modules if any(m == h or m.startswith(h + ".") for h in json.loads(sys.argv[3])))
print(json.dumps({"code": code, "heavy": heavy}))
"""


def test_a_json_only_run_imports_no_pdf_plotting_or_statistics_stack(tmp_path):
    dossier = tmp_path / "dossier.yaml"
    dossier.write_text(DOSSIER, encoding="utf-8")
    out = subprocess.run([sys.executable, "-c", PROBE, str(dossier), str(tmp_path / "out"), json.dumps(HEAVY)],
                         capture_output=True, text=True, timeout=600, check=False)
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout.strip().splitlines()[-1])
    assert report["code"] == 0 and (tmp_path / "out" / "results.json").is_file()
    assert report["heavy"] == []


def test_the_recorded_environment_gives_the_versions_importlib_metadata_gives():
    from importlib.metadata import PackageNotFoundError, version

    from gsi_assess.pipeline import DEPENDENCIES, _environment

    recorded = _environment()
    for name in DEPENDENCIES:
        try:
            expected = version(name)
        except PackageNotFoundError:
            expected = "not installed"
        assert recorded[name] == expected, name


def test_names_and_versions_read_from_the_metadata_head_are_importlib_metadatas():
    from importlib.metadata import distributions

    from gsi_assess.distributions import name_and_version

    for dist in distributions():
        assert name_and_version(dist) == (dist.name, dist.version)
