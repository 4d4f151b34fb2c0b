"""Turning pydantic validation errors into one clear :class:`UserError`."""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ValidationError

from .errors import UserError, excerpt
from .yamlsource import YamlDocument

_HINTS = {
    "missing": "add this field",
    "extra_forbidden": "remove it or check its spelling",
    "greater_than": "use a positive value",
    "greater_than_equal": "use a value within the allowed range",
    "literal_error": "use one of the allowed values",
    "float_parsing": "write a number",
    "float_type": "write a number (true, false and quoted text are not numbers)",
    "finite_number": "write a finite number (.nan and .inf are not allowed)",
    "int_parsing": "write a whole number",
    "int_type": "write a whole number (true, false, 2.0 and quoted text are not)",
    "int_from_float": "write a whole number",
    "bool_type": "write true or false",
    "string_type": "write a text value (put numbers meant as text in quotes)",
    "date_type": "write a date as YYYY-MM-DD",
    "date_parsing": "write a date as YYYY-MM-DD",
    "date_from_datetime_parsing": "write a real date as YYYY-MM-DD",
    "date_from_datetime_inexact": "write a date as YYYY-MM-DD",
    "list_type": "write a YAML list",
    "dict_type": "write a YAML mapping (key: value lines)",
    "model_type": "write a YAML mapping (key: value lines)",
}


def field_path(loc: tuple) -> str:
    """``('vehicle', 'gears', 2, 'ratio')`` → ``vehicle.gears[2].ratio``; union tags (``@...``) dropped."""
    text = ""
    for part in loc:
        if isinstance(part, str) and part.startswith("@"):
            continue
        if isinstance(part, int):
            text += f"[{part}]"
        else:
            text += ("." if text else "") + str(part)
    return text


def clean_loc(loc: tuple) -> tuple:
    return tuple(p for p in loc if not (isinstance(p, str) and p.startswith("@")))


def validate(model: type[BaseModel], data: Any, *, doc: YamlDocument | None, prefix: tuple = (),
             context: dict | None = None) -> Any:
    """Validate ``data`` against ``model``; the first error becomes a :class:`UserError`
    naming the file, field path and line."""
    try:
        return model.model_validate(data, context=context)
    except ValidationError as exc:
        raise to_user_error(exc, doc=doc, prefix=prefix) from None


def to_user_error(exc: ValidationError, *, doc: YamlDocument | None, prefix: tuple = ()) -> UserError:
    errors = exc.errors(include_url=False)
    first = errors[0]
    loc = prefix + clean_loc(tuple(first["loc"]))
    message = first["msg"]
    if message.startswith("Value error, "):
        message = message[len("Value error, "):]
    if first["type"] not in ("missing",) and "input" in first and not isinstance(first["input"], (dict, list)):
        message += f" (got {excerpt(first['input']) if isinstance(first['input'], str) else repr(first['input'])})"
    if len(errors) > 1:
        message += f"; {len(errors) - 1} more problem(s) after this one is fixed"
    hint = _HINTS.get(first["type"])
    if first["type"] == "extra_forbidden" and doc is not None:
        hint = "remove it or check its spelling"
    line = doc.line_of(loc) if doc is not None else None
    return UserError(message, file=None if doc is None else doc.path, field=field_path(loc) or None,
                     line=line, hint=hint)
