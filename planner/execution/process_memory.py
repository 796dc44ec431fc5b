"""A long process's memory kept flat: large arrays from mmap, not the heap.

glibc serves an allocation from `mmap` above a threshold that it raises each time such a
block is freed (up to 32 MB), so after the first few perceptions the depth images,
clouds and KD-trees of every look land on the heap, which fragments and keeps growing
for several runs: a soak of one run repeated 20 times grew 20 % before levelling off,
and 12 looks alone grew 378 → 488 MB. A fixed threshold of 64 KiB keeps them on `mmap`,
returned whole when freed (the same looks: 336 → 346 MB).
"""

import ctypes
import sys

__all__ = ["MMAP_THRESHOLD_BYTES", "fix_mmap_threshold"]

MMAP_THRESHOLD_BYTES = 64 * 1024
_M_MMAP_THRESHOLD = -3
"""mallopt's parameter number (malloc.h); setting it also stops the dynamic adjustment."""


def fix_mmap_threshold(threshold_bytes: int = MMAP_THRESHOLD_BYTES) -> bool:
    """Sets glibc's mmap threshold for this process; False where there is no glibc."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL("libc.so.6")
    except OSError:
        return False
    return bool(libc.mallopt(_M_MMAP_THRESHOLD, int(threshold_bytes)))
