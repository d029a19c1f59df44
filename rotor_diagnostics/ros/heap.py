"""A fixed glibc mmap threshold for the long-running processes (nodes and `record`).

glibc serves a request of at least `M_MMAP_THRESHOLD` bytes (128 KiB at start) with its own
mmap, returned to the OS on free, and raises the threshold to the size of each such block
freed. The monitor allocates numpy temporaries of hundreds of KiB for every window, their size
following the speed (a window is a number of revolutions), so after the first ones they come
from the heap, and the heap keeps growing with holes of the old sizes and an untrimmed top
(measured: 10 MB free in a 41 MB heap, creeping up with each change of speed, while the
objects in use stay at 31 MB). Setting the threshold once turns that adjustment off (and
keeps the trim threshold at its 128 KiB default): large temporaries go back to the OS when
freed and the heap stays the size of what is in use.

Only on glibc, and not when the environment sets `MALLOC_MMAP_THRESHOLD_` (the user's choice).
"""

from __future__ import annotations

import ctypes
import os
import platform

#: mallopt(3) parameter number of M_MMAP_THRESHOLD.
M_MMAP_THRESHOLD = -3
#: Bytes from which a request gets its own mapping (twice glibc's starting value).
MMAP_THRESHOLD_BYTES = 256 * 1024


def pin_mmap_threshold(threshold: int = MMAP_THRESHOLD_BYTES) -> bool:
    """Fix glibc's mmap threshold at `threshold` bytes; True when it was set."""
    if platform.libc_ver()[0] != "glibc" or "MALLOC_MMAP_THRESHOLD_" in os.environ:
        return False
    mallopt = ctypes.CDLL(None).mallopt
    mallopt.argtypes, mallopt.restype = (ctypes.c_int, ctypes.c_int), ctypes.c_int
    return mallopt(M_MMAP_THRESHOLD, threshold) == 1
