"""``python -m gsi_assess.fleet.child``: one dossier of a batch, in the limited process :mod:`.isolation` starts.

Reads ``{"task": …, "passphrase": …}`` as JSON from standard input, assesses the dossier and writes
its report as one JSON line on standard output. Running out of address space ends it with
:data:`~gsi_assess.fleet.isolation.MEMORY_EXIT`.
"""

from __future__ import annotations

import json
import os
import sys


def main() -> int:
    request = json.loads(sys.stdin.read())
    from ..report.background import one_core
    from .isolation import MEMORY_EXIT
    from .tasks import DossierTask, assess_here

    one_core()

    task = DossierTask(**request["task"])
    passphrase = request.get("passphrase")
    if passphrase and task.settings and (task.settings.get("signing") or {}).get("passphrase_env"):
        os.environ[task.settings["signing"]["passphrase_env"]] = passphrase  # only this process sees it
    try:
        report = assess_here(task)
    except MemoryError:
        return MEMORY_EXIT
    if report.get("error_kind") == "internal" and "MemoryError" in (report.get("error") or ""):
        return MEMORY_EXIT
    sys.stdout.write("\n" + json.dumps(report, default=str) + "\n")
    sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
