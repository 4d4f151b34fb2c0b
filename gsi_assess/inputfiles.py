"""Files named by untrusted documents: confined to the document's folder, regular, bounded in size.

A dossier (or a fleet file) may name files only inside its own folder tree,
symlinks resolved, unless the authority allows more folders (``--allow-dir``).
Every such file must be a regular file — not a FIFO (reading one blocks
forever), a device, a socket or a pseudo-file under ``/proc`` or ``/sys`` — and
no larger than the limits of :mod:`gsi_assess.limits`, checked when the path
is resolved, before anything reads it. :func:`read_bytes` is the one way such
a file is read: it re-checks on the open file, so a file swapped for a FIFO
after the check cannot hang the run either.
"""

from __future__ import annotations

import contextlib
import glob
import os
import stat
from contextvars import ContextVar
from pathlib import Path
from typing import Iterator, Sequence

from . import limits as _limits
from .errors import UserError, excerpt

PSEUDO_FILESYSTEMS = (Path("/proc"), Path("/sys"), Path("/dev"))
"""Trees whose files are not data (kernel state, devices): never read as input, even when allowed."""

GLOB_CHARACTERS = "*?["

_ALLOWED: ContextVar[tuple[Path, ...]] = ContextVar("gsi_assess_allowed_dirs", default=())


def allowed_dirs() -> tuple[Path, ...]:
    """Folders the authority allows beyond each document's own (resolved, absolute)."""
    return _ALLOWED.get()


@contextlib.contextmanager
def allowing(dirs: Sequence[str | Path]) -> Iterator[tuple[Path, ...]]:
    """Run the body with ``dirs`` allowed as well (the command line's ``--allow-dir``)."""
    resolved = []
    for d in dirs:
        path = Path(os.path.realpath(d))
        if not path.is_dir():
            raise UserError("--allow-dir names no folder", file=d)
        resolved.append(path)
    token = _ALLOWED.set(tuple(resolved))
    try:
        yield tuple(resolved)
    finally:
        _ALLOWED.reset(token)


def _kind(mode: int) -> str | None:
    """What a non-regular file is, or None for a regular file."""
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def _in_pseudo_filesystem(path: Path) -> bool:
    return any(path == root or path.is_relative_to(root) for root in PSEUDO_FILESYSTEMS)


def size_limit(kind: str) -> tuple[str, str]:
    """(limit name for bytes, limit name for lines or "") of a file of ``kind`` ('yaml' or 'data')."""
    if kind == "yaml":
        return "yaml_file_bytes", ""
    if kind == "data":
        return "data_file_bytes", "data_file_lines"
    raise ValueError(f"unknown file kind {kind!r}")


class FileRefused(UserError):
    """The named file exists but is refused for what it is: not a regular file, unreadable, or above
    its size limit. A batch records this as the failure of the one member whose file it is; where a
    path points (outside the allowed folders, to nothing) stays an error of the naming document."""


def check_regular(path: Path, *, what: str, kind: str, field: str | None = None,
                  document: str | Path | None = None, line: int | None = None) -> os.stat_result:
    """Stat ``path`` (symlinks followed): it must exist, be a regular file outside /proc, /sys, /dev,
    and be within the byte limit of ``kind``. Errors name ``document``/``field`` when given, else the file;
    every error but "not found" is a :class:`FileRefused`."""
    def fail(message: str, hint: str | None = None, error: type[UserError] = FileRefused) -> UserError:
        if document is not None:
            return error(f"{what} {message}", file=document, field=field, line=line, hint=hint)
        return error(f"{what} {message}", file=path, hint=hint)

    real = Path(os.path.realpath(path))
    if _in_pseudo_filesystem(real):
        raise fail(f"is a special file ({real}), not data", "name a regular file")
    try:
        st = os.stat(real)
    except FileNotFoundError:
        raise fail(f"not found (looked for {real})", "check the path", UserError) from None
    except (PermissionError, OSError) as exc:
        raise fail(f"cannot be read ({exc.strerror})") from None
    problem = _kind(st.st_mode)
    if problem is not None:
        raise fail(f"is {problem}, not a regular file ({real})", "name a regular file")
    bytes_name, _ = size_limit(kind)
    message = _limits.check(bytes_name, st.st_size, "its size")
    if message:
        raise fail(f"({real}) is too large: {message}")
    return st


