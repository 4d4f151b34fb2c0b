"""A process that has imported the assessment once and forks a fresh child for every dossier of a batch.

Starting ``python -m gsi_assess.fleet.child`` for each dossier (:mod:`.isolation`) costs Python's
start-up and the imports of the pipeline, pydantic's models and the report writers, about 1.5 s of
CPU per dossier; a fork of a process that holds them costs a few milliseconds. The zygote keeps
every guarantee of the per-dossier process:

* it is started like one (``python -m gsi_assess.fleet.zygote``) with the clean environment
  (:func:`.isolation.clean_environment`), so neither it nor a child forked from it holds a variable
  of the batch's environment (``/proc/self/environ`` of a child is the zygote's, the clean one);
* each child is forked from the zygote as it was after its imports, never from a process that ran
  a dossier: nothing one dossier did is seen by the next;
* the child starts a session of its own (a timeout stops everything it started), sets its address
  space limit (``RLIMIT_AS``, the dossier's ``dossier_memory_mb``) before it reads anything, reads
  its request — the signing key's passphrase included — from its standard input and writes its
  report on its standard output, as :func:`.child.main` does in a process of its own;
* its standard input and output are pipes the batch worker made; the zygote only passes them on
  (it never reads the request), tells the worker the child's process id at once and its exit
  status when it ends.

Worker and zygote talk over a UNIX socket: per dossier, one message carrying the memory limit and
three descriptors (the child's standard input and output, and a socket for the answers: process id,
then exit status). The zygote ends when the worker's end of the socket closes.
"""

from __future__ import annotations

import importlib
import json
import os
import resource
import selectors
import signal
import socket
import subprocess
import sys
import threading

PRELOAD = ("gsi_assess.pipeline", "gsi_assess.fleet.child", "gsi_assess.fleet.tasks", "gsi_assess.report.json_report",
           "gsi_assess.report.html_report", "matplotlib.figure", "matplotlib.backends.backend_svg")
"""Modules imported before the first fork (what every dossier with an HTML report imports)."""

CHILD_FAILED = 70
"""Exit status of a child that failed outside :func:`.child.main` (e.g. setting up its descriptors)."""

START_SECONDS = 300
"""How long the worker waits for the zygote's imports before it gives up on it."""


# ------------------------------------------------------------------------------------------ zygote
def _preload() -> None:
    for name in PRELOAD:
        importlib.import_module(name)
    from ..report.html_report import environment
    from ..resources import data_dir
    from .tasks import _registry

    templates = environment()
    for path in sorted(data_dir("templates").glob("*.j2")):  # compiled once here, not in every child
        templates.get_template(path.name)
    registry = _registry()
    for kind_key in registry._entries:  # make every built-in's specs now, once, not in each child
        for entry in registry.entries(kind_key):
            entry.spec  # noqa: B018 - realises a deferred entry


def _child(stdin_fd: int, stdout_fd: int, memory_mb: int) -> None:
    """In the forked child: become the dossier's process; never returns."""
    code = CHILD_FAILED
    try:
        os.setsid()
        limit = memory_mb * 2**20
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(stdin_fd, 0)
        os.dup2(stdout_fd, 1)
        os.dup2(devnull, 2)
        os.closerange(3, resource.getrlimit(resource.RLIMIT_NOFILE)[0])  # the zygote's sockets among them
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        from .child import main

        code = main()
        sys.stdout.flush()
    except MemoryError:
        from .isolation import MEMORY_EXIT

        code = MEMORY_EXIT
    except BaseException:  # noqa: BLE001 - whatever happens, the child ends here, not in the zygote's loop
        pass
    finally:
        os._exit(code)


def serve(control: socket.socket) -> None:
    """The zygote's loop: fork a child per request, answer its process id and, when it ends, its exit status."""
    _preload()
    sys.stdout.flush()
    control.send(b"ready")
    selector = selectors.DefaultSelector()
    selector.register(control, selectors.EVENT_READ, None)
    while True:
        for key, _ in selector.select():
            if key.data is None:
                message, fds, _, _ = socket.recv_fds(control, 4096, 3)
                if not message:  # the worker is gone
                    return
                stdin_fd, stdout_fd, reply_fd = fds
                pid = os.fork()
                if pid == 0:
                    _child(stdin_fd, stdout_fd, int(json.loads(message)["memory_mb"]))
                os.close(stdin_fd)
                os.close(stdout_fd)
                reply = socket.socket(fileno=reply_fd)
                reply.send(str(pid).encode())
                selector.register(os.pidfd_open(pid), selectors.EVENT_READ, (pid, reply))
            else:
                pid, reply = key.data
                selector.unregister(key.fd)
                os.close(key.fd)
                _, status = os.waitpid(pid, 0)
                with _quiet():
                    reply.send(str(os.waitstatus_to_exitcode(status)).encode())
                reply.close()


class _quiet:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return exc[0] is not None and issubclass(exc[0], OSError)


def main() -> int:
    serve(socket.socket(fileno=int(sys.argv[1])))
    return 0


# ------------------------------------------------------------------------------------------ worker
def available() -> bool:
    """Whether this system can run dossiers through a zygote (fork, pidfd and descriptor passing)."""
    return hasattr(os, "fork") and hasattr(os, "pidfd_open") and hasattr(socket, "send_fds")


class Zygote:
    """The worker's handle on its zygote process (one per worker process, see :func:`shared`)."""

    def __init__(self, environment: dict[str, str]) -> None:
        mine, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        self.process = subprocess.Popen([sys.executable, "-m", "gsi_assess.fleet.zygote", str(theirs.fileno())],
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
            with _quiet():  # a child that died early closed its end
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


if __name__ == "__main__":
    sys.exit(main())
