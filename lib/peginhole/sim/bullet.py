"""The one place the package imports pybullet and opens a physics client.

pybullet's C library writes a build-time banner to standard error when it is imported and
``argv[0]=`` to standard output when a client connects, straight to the process's file
descriptors 1 and 2 (below Python's ``sys.stdout``/``sys.stderr``). In a notebook kernel that
text lands in the saved cell outputs, so both happen here with the two descriptors pointed at
the null device for their duration. Errors still surface: pybullet raises Python exceptions,
which are printed after the block.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
from collections.abc import Iterator


@contextlib.contextmanager
def c_output_silenced() -> Iterator[None]:
    """Discard what C code writes to file descriptors 1 and 2 inside the block."""
    libc = ctypes.CDLL(None)
    sys.stdout.flush()
    sys.stderr.flush()
    libc.fflush(None)
    saved = [os.dup(1), os.dup(2)]
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        libc.fflush(None)  # what C's stdio buffered inside the block goes to the null device too
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


with c_output_silenced():  # the banner is written at import
    import pybullet as pb  # noqa: E402
    import pybullet_data  # noqa: E402
    from pybullet_utils import bullet_client  # noqa: E402


def connect_direct() -> bullet_client.BulletClient:
    """A new headless (``DIRECT``) physics client, without pybullet's connect banner."""
    with c_output_silenced():
        return bullet_client.BulletClient(connection_mode=pb.DIRECT)


__all__ = ["bullet_client", "c_output_silenced", "connect_direct", "pb", "pybullet_data"]
