"""Freed heap pages go back to the system."""

import sys

import numpy as np
import pytest

from planner.execution.process_memory import release_free_memory


def _resident_pages() -> int:
    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1])


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's malloc_trim")
def test_pages_freed_inside_the_heap_are_returned() -> None:
    # blocks below glibc's mmap threshold live on the heap; with one still in use above
    # them, freeing them cannot shrink the heap from its top, and their pages stay
    # resident until the heap is trimmed
    blocks = [np.ones(1000) for _ in range(20_000)]  # 160 MB in 8 kB blocks
    in_use_above = np.ones(1000)
    del blocks
    freed = _resident_pages()
    release_free_memory()
    assert _resident_pages() < freed - 20_000  # at least 80 MB of the 160 returned
    assert in_use_above.sum() == 1000
