"""Publishing outputs safely: the one staging helper behind every output gsi-assess writes.

:func:`publishing` is used by every command that writes files (an assessment's reports, a
batch's fleet outputs, ``calibrate``, ``dyno simulate``, ``dyno map``, ``keygen``). A run

1. takes the **output folder's lock** (``.gsi-assess.lock`` in the folder, ``flock``) and holds it
   until it has published or failed: two runs into one folder never interleave (the second waits,
   saying for whom);
2. **removes stale staging** left by killed runs: every ``.gsi-staging-*`` folder carries a marker
   file (:data:`MARKER`), and while the lock is held no live run can own one; a publication
   that a killed run had begun is completed first (see 4);
3. hands out its **own staging folder**, which is all it ever deletes on failure (plus the output
   folder itself when it created it and it is still empty);
4. **publishes atomically**: when the body succeeded, a journal (:data:`JOURNAL`) listing the new
   files is written first, the files are renamed into place, files of the folder's previous
   publication that this one does not replace are removed, the folder's output manifest
   (:data:`OUTPUTS_MANIFEST`: each file with its SHA-256) is written, and the journal is removed.
   A run killed between those steps leaves the journal, and the next run into the folder rolls the
   publication forward before anything else: nobody is left with a new results.json beside an old
   report, or with two runs' files mixed.

Problems with the output folder (``-o`` naming a file, a read-only folder, a full disk) are found
when the folder is opened, before the caller computes anything, and are
:class:`~gsi_assess.errors.UserError` (exit 2) with a plain I/O message; an I/O error while
writing later is turned into the same kind of message (:func:`io_errors_as_user_errors`).

SIGTERM is handled like SIGINT by the command line (:func:`terminate_like_interrupt`), so a run
stopped by a service manager cleans its staging folder and releases the lock.
"""

from __future__ import annotations

import contextlib
import datetime as dt
import errno
import fcntl
import hashlib
import json
import os
import shutil
import signal
import socket
import sys
import uuid
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

from .errors import UserError

__all__ = [
    "LOCK_FILE",
    "MARKER",
    "OUTPUTS_MANIFEST",
    "Staging",
    "io_errors_as_user_errors",
    "publishing",
    "sha256_file",
    "terminate_like_interrupt",
]

LOCK_FILE = ".gsi-assess.lock"
"""The output folder's lock file (exists while a run holds the folder)."""
STAGING_PREFIX = ".gsi-staging-"
MARKER = ".gsi-staging.json"
"""Marker inside every staging folder: who made it (pid, host, time). Only folders with it are ever removed."""
OUTPUTS_MANIFEST = ".gsi-assess-outputs.json"
"""The folder's output manifest: the files of its last publication with their SHA-256."""
JOURNAL = ".gsi-assess-journal.json"
"""A publication under way: written before the first rename, removed after the last step."""
MANIFEST_FORMAT = "gsi-assess-outputs"
MIN_FREE_BYTES = 64 << 20
"""Free space the output folder's file system must have before a run starts [bytes]."""

_IO_ERRNOS = {errno.ENOSPC, errno.EDQUOT, errno.EROFS, errno.EACCES, errno.EPERM, errno.EFBIG, errno.ENOTDIR,
              errno.EISDIR, errno.EEXIST, errno.EIO}
"""Errors of the output folder itself (full, read-only, not ours): reported as user errors, not bugs."""


@dataclass
class Staging:
    """The staging folder of one run; write the outputs into :attr:`path`."""

    path: Path
    outdir: Path
    order: list[str] = field(default_factory=list)
    """Names (relative to :attr:`path`) in the order the caller wants them listed; files not named come after."""
    published: list[Path] = field(default_factory=list)
    """Where the files went, once :func:`publishing` has published them (in the order written)."""


def _io_message(exc: OSError, what: str, where: Path) -> UserError:
    reason = exc.strerror or str(exc)
    hints = {
        errno.ENOSPC: "free some space on that disk, or write elsewhere with -o",
        errno.EDQUOT: "free some space (disk quota), or write elsewhere with -o",
        errno.EFBIG: "the file system refuses files this large; write elsewhere with -o",
        errno.EROFS: "the folder is on a read-only file system; write elsewhere with -o",
        errno.EACCES: "the folder is not writable for this user; write elsewhere with -o",
        errno.EPERM: "the folder is not writable for this user; write elsewhere with -o",
        errno.ENOTDIR: "-o names a file or a path through a file; give a folder",
        errno.EEXIST: "-o names a file, not a folder; give a folder",
    }
    return UserError(f"cannot write the {what}: {reason}", file=str(exc.filename or where),
                     hint=hints.get(exc.errno, "check the output folder, or write elsewhere with -o"))


@contextlib.contextmanager
def io_errors_as_user_errors(what: str, where: Path) -> Iterator[None]:
    """Turn an I/O error of the output folder (full disk, read-only, ...) into a :class:`UserError`."""
    try:
        yield
    except OSError as exc:
        if exc.errno in _IO_ERRNOS:
            raise _io_message(exc, what, where) from None
        raise


