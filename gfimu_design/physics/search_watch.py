"""Who watches the certified searches of this context: a callback that the branch-and-bound
(:func:`gfimu_design.physics.worst_state_search.search`) calls with the boxes of each round
it bounds, so that a caller can show progress without the search knowing how. The standard
library only: the command line sets it up before it knows whether anything is searched."""

from __future__ import annotations

import contextlib
import contextvars

_WATCHER: contextvars.ContextVar = contextvars.ContextVar("search_watcher", default=None)


@contextlib.contextmanager
def watched(callback):
    """Within it, every search of this context calls ``callback(boxes)`` with the number of
    boxes of each round it bounds (the CLI's progress bar, on a terminal)."""
    token = _WATCHER.set(callback)
    try:
        yield
    finally:
        _WATCHER.reset(token)


def watcher():
    """The callback of the innermost :func:`watched`, or None."""
    return _WATCHER.get()
