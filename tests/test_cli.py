"""The command line as a user meets it: every subcommand answers --help and --version, labels read
as English, unknown plugin names point at their dossier line, the docs name every command and the
examples' commands run as written after the quick start."""

from __future__ import annotations

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from gsi_assess import __version__
from gsi_assess.cli import _subcommand_parsers, build_parser, main

REPO = Path(__file__).resolve().parents[1]
README = REPO / "README.md"


def _command_paths() -> list[tuple[str, ...]]:
    """Every command path, e.g. ('run',), ('dyno', 'map')."""
    paths = []

    def walk(parser, prefix):
        for action in parser._actions:
            if action.__class__.__name__ == "_SubParsersAction":
                for name, child in action.choices.items():
                    paths.append((*prefix, name))
                    walk(child, (*prefix, name))

    walk(build_parser(), ())
    return paths


COMMANDS = _command_paths()


def test_the_command_list_is_complete():
    assert {("run",), ("validate",), ("plugins",), ("cycle",), ("schema",), ("gtr15",), ("keygen",),
            ("verify",), ("dyno",), ("dyno", "simulate"), ("dyno", "map"), ("calibrate",), ("batch",)} <= set(COMMANDS)


@pytest.mark.parametrize("path", COMMANDS, ids=" ".join)
def test_every_subcommand_prints_its_version(path, capsys):
    with pytest.raises(SystemExit) as exc:
        main([*path, "--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"gsi-assess {__version__}"


@pytest.mark.parametrize("path", COMMANDS, ids=" ".join)
def test_every_subcommand_prints_its_help(path, capsys):
    with pytest.raises(SystemExit) as exc:
        main([*path, "--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith(f"usage: gsi-assess {' '.join(path)}") and "--version" in out


def test_every_parser_has_the_common_options():
    for parser in (build_parser(), *_subcommand_parsers(build_parser())):
        assert "--version" in parser._option_string_actions, parser.prog


@pytest.mark.parametrize("argv, expected", [
    (["d.yaml"], ["run", "d.yaml"]),
    (["-v", "d.yaml", "-o", "out"], ["-v", "run", "d.yaml", "-o", "out"]),
    (["--quiet", "d.yaml"], ["--quiet", "run", "d.yaml"]),
    (["-v", "run", "d.yaml"], ["-v", "run", "d.yaml"]),
    (["validate", "d.yaml"], ["validate", "d.yaml"]),
])
def test_a_bare_dossier_means_run_also_after_the_top_level_flags(argv, expected):
    from gsi_assess.cli import _normalise

    parser = build_parser()
    assert _normalise(argv, parser) == expected
    assert parser.parse_args(expected).handler


def test_plugins_listing_uses_english_plurals(capsys):
    assert main(["plugins"]) == 0
    out = capsys.readouterr().out
    assert "shift strategies (" in out and "search strategies (" in out and "vehicle-model backends (" in out
    assert "strategys" not in out


def test_verify_help_shows_trust_as_required(capsys):
    with pytest.raises(SystemExit):
        main(["verify", "--help"])
    usage = capsys.readouterr().out.split("\n\n")[0]
    assert "--trust ROOT.pem" in usage and "[--trust" not in usage


# ----------------------------------------------------------------------------- unknown names

SMALL_DOSSIER = """\
format: gsi-assess-dossier
format_version: 1
assessment:
  report_number: CLI-1
  authority: A
  technical_service: T
  manufacturer: M
  vehicle: {make: Citroen, type: Berlingo}
  report_date: 2026-12-12
vehicle: berlingo
cycles:
  - name: nedc_automatic
    hz: 1
schedules:
  - name: STD
    strategy: r83
  - name: C
    strategy: speed_thresholds
    upshift_kmh: [19.3, 30.0, 36.9, 50.0]
search:
  - strategy: dp
outputs:
  writers: [json]
"""


@pytest.mark.parametrize("old, new, line, field, kind", [
    ("vehicle: berlingo", "vehicle: berlingoo", 10, "vehicle", "vehicle"),
    ("  - name: nedc_automatic", "  - name: nedc_automatik", 12, "cycles[0].name", "cycle"),
    ("    strategy: speed_thresholds", "    strategy: speed_threshold", 18, "schedules[1].strategy", "shift strategy"),
    ("  - strategy: dp", "  - strategy: dq", 21, "search[0].strategy", "search strategy"),
    ("  writers: [json]", "  writers: [json, htm]", 23, "outputs.writers[1]", "report writer"),
])
def test_unknown_plugin_name_names_file_line_and_field(tmp_path, capsys, registry, old, new, line, field, kind):
    assert SMALL_DOSSIER.splitlines()[line - 1].startswith(old.split(":")[0])
    path = tmp_path / "dossier.yaml"
    path.write_text(SMALL_DOSSIER.replace(old, new, 1), encoding="utf-8")
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"gsi-assess: error: {path}:{line}: {field}: unknown {kind} ")
    assert "installed: " in err and "Traceback" not in err


def test_the_small_dossier_is_valid(tmp_path, capsys, registry):
    path = tmp_path / "dossier.yaml"
    path.write_text(SMALL_DOSSIER, encoding="utf-8")
    assert main(["validate", str(path)]) == 0


# ----------------------------------------------------------------------------- documentation

def _readme_command_table() -> str:
    text = README.read_text(encoding="utf-8")
    start = text.index("## Command line")
    return text[start:text.index("\n## ", start + 3)]


@pytest.mark.parametrize("path", COMMANDS, ids=" ".join)
def test_readme_documents_every_command(path):
    assert f"`gsi-assess {' '.join(path)}" in _readme_command_table()


def _bash_blocks(path: Path) -> list[str]:
    return re.findall(r"```bash\n(.*?)```", path.read_text(encoding="utf-8"), flags=re.S)


EXAMPLE_READMES = sorted((REPO / "examples").rglob("README.md"))


def _example_commands() -> list[tuple[str, str]]:
    found = []
    for readme in EXAMPLE_READMES:
        for block in _bash_blocks(readme):
            for line in block.splitlines():
                command = line.split("  #")[0].strip()
                if command:
                    found.append((str(readme.relative_to(REPO)), command))
    return found


@pytest.mark.parametrize("readme, command", _example_commands())
def test_example_commands_use_the_quick_start_environment(readme, command):
    # The quick start installs into .venv and never activates it: a bare `python` or `gsi-assess`
    # would be the system's (or missing).
    program = shlex.split(command)[0]
    assert program in (".venv/bin/python", ".venv/bin/gsi-assess"), f"{readme}: {command}"


@pytest.mark.parametrize("readme, command", [c for c in _example_commands() if c[1].startswith(".venv/bin/gsi-")])
def test_example_gsi_assess_commands_parse(readme, command):
    argv = shlex.split(command)[1:]
    parser = build_parser()
    from gsi_assess.cli import _normalise

    args = parser.parse_args(_normalise(argv, parser))
    assert args.handler


def test_fleet_readme_runs_as_written_after_the_quick_start(tmp_path):
    """The first block of the fleet README, run verbatim in a checkout whose .venv is this environment."""
    import shutil

    shutil.copytree(REPO / "examples" / "fleet", tmp_path / "examples" / "fleet",
                    ignore=shutil.ignore_patterns("generated"))
    bindir = tmp_path / ".venv" / "bin"
    bindir.mkdir(parents=True)
    for name, target in (("python", sys.executable), ("gsi-assess", str(Path(sys.executable).with_name("gsi-assess")))):
        (bindir / name).write_text(f'#!/bin/sh\nexec "{target}" "$@"\n')
        (bindir / name).chmod(0o755)
    first = _bash_blocks(REPO / "examples" / "fleet" / "README.md")[0].splitlines()
    generate = next(line for line in first if "make_fleet.py" in line)
    done = subprocess.run(["bash", "-c", generate], cwd=tmp_path, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    fleet = tmp_path / "examples" / "fleet" / "generated" / "fleet.yaml"
    assert fleet.is_file()
    batch = next(line for line in first if " batch " in line)
    assert "examples/fleet/generated/fleet.yaml" in batch  # the batch line reads what the generator wrote


def _marked_block(marker: str) -> str:
    text = README.read_text(encoding="utf-8")
    after = text[text.index(f"<!-- {marker} -->"):]
    return re.search(r"```bash\n(.*?)```", after, flags=re.S).group(1)


def test_readme_lists_the_system_libraries_and_ci_installs_them_the_same_way():
    packages = _marked_block("system-packages").split()
    # WeasyPrint: Pango and HarfBuzz's subsetter; the signed-report tests: pdfsig/pdftoppm
    assert {"libpango-1.0-0", "libpangoft2-1.0-0", "libharfbuzz-subset0", "poppler-utils"} <= set(packages)
    ci = (REPO / ".ci" / "run").read_text(encoding="utf-8")
    assert "extract system-packages" in ci and 'bash -c "$packages_cmd"' in ci
