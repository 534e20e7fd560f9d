"""Running a command with its stderr on a pseudo-terminal, as a person at a terminal sees
it (progress bars show only there)."""

from __future__ import annotations


def on_a_terminal(argv, rows: int = 40, columns: int = 120):
    """Run argv with stderr on a pseudo-terminal of 120 columns; (status, what it showed)."""
    status, chunks = timed_on_a_terminal(argv, rows, columns)
    return status, "".join(text for _, text in chunks)


def timed_on_a_terminal(argv, rows: int = 40, columns: int = 120):
    """Run argv with stderr on a pseudo-terminal of ``rows`` × ``columns`` (0 × 0: one that
    reports no size); (status, [(seconds since the start, text shown then), …])."""
    import fcntl
    import os
    import struct
    import subprocess
    import termios
    import time

    master, slave = os.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", rows, columns, 0, 0))
    start = time.monotonic()
    process = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=slave)
    os.close(slave)
    chunks = []
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:
            break
        if not chunk:
            break
        chunks.append((time.monotonic() - start, chunk.decode("utf-8", "replace")))
    os.close(master)
    return process.wait(), chunks
