"""A long process's memory kept flat: the heap's free pages returned after each look and
action.

glibc serves an allocation from `mmap` above a threshold that it raises each time such a
block is freed (up to 32 MB), so after the first few perceptions the depth images,
clouds and KD-trees of every look land on the heap, which fragments: a soak of one run
repeated 20 times grew 20 % before levelling off, and 12 looks alone grew 378 → 488 MB.
`malloc_trim(0)` after each look returns the free pages inside the heap too (the same
looks: 488 → 488 MB).

A fixed threshold of 64 KiB kept the memory flat as well (483 → 483 MB) but made every
large array a fresh mapping whose pages fault in on first touch: a look took 1.16 s
instead of 0.69 s, and 1000 learned push predictions 0.27 s instead of 0.10 s
(docs/benchmarks.md, Soak).
"""

import ctypes
import sys
from functools import cache

__all__ = ["release_free_memory"]


@cache
def _libc() -> ctypes.CDLL | None:
    if not sys.platform.startswith("linux"):
        return None
    try:
        return ctypes.CDLL("libc.so.6")
    except OSError:
        return None


def release_free_memory() -> bool:
    """Returns the free pages of this process's heap to the system (glibc's
    `malloc_trim(0)`); False where there is no glibc or nothing was returned."""
    libc = _libc()
    return libc is not None and bool(libc.malloc_trim(0))
