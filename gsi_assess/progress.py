"""Progress of long work, and where the time went.

Anything that can take more than a second reports through a :class:`Reporter`, found in its
context (``RunContext.progress`` for plugins, ``SearchSetting.progress`` for searches,
``write(..., shared)["progress"]`` for report writers)::

    with ctx.progress.step("calibration", total=len(gears)) as task:
        for gear in gears:
            fit(gear)
            task.advance()

Callers never import the display library and never check whether anyone is watching: the
default reporter, :data:`SILENT`, does nothing, so the Python API and the tests stay quiet. The
command line passes a :class:`ConsoleReporter`, which draws tqdm bars on stderr when stderr is a
terminal (not with ``--quiet``), prints each finished step with its time with ``--verbose``, and
ends with the total wall time split by step (:meth:`ConsoleReporter.summary`).

Steps nest: a step opened inside another is shown below it and counted inside it.
"""

from __future__ import annotations

import sys
import threading
import time
from contextlib import AbstractContextManager, contextmanager
from dataclasses import dataclass, field
from typing import Iterator, Protocol, TextIO


class Task(Protocol):
    """A running step: what its owner tells the reporter while it works."""

    def advance(self, amount: float = 1) -> None:
        """``amount`` more units of the step's total are done."""

    def set_total(self, total: float | None) -> None:
        """The step's total became known (or changed)."""

    def note(self, text: str) -> None:
        """A short status shown beside the step, e.g. the current schedule or best fuel so far."""


class Reporter(Protocol):
    """Where progress goes. ``step`` is a context manager yielding the :class:`Task`."""

    def step(self, label: str, total: float | None = None, unit: str = "") -> AbstractContextManager[Task]:
        """A step of work called ``label``; ``total`` units (``unit``, e.g. "schedules") if known."""

    def log(self, text: str) -> None:
        """A line for the record (shown with ``--verbose``), e.g. one per finished item of a batch."""


class _NoTask:
    def advance(self, amount: float = 1) -> None:
        pass

    def set_total(self, total: float | None) -> None:
        pass

    def note(self, text: str) -> None:
        pass


NO_TASK: Task = _NoTask()
"""A task that ignores what it is told."""


class SilentReporter:
    """Reports nothing (the default: library use, tests, ``--quiet`` without ``--verbose``)."""

    @contextmanager
    def step(self, label: str, total: float | None = None, unit: str = "") -> Iterator[Task]:
        yield NO_TASK

    def log(self, text: str) -> None:
        pass


SILENT = SilentReporter()
"""The reporter used where none is given."""


@dataclass
class StepTime:
    """One finished (or running) step: its label, nesting depth and wall time [s]."""

    label: str
    depth: int
    start_s: float
    end_s: float | None = None
    children: list["StepTime"] = field(default_factory=list)

    @property
    def seconds(self) -> float:
        return (self.end_s if self.end_s is not None else time.perf_counter()) - self.start_s


class _ConsoleTask:
    def __init__(self, reporter: "ConsoleReporter", record: StepTime, bar) -> None:
        self.reporter, self.record, self.bar = reporter, record, bar

    def advance(self, amount: float = 1) -> None:
        if self.bar is not None:
            self.bar.update(amount)

    def set_total(self, total: float | None) -> None:
        if self.bar is not None:
            self.bar.total = total
            self.bar.refresh()

    def note(self, text: str) -> None:
        if self.bar is not None:
            self.bar.set_postfix_str(text, refresh=True)


