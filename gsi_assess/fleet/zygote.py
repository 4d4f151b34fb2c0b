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

The worker's side is :mod:`.forked`. Worker and zygote talk over a UNIX socket: per dossier, one message carrying the memory limit and
three descriptors (the child's standard input and output, and a socket for the answers: process id,
then exit status). The zygote ends when the worker's end of the socket closes.
"""

from __future__ import annotations

import contextlib
import gc
import importlib
import json
import os
import resource
import selectors
import signal
import socket
import sys

PRELOAD = ("gsi_assess.pipeline", "gsi_assess.fleet.child", "gsi_assess.fleet.tasks", "gsi_assess.fleet.redact",
           "gsi_assess.report.json_report", "gsi_assess.report.html_report", "gsi_assess.report.background",
           "gsi_assess.uncertainty.assess", "matplotlib.figure", "matplotlib.backends.backend_svg", "matplotlib.contour",
           "xml.etree.ElementTree", "multiprocessing", "statistics")
"""Modules imported before the first fork (what every dossier with an HTML report imports)."""

CHILD_FAILED = 70
"""Exit status of a child that failed outside :func:`.child.main` (e.g. setting up its descriptors)."""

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
    _warm_figures()


def _warm_figures() -> None:
    """Draw and write one throwaway figure with every kind of artist the report's figures use.

    What matplotlib does once per process happens here, once, instead of in every child: font
    look-up and loading, the raster formats' registration (PIL's plugins, for the rasterised
    layers), the modules it imports on first use, and the first pass through the SVG writer and
    :func:`~gsi_assess.report.figures.lean_svg`. Nothing of it enters a figure a child draws: every
    report figure sets its own style (``figures.STYLE``) and its SVG depends only on what it shows.
    """
    import numpy as np

    from ..report import figures

    fig, (ax, bars) = figures.subplots(2, 1, figsize=(3.0, 3.0))
    figures.margins(fig)
    x = np.linspace(0.0, 1.0, 12)
    ax.plot(x, x, linewidth=0.8, label="line", **figures.STYLES[1])
    ax.step(x, x, where="post", linewidth=1.0)
    ax.plot(x, x[::-1], linestyle="none", marker="o", markersize=2, rasterized=True)
    ax.axvspan(0.2, 0.4, color="0.9", zorder=0)
    ax.text(0.5, 1.02, "phase", ha="center", va="bottom", transform=ax.get_xaxis_transform(), fontsize=8)
    ax.annotate("point", (0.5, 0.5), textcoords="offset points", xytext=(6, -6), fontsize=8)
    ax.errorbar([0.3], [0.3], yerr=[0.1], fmt="D", capsize=3)
    cs = ax.contour(x, x, np.add.outer(x, x), levels=[0.5, 1.0], colors="0.45", linewidths=0.7)
    ax.clabel(cs, fmt="%.0f", fontsize=7)
    twin = ax.twinx()
    twin.tick_params(labelsize=7, colors="0.4")
    ax.legend(fontsize=8, loc="upper left")
    ax.set_xlabel("time [s]")
    bar = bars.bar([0, 1], [1.0, 2.0], 0.4, hatch="//", edgecolor="black", linewidth=0.5, label="bar")
    bars.bar_label(bar, fmt="%.1f", fontsize=7)
    bars.set_xticks([0, 1], ["a", "b"], rotation=15)
    figures.to_svg(fig)
    _warm_svgplot()


def _warm_svgplot() -> None:
    """Load the font metrics :mod:`~gsi_assess.report.svgplot` measures labels with (every printable
    ASCII character but tab and line breaks) and write one chart of each kind of artist, once, here."""
    import string

    import numpy as np

    from ..report import svgplot

    svgplot.text_width(string.digits + string.ascii_letters + string.punctuation + " ", svgplot.FONT_SIZE)
    chart = svgplot.Figure(3.0, 2.0)
    ax = chart.add_axes(left=0.5, right=0.4, top=0.1, bottom=0.4)
    x = np.linspace(0.0, 1.0, 12)
    ax.line(x, x, label="line", linestyle="--", marker="o", markersize=2)
    ax.line(x, x[::-1], step=True)
    ax.band(x, x - 0.1, x + 0.1, color="#1f5fa8", alpha=0.2, label="band")
    ax.points([0.5], [0.5], marker="X", label="point")
    ax.errorbar(0.5, 0.5, 0.4, 0.6, color="#c0392b", label="interval")
    ax.hline(0.5, linestyle=":")
    ax.vspan(0.2, 0.4, color="0.9")
    ax.annotate(0.5, 0.5, "point", dx_pt=6, dy_pt=-6, va="top")
    ax.xlabel, ax.ylabel = "time [s]", "speed [km/h]"
    ax.legend(loc="upper left")
    ax.twin().line(x, 2 * x)
    ax.points(x, x, marker="^", markersize=2, rasterized=True)
    ax.bars([0.5], [0.5], 0.2, color="0.75", hatch="//", value_format="%.1f")
    ax.contour(*np.meshgrid(x, x), np.add.outer(x, x), [0.5, 1.0], label_format="%.0f")
    chart.svg()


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
    # Everything imported so far lives as long as the zygote: moved out of the collector's view, a
    # child's collections neither walk it nor write to (and so copy) the pages it shares with the zygote.
    gc.collect()
    gc.freeze()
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
                with contextlib.suppress(OSError):
                    reply.send(str(os.waitstatus_to_exitcode(status)).encode())
                reply.close()


def main() -> int:
    serve(socket.socket(fileno=int(sys.argv[1])))
    return 0


if __name__ == "__main__":
    sys.exit(main())
