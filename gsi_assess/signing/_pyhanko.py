"""Quiet, lazy access to pyHanko (imported only when signing or verifying)."""

from __future__ import annotations

import contextlib
import logging
import warnings
from collections.abc import Iterator

_NOISY_LOGGERS = ("pyhanko", "pyhanko_certvalidator")


def import_pyhanko() -> None:
    """Import pyHanko once, hiding the DSA deprecation warning cryptography emits on import."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*DSA.*", category=DeprecationWarning)
        try:
            from cryptography.utils import CryptographyDeprecationWarning
        except ImportError:  # pragma: no cover
            pass
        else:
            warnings.filterwarnings("ignore", category=CryptographyDeprecationWarning)
        import pyhanko.sign  # noqa: F401
        import pyhanko.sign.validation  # noqa: F401


@contextlib.contextmanager
def quiet_pyhanko() -> Iterator[None]:
    """Silence pyHanko's loggers for the duration.

    pyHanko logs full tracebacks at ERROR level for an untrusted certificate or
    a broken signature; we report those ourselves, in one line each.
    """
    loggers = [logging.getLogger(name) for name in _NOISY_LOGGERS]
    saved = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.CRITICAL + 1)
    try:
        yield
    finally:
        for lg, level in zip(loggers, saved):
            lg.setLevel(level)
