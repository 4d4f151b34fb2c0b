"""Report work done by a second process while this one goes on: the run's second core.

A report's figures and its PDF are pure functions of data this process already holds, so a
forked child (which inherits that data without copying or pickling it) can compute one of them
while the parent computes another; the child sends back only its result (SVG text, PDF bytes).

The child is an optimisation, never a second code path for errors: if it cannot be forked, fails,
or sends nothing usable, :meth:`Background.result` computes the value here, in this process, the
ordinary way (so an error is raised as it would be without the child, with its message and
traceback). The child never writes a file and leaves through ``os._exit``, so it neither flushes
this process's buffered output nor runs its exit handlers.
"""

from __future__ import annotations

import os
import pickle
import signal
from collections.abc import Callable
from typing import Generic, TypeVar

T = TypeVar("T")

_in_child = False
"""True in a forked helper: it computes its value itself and forks no helper of its own."""


def second_core_free() -> bool:
    """True where forking a helper can shorten a run: POSIX ``fork``, two or more usable cores, and not
    a daemonic worker of a process pool (a fleet's workers already keep every core busy)."""
    if _in_child or not hasattr(os, "fork"):
        return False
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # pragma: no cover - platforms without affinity
        cores = os.cpu_count() or 1
    if cores < 2:
        return False
    import multiprocessing

    return not multiprocessing.current_process().daemon


class Background(Generic[T]):
    """``compute()`` started in a forked child (where :func:`second_core_free`); :meth:`result` gives its value.

    Call :meth:`result` (or :meth:`close`) exactly once; both reap the child.
    """

    def __init__(self, compute: Callable[[], T], *, fork: bool | None = None) -> None:
        self._compute = compute
        self._pid: int | None = None
        self._fd: int | None = None
        if not (second_core_free() if fork is None else fork):
            return
        read, write = os.pipe()
        try:
            pid = os.fork()
        except OSError:
            os.close(read)
            os.close(write)
            return
        if pid == 0:  # the child: compute, send, leave without running any of the parent's exit code
            global _in_child
            _in_child = True
            os.close(read)
            status = 1
            try:
                data = pickle.dumps(compute(), protocol=pickle.HIGHEST_PROTOCOL)
                with os.fdopen(write, "wb") as pipe:
                    pipe.write(data)
                status = 0
            except BaseException:  # noqa: BLE001 - the parent computes it again and raises there
                pass
            finally:
                os._exit(status)
        os.close(write)
        self._pid, self._fd = pid, read

    @property
    def forked(self) -> bool:
        """Whether a child is computing the value."""
        return self._pid is not None

    def result(self) -> T:
        """The child's value; computed here if there is no child or it sent nothing usable."""
        if self._pid is not None:
            with os.fdopen(self._fd, "rb") as pipe:
                data = pipe.read()
            _, status = os.waitpid(self._pid, 0)
            self._pid = self._fd = None
            if status == 0 and data:
                try:
                    return pickle.loads(data)
                except Exception:  # noqa: BLE001 - a truncated or foreign payload: compute it here
                    pass
        return self._compute()

    def close(self) -> None:
        """Stop and reap the child if its value is no longer wanted."""
        if self._pid is None:
            return
        try:
            os.kill(self._pid, signal.SIGKILL)
        except ProcessLookupError:  # pragma: no cover - it had already left
            pass
        os.waitpid(self._pid, 0)
        os.close(self._fd)
        self._pid = self._fd = None
