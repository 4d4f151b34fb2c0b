"""The batch worker's side of its zygote (:mod:`.zygote`): starting it, and the dossier processes it forks.

:func:`shared` starts the worker's zygote on first use (``python -m gsi_assess.fleet.zygote`` with
the environment given, the clean one of :func:`.isolation.clean_environment`); :meth:`Zygote.fork`
asks it for one dossier's process, handing over the pipes that become the child's standard input
and output; :class:`ForkedChild` sends the request, reads the report and gets the exit status.
"""

from __future__ import annotations

import contextlib
import json
import os
import selectors
import socket
import subprocess
import sys
import threading

START_SECONDS = 300
"""How long the worker waits for the zygote's imports before it gives up on it."""


def module_command(module: str, *args: str) -> list[str]:
    """The command line that runs ``module`` in this interpreter as a dossier's process or a zygote.

    ``-P``: the current folder is not put first on ``sys.path``, so a folder holding a package of
    the same name (a ``gsi_assess/`` beside the batch's files, say) cannot replace the code that runs
    the dossiers.
    """
    return [sys.executable, "-P", "-m", module, *args]


def available() -> bool:
    """Whether this system can run dossiers through a zygote (fork, pidfd and descriptor passing)."""
    return hasattr(os, "fork") and hasattr(os, "pidfd_open") and hasattr(socket, "send_fds")


class Zygote:
    """The worker's handle on its zygote process (one per worker process, see :func:`shared`)."""

    def __init__(self, environment: dict[str, str]) -> None:
        mine, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        self.process = subprocess.Popen(module_command("gsi_assess.fleet.zygote", str(theirs.fileno())),
                                        pass_fds=(theirs.fileno(),), stdin=subprocess.DEVNULL,
                                        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=environment)
        theirs.close()
        self.control = mine
        self._lock = threading.Lock()
        mine.settimeout(START_SECONDS)
        try:
            ready = mine.recv(16)
        except OSError:
            ready = b""
        if ready != b"ready":
            self.close()
            raise RuntimeError("the batch's pre-imported process did not start")
        mine.settimeout(None)

    def alive(self) -> bool:
        return self.process.poll() is None

    def fork(self, memory_mb: int) -> "ForkedChild":
        """A new child for one dossier, with its address space limited to ``memory_mb`` MiB."""
        stdin_r, stdin_w = os.pipe()
        stdout_r, stdout_w = os.pipe()
        answers, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        try:
            with self._lock:
                socket.send_fds(self.control, [json.dumps({"memory_mb": memory_mb}).encode()],
                                [stdin_r, stdout_w, theirs.fileno()])
        finally:
            for fd in (stdin_r, stdout_w):
                os.close(fd)
            theirs.close()
        answers.settimeout(60)
        try:
            pid = int(answers.recv(32) or b"0")
        except (OSError, ValueError):
            pid = 0
        if pid <= 0:
            for fd in (stdin_w, stdout_r):
                os.close(fd)
            answers.close()
            raise RuntimeError("the batch's pre-imported process did not fork")
        return ForkedChild(pid, stdin_w, stdout_r, answers)

    def close(self) -> None:
        self.control.close()
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()


class ForkedChild:
    """A dossier's process forked by the zygote: its id, its standard input and output, its exit status."""

    def __init__(self, pid: int, stdin_fd: int, stdout_fd: int, answers: socket.socket) -> None:
        self.pid, self.stdin_fd, self.stdout_fd, self.answers = pid, stdin_fd, stdout_fd, answers

    def communicate(self, request: str, deadline: float, clock) -> str | None:
        """Send ``request``, read the child's output until it closes it; None if ``deadline`` (of ``clock``)
        passes first. Closes both pipes."""
        try:
            with contextlib.suppress(OSError):  # a child that died early closed its end
                data = request.encode()
                while data:
                    data = data[os.write(self.stdin_fd, data):]
            os.close(self.stdin_fd)
            self.stdin_fd = -1
            chunks = []
            with selectors.DefaultSelector() as waiting:
                waiting.register(self.stdout_fd, selectors.EVENT_READ)
                while True:
                    left = deadline - clock()
                    if left <= 0 or not waiting.select(left):
                        return None
                    chunk = os.read(self.stdout_fd, 1 << 16)
                    if not chunk:
                        return b"".join(chunks).decode("utf-8", "replace")
                    chunks.append(chunk)
        finally:
            for fd in (self.stdin_fd, self.stdout_fd):
                if fd >= 0:
                    os.close(fd)
            self.stdin_fd = self.stdout_fd = -1

    def exit_status(self, timeout: float = 60) -> int | None:
        """The child's exit status as ``subprocess`` gives it (negative: the signal that ended it)."""
        self.answers.settimeout(timeout)
        try:
            return int(self.answers.recv(32))
        except (OSError, ValueError):
            return None
        finally:
            self.answers.close()


_SHARED: dict[str, Zygote] = {}
_SHARED_LOCK = threading.Lock()


def shared(environment: dict[str, str]) -> Zygote:
    """This process's zygote for ``environment``, started on first use (again if it has died)."""
    key = json.dumps(environment, sort_keys=True)
    with _SHARED_LOCK:
        zygote = _SHARED.get(key)
        if zygote is None or not zygote.alive():
            zygote = _SHARED[key] = Zygote(environment)
        return zygote
