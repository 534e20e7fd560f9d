"""Progress of long commands: a bar with an ETA per batch of tasks (on a terminal only), one
line up front when a run will take more than an hour, estimated from its first tasks, and,
for every command, a status line (:class:`SearchProgress`): the time it has run and the boxes
its certified searches have bounded, shown from SEARCH_DELAY_S on and redrawn every TICK_S,
whatever the terminal reports of its size (a terminal of no size made tqdm draw nothing)."""

from __future__ import annotations

import os
import sys
import threading
import time

from .output import PROG

SEARCH_DELAY_S = 2.0
TICK_S = 0.5
_BARS = [0]
"""Task bars (:class:`Progress`) drawing now: the status line gives way to them."""
LONG_RUN_S = 3600.0
PROBE_S = 2.0  # the estimate is made once the first tasks have taken this long


class Progress:
    """Wraps an executor (or None: this process) so that each ``map`` shows its progress."""

    def __init__(self, runner, label: str, quiet: bool = False):
        self.runner, self.label, self.quiet = runner, label, quiet
        self._warned = False

    def map(self, func, items, **options):
        from tqdm import tqdm

        items = list(items)
        results = self.runner.map(func, items, **options) if self.runner else map(func, items)
        start = time.monotonic()
        with tqdm(total=len(items), desc=self.label, unit="task", delay=1.0, leave=False,
                  disable=True if self.quiet else None, file=sys.stderr) as bar:
            _BARS[0] += 1
            try:
                for done, result in enumerate(results, 1):
                    bar.update(1)
                    self._estimate(time.monotonic() - start, done, len(items))
                    yield result
            finally:
                _BARS[0] -= 1

    def _estimate(self, elapsed: float, done: int, total: int) -> None:
        if self._warned or elapsed < PROBE_S or done >= total:
            return
        self._warned = True
        remaining = elapsed / done * (total - done)
        if remaining > LONG_RUN_S:
            print(f"{PROG}: {self.label}: about {remaining / 3600:.1f} h to go ({total:,} "
                  f"tasks); Ctrl-C stops it and keeps any previous output", file=sys.stderr)


def _columns() -> int:
    """The width of the terminal stderr is on; 80 where it reports none (0) or no size."""
    try:
        columns = os.get_terminal_size(sys.stderr.fileno()).columns
    except (OSError, ValueError):
        columns = 0
    return columns or 80


class SearchProgress:
    """A callback of :func:`gfimu_design.physics.search_watch.watched` and the command's
    status line on stderr: ``gfimu-design parts: 12 s, 1,234,567 boxes bounded by certified
    searches``, from SEARCH_DELAY_S on, redrawn every TICK_S by a thread (so a search whose
    rounds are slow, a yield's units or a layout search never leave the terminal silent), and
    cleared when the command ends — on a terminal, and not while JSON or CSV goes to a pipe,
    nor under ``--quiet``."""

    def __init__(self, fmt: str, command: str = "", quiet: bool = False):
        self.quiet = quiet or not sys.stderr.isatty() or (
            fmt != "table" and not sys.stdout.isatty())
        self.label = f"{PROG} {command}".strip()
        self.boxes = 0
        self._start = time.monotonic()
        self._stop = threading.Event()
        self._drawn = False
        self._thread = None if self.quiet else threading.Thread(
            target=self._run, daemon=True, name="gfimu-status-line")
        if self._thread is not None:
            self._thread.start()

    def __call__(self, boxes: int) -> None:
        self.boxes += boxes

    def _run(self) -> None:
        if self._stop.wait(SEARCH_DELAY_S):
            return
        while not self._stop.is_set():
            if not _BARS[0]:
                self._draw()
            self._stop.wait(TICK_S)

    def _draw(self) -> None:
        text = f"{self.label}: {time.monotonic() - self._start:.0f} s"
        if self.boxes:
            text += f", {self.boxes:,} boxes bounded by certified searches (joint grade)"
        sys.stderr.write("\r" + text[:max(_columns() - 1, 20)] + "\x1b[K")
        sys.stderr.flush()
        self._drawn = True

    def close(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
        if self._drawn:
            sys.stderr.write("\r\x1b[K")
            sys.stderr.flush()
