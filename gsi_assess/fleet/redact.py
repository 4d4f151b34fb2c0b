"""Defence in depth: no value of the environment reaches a fleet output.

Every dossier runs in a process with a clean environment (:mod:`.isolation`), so a dossier cannot
read the batch's variables. Should a message still carry one (a plugin that prints its own
environment, a worker on another machine), :func:`redact` replaces each value of the environment
that could be a secret by ``[redacted]`` in everything a batch records: errors, tracebacks, labels,
summary rows. Which values: those of variables whose name says secret (``PASS``, ``TOKEN``, ``KEY``,
…) from 4 characters on, and those of every other variable from 8 characters on, except the ones
that only locate things and appear in ordinary messages (:data:`HARMLESS`: ``PATH``, ``HOME``, …).
"""

from __future__ import annotations

import os
import re
from typing import Any

REDACTED = "[redacted]"
SECRET_NAME = re.compile(r"PASS|SECRET|TOKEN|KEY|CREDENTIAL|AUTH|COOKIE|SESSION|PRIVATE|SIGN", re.IGNORECASE)
HARMLESS = frozenset({"PATH", "HOME", "PWD", "OLDPWD", "SHELL", "USER", "LOGNAME", "LANG", "LANGUAGE", "TERM",
                      "HOSTNAME", "TMPDIR", "VIRTUAL_ENV", "PYTHONPATH", "SHLVL", "_", "TZ", "MPLBACKEND",
                      "MPLCONFIGDIR", "XDG_CACHE_HOME", "XDG_RUNTIME_DIR", "LD_LIBRARY_PATH", "GSI_ASSESS_PLUGINS",
                      "OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE", "SOURCE_DATE_EPOCH", "PYTHONHASHSEED"})


def secret_values(environ: dict[str, str] | None = None, extra: tuple[str, ...] = ()) -> list[str]:
    """The values :func:`redact` removes, longest first (so that a value inside another goes with it)."""
    environ = os.environ if environ is None else environ
    found = set(v for v in extra if v and len(v) >= 4)
    for name, value in environ.items():
        if name in HARMLESS or name.startswith("LC_"):
            continue
        if (SECRET_NAME.search(name) and len(value) >= 4) or len(value) >= 8:
            found.add(value)
    return sorted(found, key=len, reverse=True)


def redact(obj: Any, values: list[str] | None = None) -> Any:
    """``obj`` (strings, lists, dicts, nested) with every one of ``values`` replaced by ``[redacted]``."""
    values = secret_values() if values is None else values
    if not values:
        return obj
    if isinstance(obj, str):
        for v in values:
            if v in obj:
                obj = obj.replace(v, REDACTED)
        return obj
    if isinstance(obj, dict):
        return {k: redact(v, values) for k, v in obj.items()}
    if isinstance(obj, list):
        return [redact(v, values) for v in obj]
    if isinstance(obj, tuple):
        return tuple(redact(v, values) for v in obj)
    return obj