class ConsoleReporter:
    """Progress bars (tqdm) on ``stream`` and, with ``verbose``, the time of every step.

    :param stream: where to draw (stderr).
    :param bars: draw bars; None (default) draws them only when ``stream`` is a terminal.
    :param verbose: print every finished step with its wall time, and :meth:`summary` at the end.
    """

    REFRESH_S = 0.5
    """How often open bars are redrawn, so that a step without a total still shows its clock."""

    def __init__(self, stream: TextIO | None = None, *, bars: bool | None = None, verbose: bool = False) -> None:
        self.stream = stream if stream is not None else sys.stderr
        isatty = getattr(self.stream, "isatty", None)
        self.bars = bool(isatty and isatty()) if bars is None else bars
        self.verbose = verbose
        self.started_s = time.perf_counter()
        self.roots: list[StepTime] = []
        self._stack: list[StepTime] = []
        self._open_bars: list = []
        self._lock = threading.Lock()
        self._ticker: threading.Thread | None = None
        self._stop = threading.Event()

    # ----------------------------------------------------------------- steps
    @contextmanager
    def step(self, label: str, total: float | None = None, unit: str = "") -> Iterator[Task]:
        record = StepTime(label, len(self._stack), time.perf_counter())
        (self._stack[-1].children if self._stack else self.roots).append(record)
        self._stack.append(record)
        bar = self._open_bar(label, total, unit, record.depth) if self.bars else None
        try:
            yield _ConsoleTask(self, record, bar)
        finally:
            record.end_s = time.perf_counter()
            self._stack.pop()
            if bar is not None:
                self._close_bar(bar)
            if self.verbose:
                self.write(f"{'  ' * record.depth}{label}: {record.seconds:.2f} s")

    def log(self, text: str) -> None:
        if self.verbose:
            self.write(text)

    def write(self, text: str) -> None:
        """A line on the stream that does not tear the bars."""
        if self.bars:
            from tqdm import tqdm

            with self._lock:
                tqdm.write(f"gsi-assess: {text}", file=self.stream)
        else:
            print(f"gsi-assess: {text}", file=self.stream, flush=True)

    # -------------------------------------------------------------- summary
    def summary(self) -> str:
        """The total wall time and its split by step (nested steps indented), as text."""
        total = time.perf_counter() - self.started_s
        lines = [f"total wall time {total:.2f} s (from the command line read to the last step), by step:"]
        width = max([len("  " * s.depth + s.label) for s in _walk(self.roots)] + [len("other")])

        def share(seconds: float) -> str:
            return f"{100 * seconds / total:5.1f} %" if total > 0 else ""

        for s in _walk(self.roots):
            lines.append(f"  {('  ' * s.depth + s.label):<{width}}  {s.seconds:8.2f} s  {share(s.seconds)}")
        other = total - sum(s.seconds for s in self.roots)
        lines.append(f"  {'other':<{width}}  {other:8.2f} s  {share(other)}")
        return "\n".join(lines)

    def print_summary(self) -> None:
        if self.verbose:
            for line in self.summary().splitlines():
                self.write(line)

    # ------------------------------------------------------------------ bars
    def _open_bar(self, label: str, total: float | None, unit: str, depth: int):
        from tqdm import tqdm

        fmt = None if total is not None else "{desc}: {elapsed}{postfix}"
        with self._lock:
            bar = tqdm(total=total, desc=label, unit=f" {unit}" if unit else "it", file=self.stream, leave=False,
                       position=depth, dynamic_ncols=True, mininterval=0.2, bar_format=fmt)
            self._open_bars.append(bar)
            if self._ticker is None:
                self._stop.clear()
                self._ticker = threading.Thread(target=self._tick, name="gsi-assess-progress", daemon=True)
                self._ticker.start()
        return bar

    def _close_bar(self, bar) -> None:
        ticker = None
        with self._lock:
            self._open_bars.remove(bar)
            bar.close()
            if not self._open_bars:
                ticker, self._ticker = self._ticker, None
                self._stop.set()
        if ticker is not None:
            ticker.join()  # outside the lock: the ticker takes it to redraw

    def _tick(self) -> None:
        while not self._stop.wait(self.REFRESH_S):
            with self._lock:
                for bar in self._open_bars:
                    bar.refresh()


def _walk(steps: list[StepTime]) -> Iterator[StepTime]:
    for s in steps:
        yield s
        yield from _walk(s.children)