class _FolderLock:
    """``flock`` on the folder's lock file; the file is removed when released (safely: see :meth:`acquire`)."""

    def __init__(self, folder: Path) -> None:
        self.path = folder / LOCK_FILE
        self.fd: int | None = None

    def acquire(self, say) -> None:
        waited = False
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                if not waited and say is not None:
                    holder = os.pread(fd, 200, 0).decode("utf-8", "replace").strip() or "another run"
                    print(f"gsi-assess: waiting for {holder} to finish with {self.path.parent}", file=say,
                          flush=True)
                    waited = True
                fcntl.flock(fd, fcntl.LOCK_EX)
            # The holder before us may have removed the lock file on release: a lock on an unlinked
            # file protects nothing, so check that the path still names the locked file.
            try:
                same = os.stat(self.path).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if same:
                self.fd = fd
                os.ftruncate(fd, 0)
                os.pwrite(fd, f"gsi-assess run {os.getpid()} on {socket.gethostname()}\n".encode(), 0)
                return
            os.close(fd)

    def release(self) -> None:
        if self.fd is None:
            return
        with contextlib.suppress(OSError):
            os.unlink(self.path)  # while still locked: a waiter re-checks the inode and retries
        os.close(self.fd)
        self.fd = None


def sha256_file(path: Path) -> str:
    """SHA-256 of a file, hex, read in 1 MiB chunks."""
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            digest.update(chunk)
    return digest.hexdigest()


def _write_json_atomically(path: Path, data: dict) -> None:
    tmp = path.with_name(f"{path.name}.{uuid.uuid4().hex}.tmp")
    with open(tmp, "w", encoding="utf-8") as fh:
        json.dump(data, fh, indent=2, ensure_ascii=False)
        fh.write("\n")
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def _read_json(path: Path, fmt: str) -> dict | None:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and data.get("format") == fmt else None


def _safe_name(outdir: Path, name: object) -> Path | None:
    """``outdir / name`` if ``name`` is a plain relative path inside ``outdir``, else None (never follow a
    journal or manifest out of its folder)."""
    if not isinstance(name, str) or not name or name.startswith("/") or "\\" in name:
        return None
    parts = name.split("/")
    if any(p in ("", ".", "..") for p in parts) or parts[0] in (LOCK_FILE, OUTPUTS_MANIFEST, JOURNAL) \
            or parts[0].startswith(STAGING_PREFIX):
        return None
    return outdir / name


def _complete(outdir: Path, journal: dict) -> list[Path]:
    """Carry out a journaled publication (again, after a killed run: every step may be repeated)."""
    staging = outdir / str(journal.get("staging", ""))
    files = [n for n in journal.get("files", []) if _safe_name(outdir, n) is not None]
    published = []
    for name in files:
        source, target = staging / name, outdir / name
        if staging.parent == outdir and staging.name.startswith(STAGING_PREFIX) and source.is_file():
            target.parent.mkdir(parents=True, exist_ok=True)
            os.replace(source, target)
        published.append(target)
    if journal.get("manifest"):
        for name in journal.get("remove", []):
            target = _safe_name(outdir, name)
            if target is not None and name not in files:
                with contextlib.suppress(FileNotFoundError, IsADirectoryError):
                    target.unlink()
        _write_json_atomically(outdir / OUTPUTS_MANIFEST, {
            "format": MANIFEST_FORMAT, "format_version": 1, "what": journal.get("what", ""),
            "published_utc": journal.get("published_utc"), "files": files,
            "sha256": {name: sha256_file(outdir / name) for name in files if (outdir / name).is_file()}})
    (outdir / JOURNAL).unlink(missing_ok=True)
    return published


def _roll_forward(outdir: Path) -> None:
    """Complete a publication that a killed run had begun."""
    journal = _read_json(outdir / JOURNAL, MANIFEST_FORMAT + "-journal")
    if journal is not None:
        _complete(outdir, journal)
    else:
        (outdir / JOURNAL).unlink(missing_ok=True)  # unreadable: written only half, so nothing was renamed


def _remove_stale_staging(outdir: Path) -> list[Path]:
    """Remove staging folders of runs that no longer exist (only folders carrying our marker)."""
    removed = []
    for child in outdir.iterdir():
        if not child.name.startswith(STAGING_PREFIX) or not child.is_dir() or child.is_symlink():
            continue
        marker = child / MARKER
        if not marker.is_file():
            continue  # not ours: leave it alone
        # We hold the lock, and every run holds it while its staging folder exists: this one is stale.
        shutil.rmtree(child, ignore_errors=True)
        removed.append(child)
    return removed


