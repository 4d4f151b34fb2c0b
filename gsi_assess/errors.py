"""Errors that the command line turns into one clear message and exit code 2.

Anything a user can get wrong (a dossier field, a data file, a plugin name)
raises :class:`UserError`; everything else is an internal fault (exit 1).
"""

from __future__ import annotations

from pathlib import Path


class UserError(Exception):
    """A problem with the user's input, reported without a traceback.

    :param message: what is wrong, in one sentence.
    :param file: the file the problem is in, if any.
    :param field: dotted field path inside that file, e.g. ``vehicle.gears[2].ratio``.
    :param line: 1-based line number inside that file, if known.
    :param hint: how to fix it.
    """

    def __init__(
        self,
        message: str,
        *,
        file: str | Path | None = None,
        field: str | None = None,
        line: int | None = None,
        hint: str | None = None,
    ) -> None:
        super().__init__(message)
        self.message = message
        self.file = None if file is None else str(file)
        self.field = field
        self.line = line
        self.hint = hint

    def located(self, *, file: str | Path | None = None, field_prefix: str | None = None) -> "UserError":
        """Return a copy that also names ``file`` and/or prefixes the field path."""
        field = self.field
        if field_prefix:
            field = field_prefix if not field else (
                f"{field_prefix}{field}" if field.startswith("[") else f"{field_prefix}.{field}")
        return UserError(self.message, file=self.file or file, field=field, line=self.line, hint=self.hint)

    def __str__(self) -> str:
        where = []
        if self.file:
            where.append(self.file + (f":{self.line}" if self.line else ""))
        if self.field:
            where.append(self.field)
        text = (": ".join(where) + ": " if where else "") + self.message
        if self.hint:
            text += f" ({self.hint})"
        return text


class PluginNotFound(UserError):
    """A dossier or command named a plugin that is not installed."""
