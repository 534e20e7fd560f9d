"""Progress of long commands: a bar with an ETA per batch of tasks (on a terminal only), one
line up front when a run will take more than an hour, estimated from its first tasks, and a
count of the boxes a certified search bounds (:class:`SearchProgress`), shown once a command
has run for SEARCH_DELAY_S."""

from __future__ import annotations

import sys
import time
from typing import Any

from .output import PROG

SEARCH_DELAY_S = 2.0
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
            for done, result in enumerate(results, 1):
                bar.update(1)
                self._estimate(time.monotonic() - start, done, len(items))
                yield result

    def _estimate(self, elapsed: float, done: int, total: int) -> None:
        if self._warned or elapsed < PROBE_S or done >= total:
            return
        self._warned = True
        remaining = elapsed / done * (total - done)
        if remaining > LONG_RUN_S:
            print(f"{PROG}: {self.label}: about {remaining / 3600:.1f} h to go ({total:,} "
                  f"tasks); Ctrl-C stops it and keeps any previous output", file=sys.stderr)


class SearchProgress:
    """A callback of :func:`gfimu_design.physics.search_watch.watched`: the boxes that
    the joint grade's searches of this process have bounded, as a bar on stderr once they
    have run for SEARCH_DELAY_S — on a terminal, and not while JSON or CSV goes to a pipe
    (tqdm is imported at the first box, so commands that search nothing never load it)."""

    def __init__(self, fmt: str):
        self.quiet = not sys.stderr.isatty() or (fmt != "table" and not sys.stdout.isatty())
        self.bar: Any = None  # a tqdm bar, made at the first box

    def __call__(self, boxes: int) -> None:
        if self.quiet:
            return
        if self.bar is None:
            from tqdm import tqdm

            self.bar = tqdm(desc="joint grade: certified search", unit=" boxes",
                            delay=SEARCH_DELAY_S, leave=False, file=sys.stderr)
        self.bar.update(boxes)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