def read_bytes(path: str | Path, *, what: str, kind: str) -> bytes:
    """The bytes of the regular file ``path``, within the limits of ``kind`` ('yaml' or 'data').

    Opened without blocking and checked on the open descriptor (regular file, size), then read
    up to one byte beyond the limit, so neither a FIFO nor a file that lies about its size (a
    pseudo-file reports 0 bytes) can hang the run or fill memory. Errors name the file.
    """
    path = Path(path)
    real = Path(os.path.realpath(path))
    if _in_pseudo_filesystem(real):
        raise UserError(f"{what} is a special file ({real}), not data", file=path, hint="name a regular file")
    bytes_name, lines_name = size_limit(kind)
    limit = getattr(_limits.active(), bytes_name)
    try:
        fd = os.open(real, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise UserError(f"{what} not found", file=path, hint="check the path") from None
    except IsADirectoryError:
        raise UserError(f"{what} is a directory, not a file", file=path) from None
    except OSError as exc:
        raise UserError(f"{what} cannot be read ({exc.strerror})", file=path) from None
    try:
        st = os.fstat(fd)
        problem = _kind(st.st_mode)
        if problem is not None:
            raise UserError(f"{what} is {problem}, not a regular file", file=path, hint="name a regular file")
        message = _limits.check(bytes_name, st.st_size, "its size")
        if message:
            raise UserError(f"{what} is too large: {message}", file=path)
        chunks = []
        remaining = limit + 1
        while remaining > 0:
            try:
                chunk = os.read(fd, min(remaining, 1 << 20))
            except BlockingIOError:  # not a regular file after all
                raise UserError(f"{what} is not a regular file", file=path) from None
            except OSError as exc:
                raise UserError(f"{what} cannot be read ({exc.strerror})", file=path) from None
            if not chunk:
                break
            chunks.append(chunk)
            remaining -= len(chunk)
        data = b"".join(chunks)
    finally:
        os.close(fd)
    if len(data) > limit:
        raise UserError(f"{what} is too large: {_limits.exceeded(bytes_name, len(data), 'its size')}", file=path)
    if lines_name:
        message = _limits.check(lines_name, data.count(b"\n"), "its number of lines")
        if message:
            raise UserError(f"{what} is too long: {message}", file=path)
    return data


def decode(data: bytes, *, path: str | Path, what: str, encoding: str = "utf-8") -> str:
    """``data`` read from ``path`` as text; bytes that are not ``encoding`` are a :class:`UserError`
    naming the line and byte."""
    try:
        return data.decode(encoding)
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise UserError(f"{what} is not UTF-8 text ({exc.reason} at byte {exc.start})", file=path,
                        line=line, hint="save the file as UTF-8") from None


def read_text(path: str | Path, *, what: str, kind: str, encoding: str = "utf-8") -> str:
    """:func:`read_bytes` then :func:`decode`."""
    return decode(read_bytes(path, what=what, kind=kind), path=path, what=what, encoding=encoding)


# ------------------------------------------------------------------ confinement
def _allowed_roots(base: Path) -> tuple[Path, ...]:
    return (base, *allowed_dirs())


def confine(value: str, *, base: str | Path, field: str, document: str | Path, what: str = "file",
            kind: str = "data", line: int | None = None) -> Path:
    """The regular file ``value`` names, relative to ``base`` (the naming document's folder).

    The path is resolved with every symlink; it must lie inside ``base`` or a folder the
    authority allowed, be a regular file and be within the size limit of ``kind``.
    Errors name ``document``, ``field`` and the resolved path; a file refused for what it is (not
    regular, unreadable, too large) is a :class:`FileRefused`.

    :returns: the resolved, absolute path.
    """
    root = Path(os.path.realpath(base))
    shown = excerpt(value, 200)
    if not isinstance(value, str) or not value.strip():
        raise UserError(f"{what} path is empty", file=document, field=field, line=line)
    if "\x00" in value:
        raise UserError(f"{what} path {shown} contains a NUL character", file=document, field=field, line=line)
    resolved = Path(os.path.realpath(root / value))
    roots = _allowed_roots(root)
    if not any(resolved == r or resolved.is_relative_to(r) for r in roots):
        raise UserError(f"{what} {shown} resolves to {resolved}, outside the dossier's folder {root}",
                        file=document, field=field, line=line,
                        hint="keep input files in the dossier's folder tree (the authority may allow more "
                             "folders with --allow-dir)")
    # The name first: what the path is decides, before what the file is (:class:`FileRefused`).
    _check_embeddable(resolved, root, what=f"{what} {shown}", field=field, document=document, line=line)
    check_regular(resolved, what=f"{what} {shown}", kind=kind, field=field, document=document, line=line)
    return resolved


def _check_embeddable(resolved: Path, root: Path, **where) -> None:
    """The signed report embeds every input under its path relative to the dossier: a name the report
    could not carry (``<``, ``:``, a control character…) is refused now, not after the computation."""
    from .signing.manifest import check_attachment_name  # the rule of the report's attachment names

    name = resolved.relative_to(root).as_posix() if resolved.is_relative_to(root) else resolved.name
    problem = check_attachment_name(name)
    if problem:
        raise UserError(f"{where['what']}: its name cannot be embedded in the signed report ({problem})",
                        file=where["document"], field=where["field"], line=where["line"],
                        hint="rename the file without < > : \" | ? * \\ or control characters")


def is_pattern(value: str) -> bool:
    """True when ``value`` is a glob pattern (``*``, ``?`` or ``[``)."""
    return any(ch in value for ch in GLOB_CHARACTERS)


def expand(pattern: str, *, base: str | Path, field: str, document: str | Path, what: str = "file",
           kind: str = "data", line: int | None = None) -> list[tuple[str, Path]]:
    """Every file the glob ``pattern`` (relative to ``base``) matches, each :func:`confine`-d.

    :returns: (name relative to ``base`` in POSIX form, or the absolute path for a match in an
        allowed folder; resolved path), sorted by name. No match is a :class:`UserError`.
    """
    root = Path(os.path.realpath(base))
    if "\x00" in pattern:
        raise UserError(f"{what} pattern contains a NUL character", file=document, field=field, line=line)
    if "**" in pattern:
        raise UserError(f"{what} pattern {excerpt(pattern)} uses '**'", file=document, field=field, line=line,
                        hint="name the folders: dyno/*.csv, dyno/*/*.csv")
    limit = _limits.active().input_files
    matches: list[str] = []
    for match in glob.iglob(str(root / pattern)):
        matches.append(match)
        if len(matches) > limit:
            raise UserError(_limits.exceeded("input_files", len(matches), f"the number of files {excerpt(pattern)} "
                                             f"matches (at least)"), file=document, field=field, line=line)
    out = []
    for match in sorted(matches):
        if os.path.isdir(match):
            continue
        resolved = confine(os.path.relpath(match, root), base=root, field=field, document=document, what=what,
                           kind=kind, line=line)
        name = Path(os.path.relpath(match, root)).as_posix()
        out.append((name if not name.startswith("../") else str(resolved), resolved))
    if not out:
        raise UserError(f"{excerpt(pattern)} matches no file", file=document, field=field, line=line,
                        hint="paths are relative to the dossier")
    return out
