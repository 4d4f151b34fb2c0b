"""Errors that the command line turns into one clear message and exit code 2, and the helpers
that make anything taken from a user's files safe to print or render.

Anything a user can get wrong (a dossier field, a data file, a plugin name)
raises :class:`UserError`; everything else is an internal fault (exit 1).

Dossiers and the files they name are untrusted: a message must never echo a
file wholesale (a header line can be megabytes long, or be ``/proc/self/environ``),
and text shown on a terminal or in a report must not carry control characters
(ANSI escapes rewrite a console summary) or bidirectional-override characters
(they reorder what a reader sees). Every message and every rendered string that
quotes user content goes through :func:`excerpt` or :func:`clean_text`.
"""

from __future__ import annotations

import unicodedata
from pathlib import Path

EXCERPT_CHARS = 40
"""Characters of a user's text an error message quotes at most (see :func:`excerpt`)."""

MESSAGE_PART_CHARS = 600
"""A message, file name, field path or hint longer than this is cut (a safety net: messages
quote user content through :func:`excerpt`, which is far shorter)."""

_UNSAFE_CATEGORIES = frozenset({"Cc", "Cf", "Cs", "Zl", "Zp"})
"""Unicode categories removed from printed and rendered text: control characters (C0, C1, DEL:
ANSI escapes, carriage returns), format characters (bidirectional embeddings, overrides and
isolates, zero-width characters), lone surrogates, and line and paragraph separators."""


def unsafe_characters(text: str, *, allow_newlines: bool = False) -> list[str]:
    """The distinct characters of ``text`` that :func:`clean_text` would remove, in order of appearance."""
    if text.isprintable():  # fast path: no C*, Z[lp] character at all
        return []
    found: dict[str, None] = {}
    for ch in text:
        if ch in found or ch.isprintable() or (allow_newlines and ch in "\n\t"):
            continue
        if unicodedata.category(ch) in _UNSAFE_CATEGORIES:
            found[ch] = None
    return list(found)


def clean_text(text: str, *, allow_newlines: bool = False) -> str:
    """``text`` without control, format (bidi, zero-width), surrogate and separator characters.

    :param allow_newlines: keep ``\\n`` and ``\\t`` (multi-line free text in a report).
    """
    text = str(text)
    bad = unsafe_characters(text, allow_newlines=allow_newlines)
    if not bad:
        return text
    return text.translate({ord(ch): None for ch in bad})


def excerpt(text: str, limit: int = EXCERPT_CHARS) -> str:
    """A short, quoted, escaped excerpt of user text for an error message.

    At most ``limit`` characters are quoted (``repr`` style, so control and bidi characters
    show as escapes, never act); a longer text is cut with its length given, so a message
    never echoes a file's contents wholesale.
    """
    text = str(text)
    if len(text) <= limit:
        return repr(text)
    return f"{text[:limit]!r}… ({len(text)} characters)"


def excerpt_list(items, limit: int = 8) -> str:
    """Up to ``limit`` items of a user's list (column names, say), each an :func:`excerpt`, with
    the count of the rest: ``'a', 'b', … (12 in all)``; ``none`` for an empty list."""
    items = list(items)
    if not items:
        return "none"
    shown = ", ".join(excerpt(i, 24) for i in items[:limit])
    return shown if len(items) <= limit else f"{shown}, … ({len(items)} in all)"


def _cap(text: str) -> str:
    text = clean_text(text)
    if len(text) <= MESSAGE_PART_CHARS:
        return text
    return f"{text[:MESSAGE_PART_CHARS]}… ({len(text) - MESSAGE_PART_CHARS} more characters left out)"


class UserError(Exception):
    """A problem with the user's input, reported without a traceback.

    :param message: what is wrong, in one sentence. Quote user content through :func:`excerpt`.
    :param file: the file the problem is in, if any.
    :param field: dotted field path inside that file, e.g. ``vehicle.gears[2].ratio``.
    :param line: 1-based line number inside that file, if known.
    :param hint: how to fix it.

    ``str()`` of the error is safe to print: every part is cleaned of control and bidi
    characters and cut to a bounded length.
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
            where.append(_cap(self.file) + (f":{self.line}" if self.line else ""))
        if self.field:
            where.append(_cap(self.field))
        text = (": ".join(where) + ": " if where else "") + _cap(self.message)
        if self.hint:
            text += f" ({_cap(self.hint)})"
        return text


class PluginNotFound(UserError):
    """A dossier or command named a plugin that is not installed."""
