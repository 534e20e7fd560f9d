"""Progress of long commands: a bar with an ETA per batch of tasks (on a terminal only), and
one line up front when a run will take more than an hour, estimated from its first tasks."""

from __future__ import annotations

import sys
import time

from .output import PROG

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