def _check_folder(outdir: Path, what: str, min_free: int) -> bool:
    """Refuse an output folder that cannot be used; create it. Returns True if it was created."""
    if outdir.exists() and not outdir.is_dir():
        raise UserError(f"the output folder for the {what} is a file, not a folder", file=outdir,
                        hint="give a folder with -o (it is created if missing)")
    ancestor = outdir
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise UserError(f"the output folder for the {what} lies under a file ({ancestor})", file=outdir,
                        hint="give a folder with -o")
    created = not outdir.exists()
    with io_errors_as_user_errors(what, outdir):
        outdir.mkdir(parents=True, exist_ok=True)
    try:
        free = shutil.disk_usage(outdir).free
    except OSError:
        free = None
    if free is not None and free < min_free:
        if created:
            with contextlib.suppress(OSError):
                outdir.rmdir()
        raise UserError(f"no space for the {what}: {free / 2**20:.1f} MiB free on the output folder's disk, "
                        f"a run needs at least {min_free / 2**20:.0f} MiB", file=outdir,
                        hint="free some space, or write elsewhere with -o")
    return created


@contextlib.contextmanager
def publishing(outdir: str | os.PathLike[str], *, what: str = "outputs", manifest: bool = True,
               min_free_bytes: int = MIN_FREE_BYTES, say=None) -> Iterator[Staging]:
    """Hold ``outdir``'s lock, give a fresh staging folder, and publish what the body wrote there.

    :param what: what is written, for messages ("assessment outputs", "recordings", ...).
    :param manifest: keep the folder's output manifest (:data:`OUTPUTS_MANIFEST`): the folder holds
        one publication at a time, and files of the previous one that this one does not replace are
        removed. ``False`` for commands that write a few files into a folder they share with other
        files (``calibrate``, ``dyno map``): their files are replaced one by one, nothing else is
        touched, and the publication is still journaled so that a killed run is completed.
    :param say: stream for a "waiting for …" line when another run holds the folder (default stderr).
    :raises UserError: the folder is a file, read-only, or its disk is (nearly) full — before the
        body runs; an I/O error while publishing.

    Everything in the staging folder when the body returns is published, sub-folders included.
    On any exception (``KeyboardInterrupt`` too) nothing is published, the staging folder is
    removed, and so is ``outdir`` if this run created it and it is empty again.
    """
    outdir = Path(outdir)
    say = sys.stderr if say is None else say
    created = _check_folder(outdir, what, min_free_bytes)
    lock = _FolderLock(outdir)
    staging: Path | None = None
    try:
        with io_errors_as_user_errors(what, outdir):
            while True:
                try:
                    lock.acquire(say)
                    break
                except FileNotFoundError:  # the run we waited for removed the folder it had created, empty
                    outdir.mkdir(parents=True, exist_ok=True)
                    created = True
            _roll_forward(outdir)
            _remove_stale_staging(outdir)
            staging = outdir / f"{STAGING_PREFIX}{uuid.uuid4().hex[:12]}"
            staging.mkdir()
            (staging / MARKER).write_text(json.dumps({
                "pid": os.getpid(), "host": socket.gethostname(),
                "started_utc": dt.datetime.now(dt.timezone.utc).replace(microsecond=0).isoformat(),
                "what": what}) + "\n", encoding="utf-8")
        stage = Staging(path=staging, outdir=outdir)
        yield stage
        with io_errors_as_user_errors(what, outdir):
            stage.published = _publish(staging, outdir, what, manifest, stage.order)
    except BaseException:
        if staging is not None:
            shutil.rmtree(staging, ignore_errors=True)
        if created:
            lock.release()
            with contextlib.suppress(OSError):
                outdir.rmdir()  # only if empty: never anything another run published meanwhile
        raise
    finally:
        if staging is not None:
            shutil.rmtree(staging, ignore_errors=True)
        lock.release()


def _publish(staging: Path, outdir: Path, what: str, keep_manifest: bool, order: list[str]) -> list[Path]:
    found = sorted(p.relative_to(staging).as_posix() for p in staging.rglob("*")
                   if p.is_file() and p.name != MARKER)
    names = [n for n in dict.fromkeys(order) if n in found] + [n for n in found if n not in order]
    previous = _read_json(outdir / OUTPUTS_MANIFEST, MANIFEST_FORMAT) if keep_manifest else None
    old = [n for n in (previous or {}).get("files", []) if isinstance(n, str)]
    journal = {"format": MANIFEST_FORMAT + "-journal", "format_version": 1, "what": what,
               "published_utc": dt.datetime.now(dt.timezone.utc).replace(microsecond=0).isoformat(),
               "staging": staging.name, "files": names, "manifest": keep_manifest,
               "remove": [n for n in old if n not in names]}
    _write_json_atomically(outdir / JOURNAL, journal)
    return _complete(outdir, journal)


@contextlib.contextmanager
def terminate_like_interrupt() -> Iterator[None]:
    """While the body runs, SIGTERM raises :class:`KeyboardInterrupt` in the main thread, as SIGINT does,
    so that a terminated run removes its staging folder and releases its output folder's lock."""
    def _handler(signum, frame):
        raise KeyboardInterrupt(f"signal {signum}")

    try:
        previous = signal.signal(signal.SIGTERM, _handler)
    except ValueError:  # not the main thread: signals cannot be handled here
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
