"""Running a command with its stderr on a pseudo-terminal, as a person at a terminal sees
it (progress bars show only there)."""

from __future__ import annotations


def on_a_terminal(argv):
    """Run argv with stderr on a pseudo-terminal of 120 columns; (status, what it showed)."""
    import fcntl
    import os
    import struct
    import subprocess
    import termios

    master, slave = os.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 120, 0, 0))
    process = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=slave)
    os.close(slave)
    shown = b""
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:
            break
        if not chunk:
            break
        shown += chunk
    os.close(master)
    return process.wait(), shown.decode("utf-8", "replace")
