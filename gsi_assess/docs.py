"""Reference documentation generated from the models, so README.md cannot drift from the code.

``python -m gsi_assess.docs`` prints the dossier and results references that
README.md carries between its ``<!-- BEGIN ... -->`` / ``<!-- END ... -->``
markers; a test checks that the README is up to date.
"""

from __future__ import annotations

import sys
import types
import typing
from typing import Any

from pydantic import BaseModel


def _type_name(annotation: Any) -> str:
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if origin is typing.Annotated:
        return _type_name(args[0])
    if origin in (typing.Union, types.UnionType):
        return " or ".join(_type_name(a) for a in args if a is not type(None)) + (
            " (optional)" if type(None) in args else "")
    if origin is typing.Literal:
        return " \\| ".join(f"`{a}`" for a in args)
    if origin in (list, tuple):
        return f"list of {_type_name(args[0])}" if args else "list"
    if origin is dict:
        return "mapping"
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return f"[{annotation.__name__}](#{annotation.__name__.lower()})"
    return getattr(annotation, "__name__", str(annotation))


def _nested_models(annotation: Any) -> list[type[BaseModel]]:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    found = []
    for arg in typing.get_args(annotation):
        found.extend(_nested_models(arg))
    return found


def model_table(model: type[BaseModel], seen: set | None = None, *, title: str | None = None) -> str:
    """Markdown tables for ``model`` and every model nested in it."""
    seen = set() if seen is None else seen
    if model in seen:
        return ""
    seen.add(model)
    lines = [f"#### {title or model.__name__}", ""]
    doc = (model.__doc__ or "").strip().splitlines()
    if doc and not doc[0].startswith("!!!") and model.__doc__ is not BaseModel.__doc__:
        lines += [doc[0], ""]
    lines += ["| field | type | required | default | meaning |", "|---|---|---|---|---|"]
    nested = []
    for name, info in model.model_fields.items():
        default = "" if info.is_required() else (
            "computed" if info.default_factory is not None else f"`{info.default!r}`")
        meaning = (info.description or "").replace("|", "\\|")
        required = "yes" if info.is_required() else "no"
        lines.append(f"| `{name}` | {_type_name(info.annotation)} | {required} | {default} | {meaning} |")
        nested.extend(_nested_models(info.annotation))
    text = "\n".join(lines) + "\n\n"
    for sub in nested:
        text += model_table(sub, seen)
    return text


def dossier_reference() -> str:
    from .dossier import Dossier
    from .plugins import build_registry

    text = model_table(Dossier)
    registry = build_registry(load_entry_points=False)
    text += "### Plugin sections\n\nThe `model` section, each `schedules` and `search` entry and the driver model's fields of `driver_response` are validated by the plugin they name.\n\n"
    from .measurements import MeasurementsSection

    text += model_table(MeasurementsSection, title="section `measurements`")
    for entry in registry.entries("search_strategy"):
        text += model_table(entry.spec.params_model, title=f"search strategy `{entry.name}`")
    for entry in registry.entries("vehicle_model"):
        text += model_table(entry.spec.params_model, title=f"model backend `{entry.name}`")
    for entry in registry.entries("shift_strategy"):
        text += model_table(entry.spec.params_model, title=f"shift strategy `{entry.name}`")
    for entry in registry.entries("driver_model"):
        text += model_table(entry.spec.params_model, title=f"driver model `{entry.name}`")
    return text.rstrip() + "\n"


def results_reference() -> str:
    from .plugins import build_registry
    from .precision import precision_reference
    from .results import AssessmentResult

    seen: set = set()
    text = model_table(AssessmentResult, seen)
    text += ("### Search blocks\n\nEach `search[i]` holds the fields of [SearchBlock](#searchblock) and then the "
             "fields of its strategy's result block:\n\n")
    for entry in build_registry(load_entry_points=False).entries("search_strategy"):
        text += model_table(entry.spec.result_model, seen, title=f"search block of `{entry.name}`")
    text += ("#### Precision of the numbers\n\n"
             "results.json writes each number to a fixed resolution chosen by the unit its field name ends "
             "with (numbers in a mapping or list take the unit of the field holding them: `fuel_g.part1`, "
             "`upshift_kmh[0]`). The computation itself keeps full double precision; the rounding is applied "
             "only when the file is written, so reruns stay byte-identical and diffs show changes of "
             "substance. Compare results from different versions with a relative tolerance.\n\n")
    text += precision_reference()
    return text.rstrip() + "\n"


def settings_reference() -> str:
    from .settings import AuthoritySettings

    return model_table(AuthoritySettings).rstrip() + "\n"


def limits_reference() -> str:
    from .limits import reference_table

    return reference_table() + "\n"


REFERENCES = {
    "DOSSIER REFERENCE": dossier_reference,
    "RESULTS REFERENCE": results_reference,
    "SETTINGS REFERENCE": settings_reference,
    "LIMITS REFERENCE": limits_reference,
}
"""The generated sections of README.md, by marker name."""


def update_readme(path) -> bool:
    """Rewrite the generated sections of README.md in place; True if anything changed."""
    from pathlib import Path

    path = Path(path)
    text = path.read_text(encoding="utf-8")
    new = text
    for name, make in REFERENCES.items():
        body = make()
        begin, end = f"<!-- BEGIN {name} -->\n", f"<!-- END {name} -->"
        start, stop = new.index(begin) + len(begin), new.index(end)
        new = new[:start] + body + new[stop:]
    if new != text:
        path.write_text(new, encoding="utf-8")
    return new != text


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--update"]:
        changed = update_readme(argv[1] if len(argv) > 1 else "README.md")
        print("README updated" if changed else "README already up to date")
        return 0
    for k, (name, make) in enumerate(REFERENCES.items()):
        if k:
            print()
        print(f"<!-- BEGIN {name} -->")
        print(make())
        print(f"<!-- END {name} -->")
    return 0


if __name__ == "__main__":
    sys.exit(main())
