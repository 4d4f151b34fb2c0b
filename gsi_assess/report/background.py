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

import gc
import os
import pickle
import signal
from collections.abc import Callable
from typing import Generic, TypeVar

T = TypeVar("T")

_in_child = False
"""True in a forked helper: it computes its value itself and forks no helper of its own."""

_one_core = False
"""True in a process that is one of a batch's workers (:func:`one_core`)."""


def one_core() -> None:
    """From now on this process forks no helper: it runs one dossier of a batch, whose workers already
    keep every core busy, so a helper would only add its fork and copied pages to the vehicle's CPU time."""
    global _one_core
    _one_core = True


def second_core_free() -> bool:
    """True where forking a helper can shorten a run: POSIX ``fork``, two or more usable cores, and neither
    a daemonic worker of a process pool nor a batch's dossier process (:func:`one_core`): a fleet's
    workers already keep every core busy."""
    if _in_child or _one_core or not hasattr(os, "fork"):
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

    With ``takes_input=True`` the child first runs ``warm_up()`` (imports, say) while this process
    prepares the input, then waits for it: ``compute(input)`` once :meth:`send` has given it (pickled
    through a pipe).

    Call :meth:`result` (or :meth:`close`) exactly once; both reap the child.
    """

    def __init__(self, compute: Callable[..., T], *, fork: bool | None = None, takes_input: bool = False,
                 warm_up: Callable[[], object] | None = None) -> None:
        self._compute = compute
        self._takes_input = takes_input
        self._input: object = None
        self._pid: int | None = None
        self._fd: int | None = None
        self._send_fd: int | None = None
        self._froze = False
        if not (second_core_free() if fork is None else fork):
            return
        read, write = os.pipe()
        task_read, task_write = os.pipe() if takes_input else (None, None)
        self._froze = _freeze()
        try:
            pid = os.fork()
        except OSError:
            for fd in (read, write, task_read, task_write):
                if fd is not None:
                    os.close(fd)
            self._thaw()
            return
        if pid == 0:  # the child: compute, send, leave without running any of the parent's exit code
            global _in_child
            _in_child = True
            os.close(read)
            status = 1
            try:
                if takes_input:
                    os.close(task_write)
                    if warm_up is not None:
                        warm_up()
                    with os.fdopen(task_read, "rb") as pipe:
                        value = compute(pickle.load(pipe))
                else:
                    value = compute()
                data = pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)
                with os.fdopen(write, "wb") as pipe:
                    pipe.write(data)
                status = 0
            except BaseException:  # noqa: BLE001 - the parent computes it again and raises there
                pass
            finally:
                os._exit(status)
        os.close(write)
        if takes_input:
            os.close(task_read)
        self._pid, self._fd, self._send_fd = pid, read, task_write

    @property
    def forked(self) -> bool:
        """Whether a child is computing the value."""
        return self._pid is not None

    def send(self, value: object) -> None:
        """Give the child (``takes_input=True``) its input; it is kept here too, in case the child fails."""
        self._input = value
        if self._send_fd is None:
            return
        fd, self._send_fd = self._send_fd, None
        try:
            with os.fdopen(fd, "wb") as pipe:
                pickle.dump(value, pipe, protocol=pickle.HIGHEST_PROTOCOL)
        except (OSError, pickle.PicklingError, TypeError, AttributeError):
            pass  # the child gets no input and leaves: result() computes the value here

    def result(self) -> T:
        """The child's value; computed here if there is no child or it sent nothing usable."""
        if self._send_fd is not None:  # no input was sent: the child must not wait for one
            os.close(self._send_fd)
            self._send_fd = None
        if self._pid is not None:
            with os.fdopen(self._fd, "rb") as pipe:
                data = pipe.read()
            _, status = os.waitpid(self._pid, 0)
            self._pid = self._fd = None
            self._thaw()
            if status == 0 and data:
                try:
                    return pickle.loads(data)
                except Exception:  # noqa: BLE001 - a truncated or foreign payload: compute it here
                    pass
        return self._compute(self._input) if self._takes_input else self._compute()

    def close(self) -> None:
        """Stop and reap the child if its value is no longer wanted."""
        if self._send_fd is not None:
            os.close(self._send_fd)
            self._send_fd = None
        if self._pid is None:
            return
        try:
            os.kill(self._pid, signal.SIGKILL)
        except ProcessLookupError:  # pragma: no cover - it had already left
            pass
        os.waitpid(self._pid, 0)
        os.close(self._fd)
        self._pid = self._fd = None
        self._thaw()

    def _thaw(self) -> None:
        if self._froze:
            self._froze = False
            _thaw()


_freezes = 0
"""Helpers alive that froze this process's objects (:func:`_freeze`)."""


def _freeze() -> bool:
    """Freeze every object so far out of the cyclic collector while a helper lives (True if done here).

    They live on in both processes: the collector need not scan them again, in either. Scanning
    costs each collection of the oldest generation a walk over the whole heap, and in the child it
    would copy every page it touches (the collector writes to the objects). Once the last helper that
    froze them is reaped they are the collector's again (:func:`_thaw`), so that cycles among them
    that have become garbage are freed. Objects someone else froze (a batch's zygote) are left alone.
    """
    global _freezes
    if _freezes == 0 and gc.get_freeze_count():
        return False
    gc.freeze()
    _freezes += 1
    return True


def _thaw() -> None:
    global _freezes
    _freezes -= 1
    if _freezes == 0:
        gc.unfreeze()
